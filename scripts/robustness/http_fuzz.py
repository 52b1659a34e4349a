#!/usr/bin/env python3
"""Random parameter bodies and corrupt uploads against a running `raybeat serve`: no answer may
be a 5xx, a rejected body must say why, stored overrides stay finite, and the server stays up.

    cargo build --release && python3 scripts/robustness/http_fuzz.py [SEED] [BODIES] [BINARY]

Starts the server itself on a free loopback port with a fresh data folder. Needs requests.
"""
import json, random, requests, collections, sys, subprocess, tempfile, time, socket, pathlib, shutil
ROOT = pathlib.Path(__file__).resolve().parents[2]
random.seed(int(sys.argv[1]) if len(sys.argv) > 1 else 1)
BIN = sys.argv[3] if len(sys.argv) > 3 else str(ROOT / "target/release/raybeat")
sock = socket.socket(); sock.bind(("127.0.0.1", 0)); port = sock.getsockname()[1]; sock.close()
U = f"http://127.0.0.1:{port}"
data_dir = tempfile.mkdtemp(prefix="raybeat-fuzz-")
server = subprocess.Popen([BIN, "serve", "--addr", f"127.0.0.1:{port}", "--data", data_dir], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
for _ in range(100):
    try:
        requests.get(U + "/api/health", timeout=1); break
    except requests.ConnectionError:
        time.sleep(0.1)
catalog = requests.get(U + "/api/scenes").json()["scenes"]
scenes = [s["name"] for s in catalog]
pnames = [p["name"] for s in catalog for p in s["params"]]
def rv(depth=0):
    c = random.randrange(10 if depth < 3 else 6)
    return [lambda: random.choice([0, -1, 1e308, -1e308, 1e-45, 3.5, 2**63, -2**64]), lambda: random.choice(["", "x"*10000, "NaN", "Infinity", "menger", "\u0000", "é"]),
            lambda: None, lambda: random.choice([True, False]), lambda: random.choice(pnames), lambda: random.choice(scenes),
            lambda: [rv(depth+1) for _ in range(random.randrange(4))], lambda: {random.choice(pnames + ["source","gain","offset","smoothing_s","param","x"]): rv(depth+1) for _ in range(random.randrange(4))},
            lambda: {"param": random.choice(pnames), "source": random.choice(["levels.bass","beat.phase","lfos.x","nope","",None]), "gain": rv(depth+1)},
            lambda: [{"param": random.choice(pnames), "source": random.choice(["levels.bass","hits.all","x"]), "gain": rv(depth+1), "offset": rv(depth+1)}]][c]()
codes = collections.Counter(); bad = []
for i in range(int(sys.argv[2]) if len(sys.argv) > 2 else 500):
    body = {k: rv() for k in random.sample(["scene", "overrides", "mappings", "reset_mappings", "extra"], random.randrange(5))}
    if random.random() < 0.3: body["scene"] = random.choice(scenes)
    if random.random() < 0.3: body["overrides"] = {random.choice(pnames + ["bogus"]): rv() for _ in range(3)}
    method = random.choice(["put", "patch"])
    data = json.dumps(body, allow_nan=True)
    if random.random() < 0.1: data = data[:random.randrange(len(data)+1)]
    r = getattr(requests, method)(U + "/api/params", data=data, headers={"content-type": random.choice(["application/json", "application/json", "text/plain"])})
    codes[(method, r.status_code)] += 1
    if r.status_code >= 500 or (r.status_code >= 400 and not r.text): bad.append((method, data[:300], r.status_code, r.text[:200]))
    if r.status_code == 200:
        v = requests.get(U + "/api/params").json()
        if any(not isinstance(x, (int, float)) or x != x or abs(x) == float('inf') for x in v["overrides"].values()): bad.append(("stored non-finite", data[:200]))
for p in ["/api/songs/%2e%2e", "/api/songs/" + "x"*5000, "/api/songs/demo/audio", "/api/songs/nope/audio", "/api/fpga/ws?scene=nope"]:
    r = requests.get(U + p); codes[("get", p[:30], r.status_code)] += 1
fixtures = [ROOT / "tests/data" / f"sine440_880_stereo.{e}" for e in ("flac", "mp3", "ogg")]
for i in range(60):
    s = bytearray(random.choice(fixtures).read_bytes())
    for _ in range(random.randint(1, 30)): s[random.randrange(len(s))] ^= 1 << random.randrange(8)
    if random.random() < 0.3: s = s[:random.randrange(len(s))]
    name = random.choice(["a.flac", "b.mp3", "c.ogg", "d", "../../e.wav"])
    r = requests.post(U + "/api/songs", files={"file": (name, bytes(s))})
    codes[("upload", r.status_code)] += 1
    if r.status_code not in (201, 415): bad.append(("upload", name, r.status_code, r.text[:200]))
alive = requests.get(U + "/api/health").ok
server.terminate(); server.wait()
shutil.rmtree(data_dir, ignore_errors=True)
print(sorted(codes.items(), key=str))
for b in bad[:20]: print("BAD", b)
print(f"{sum(codes.values())} requests, {len(bad)} bad, server {'up' if alive else 'DOWN'} at the end")
sys.exit(0 if alive and not bad else 1)
