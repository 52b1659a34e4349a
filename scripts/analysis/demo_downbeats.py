#!/usr/bin/env python3
"""Downbeat F of the built-in demo song against its bar starts, whole song and per part.

    python3 scripts/analysis/demo_downbeats.py [--raybeat target/release/raybeat] [--config CFG.json ...]

The bar starts follow the part table of server/core/src/audio/demo.rs (15 bars at 124 BPM,
3 at 124, 9 at 80, 17 at 160, then the final downbeat); every part is in 4/4. Each --config
is one more row (analyzer settings as `raybeat analyze --config` takes them).
"""
import argparse
import json
import subprocess

import mir_eval
import numpy as np

PARTS = [("happy", 15, 124.0), ("break", 3, 124.0), ("sad", 9, 80.0), ("angry", 17, 160.0)]


def bar_starts():
    t, down, spans = 0.0, [], []
    for name, bars, bpm in PARTS:
        start = t
        for _ in range(bars):
            down.append(t)
            t += 4 * 60.0 / bpm
        spans.append((name, start, t))
    return np.array(down + [t]), spans


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raybeat", default="target/release/raybeat")
    ap.add_argument("--config", action="append", default=[None])
    args = ap.parse_args()
    truth, spans = bar_starts()
    print("| settings | downbeat F | " + " | ".join(n for n, _, _ in spans) + " |")
    print("|---|---:|" + "---:|" * len(spans))
    for cfg in args.config:
        cmd = [args.raybeat, "analyze", "--demo", "--json"] + (["--config", cfg] if cfg else [])
        est = np.array(json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)["downbeats"])
        whole = mir_eval.beat.f_measure(mir_eval.beat.trim_beats(truth), mir_eval.beat.trim_beats(est))
        # per part: the estimate's downbeats from just before the part's first bar line
        parts = [mir_eval.beat.f_measure(truth[(truth >= a) & (truth < b)], est[(est >= a - 0.1) & (est < b - 0.1)]) for _, a, b in spans]
        print(f"| {cfg or 'defaults'} | {whole:.3f} | " + " | ".join(f"{p:.2f}" for p in parts) + " |")


if __name__ == "__main__":
    main()
