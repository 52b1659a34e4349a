#!/usr/bin/env python3
"""Is harmonic change a usable metrical-level / phase cue on the planetblupi songs?
(docs/analysis.md, "Metrical level: what was tried".) A causal chroma-change signal:
12-bin chroma of a 4096-point Hann FFT every 512 samples (bins 60-2000 Hz, each to its nearest
pitch class, magnitudes), unit-normalised; change = 1 - cosine(chroma now, chroma 80 ms ago).
A position's change is the largest change in the 150 ms after it (the window ends after the note).

Prints per song
 * truth: mean change at eight positions over two notated beats (0 = beat A, 2 = its off-beat,
   4 = beat B, 6 = its off-beat; A is the parity with more change);
 * level test on raybeat's default beats: parity contrast max(even, odd) / min(even, odd) of the
   mean change over 16-beat windows (median, 10th and 90th percentile);
 * phase test on raybeat's beats without octave doubling (tempo.double_ratio 10): off-beat /
   on-beat mean change over 16-beat windows, and beat F (mir_eval) of those beats as they are
   and with every window whose ratio exceeds K shifted by half a period.

    cargo build --release && python3 scripts/analysis/harmonic_change.py music000 music002 ...
"""
import json, pathlib, subprocess, sys, tempfile, wave

import numpy as np
import mir_eval

ROOT = pathlib.Path(__file__).resolve().parents[2]
SONGS = ROOT / "tests/data/generated/planetblupi"
RAYBEAT = ROOT / "target/release/raybeat"
N, HOP, LAG_S, AFTER_S, WIN = 4096, 512, 0.08, 0.15, 16


def read_mono(path):
    with wave.open(str(path)) as w:
        sr, ch, n = w.getframerate(), w.getnchannels(), w.getnframes()
        x = np.frombuffer(w.readframes(n), dtype=np.int16).astype(np.float32) / 32768
    return x.reshape(-1, ch).mean(axis=1), sr


def change_signal(x, sr):
    frames = np.lib.stride_tricks.sliding_window_view(x, N)[::HOP] * np.hanning(N)
    mag = np.abs(np.fft.rfft(frames, axis=1))
    hz = np.fft.rfftfreq(N, 1 / sr)
    keep = (hz >= 60) & (hz <= 2000)
    pc = np.round(12 * np.log2(hz[keep] / 440.0)).astype(int) % 12
    chroma = np.zeros((len(frames), 12))
    for p in range(12):
        chroma[:, p] = mag[:, keep][:, pc == p].sum(axis=1)
    chroma /= np.linalg.norm(chroma, axis=1, keepdims=True) + 1e-9
    lag = round(LAG_S * sr / HOP)
    change = np.zeros(len(frames))
    change[lag:] = 1 - np.sum(chroma[lag:] * chroma[:-lag], axis=1)
    t_end = (np.arange(len(frames)) * HOP + N) / sr
    return t_end, change


def sampler(t_end, change):
    def at(x):
        i0, i1 = np.searchsorted(t_end, x), np.searchsorted(t_end, x + AFTER_S)
        return change[i0:i1].max() if i1 > i0 else 0.0
    return at


def raybeat(song, cfg=None):
    cmd = [str(RAYBEAT), "analyze", str(SONGS / f"{song}.wav"), "--json", "--truth-midi", str(SONGS / f"{song}.mid")]
    with tempfile.NamedTemporaryFile("w", suffix=".json") as f:
        if cfg:
            json.dump(cfg, f)
            f.flush()
            cmd += ["--config", f.name]
        return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def windows(beats):
    return [beats[i:i + WIN] for i in range(0, len(beats) - WIN + 1, WIN)]


def beat_f(ref, est):
    return mir_eval.beat.f_measure(mir_eval.beat.trim_beats(np.asarray(ref)), mir_eval.beat.trim_beats(np.asarray(est)))


def main():
    ks = [1.1, 1.2, 1.3, 1.5]
    for song in sys.argv[1:]:
        at = sampler(*change_signal(*read_mono(SONGS / f"{song}.wav")))
        d = raybeat(song)
        truth = np.array(d["truth"]["beats"])
        tb = truth[(truth > 3) & (truth < truth[-1] - 3)]
        p = np.median(np.diff(tb))
        prof = np.array([[np.mean([at(x + k * p / 4) for x in tb[par::2]]) for k in range(8)] for par in (0, 1)])
        prof = prof[np.argmax(prof[:, 0])]
        print(f"{song}: truth {60 / p:.1f} BPM, change at 8 positions over two beats: " + " ".join(f"{v:.3f}" for v in prof))
        b = np.array(d["beats"])
        c = []
        for w in windows(b):
            e, o = np.mean([at(x) for x in w[0::2]]), np.mean([at(x) for x in w[1::2]])
            c.append(max(e, o) / max(min(e, o), 1e-9))
        print(f"  default  {d['tempo_bpm']:6.1f} BPM beat F {d['scores']['beat_f']:.3f}; parity contrast per {WIN} beats: "
              f"median {np.median(c):.2f} (10-90% {np.percentile(c, 10):.2f}-{np.percentile(c, 90):.2f})")
        d2 = raybeat(song, {"tempo": {"double_ratio": 10.0}})
        b2 = np.array(d2["beats"])
        p2 = np.median(np.diff(b2))
        r = []
        for w in windows(b2):
            on, off = np.mean([at(x) for x in w]), np.mean([at(x + p2 / 2) for x in w])
            r.append(off / max(on, 1e-9))
        shifted = {}
        for k in ks:
            out = []
            for w, ri in zip(windows(b2), r):
                out.extend(w + p2 / 2 if ri > k else w)
            out.extend(b2[len(windows(b2)) * WIN:])
            shifted[k] = beat_f(truth, np.array(out))
        print(f"  no-double {d2['tempo_bpm']:6.1f} BPM beat F {d2['scores']['beat_f']:.3f}; off/on change per {WIN} beats: "
              f"median {np.median(r):.2f} (10-90% {np.percentile(r, 10):.2f}-{np.percentile(r, 90):.2f}); shifted where > K: "
              + ", ".join(f"K {k}: F {f:.3f}" for k, f in shifted.items()))


if __name__ == "__main__":
    main()
