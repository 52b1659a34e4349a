#!/usr/bin/env python3
"""Build the development corpus of issue 21 into tests/data/corpus/ (gitignored).

Sources (all from Debian and PyPI packages; nothing is downloaded from elsewhere):
  music21's bundled corpus      m21.py          (PyPI music21==10.5.1)
  Planet Blupi MIDI songs       blupi.py        (Debian planetblupi-music-midi)
  MMA accompaniment grooves     mma_grooves.py  (Debian mma 21.09)
  drum loops, tiled             loops.py        (npm supersonic-scsynth-samples, package.json)
Every MIDI piece is rendered with fluidsynth and each soundfont in common.SOUNDFONTS
(TimGM6mb, MuseScore General, OPL3 FM); the loops are recordings and are only tiled.
FluidR3_GM is reserved for the held-out evaluation: only `--heldout` renders with it, into
tests/data/corpus/heldout/, and nothing in tuning may read that folder.

Split: by piece (every rendering of a piece in the same half), `tune` or `report` by a hash of
the piece id, except the material the tracker was already tuned on, which is `tune` whatever
its hash: the ten planetblupi songs, the plain Amen loop (compare.py's "amen x20"), and the
Bach chorales whose mood-set renderings were training rows (data/mood/renders.csv, where the
key methods were compared).

Idempotent: a piece whose MIDI/truth/audio exist is not made again (delete a file to remake
it). Runs on nproc processes.

    python3 scripts/corpus/build.py [--jobs N] [--heldout] [--raybeat target/release/raybeat]

Writes tests/data/corpus/manifest.json: one entry per piece (id, source, group, meter, mode,
key, tempo, split, files per soundfont, truth file), all paths relative to the repository.
"""
import argparse
import csv
import multiprocessing
import os
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import blupi  # noqa: E402
import loops  # noqa: E402
import m21  # noqa: E402
import mma_grooves  # noqa: E402
from common import CORPUS, HELDOUT_SOUNDFONTS, ROOT, SOUNDFONTS, rel, render, split_of, write_json  # noqa: E402

import json  # noqa: E402


def mood_training_pieces():
    """Piece ids of the mood data set's training rows (bach-bwvNNN)."""
    p = ROOT / "data/mood/renders.csv"
    if not p.exists():
        return set()
    with open(p) as f:
        return {r["piece"] for r in csv.DictReader(f) if r["split"] == "train"}


def make_piece(job):
    """MIDI + truth of one piece (or the tiled loop); returns its manifest entry."""
    kind, spec, raybeat = job
    pid = spec["id"]
    truth_path = CORPUS / "truth" / f"{pid}.json"
    mid_path = CORPUS / "midi" / f"{pid}.mid"
    mid_path.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if kind == "loop":
        wav = CORPUS / "audio/recording" / f"{pid}.wav"
        if truth_path.exists() and wav.exists():
            truth = json.loads(truth_path.read_text())
        else:
            truth = loops.make(spec, wav)
            write_json(truth_path, truth)
        return {"kind": kind, "spec": spec, "truth": truth, "files": {"recording": rel(wav)}, "midi": None,
                "seconds": time.perf_counter() - t0}
    if truth_path.exists() and mid_path.exists():
        truth = json.loads(truth_path.read_text())
    else:
        if kind == "m21":
            m21.write_midi(spec["row"], mid_path)
            truth = m21.truth(spec["row"])
        elif kind == "mma":
            truth = mma_grooves.make(spec, mid_path)
        elif kind == "blupi":
            truth = blupi.make(spec, mid_path, raybeat)
        else:
            raise ValueError(kind)
        write_json(truth_path, truth)
    return {"kind": kind, "spec": spec, "truth": truth, "midi": rel(mid_path), "seconds": time.perf_counter() - t0}


def render_job(job):
    mid, wav, sf = job
    t0 = time.perf_counter()
    render(ROOT / mid, wav, sf)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--raybeat", default=str(ROOT / "target/release/raybeat"),
                    help="raybeat binary, for the planetblupi songs' MIDI truth (its analysis is not used)")
    ap.add_argument("--heldout", action="store_true",
                    help="also render every MIDI piece with FluidR3_GM into tests/data/corpus/heldout/ (reporting only)")
    args = ap.parse_args()
    t_start = time.perf_counter()
    CORPUS.mkdir(parents=True, exist_ok=True)

    rows = m21.survey(args.jobs)
    chosen = m21.select(rows)
    jobs = [("m21", {"id": m21.piece_id(r), "row": r, "group": r["group"]}, args.raybeat) for r in chosen]
    jobs += [("blupi", p, args.raybeat) for p in blupi.pieces()]
    jobs += [("mma", p, args.raybeat) for p in mma_grooves.pieces()]
    jobs += [("loop", p, args.raybeat) for p in loops.pieces()]
    print(f"build: {len(jobs)} pieces ({len(chosen)} music21, {len(blupi.pieces())} planetblupi, "
          f"{len(mma_grooves.pieces())} MMA, {len(loops.pieces())} loops) on {args.jobs} processes", file=sys.stderr)
    with multiprocessing.Pool(args.jobs) as pool:
        made = pool.map(make_piece, jobs, chunksize=1)
    t_midi = time.perf_counter()

    fonts = dict(SOUNDFONTS)
    if args.heldout:
        missing = [p for p in HELDOUT_SOUNDFONTS.values() if not os.path.exists(p)]
        if missing:
            raise SystemExit(f"--heldout needs {missing} (apt-get install fluid-soundfont-gm)")
    renders = []
    for m in made:
        if m["midi"] is None:
            continue
        m["files"] = {}
        for name, sf in fonts.items():
            wav = CORPUS / "audio" / name / f"{m['spec']['id']}.wav"
            m["files"][name] = rel(wav)
            renders.append((m["midi"], wav, sf))
        if args.heldout:
            m["heldout_files"] = {}
            for name, sf in HELDOUT_SOUNDFONTS.items():
                wav = CORPUS / "heldout" / name / f"{m['spec']['id']}.wav"
                m["heldout_files"][name] = rel(wav)
                renders.append((m["midi"], wav, sf))
    todo = [r for r in renders if not r[1].exists()]
    print(f"build: {len(renders) - len(todo)} renderings exist, {len(todo)} to render", file=sys.stderr)
    with multiprocessing.Pool(args.jobs) as pool:
        for i, _ in enumerate(pool.imap_unordered(render_job, todo, chunksize=1)):
            if (i + 1) % 25 == 0 or i + 1 == len(todo):
                print(f"  rendered {i + 1}/{len(todo)}", file=sys.stderr)
    t_render = time.perf_counter()

    mood_train = mood_training_pieces()
    pieces = []
    for m in made:
        spec, truth = m["spec"], m["truth"]
        pid = spec["id"]
        forced = None
        if m["kind"] == "blupi":
            forced = "tune"
        elif m["kind"] == "loop":
            forced = spec.get("forced_split")
        elif m["kind"] == "m21" and spec["row"]["path"].startswith("bach/"):
            stem = pathlib.Path(spec["row"]["path"]).stem
            if f"bach-{stem}" in mood_train:
                forced = "tune"
        entry = {
            "id": pid, "source": {"m21": "music21", "blupi": "planetblupi", "mma": "mma", "loop": "drum-loop"}[m["kind"]],
            "group": spec["group"], "meter": truth["meter"],
            "mode": truth["key"].split()[1] if truth.get("key") else None, "key": truth.get("key"),
            "key_source": truth.get("key_source"), "tempo_bpm": round(truth["tempo_bpm"], 3),
            "split": split_of(pid, forced), "split_forced": bool(forced),
            "truth": rel(CORPUS / "truth" / f"{pid}.json"), "midi": m["midi"], "files": m["files"],
        }
        if "heldout_files" in m:
            entry["heldout_files"] = m["heldout_files"]
        if m["kind"] == "m21":
            r = spec["row"]
            entry["origin"] = {"music21_path": r["path"], "opus_index": r["index"], "programs": r["programs"],
                               "mark": r["mark"], "quarter_bpm": r["quarter_bpm"]}
        elif m["kind"] == "mma":
            entry["origin"] = {"groove": spec["groove"], "chords": spec["chords"]}
        elif m["kind"] == "blupi":
            entry["origin"] = {"midi": spec["src"], "cut_s": m21.CLIP_S}
        else:
            entry["origin"] = truth["loop"]
        pieces.append(entry)
    pieces.sort(key=lambda e: e["id"])
    manifest = {"clip_s": m21.CLIP_S, "soundfonts": {k: v for k, v in SOUNDFONTS.items()},
                "heldout_soundfonts": HELDOUT_SOUNDFONTS if args.heldout else {}, "pieces": pieces}
    write_json(CORPUS / "manifest.json", manifest)
    n_files = sum(len(p["files"]) for p in pieces)
    print(f"build: {len(pieces)} pieces, {n_files} audio files "
          f"({sum(p['split'] == 'tune' for p in pieces)} tune / {sum(p['split'] == 'report' for p in pieces)} report pieces); "
          f"MIDI+truth {t_midi - t_start:.0f} s, rendering {t_render - t_midi:.0f} s, total {time.perf_counter() - t_start:.0f} s "
          f"-> {rel(CORPUS / 'manifest.json')}", file=sys.stderr)


if __name__ == "__main__":
    main()
