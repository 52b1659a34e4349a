#!/usr/bin/env python3
"""Side-by-side accuracy of raybeat, aubio and librosa on the rendered planetblupi songs and
the tiled Amen break, scored with PyPI mir_eval (the standard scorer). Also cross-checks
raybeat's own Rust scorer (reported in its --json) against mir_eval on the same estimates.

Regenerate docs/analysis.md's table (the one command):
    cargo build --release && python3 scripts/analysis/compare.py --write docs/analysis.md
"""
import argparse, json, pathlib, subprocess, sys, time

import numpy as np
import mir_eval

ROOT = pathlib.Path(__file__).resolve().parents[2]
GEN = ROOT / "tests/data/generated"
MIDI = pathlib.Path("/usr/share/planetblupi/music")


def run(cmd):
    t = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return out, time.perf_counter() - t


def times(text):
    return np.array(sorted(float(l.split()[0]) for l in text.splitlines() if l.strip()))


def beat_scores(ref, est):
    r, e = mir_eval.beat.trim_beats(np.asarray(ref)), mir_eval.beat.trim_beats(np.asarray(est))
    f = mir_eval.beat.f_measure(r, e)
    cmlc, cmlt, amlc, amlt = mir_eval.beat.continuity(r, e)
    return f, cmlt, amlt


def onset_f(ref, est):
    if len(ref) == 0 or len(est) == 0:
        return 0.0
    return mir_eval.onset.f_measure(np.asarray(ref), np.asarray(est), window=0.05)[0]


def timing_errors(ref, est, window):
    """Signed errors (est - ref, s) of the one-to-one matches mir_eval would make."""
    if ref is None or len(ref) == 0 or len(est) == 0:
        return []
    pairs = mir_eval.util.match_events(np.asarray(ref), np.asarray(est), window)
    return [est[j] - ref[i] for i, j in pairs]


def librosa_estimates(path):
    import librosa
    y, sr = librosa.load(str(path), sr=22050, mono=True)
    onsets = librosa.onset.onset_detect(y=y, sr=sr, units="time")
    tempo, beats = librosa.beat.beat_track(y=y, sr=sr, units="time")
    return onsets, beats, float(np.atleast_1d(tempo)[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raybeat", default=str(ROOT / "target/release/raybeat"))
    ap.add_argument("--write", help="markdown file whose table block is replaced")
    ap.add_argument("--no-librosa", action="store_true")
    ap.add_argument("--config", help="analyzer settings file passed to `raybeat analyze --config`")
    args = ap.parse_args()
    subprocess.run(["bash", str(ROOT / "scripts/analysis/render_songs.sh")], check=True)

    cases = []
    # render_songs.sh cuts each song to its first 90 s; the cut MIDI is the ground truth
    for mid in sorted(MIDI.glob("*.mid")):
        cut = GEN / "planetblupi" / mid.name
        cases.append((mid.stem, cut.with_suffix(".wav"), cut))
    cases.append(("amen x20", GEN / "amen_x20.wav", None))

    rows, scorer_diffs = [], []
    errs = {}  # (tool, "onset"|"beat") -> signed timing errors over all songs
    for name, wav, mid in cases:
        cmd = [args.raybeat, "analyze", str(wav), "--json"] + (["--config", args.config] if args.config else [])
        if mid:
            cmd += ["--truth-midi", str(mid)]
        out, _ = run(cmd)
        rb = json.loads(out)
        if mid:
            ref_beats, ref_onsets = np.array(rb["truth"]["beats"]), np.array(rb["truth"]["onsets"])
            true_bpm = rb["truth"]["tempi"][0][1]
        else:
            beat = 1.753311 / 4
            ref_beats = np.arange(80) * beat
            ref_onsets = None
            true_bpm = 60 / beat
        est = {"raybeat": (np.array(rb["onsets"]), np.array(rb["beats"]), rb["tempo_bpm"])}
        a_on, _ = run(["aubio", "onset", "-i", str(wav)])
        a_bt, _ = run(["aubio", "beat", "-i", str(wav)])
        a_beats = times(a_bt)
        a_bpm = 60 / np.median(np.diff(a_beats)) if len(a_beats) > 1 else 0.0
        est["aubio"] = (times(a_on), a_beats, a_bpm)
        if not args.no_librosa:
            est["librosa"] = librosa_estimates(wav)
        row = {"name": name, "true_bpm": true_bpm}
        for tool, (on, bt, bpm) in est.items():
            errs.setdefault((tool, "onset"), []).extend(timing_errors(ref_onsets, np.asarray(on), 0.05))
            errs.setdefault((tool, "beat"), []).extend(timing_errors(ref_beats, np.asarray(bt), 0.07))
            f, cmlt, amlt = beat_scores(ref_beats, bt)
            row[tool] = {"bpm": bpm, "beat_f": f, "cmlt": cmlt, "amlt": amlt,
                         "onset_f": None if ref_onsets is None else onset_f(ref_onsets, on)}
        if mid:
            sc = rb["scores"]
            r = row["raybeat"]
            scorer_diffs.append(max(abs(sc["beat_f"] - r["beat_f"]), abs(sc["cml_t"] - r["cmlt"]),
                                    abs(sc["onset_f"] - r["onset_f"])))
        rows.append(row)
        print(name, json.dumps({k: v for k, v in row.items() if k != "name"}), file=sys.stderr)

    tools = [t for t in ["raybeat", "aubio", "librosa"] if t in rows[0]]
    fmt = lambda v: "-" if v is None else f"{v:.3f}"
    lines = ["| song | true BPM | " + " | ".join(f"{t} BPM" for t in tools) + " | "
             + " | ".join(f"beat F {t}" for t in tools) + " | " + " | ".join(f"CMLt {t}" for t in tools)
             + " | " + " | ".join(f"AMLt {t}" for t in tools)
             + " | " + " | ".join(f"onset F {t}" for t in tools) + " |",
             "|" + "---|" * (2 + 5 * len(tools))]
    for r in rows:
        lines.append(f"| {r['name']} | {r['true_bpm']:.1f} | " + " | ".join(f"{r[t]['bpm']:.1f}" for t in tools) + " | "
                     + " | ".join(fmt(r[t]["beat_f"]) for t in tools) + " | "
                     + " | ".join(fmt(r[t]["cmlt"]) for t in tools) + " | "
                     + " | ".join(fmt(r[t]["amlt"]) for t in tools) + " | "
                     + " | ".join(fmt(r[t]["onset_f"]) for t in tools) + " |")
    mean = lambda t, k: np.mean([r[t][k] for r in rows if r[t][k] is not None])
    lines.append("| **mean** | | " + " | ".join("" for _ in tools) + " | "
                 + " | ".join(f"**{mean(t, 'beat_f'):.3f}**" for t in tools) + " | "
                 + " | ".join(f"**{mean(t, 'cmlt'):.3f}**" for t in tools) + " | "
                 + " | ".join(f"**{mean(t, 'amlt'):.3f}**" for t in tools) + " | "
                 + " | ".join(f"**{mean(t, 'onset_f'):.3f}**" for t in tools) + " |")
    lines.append("")
    lines.append(f"raybeat's Rust scorer vs mir_eval on raybeat's own estimates (10 songs): "
                 f"largest difference {max(scorer_diffs):.2e}.")
    lines.append("")
    lines.append("Timing of the matched events over all songs (reported minus true time, ms; "
                 "onsets matched within 50 ms, beats within 70 ms):")
    lines.append("")
    lines.append("| tool | onset median | onset median abs | onset 95th pct abs | beat median | beat median abs | beat 95th pct abs |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|")
    for t in tools:
        o, b = np.array(errs[(t, "onset")]) * 1e3, np.array(errs[(t, "beat")]) * 1e3
        signed = lambda a: f"{np.median(a):+.1f}" if len(a) else "-"
        med = lambda a: f"{np.median(np.abs(a)):.1f}" if len(a) else "-"
        p95 = lambda a: f"{np.percentile(np.abs(a), 95):.1f}" if len(a) else "-"
        lines.append(f"| {t} | {signed(o)} | {med(o)} | {p95(o)} | {signed(b)} | {med(b)} | {p95(b)} |")
    table = "\n".join(lines)
    print(table)
    if args.write:
        write_between_markers(args.write, "compare.py", table)


def write_between_markers(path, tag, text):
    """Replaces what stands between `<!-- TAG:begin -->` and `<!-- TAG:end -->` in the file."""
    p = pathlib.Path(path)
    doc = p.read_text()
    a, b = f"<!-- {tag}:begin -->", f"<!-- {tag}:end -->"
    i, j = doc.index(a) + len(a), doc.index(b)
    p.write_text(doc[:i] + "\n" + text + "\n" + doc[j:])


if __name__ == "__main__":
    main()
