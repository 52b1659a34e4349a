"""Drum loops of the samples package (npm supersonic-scsynth-samples, Sonic Pi's samples),
tiled with sox to at least CLIP_S seconds.

Truth: the loop's length is exact (its sample count) and it is a whole number of beats, so the
beats of the tiled file are k * length / BEATS[loop]; the loop starts on beat 1 of a 4/4 bar,
so every 4th beat from 0 is a downbeat. The beat counts are a reading, not metadata the package
ships: each count makes the loop's tempo a round number (loop_electric & co. 97 BPM, as
loop_drone_g_97 names it; the arovane beats 130; amen_full 140; compus 148; garzul, mika,
safari 120; breakbeat 126) inside 80-160 BPM, the octave a drummer would count; and the
loop's onsets (librosa, checked by `python3 scripts/corpus/loops.py`) sit on that count's
sixteenth grid with their first hit at 0. Loops whose onsets fit the grid badly (under 75%
within 15 ms: loop_perc1/2, loop_weirdo, arovane_beat_b/d/e; drones and textures) are not
used. There are no exact onsets (the loops are recordings): onsets are null, not scored.
The plain Amen loop is the development set's `amen x20`, so it goes to the `tune` half.
"""
import math
import os
import pathlib
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from common import CLIP_S, ROOT  # noqa: E402

BEATS = {
    "loop_amen": 4, "loop_amen_full": 16, "loop_breakbeat": 4, "loop_compus": 16, "loop_garzul": 16,
    "loop_mika": 16, "loop_safari": 16, "loop_electric": 4, "loop_mehackit1": 4, "loop_mehackit2": 4,
    "loop_industrial": 2, "loop_tabla": 16, "arovane_beat_a": 32, "arovane_beat_c": 16,
}


def samples_dir():
    for d in [ROOT / "node_modules/supersonic-scsynth-samples/samples",
              ROOT / "tests/data/generated/npm/node_modules/supersonic-scsynth-samples/samples"]:
        if d.is_dir():
            return d
    raise SystemExit("loops: the samples package is missing: run `npm ci` in the repository root "
                     "(package.json lists supersonic-scsynth-samples)")


def pieces():
    return [{"id": f"loop-{name.replace('_', '-')}", "name": name, "group": "drum-loop",
             "forced_split": "tune" if name == "loop_amen" else None} for name in sorted(BEATS)]


def loop_seconds(path):
    out = subprocess.run(["soxi", "-s", str(path)], check=True, capture_output=True, text=True).stdout
    rate = subprocess.run(["soxi", "-r", str(path)], check=True, capture_output=True, text=True).stdout
    return int(out) / float(rate)


def make(p, wav):
    src = samples_dir() / f"{p['name']}.flac"
    length = loop_seconds(src)
    tiles = math.ceil(CLIP_S / length)
    if not wav.exists():
        wav.parent.mkdir(parents=True, exist_ok=True)
        tmp = wav.with_name(wav.stem + ".tmp.wav")
        # 44.1 kHz 16-bit stereo like the renderings; `repeat N` plays the loop N+1 times
        subprocess.run(["sox", str(src), "-r", "44100", "-c", "2", "-b", "16", str(tmp), "repeat", str(tiles - 1)], check=True)
        os.replace(tmp, wav)
    n = BEATS[p["name"]]
    beat = length / n
    beats = [k * beat for k in range(tiles * n)]
    return {"beats": beats, "downbeats": beats[::4], "onsets": None, "key": None, "key_source": "unknown: drums",
            "meter": "4/4", "tempo_bpm": 60.0 / beat, "beats_per_bar": 4,
            "loop": {"file": f"{p['name']}.flac", "seconds": length, "beats": n, "tiles": tiles}}


def check():
    """The grid check behind BEATS: librosa onsets of the loop (tiled three times, the middle
    copy kept, so the first hit is not lost at the file start) against the sixteenth grid of
    the beat count, at the best constant offset within +-60 ms."""
    import librosa
    import numpy as np
    for name in sorted(BEATS):
        y, sr = librosa.load(str(samples_dir() / f"{name}.flac"), sr=None, mono=True)
        length = len(y) / sr
        beat = length / BEATS[name]
        on = librosa.onset.onset_detect(y=np.tile(y, 3), sr=sr, units="time", hop_length=128)
        on = on[(on >= length) & (on < 2 * length)] - length
        six = beat / 4
        fit, off = max((np.mean(np.abs((on - o) / six - np.round((on - o) / six)) * six < 0.015), o)
                       for o in np.arange(-0.06, 0.06, 0.002))
        print(f"{name:16s} {length:7.3f} s  {BEATS[name]:2d} beats  {60 / beat:6.2f} BPM  "
              f"{len(on):3d} onsets, {100 * fit:3.0f}% on the sixteenth grid (offset {1000 * off:+.0f} ms)")


if __name__ == "__main__":
    check()
