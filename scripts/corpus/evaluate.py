#!/usr/bin/env python3
"""Honest evaluation on the development corpus of issue 21 (scripts/corpus/build.py): raybeat,
aubio, librosa and madmom on the same files, scored with mir_eval, reported per split (tune /
report), per genre group and per soundfont.

    python3 scripts/corpus/build.py
    bash scripts/corpus/setup_madmom.sh            # optional: madmom's scratch venv
    python3 scripts/corpus/evaluate.py --write docs/analysis.md
    python3 scripts/corpus/build.py --heldout      # FluidR3_GM renderings (apt-get install fluid-soundfont-gm)
    python3 scripts/corpus/evaluate.py --heldout --write docs/analysis.md

--heldout scores the FluidR3_GM renderings of every MIDI piece (a timbre no setting was chosen on)
beside the same pieces' corpus renderings, and writes its own block (corpus/evaluate.py:heldout):
on the report half both the pieces and the soundfont are unseen by the tuning.

What runs (per audio file):
  raybeat   `raybeat analyze FILE --json` (beats, downbeats, onsets) and `raybeat mood FILE
            --json` (key), the release binary (--raybeat), default settings
  aubio     `aubio onset` and `aubio beat` (aubio-tools), as scripts/analysis/compare.py runs them
  librosa   onset_detect and beat_track (compare.librosa_estimates); librosa has no key
            estimator, so "librosa key" is a baseline written here: the mean chroma_cqt
            correlated with the Krumhansl-Kessler profiles (scripts/mood/make_dataset.py's)
  madmom    bundled models, see madmom_worker.py: offline RNN+DBN beats and the online (causal)
            mode, CNN onsets, RNN+DBN downbeats, CNN key; in the scratch venv .venv-madmom
Scores: mir_eval 0.8.2. Beats: F (70 ms), CMLt, AMLt, the first 5 s trimmed (compare.beat_scores);
onsets: F within 50 ms (compare.onset_f); downbeats: beat F-measure on the downbeat lists (first
5 s trimmed); key: MIREX weighted score (mir_eval.key.weighted_score). Estimated lists that are
not sorted are sorted before scoring (mir_eval rejects them) and counted in the report.

aubio, librosa and madmom results are cached under tests/data/corpus/results/ (their output
does not change); raybeat runs every time. Nothing here changes a tracker setting.
"""
import argparse
import collections
import json
import math
import multiprocessing
import os
import pathlib
import platform
import subprocess
import sys
import time
import warnings

import numpy as np
import mir_eval

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from common import CORPUS, ROOT, rel  # noqa: E402  (also puts scripts/analysis on sys.path)
import compare  # noqa: E402  scripts/analysis/compare.py

RESULTS = CORPUS / "results"
MADMOM_PY = ROOT / ".venv-madmom/bin/python"
RIGHT = 0.8  # a continuity score at or above this counts as "right" for the error counts
TOOLS = ["raybeat", "aubio", "librosa", "madmom", "madmom-online"]
SOUNDFONT_ORDER = ["timgm6mb", "musescore", "opl3", "recording", "fluidr3"]
HELDOUT = "fluidr3"  # common.HELDOUT_SOUNDFONTS: never rendered into the corpus, never read by tune.py


# ---------------------------------------------------------------- estimates

def cache_path(tool, sf, pid):
    return RESULTS / tool / sf / f"{pid}.json"


def save(path, obj):
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(obj))
    os.replace(tmp, path)


def chroma_key(path):
    """Baseline key estimate (not a librosa feature): mean CQT chroma against the 24 rotated
    Krumhansl-Kessler profiles, best Pearson correlation."""
    import librosa
    sys.path.insert(0, str(ROOT / "scripts/mood"))
    from make_dataset import KK_MAJOR, KK_MINOR, PITCH_NAMES
    y, sr = librosa.load(str(path), sr=22050, mono=True)
    chroma = librosa.feature.chroma_cqt(y=y, sr=sr).mean(axis=1)
    best = None
    for tonic in range(12):
        for mode, prof in (("major", KK_MAJOR), ("minor", KK_MINOR)):
            r = np.corrcoef(chroma, np.roll(prof, tonic))[0, 1]
            if best is None or r > best[0]:
                best = (r, tonic, mode)
    return f"{PITCH_NAMES[best[1]]} {best[2]}"


def run_file(job):
    """raybeat (always), aubio and librosa (cached) on one audio file."""
    pid, sf, wav, raybeat, tools = job
    out = {}
    if "raybeat" in tools:
        t = time.perf_counter()
        a = json.loads(subprocess.run([raybeat, "analyze", wav, "--json"], check=True, capture_output=True, text=True).stdout)
        t_an = time.perf_counter() - t
        t = time.perf_counter()
        m = json.loads(subprocess.run([raybeat, "mood", wav, "--json"], check=True, capture_output=True, text=True).stdout)
        t_mood = time.perf_counter() - t
        r = {"beats": a["beats"], "downbeats": a["downbeats"], "onsets": a["onsets"], "tempo_bpm": a["tempo_bpm"],
             "key": m.get("key"), "seconds": {"analyze": t_an, "mood": t_mood}, "duration_s": a["duration_s"]}
        save(cache_path("raybeat", sf, pid), r)
        out["raybeat"] = r
    if "aubio" in tools:
        p = cache_path("aubio", sf, pid)
        if not p.exists():
            on, t_on = compare.run(["aubio", "onset", "-i", wav])
            bt, t_bt = compare.run(["aubio", "beat", "-i", wav])
            save(p, {"onsets": compare.times(on).tolist(), "beats": compare.times(bt).tolist(),
                     "seconds": {"onset": t_on, "beat": t_bt}})
        out["aubio"] = json.loads(p.read_text())
    if "librosa" in tools:
        p = cache_path("librosa", sf, pid)
        if not p.exists():
            t = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                on, bt, bpm = compare.librosa_estimates(wav)
                t_bt = time.perf_counter() - t
                t = time.perf_counter()
                key = chroma_key(wav)
            save(p, {"onsets": np.asarray(on).tolist(), "beats": np.asarray(bt).tolist(), "tempo_bpm": bpm, "key": key,
                     "seconds": {"onset+beat": t_bt, "key": time.perf_counter() - t}})
        out["librosa"] = json.loads(p.read_text())
    return pid, sf, out


def run_madmom(jobs, n_proc):
    """madmom_worker.py in the scratch venv, n_proc workers over the uncached files."""
    todo = [(wav, str(cache_path("madmom", sf, pid))) for pid, sf, wav in jobs if not cache_path("madmom", sf, pid).exists()]
    for _, out in todo:
        pathlib.Path(out).parent.mkdir(parents=True, exist_ok=True)
    print(f"madmom: {len(jobs) - len(todo)} cached, {len(todo)} to run on {n_proc} processes", file=sys.stderr)
    procs = []
    for k in range(n_proc):
        chunk = todo[k::n_proc]
        if not chunk:
            continue
        p = subprocess.Popen([str(MADMOM_PY), str(HERE / "madmom_worker.py")], stdin=subprocess.PIPE, text=True)
        p.stdin.write(json.dumps(chunk))
        p.stdin.close()
        procs.append(p)
    bad = [p.wait() for p in procs]
    if any(bad):
        print(f"madmom: a worker failed (exit codes {bad})", file=sys.stderr)


# ---------------------------------------------------------------- scoring

def trimmed(x):
    return mir_eval.beat.trim_beats(np.asarray(x, dtype=float))


def level_of(ref, est):
    """The estimate's metrical level against the truth from the median beat periods."""
    r, e = trimmed(ref), trimmed(est)
    if len(r) < 2 or len(e) < 2:
        return "none", float("nan")
    ratio = float(np.median(np.diff(e)) / np.median(np.diff(r)))
    for name, target in (("same", 1.0), ("double", 0.5), ("half", 2.0), ("triple", 1 / 3), ("third", 3.0),
                         ("3:2", 2 / 3), ("2:3", 1.5)):
        if abs(ratio / target - 1) < 0.06:
            return name, ratio
    return "other", ratio


def score(truth, est):
    s = {}
    beats = np.asarray(est.get("beats") or [], dtype=float)
    s["unsorted"] = bool(len(beats) > 1 and np.any(np.diff(beats) <= 0))
    beats = np.sort(beats)
    f, cmlt, amlt = (float(x) for x in compare.beat_scores(truth["beats"], beats))
    s.update(beat_f=f, cmlt=cmlt, amlt=amlt)
    s["level"], s["ratio"] = level_of(truth["beats"], beats)
    s["aml_only"] = bool(amlt >= RIGHT and cmlt < RIGHT)
    s["offbeat"] = bool(s["aml_only"] and s["level"] == "same")
    s["octave"] = s["level"] in ("double", "half", "triple", "third")
    if "onsets" in est and est["onsets"] is not None and truth.get("onsets"):
        s["onset_f"] = float(compare.onset_f(np.asarray(truth["onsets"]), np.sort(np.asarray(est["onsets"], dtype=float))))
    if "downbeats" in est and est["downbeats"] is not None:
        ref_d, est_d = trimmed(truth["downbeats"]), trimmed(np.sort(np.asarray(est["downbeats"], dtype=float)))
        s["downbeat_f"] = float(mir_eval.beat.f_measure(ref_d, est_d)) if len(ref_d) else None
    if "key" in est and truth.get("key"):
        try:
            s["key"] = float(mir_eval.key.weighted_score(truth["key"], est["key"])) if est["key"] else 0.0
        except ValueError:
            s["key"] = 0.0
            s["key_unparsed"] = est["key"]
    return s


def too_close(beats, bpm, around=4):
    """raybeat's lists against issue 21's invariant, beats at least 40% of the beat period
    apart: (against the period of the song's one reported tempo, against the local period).
    The tracker follows a local tempo and may take a stretch at twice the song's tempo, where
    beats half the song's period apart are in step. The local period of a gap is the shorter
    of the median intervals on each side of it (`around` each): at a change of tempo the
    shorter is the one followed from then on (tests/integration/audio/monotonic.rs holds the
    frames to the shorter of the two periods they report, for the same reason), so only a beat
    out of step with its neighbours fails the second test. A list that is not increasing fails
    both."""
    b = np.asarray(beats, dtype=float)
    if len(b) < 2:
        return False, False
    d = np.diff(b)
    if np.any(d <= 0):
        return True, True
    period = 60.0 / bpm if bpm and bpm > 0 else np.median(d)
    local = [min([np.median(x) for x in (d[max(0, i - around):i], d[i + 1:i + 1 + around]) if len(x)] or [d[i]])
             for i in range(len(d))]
    return bool(np.any(d < 0.4 * period)), bool(np.any(d < 0.4 * np.asarray(local)))


# ---------------------------------------------------------------- report

def mean(xs):
    xs = [x for x in xs if x is not None and not (isinstance(x, float) and math.isnan(x))]
    return (sum(xs) / len(xs), len(xs)) if xs else (None, 0)


def fmt(v):
    return "-" if v is None else f"{v:.3f}"


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" if i == 0 else "---:" for i in range(len(header))) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def corpus_tables(pieces):
    lines = []
    by = lambda key: sorted({key(p) for p in pieces}, key=lambda x: (x is None, str(x)))
    n_ren = lambda ps: sum(len(p["files"]) for p in ps)
    rows = []
    for split in ("tune", "report"):
        ps = [p for p in pieces if p["split"] == split]
        rows.append([split, len(ps), n_ren(ps), sum(p["split_forced"] for p in ps)])
    rows.append(["**all**", len(pieces), n_ren(pieces), sum(p["split_forced"] for p in pieces)])
    lines.append(table(["split", "pieces", "renderings", "forced to tune (already used in tuning)"], rows))
    for title, key in (("source", lambda p: p["source"]), ("genre group", lambda p: p["group"]),
                       ("meter", lambda p: p["meter"]), ("mode", lambda p: p["mode"] or "unknown key"),
                       ("soundfont", None)):
        lines.append("")
        if key is None:
            sfs = [s for s in SOUNDFONT_ORDER if any(s in p["files"] for p in pieces)]
            rows = [[s] + [sum(s in p["files"] for p in pieces if p["split"] == sp) for sp in ("tune", "report")]
                    + [sum(s in p["files"] for p in pieces)] for s in sfs]
            lines.append(table(["soundfont", "tune renderings", "report renderings", "all"], rows))
            continue
        rows = [[v] + [sum(key(p) == v and p["split"] == sp for p in pieces) for sp in ("tune", "report")]
                + [sum(key(p) == v for p in pieces)] for v in by(key)]
        lines.append(table([title, "tune pieces", "report pieces", "all"], rows))
    return "\n".join(lines)


def report(pieces, scores, tools, info, invariance=True):
    """scores[(pid, sf)][tool] = score dict. invariance: the same-piece-three-soundfonts table."""
    L = []
    tool_label = {"raybeat": "raybeat", "aubio": "aubio", "librosa": "librosa (key: chroma+KK baseline)",
                  "madmom": "madmom offline (RNN+DBN)", "madmom-online": "madmom online (beats only)"}
    pmap = {p["id"]: p for p in pieces}

    def cell(sel, tool, k):
        v, n = mean([scores[x][tool].get(k) for x in sel if tool in scores[x]])
        return v, n

    L.append("#### Corpus")
    L.append("")
    L.append(corpus_tables(pieces))
    L.append("")
    L.append("#### Summary (mean over renderings; a piece counts once per soundfont)")
    L.append("")
    hdr = ["split", "tool", "renderings", "beat F", "CMLt", "AMLt", "onset F", "downbeat F", "key MIREX",
           f"AMLt right, CMLt wrong (>= {RIGHT})", "of which off-beat", "tempo octave wrong"]
    rows = []
    for split in ("tune", "report"):
        sel = [x for x in scores if pmap[x[0]]["split"] == split]
        for tool in tools:
            have = [x for x in sel if tool in scores[x]]
            if not have:
                rows.append([split, tool_label[tool], 0] + ["not run"] + [""] * (len(hdr) - 4))
                continue
            vals = [fmt(cell(have, tool, k)[0]) for k in ("beat_f", "cmlt", "amlt", "onset_f", "downbeat_f", "key")]
            n = len(have)
            cnt = lambda k: sum(bool(scores[x][tool].get(k)) for x in have)
            rows.append([split, tool_label[tool], n] + vals + [f"{cnt('aml_only')} ({100 * cnt('aml_only') / n:.0f}%)",
                                                                cnt("offbeat"), f"{cnt('octave')} ({100 * cnt('octave') / n:.0f}%)"])
    L.append(table(hdr, rows))
    L.append("")
    L.append("Counts: onset F over renderings with note truth (not the drum loops), key over renderings "
             "with a known key, downbeat F over all. \"Tempo octave wrong\": the median estimated beat period "
             "is 2x, 1/2x, 3x or 1/3x the true one (within 6%).")
    for split in ("tune", "report"):
        sel = [x for x in scores if pmap[x[0]]["split"] == split]
        for title, key, order in (("genre group", lambda x: pmap[x[0]]["group"], None),
                                  ("soundfont", lambda x: x[1], SOUNDFONT_ORDER)):
            L.append("")
            L.append(f"#### {split} half, per {title}")
            L.append("")
            vals = sorted({key(x) for x in sel}, key=lambda v: order.index(v) if order else v)
            hdr = [title, "renderings"] + [f"beat F {t}" for t in tools] + [f"CMLt {t}" for t in ("raybeat", "madmom") if t in tools] \
                + [f"onset F {t}" for t in tools if t != "madmom-online"]
            rows = []
            for v in vals:
                s = [x for x in sel if key(x) == v]
                row = [v, len(s)] + [fmt(cell(s, t, "beat_f")[0]) for t in tools] \
                    + [fmt(cell(s, t, "cmlt")[0]) for t in ("raybeat", "madmom") if t in tools] \
                    + [fmt(cell(s, t, "onset_f")[0]) for t in tools if t != "madmom-online"]
                rows.append(row)
            L.append(table(hdr, rows))
    for split in ("tune", "report"):
        sel = [x for x in scores if pmap[x[0]]["split"] == split]
        L.append("")
        L.append(f"#### {split} half: downbeats per meter, key per mode")
        L.append("")
        dtools = [t for t in ("raybeat", "madmom") if t in tools]
        ktools = [t for t in ("raybeat", "librosa", "madmom") if t in tools]
        rows = []
        for m in sorted({pmap[x[0]]["meter"] for x in sel}):
            s = [x for x in sel if pmap[x[0]]["meter"] == m]
            rows.append([m, len(s)] + [fmt(cell(s, t, "downbeat_f")[0]) for t in dtools])
        L.append(table(["meter", "renderings"] + [f"downbeat F {t}" for t in dtools], rows))
        L.append("")
        rows = []
        for mode in ("major", "minor"):
            s = [x for x in sel if pmap[x[0]]["mode"] == mode]
            rows.append([mode, len(s)] + [fmt(cell(s, t, "key")[0]) for t in ktools])
        L.append(table(["mode", "renderings"] + [f"key MIREX {t}" for t in ktools], rows))
    # soundfont invariance and raybeat's list invariants
    if invariance:
        rows = []
        for split in ("tune", "report"):
            spread, octave_diff, n = 0, 0, 0
            for p in pieces:
                if p["split"] != split or "recording" in p["files"]:
                    continue
                ss = [scores[(p["id"], sf)]["raybeat"] for sf in p["files"] if (p["id"], sf) in scores and "raybeat" in scores[(p["id"], sf)]]
                if len(ss) < 2:
                    continue
                n += 1
                fs = [s["beat_f"] for s in ss]
                spread += max(fs) - min(fs) > 0.05
                octave_diff += len({s["level"] for s in ss}) > 1
            rows.append([split, n, spread, octave_diff])
        L.append("")
        L.append("#### Same piece, three soundfonts (raybeat)")
        L.append("")
        L.append(table(["split", "pieces", "beat F spread > 0.05", "metrical level differs"], rows))
    if "raybeat" in tools:
        def flagged(key):
            return sorted(x for x in scores if "raybeat" in scores[x] and scores[x]["raybeat"].get(key))

        def listed(xs):
            return (f" ({', '.join(f'{a}/{b}' for a, b in xs[:8])}{', ...' if len(xs) > 8 else ''})" if xs else "")

        uns, bad, song = flagged("unsorted"), flagged("too_close"), flagged("too_close_song_tempo")
        L.append("")
        L.append(f"raybeat beat lists not strictly increasing: {len(uns)} of {len(scores)} renderings; "
                 f"with two beats under 40% of the local beat period apart (the shorter of the median "
                 f"intervals on each side, 4 each): {len(bad)}{listed(bad)}; under 40% of the period of the song's one "
                 f"reported tempo (a stretch tracked at twice that tempo shows here, and is in step): "
                 f"{len(song)}{listed(song)}.")
    L.append("")
    L.append(info)
    return "\n".join(L)


def corpus_scores(p, scores, tool):
    """`tool`'s scores on piece `p`'s corpus renderings (the soundfonts of its "files")."""
    return [scores[(p["id"], sf)][tool] for sf in p["files"] if tool in scores.get((p["id"], sf), {})]


def heldout_report(pieces, scores, tools, info):
    """The FluidR3_GM renderings: the usual report over them alone, then the gap to the same
    pieces' corpus renderings (the three soundfonts some settings were chosen on)."""
    view = [dict(p, files={HELDOUT: p["heldout_files"][HELDOUT]}) for p in pieces]
    held = {x: v for x, v in scores.items() if x[1] == HELDOUT}
    L = [report(view, held, tools, info="", invariance=False).rstrip()]
    L.append("")
    L.append("#### Held-out soundfont against the corpus soundfonts, same pieces")
    L.append("")
    L.append("Means over the pieces that have both; \"corpus\" is the mean over that piece's TimGM6mb, "
             "MuseScore General and OPL3 renderings.")
    L.append("")
    hdr = ["split", "tool", "pieces"] + [f"{k} {w}" for k in ("beat F", "CMLt", "onset F", "downbeat F", "key MIREX")
                                         for w in ("corpus", "FluidR3")]
    rows = []
    for split in ("tune", "report"):
        for tool in tools:
            per = []  # (corpus mean per metric, heldout per metric)
            for p in pieces:
                if p["split"] != split or tool not in held.get((p["id"], HELDOUT), {}):
                    continue
                cs = corpus_scores(p, scores, tool)
                if cs:
                    per.append((cs, held[(p["id"], HELDOUT)][tool]))
            if not per:
                continue
            row = [split, tool, len(per)]
            for k in ("beat_f", "cmlt", "onset_f", "downbeat_f", "key"):
                corpus = mean([mean([c.get(k) for c in cs])[0] for cs, _ in per])[0]
                row += [fmt(corpus), fmt(mean([h.get(k) for _, h in per])[0])]
            rows.append(row)
    L.append(table(hdr, rows))
    if "raybeat" in tools:
        L.append("")
        L.append("raybeat, piece by piece (FluidR3 against the same piece's corpus renderings):")
        L.append("")
        rows = []
        for split in ("tune", "report"):
            n = gap = level = phase = 0
            worst = []
            for p in pieces:
                h = held.get((p["id"], HELDOUT), {}).get("raybeat")
                cs = corpus_scores(p, scores, "raybeat")
                if p["split"] != split or h is None or not cs:
                    continue
                n += 1
                d = h["beat_f"] - sum(c["beat_f"] for c in cs) / len(cs)
                gap += abs(d) > 0.05
                levels = [c["level"] for c in cs]
                # the most common level, ties to the first soundfont's (max over a set was
                # decided by string hashing: 12 or 13 from run to run)
                level += h["level"] != collections.Counter(levels).most_common(1)[0][0]
                phase += h["offbeat"] and not any(c["offbeat"] for c in cs)
                worst.append((d, p["id"]))
            worst = ", ".join(f"{pid} {d:+.2f}" for d, pid in sorted(worst)[:4] if d < -0.05)
            rows.append([split, n, gap, level, phase, worst or "-"])
        L.append(table(["split", "pieces", "beat F differs from the corpus mean by > 0.05",
                        "metrical level differs from the corpus majority", "off-beat on FluidR3 only",
                        "largest drops"], rows))
    L.append("")
    L.append(info)
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--raybeat", default=str(ROOT / "target/release/raybeat"))
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--tools", default="raybeat,aubio,librosa,madmom")
    ap.add_argument("--madmom-split", choices=["both", "report", "tune"], default="both",
                    help="where madmom runs (it is the slow one)")
    ap.add_argument("--split", choices=["both", "tune", "report"], default="both")
    ap.add_argument("--write", help="markdown file whose <!-- corpus/evaluate.py:begin/end --> block is replaced "
                    "(with --heldout: the corpus/evaluate.py:heldout block)")
    ap.add_argument("--heldout", action="store_true",
                    help="score the FluidR3_GM renderings of build.py --heldout beside the same pieces' corpus renderings")
    args = ap.parse_args()
    t0 = time.perf_counter()
    manifest = json.loads((CORPUS / "manifest.json").read_text())
    pieces = manifest["pieces"]
    if args.heldout:
        pieces = [p for p in pieces if HELDOUT in p.get("heldout_files", {})]
        if not pieces:
            raise SystemExit("evaluate: the manifest has no held-out renderings: run build.py --heldout first")
    tools = [t for t in args.tools.split(",") if t]
    madmom_ok = "madmom" in tools and MADMOM_PY.exists()
    if "madmom" in tools and not madmom_ok:
        print("madmom: no scratch venv (.venv-madmom): run scripts/corpus/setup_madmom.sh; left out", file=sys.stderr)
    files = [(p["id"], sf, str(ROOT / path)) for p in pieces
             for sf, path in list(p["files"].items()) + list(p.get("heldout_files", {}).items() if args.heldout else [])
             if args.split in ("both", p["split"])]
    pool_tools = [t for t in tools if t in ("raybeat", "aubio", "librosa")]
    cached = {t: sum(cache_path(t, sf, pid).exists() for pid, sf, _ in files) for t in ("aubio", "librosa", "madmom")}
    jobs = [(pid, sf, wav, args.raybeat, pool_tools) for pid, sf, wav in files]
    print(f"evaluate: {len(files)} files, tools {pool_tools} on {args.jobs} processes", file=sys.stderr)
    est = {}
    # librosa's beat tracker is a numba gufunc cached on disk: two workers compiling it at
    # once can leave a cache that segfaults every later call (numba issue 10128; it happened
    # here, and the pool then waits for ever on the lost file). One file first, in this
    # process, compiles it once; the forked workers inherit it.
    first = next((j for j in jobs if "librosa" in pool_tools and not cache_path("librosa", j[1], j[0]).exists()), None)
    if first:
        est[(first[0], first[1])] = run_file(first)[2]
        jobs = [j for j in jobs if j is not first]
    with multiprocessing.Pool(args.jobs) as pool:
        for i, (pid, sf, out) in enumerate(pool.imap_unordered(run_file, jobs, chunksize=1)):
            est[(pid, sf)] = out
            if (i + 1) % 50 == 0:
                print(f"  {i + 1}/{len(jobs)}", file=sys.stderr)
    t_pool = time.perf_counter() - t0
    t1 = time.perf_counter()
    madmom_note = "madmom: not run."
    pmap = {p["id"]: p for p in pieces}
    if madmom_ok:
        mj = [(pid, sf, wav) for pid, sf, wav in files if args.madmom_split in ("both", pmap[pid]["split"])
              and (sf == HELDOUT or not args.heldout)]  # held-out: madmom (the slow one) on FluidR3 only
        run_madmom(mj, args.jobs)
        n_done = 0
        for pid, sf, _ in mj:
            p = cache_path("madmom", sf, pid)
            if p.exists():
                m = json.loads(p.read_text())
                est[(pid, sf)]["madmom"] = {"beats": m["beats_offline"], "onsets": m["onsets"], "downbeats": m["downbeats"],
                                            "key": m["key"], "seconds": m["seconds"]}
                est[(pid, sf)]["madmom-online"] = {"beats": m["beats_online"]}
                n_done += 1
        madmom_note = (f"madmom: run on {n_done} of {len(files)} renderings"
                       + ("" if args.madmom_split == "both" else f" (the {args.madmom_split} half only)") + ".")
    t_madmom = time.perf_counter() - t1
    report_tools = [t for t in TOOLS if t in tools or (t == "madmom-online" and madmom_ok)]
    if not madmom_ok:
        report_tools = [t for t in report_tools if not t.startswith("madmom")]
    scores = {}
    for (pid, sf), out in est.items():
        truth = json.loads((ROOT / pmap[pid]["truth"]).read_text())
        scores[(pid, sf)] = {}
        for tool, e in out.items():
            s = score(truth, e)
            if tool == "raybeat":
                s["too_close_song_tempo"], s["too_close"] = too_close(e["beats"], e.get("tempo_bpm"))
            scores[(pid, sf)][tool] = s
    save(CORPUS / ("results/scores_heldout.json" if args.heldout else "results/scores.json"),
         {f"{a}/{b}": v for (a, b), v in scores.items()})
    # speed: seconds per file of each tool in this run (shared host, wall clock of the process)
    speed = []
    for tool, keys in (("raybeat", ("analyze",)), ("aubio", ("onset", "beat")), ("librosa", ("onset+beat",)),
                       ("madmom", ("beats_offline", "onsets"))):
        ts = [sum(o[tool]["seconds"].get(k, 0) for k in keys) for o in est.values() if tool in o and "seconds" in o[tool]]
        if ts:
            speed.append(f"{tool} {np.median(ts) * 1000:.0f} ms")
    dur = [o["raybeat"]["duration_s"] for o in est.values() if "raybeat" in o]
    info = (f"{madmom_note} Median wall time per file for beats+onsets, process start included "
            f"(files of {np.median(dur):.0f} s; a shared 2-core host, not a speed measurement): " + ", ".join(speed) + ". "
            f"raybeat binary: {rel(args.raybeat) if str(pathlib.Path(args.raybeat).resolve()).startswith(str(ROOT)) else 'given with --raybeat, outside the repository'}. "
            f"This run: {t_pool:.0f} s for raybeat/aubio/librosa, {t_madmom:.0f} s for madmom, with results already cached "
            f"for {cached['aubio']} (aubio), {cached['librosa']} (librosa) and {cached['madmom']} (madmom) of the {len(files)} files; "
            f"python {platform.python_version()}, mir_eval {mir_eval.__version__}.")
    text = (heldout_report if args.heldout else report)(pieces, scores, report_tools, info)
    (CORPUS / ("report_heldout.md" if args.heldout else "report.md")).write_text(text + "\n")
    print(text)
    if args.write:
        compare.write_between_markers(args.write, "corpus/evaluate.py:heldout" if args.heldout else "corpus/evaluate.py", text)
    print(f"evaluate: {time.perf_counter() - t0:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
