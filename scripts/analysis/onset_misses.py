#!/usr/bin/env python3
"""Where raybeat's onsets go wrong on one rendered planetblupi song.

Prints the misses by MIDI instrument (channel, or GM drum note), how many misses follow the
previous true onset within 50 ms (closer than the detector's minimum interval), and, for
detections less than 100 ms apart, the onset flux between the two peaks (recomputed here the
way `server/core/src/audio/onset.rs` computes the trackers' plain flux; the peak picker reads a
whitened one since the "Adaptive whitening" change) for false and true pairs. The numbers in
docs/analysis.md ("music001's onsets") come from:

    cargo build --release
    python3 scripts/analysis/onset_misses.py music001
    echo '{"onset": {"min_interval_s": 0.03}}' > /tmp/mi.json
    python3 scripts/analysis/onset_misses.py music000 --config /tmp/mi.json

Extra arguments go to `raybeat analyze`. Needs mido, mir_eval, numpy, soundfile.
"""
import collections, json, pathlib, subprocess, sys

import mido
import mir_eval
import numpy as np
import soundfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
SONGS = ROOT / "tests/data/generated/planetblupi"


def onset_flux(path):
    """Flux per onset hop and the onset time a peak there stands for (onset.rs's formula)."""
    x, sr = soundfile.read(str(path), dtype="float32")
    x = x.mean(axis=1) if x.ndim > 1 else x
    hop, win = 256, 1024  # 5.8 ms hop, window of 4 hops at 44.1 kHz
    w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(win) / win)
    n = (len(x) - win) // hop
    frames = x[np.arange(win)[None, :] + hop * np.arange(n)[:, None]] * w
    mag = np.abs(np.fft.rfft(frames, axis=1)) * 2 / w.sum()
    lo, hi = int(np.ceil(30 / (sr / win))), int(16000 / (sr / win))
    log = np.log1p(1000 * mag[:, lo:hi])
    ref = np.maximum(np.maximum(np.roll(log, 1, 1), log), np.roll(log, -1, 1))
    rise = np.zeros_like(log)
    rise[2:] = np.maximum(log[2:] - ref[:-2], 0)  # against the spectrum two hops back
    end = (hop * np.arange(n) + win) / sr
    return rise.mean(axis=1), end - 0.48 * win / sr


def instruments(notes, t):
    """The instruments with a note-on within 30 ms of t (the truth merges within 30 ms)."""
    near = [k for (nt, k) in notes if abs(nt - t) < 0.03]
    return tuple(sorted(set(near)))


def main():
    song, extra = sys.argv[1], sys.argv[2:]
    wav, mid = SONGS / f"{song}.wav", SONGS / f"{song}.mid"
    cmd = [str(ROOT / "target/release/raybeat"), "analyze", str(wav), "--json", "--truth-midi", str(mid)] + extra
    res = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    est, ref = np.array(res["onsets"]), np.array(res["truth"]["onsets"])
    pairs = mir_eval.util.match_events(ref, est, 0.05)
    hit_ref, hit_est = {i for i, _ in pairs}, {j for _, j in pairs}
    missed = [i for i in range(len(ref)) if i not in hit_ref]
    false = [j for j in range(len(est)) if j not in hit_est]
    print(f"{song}: {len(ref)} true onsets, {len(est)} detected, {len(missed)} missed, {len(false)} false")

    notes, t = [], 0.0
    for msg in mido.MidiFile(str(mid)):
        t += msg.time
        if msg.type == "note_on" and msg.velocity > 0:
            notes.append((t, f"drum{msg.note}" if msg.channel == 9 else f"ch{msg.channel}"))
    every = collections.Counter(instruments(notes, r) for r in ref)
    miss_by = collections.Counter(instruments(notes, ref[i]) for i in missed)
    for key, count in miss_by.most_common(10):
        print(f"  missed {count:3d} of {every[key]:3d}  {' + '.join(key) or '(no note within 30 ms)'}")
    close = [i for i in missed if i > 0 and ref[i] - ref[i - 1] < 0.05]
    print(f"  missed onsets within 50 ms after the previous true onset: {len(close)} "
          f"(true onsets that close: {int((np.diff(ref) < 0.05).sum())})")

    flux, ft = onset_flux(wav)
    peaks = np.where((flux[1:-1] > flux[:-2]) & (flux[1:-1] >= flux[2:]))[0] + 1

    def peak(at):
        return peaks[np.argmin(np.abs(ft[peaks] - at))]

    def describe(kind, js):
        if not js:
            return
        a = [(peak(est[j - 1]), peak(est[j])) for j in js]
        valley = [flux[min(p, q):max(p, q) + 1].min() / min(flux[p], flux[q]) for p, q in a]
        ratio = [flux[q] / flux[p] for p, q in a]
        pct = lambda v: " / ".join(f"{x:.2f}" for x in np.percentile(v, [10, 50, 90]))
        print(f"  {kind} detections < 100 ms after the previous one: {len(js)}; flux valley / smaller peak "
              f"(10/50/90%) {pct(valley)}; second / first peak {pct(ratio)}")

    describe("false", [j for j in false if j > 0 and est[j] - est[j - 1] < 0.1])
    describe("true", [j for j in hit_est if j > 0 and j - 1 in hit_est and est[j] - est[j - 1] < 0.1])


if __name__ == "__main__":
    main()
