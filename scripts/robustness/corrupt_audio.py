#!/usr/bin/env python3
"""Corrupted audio through `raybeat analyze`: every case must exit 0 (what decodes is analysed)
or 2 (bad input, one line naming the file), never panic, hang or put a null in a frame.

    cargo build --release && python3 scripts/robustness/corrupt_audio.py [SEED] [CASES] [BINARY]

Seeds: the four fixtures in tests/data and WAVs of every sample format written here; each case
applies one corruption (bit flips, a cut, header garbage, random bytes inserted, a stretch
zeroed or repeated). Failing cases are kept as /tmp/raybeat-corrupt/bad*.bin.
"""
import random, subprocess, sys, collections, pathlib, tempfile
ROOT = pathlib.Path(__file__).resolve().parents[2]
random.seed(int(sys.argv[1]) if len(sys.argv) > 1 else 1)
B = sys.argv[3] if len(sys.argv) > 3 else str(ROOT / "target/release/raybeat")
OUT = pathlib.Path(tempfile.gettempdir()) / "raybeat-corrupt"
OUT.mkdir(exist_ok=True)
src = [ROOT / "tests/data" / f"sine440_880_stereo.{e}" for e in ("flac", "mp3", "ogg", "opus.ogg")]
# a short wav of each integer depth
import struct, math
def wav(bits, ch, sr, n, fmt=1):
    data = bytearray()
    for i in range(n):
        for c in range(ch):
            v = math.sin(2*math.pi*440*i/sr)
            if fmt == 3: data += struct.pack('<f', v)
            elif bits == 8: data += bytes([int(128 + 100*v)])
            elif bits == 16: data += struct.pack('<h', int(20000*v))
            elif bits == 24: data += int(4000000*v).to_bytes(3, 'little', signed=True)
            else: data += struct.pack('<i', int(1e9*v))
    ba = bits//8
    hdr = b'RIFF' + struct.pack('<I', 36+len(data)) + b'WAVEfmt ' + struct.pack('<IHHIIHH', 16, fmt, ch, sr, sr*ch*ba, ch*ba, bits) + b'data' + struct.pack('<I', len(data))
    return bytes(hdr + data)
seeds = [open(p,'rb').read() for p in src]
seeds += [wav(8,1,8000,4000), wav(16,2,44100,20000), wav(24,3,48000,9000), wav(32,1,96000,20000), wav(32,2,22050,10000,3)]
results = collections.Counter(); bad = []
for it in range(int(sys.argv[2]) if len(sys.argv) > 2 else 200):
    s = bytearray(random.choice(seeds))
    op = random.choice(['flip','trunc','zero','dup','hdr','insert'])
    if op == 'flip':
        for _ in range(random.randint(1, 50)): s[random.randrange(len(s))] ^= 1 << random.randrange(8)
    elif op == 'trunc': s = s[:random.randrange(len(s))]
    elif op == 'zero':
        a = random.randrange(len(s)); s[a:a+random.randint(1,4096)] = bytes(min(4096, len(s)-a))
    elif op == 'dup':
        a = random.randrange(len(s)); s = s[:a] + s[a:a+random.randint(1,2000)]*random.randint(2,5) + s[a:]
    elif op == 'hdr':
        for _ in range(random.randint(1,6)):
            i = random.randrange(min(64, len(s))); s[i] = random.randrange(256)
    elif op == 'insert':
        a = random.randrange(len(s)); s = s[:a] + random.randbytes(random.randint(1,500)) + s[a:]
    p = OUT / "case.bin"
    open(p,'wb').write(s)
    try:
        r = subprocess.run([B, "analyze", str(p), "--json", "--frames", str(OUT / "f.jsonl")], capture_output=True, text=True, timeout=60)
        if r.returncode == 0 and "null" in open(str(OUT / "f.jsonl")).read(): bad.append(("null-in-frames", op, 0, ""))
        code = r.returncode
        err = r.stderr
        one_line = err.strip().count("\n") == 0 and str(p) in err
        if 'panick' in err or code not in (0, 2) or (code == 2 and not one_line):
            k = f"bad{it}"; open(OUT / f"{k}.bin", 'wb').write(s); bad.append((k, op, code, err[-300:]))
        results[(op, code)] += 1
    except subprocess.TimeoutExpired:
        k = f"hang{it}"; open(OUT / f"{k}.bin", 'wb').write(s); bad.append((k, op, 'timeout', ''))
print("(corruption, exit code): cases", sorted(results.items()))
for b in bad: print("BAD", b)
print(f"{sum(results.values())} cases, {len(bad)} bad")
sys.exit(1 if bad else 0)
