#!/usr/bin/env python3
"""Click tracks across a range of tempi through `raybeat analyze --frames`: which ones end with
the beat clock at half the clicks' tempo. A click track has no harmony, so the harmonic cue
(audio::harmony) must leave its doubled tempo alone; where a click falls on the cue's chroma
hops drifts with the tempo, and at some tempi that drift looks like a consistent difference
between the two half-beat grids. The clicks are those of tests/integration/support/signals.rs (30 ms of a
1500 Hz tone and noise, decaying with 8 ms), from 0.25 s on, 60 s long, 44.1 kHz mono.

    cargo build --release && python3 scripts/analysis/click_sweep.py [FROM TO STEP] [-- --config CFG.json]
"""
import json, pathlib, subprocess, sys, tempfile, wave
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "target/release/raybeat"
args = sys.argv[1:]
extra = args[args.index("--") + 1:] if "--" in args else []
args = args[:args.index("--")] if "--" in args else args
lo, hi, step = (float(a) for a in args) if args else (140.0, 200.0, 1.0)
SR, SECS = 44_100, 60.0
rng = np.random.default_rng(7)
halved = []
tempi = np.arange(lo, hi + 1e-9, step)
for bpm in tempi:
    x = np.zeros(int(SECS * SR))
    n = int(0.03 * SR)
    t = np.arange(n) / SR
    for start in np.arange(0.25, SECS, 60.0 / bpm):
        i = int(round(start * SR))
        seg = 0.5 * (0.6 * np.sin(2 * np.pi * 1500 * t) + 0.4 * rng.uniform(-1, 1, n)) * np.exp(-t / 0.008)
        seg = seg[: max(0, len(x) - i)]
        x[i:i + len(seg)] += seg
    path = pathlib.Path(tempfile.gettempdir()) / "raybeat_click_sweep.wav"
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1); w.setsampwidth(2); w.setframerate(SR)
        w.writeframes((np.clip(x, -1, 1) * 32767).astype("<i2").tobytes())
    frames = path.with_suffix(".jsonl")
    subprocess.run([str(BIN), "analyze", str(path), "--frames", str(frames)] + extra, check=True, capture_output=True)
    last = json.loads(frames.read_text().splitlines()[-1])["beat"]["bpm"]
    if last < 0.75 * bpm:
        halved.append(f"{bpm:g} (clock at {last:.2f})")
print(f"click tracks {lo:g}-{hi:g} BPM every {step:g}: {len(halved)} of {len(tempi)} end at half tempo" + (": " + ", ".join(halved) if halved else ""))
