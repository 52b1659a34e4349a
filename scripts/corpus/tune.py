#!/usr/bin/env python3
"""Tries analyzer settings on the TUNE half of the corpus only (issue 21's discipline: every
setting is chosen there; the report half is scored once, by evaluate.py, after the choice).

    python3 scripts/corpus/tune.py                                  # today's defaults
    python3 scripts/corpus/tune.py --set tempo.prior_bpm=110 --set beat.continuity=0.5
    python3 scripts/corpus/tune.py --grid tempo.prior_bpm=100,110,120 --grid tempo.prior_octaves=1,1.5

Each trial runs `raybeat analyze FILE --json --config CFG` on every tune-half rendering
(--config takes any subset of AnalyzerConfig's fields; the rest keep their defaults) and
prints one line: mean beat F, CMLt, AMLt, onset F (outside bowed strings), downbeat F, and
how many renderings got no beats, an octave error or the off-beat phase. Every trial is
appended to tests/data/corpus/results/tuning-log.jsonl (settings, scores, per-rendering beat F)
so a choice can be traced back to what was tried. Key is scored by evaluate.py, not here.
"""
import argparse
import itertools
import json
import multiprocessing
import os
import pathlib
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from common import CORPUS, ROOT  # noqa: E402
from evaluate import mean as mean_n, score  # noqa: E402

LOG = CORPUS / "results/tuning-log.jsonl"


def mean(xs):
    return mean_n(xs)[0]


def parse_value(s):
    try:
        return json.loads(s)
    except json.JSONDecodeError:
        return s


def nested(settings):
    """{"tempo.prior_bpm": 110} -> {"tempo": {"prior_bpm": 110}}"""
    out = {}
    for key, v in settings.items():
        d = out
        *path, last = key.split(".")
        for p in path:
            d = d.setdefault(p, {})
        d[last] = v
    return out


def analyse(job):
    pid, sf, wav, exe, cfg_path = job
    cmd = [exe, "analyze", wav, "--json"] + (["--config", cfg_path] if cfg_path else [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return pid, sf, None, r.stderr.strip()[-300:]
    a = json.loads(r.stdout)
    return pid, sf, {k: a[k] for k in ("beats", "downbeats", "onsets", "tempo_bpm")}, None


def trial(settings, files, pmap, exe, jobs):
    with tempfile.TemporaryDirectory() as tmp:
        cfg_path = None
        if settings:
            cfg_path = os.path.join(tmp, "config.json")
            pathlib.Path(cfg_path).write_text(json.dumps(nested(settings)))
        work = [(pid, sf, wav, exe, cfg_path) for pid, sf, wav in files]
        t0 = time.perf_counter()
        with multiprocessing.Pool(jobs) as pool:
            outs = pool.map(analyse, work, chunksize=4)
        secs = time.perf_counter() - t0
    per, errors = {}, []
    for pid, sf, est, err in outs:
        if est is None:
            errors.append(f"{pid}/{sf}: {err}")
            continue
        truth = json.loads((ROOT / pmap[pid]["truth"]).read_text())
        per[f"{pid}/{sf}"] = (pmap[pid]["group"], score(truth, est))
    if errors:
        raise SystemExit("raybeat failed:\n" + "\n".join(errors[:5]))
    s = [v for _, v in per.values()]
    summary = {
        "beat_f": mean(x["beat_f"] for x in s),
        "cmlt": mean(x["cmlt"] for x in s),
        "amlt": mean(x["amlt"] for x in s),
        "onset_f": mean(x.get("onset_f") for g, x in per.values() if g != "bowed-strings"),
        "downbeat_f": mean(x.get("downbeat_f") for x in s),
        "no_beats": sum(x["level"] == "none" for x in s),
        "octave": sum(x["octave"] for x in s),
        "offbeat": sum(x["offbeat"] for x in s),
        "renderings": len(s),
        "seconds": round(secs, 1),
    }
    return summary, {k: round(v["beat_f"], 3) for k, (_, v) in per.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--raybeat", default=str(ROOT / "target/release/raybeat"))
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="a setting for every trial, e.g. tempo.prior_bpm=110")
    ap.add_argument("--grid", action="append", default=[], metavar="FIELD=V1,V2,...",
                    help="one trial per combination of the listed values")
    ap.add_argument("--only", help="comma-separated genre groups to run (a quick look; not for choosing)")
    ap.add_argument("--label", default="", help="a note stored with the trials in the log")
    ap.add_argument("--worst", type=int, default=0, help="also print the N lowest-scoring renderings")
    args = ap.parse_args()
    manifest = json.loads((CORPUS / "manifest.json").read_text())
    pmap = {p["id"]: p for p in manifest["pieces"]}
    only = set(args.only.split(",")) if args.only else None
    # The tune half only, by construction: the report half never reaches a trial.
    files = [(p["id"], sf, str(ROOT / path)) for p in manifest["pieces"] if p["split"] == "tune"
             and (only is None or p["group"] in only) for sf, path in p["files"].items()]
    fixed = dict(kv.split("=", 1) for kv in args.set)
    fixed = {k: parse_value(v) for k, v in fixed.items()}
    axes = [(k, [parse_value(x) for x in vs.split(",")]) for k, vs in (g.split("=", 1) for g in args.grid)]
    combos = [dict(zip([k for k, _ in axes], vals)) for vals in itertools.product(*[v for _, v in axes])] or [{}]
    print(f"tune: {len(files)} tune-half renderings, {len(combos)} trial(s)", file=sys.stderr)
    print("| settings | beat F | CMLt | AMLt | onset F | downbeat F | no beats | octave | off-beat | s |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    LOG.parent.mkdir(parents=True, exist_ok=True)
    for c in combos:
        settings = {**fixed, **c}
        summary, per = trial(settings, files, pmap, args.raybeat, args.jobs)
        label = ", ".join(f"{k}={v}" for k, v in settings.items()) or "defaults"
        f = lambda k: "-" if summary[k] is None else f"{summary[k]:.3f}"  # noqa: E731
        print(f"| {label} | {f('beat_f')} | {f('cmlt')} | {f('amlt')} | {f('onset_f')} | {f('downbeat_f')} | "
              f"{summary['no_beats']} | {summary['octave']} | {summary['offbeat']} | {summary['seconds']} |", flush=True)
        with LOG.open("a") as fh:
            fh.write(json.dumps({"time": time.strftime("%Y-%m-%dT%H:%M:%S"), "label": args.label, "only": args.only,
                                 "settings": settings, "summary": summary, "beat_f": per}) + "\n")
        if args.worst:
            for k, v in sorted(per.items(), key=lambda kv: kv[1])[: args.worst]:
                print(f"    {v:.3f} {k}")


if __name__ == "__main__":
    main()
