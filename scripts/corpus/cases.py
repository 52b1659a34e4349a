#!/usr/bin/env python3
"""Corpus material for the failure-kind tests of issue 21 (tests/integration/audio/corpus_cases.rs).

A few pieces of the development corpus, built the way scripts/corpus/build.py builds them
(the same MIDI, truth and fluidsynth rendering) but on their own: no music21 survey, so the
tests need a few seconds per piece rather than the corpus's minutes. Every case is a piece
of the corpus's *tune* half (tests/data/corpus/manifest.json: split "tune"), so a test
failure sends whoever fixes it to material the report half does not hold. The bowed
strings are rendered with the three corpus soundfonts (TimGM6mb, MuseScore General, OPL3),
the minor-key pieces with TimGM6mb, into tests/data/generated/corpus-cases/ (gitignored; a
case whose WAVs and truth exist is not made again).

    python3 scripts/corpus/cases.py

Prints one line per rendering: `id<TAB>kind<TAB>soundfont<TAB>wav<TAB>truth json`, paths
relative to the repository.
"""
import pathlib
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import m21  # noqa: E402
import mma_grooves  # noqa: E402
from common import ROOT, SOUNDFONTS, rel, render, write_json  # noqa: E402

import json  # noqa: E402

OUT = ROOT / "tests/data/generated/corpus-cases"

# (id, kind, music21 corpus path, opus index): bowed strings (soft attacks) and minor keys.
M21_CASES = [
    ("m21-beethoven-opus18no1-movement1", "bowed", "beethoven/opus18no1/movement1.krn", 0),
    ("m21-beethoven-opus59no3-movement2", "bowed-minor", "beethoven/opus59no3/movement2.mxl", 0),
    ("m21-bach-bwv248-64-s", "minor", "bach/bwv248.64-s.mxl", 0),
]
# MMA grooves of the tune half in a minor key (their key is right by construction).
MMA_CASES = ["mma-funk1", "mma-jazzwaltz", "mma-ska", "mma-polka", "mma-16beat1"]


def m21_case(pid, path, index, mid):
    score = dict(m21.scores_of(path))[index]
    row = m21.describe(score, path, index)
    if "skip" in row:
        raise RuntimeError(f"{pid}: {row['skip']}")
    m21.write_midi(row, mid)
    return m21.truth(row)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    grooves = {p["id"]: p for p in mma_grooves.pieces()}
    jobs = [(pid, kind, ("m21", path, index)) for pid, kind, path, index in M21_CASES]
    jobs += [(pid, "minor", ("mma", grooves[pid], None)) for pid in MMA_CASES]
    for pid, kind, (source, spec, index) in jobs:
        truth_path = OUT / f"{pid}.json"
        # the bowed strings under every corpus soundfont (their attacks are what changes),
        # the keys under TimGM6mb
        fonts = list(SOUNDFONTS) if kind.startswith("bowed") else ["timgm6mb"]
        wavs = {sf: OUT / f"{pid}-{sf}.wav" for sf in fonts}
        if not (truth_path.exists() and all(w.exists() for w in wavs.values())):
            with tempfile.TemporaryDirectory() as tmp:
                mid = pathlib.Path(tmp) / f"{pid}.mid"
                truth = m21_case(pid, spec, index, mid) if source == "m21" else mma_grooves.make(spec, mid)
                for sf, wav in wavs.items():
                    render(mid, wav, SOUNDFONTS[sf])
            write_json(truth_path, truth)
        for sf, wav in wavs.items():
            print(f"{pid}\t{kind}\t{sf}\t{rel(wav)}\t{rel(truth_path)}")


if __name__ == "__main__":
    main()
