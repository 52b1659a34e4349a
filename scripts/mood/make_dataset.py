#!/usr/bin/env python3
"""Regenerate the mood data set: symbolic music -> controlled renderings -> audio features.

Pieces: Bach chorales from the music21 corpus (score key known) and the ten Debian
planetblupi-music-midi songs (their key is only estimated from the notes; they are left out
of the key score). Each piece is rendered three times through fluidsynth with the
TimGM6mb soundfont, once per mood, with cues drawn at random (fixed seed) from the ranges of
CUE_RULES below. The label of a rendering is the mood whose cue ranges it was drawn from:
it comes from score and performance cues (Juslin & Laukka 2004), not from listener ratings.

Split: by piece (a hash of the piece id), so no piece is in both training and test.

Outputs
  tests/data/generated/mood/*.s16      raw 16-bit stereo 44.1 kHz renderings (gitignored)
  data/mood/renders.csv                one row per rendering: cues, label, key, split
  data/mood/features.csv               written by `raybeat mood features` from renders.csv
  server/core/src/mood/model.json           the shipped model, `raybeat mood train` on features.csv

Usage (from the repository root):
  python3 scripts/mood/make_dataset.py [--chorales 120] [--seconds 20] [--no-features]
  (--no-features: render only; skip the features and the model)
"""
import argparse
import csv
import hashlib
import os
import random
import subprocess
import sys

import mido
from music21 import corpus

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT_AUDIO = os.path.join(ROOT, "tests", "data", "generated", "mood")
OUT_DATA = os.path.join(ROOT, "data", "mood")
SOUNDFONT = "/usr/share/sounds/sf2/TimGM6mb.sf2"
BLUPI = "/usr/share/planetblupi/music"
SAMPLE_RATE = 44100
SEED = 5
TPB = 480

PITCH_NAMES = ["C", "C#", "D", "Eb", "E", "F", "F#", "G", "Ab", "A", "Bb", "B"]

# General MIDI programs (0-based) grouped by timbre.
BRIGHT = [0, 1, 12, 25, 46, 56, 72]      # pianos, marimba, steel guitar, harp, trumpet, piccolo
DULL = [42, 48, 49, 52, 71, 89]          # cello, strings, slow strings, choir, clarinet, warm pad
HARSH = [29, 30, 61, 62, 80, 81]         # overdriven/distorted guitar, brass, square/saw leads

# The cue rules: each mood is a region of performance-cue space (Juslin & Laukka 2004,
# table of acoustic cues: happiness = major, fast, moderately loud to loud, bright, staccato;
# sadness = minor, slow, soft, dull, legato, no percussion; anger = minor, fast, loud,
# harsh/sharp timbre, sharp attacks, percussion).
CUE_RULES = {
    "happy": dict(mode="major", bpm=(96, 150), velocity=(68, 127), programs=BRIGHT,
                  articulation=(0.5, 0.85), drums_p=0.5, drum_velocity=(60, 110)),
    "sad": dict(mode="minor", bpm=(48, 76), velocity=(35, 62), programs=DULL,
                articulation=(0.95, 1.0), drums_p=0.0, drum_velocity=(0, 0)),
    "angry": dict(mode="minor", bpm=(118, 172), velocity=(100, 127), programs=HARSH,
                  articulation=(0.35, 0.7), drums_p=0.85, drum_velocity=(100, 127)),
}

MAJOR_TO_MINOR = {4: 3, 9: 8, 11: 10}    # lower 3rd, 6th, 7th degrees
MINOR_TO_MAJOR = {3: 4, 8: 9, 10: 11}    # raise them


def split_of(piece_id):
    """70/30 train/test by a stable hash of the piece id."""
    h = int(hashlib.sha1(piece_id.encode()).hexdigest()[:8], 16)
    return "test" if h % 10 < 3 else "train"


def chorale_pieces(limit):
    """(id, notes, tonic_pc, mode, key_known) for chorales whose key is unambiguous: the
    last bass note is the tonic of the signature's major or relative minor key."""
    paths = sorted(p for p in corpus.getComposer("bach") if p.suffix == ".mxl")
    out = []
    for path in paths:
        if len(out) >= limit:
            break
        try:
            s = corpus.parse(path).stripTies()
        except Exception as e:  # a corpus file music21 cannot read: skip it, say so
            print(f"skip {path.name}: {e}", file=sys.stderr)
            continue
        if len(s.parts) != 4:
            continue
        ks = s.recurse().getElementsByClass("KeySignature")
        bass = s.parts[-1].flatten().notes
        if not ks or not bass:
            continue
        last = bass[-1].pitches[0].pitchClass
        major = ks[0].asKey("major").tonic.pitchClass
        minor = ks[0].asKey("minor").tonic.pitchClass
        if last == major:
            tonic, mode = major, "major"
        elif last == minor:
            tonic, mode = minor, "minor"
        else:
            continue  # modal ending: no unambiguous score key
        notes = []
        for part in s.parts:
            for n in part.flatten().notes:
                for p in n.pitches:
                    notes.append((float(n.offset), float(n.duration.quarterLength), p.midi, False))
        out.append(("bach-" + path.stem, notes, tonic, mode, True))
    return out


def blupi_pieces():
    """The Debian planetblupi songs: notes in beats from the MIDI; drums kept as drums;
    key estimated by music21 from the notes (not a score key: excluded from the key score)."""
    out = []
    for name in sorted(os.listdir(BLUPI)):
        if not name.endswith(".mid"):
            continue
        path = os.path.join(BLUPI, name)
        mid = mido.MidiFile(path)
        notes = []
        for track in mid.tracks:
            t = 0
            on = {}
            for msg in track:
                t += msg.time
                if msg.type == "note_on" and msg.velocity > 0:
                    on[(msg.channel, msg.note)] = t
                elif msg.type in ("note_off", "note_on"):
                    start = on.pop((msg.channel, msg.note), None)
                    if start is not None:
                        b = start / mid.ticks_per_beat
                        d = max(t - start, 1) / mid.ticks_per_beat
                        notes.append((b, d, msg.note, msg.channel == 9))
        tonic, mode = symbolic_key(notes)
        out.append(("blupi-" + name[:-4], notes, tonic, mode, False))
    return out


# Krumhansl-Kessler probe-tone profiles (C major, C minor).
KK_MAJOR = [6.35, 2.23, 3.48, 2.33, 4.38, 4.09, 2.52, 5.19, 2.39, 3.66, 2.29, 2.88]
KK_MINOR = [6.33, 2.68, 3.52, 5.38, 2.60, 3.53, 2.54, 4.75, 3.98, 2.69, 3.34, 3.17]


def symbolic_key(notes, first_beats=256.0):
    """Key estimate from the notes themselves: duration-weighted pitch-class histogram of
    the first beats, correlated with the 24 rotated Krumhansl-Kessler profiles. Used only to
    decide which scale degrees the mode change moves for the MIDI songs without a score key."""
    hist = [0.0] * 12
    for (b, d, p, drum) in notes:
        if not drum and b < first_beats:
            hist[p % 12] += d

    def corr(x, y):
        mx, my = sum(x) / 12, sum(y) / 12
        num = sum((a - mx) * (b - my) for a, b in zip(x, y))
        den = (sum((a - mx) ** 2 for a in x) * sum((b - my) ** 2 for b in y)) ** 0.5
        return num / den if den > 0 else 0.0

    best = None
    for tonic in range(12):
        for mode, prof in (("major", KK_MAJOR), ("minor", KK_MINOR)):
            rot = [prof[(i - tonic) % 12] for i in range(12)]
            r = corr(hist, rot)
            if best is None or r > best[0]:
                best = (r, tonic, mode)
    return best[1], best[2]


def remap_mode(pitch, tonic, from_mode, to_mode):
    if from_mode == to_mode:
        return pitch
    table = MAJOR_TO_MINOR if to_mode == "minor" else MINOR_TO_MAJOR
    deg = (pitch - tonic) % 12
    return pitch + (table[deg] - deg) if deg in table else pitch


def drum_pattern(beats, velocity, rng):
    """Rock beat: kick on 1 and 3, snare on 2 and 4, closed hi-hat on eighths."""
    hits = []
    for b in range(int(beats)):
        hits.append((b, 36 if b % 2 == 0 else 38, velocity))
        for half in (0.0, 0.5):
            hits.append((b + half, 42, max(1, velocity - 25 + rng.randint(-5, 5))))
    return hits


def write_midi(path, piece, mood, cues, rng, seconds):
    _, notes, tonic, mode, _ = piece
    bpm = cues["bpm"]
    beats_needed = seconds * bpm / 60.0
    pitched = [n for n in notes if not n[3]]
    drums = [n for n in notes if n[3]]
    length = max(n[0] + n[1] for n in pitched)
    events = []  # (tick, order, message)
    loop = 0
    while loop * length < beats_needed:
        base = loop * length
        for (b, d, p, _) in pitched:
            start = base + b
            if start >= beats_needed:
                continue
            p = remap_mode(p, tonic, mode, cues["mode"])
            vel = max(1, min(127, cues["velocity"] + rng.randint(-6, 6)))
            dur = max(0.05, d * cues["articulation"])
            t0, t1 = int(start * TPB), int((start + dur) * TPB)
            events.append((t0, 1, mido.Message("note_on", channel=0, note=p, velocity=vel)))
            events.append((t1, 0, mido.Message("note_off", channel=0, note=p, velocity=0)))
        if cues["drums"] and drums:
            for (b, d, p, _) in drums:
                start = base + b
                if start < beats_needed:
                    t0 = int(start * TPB)
                    v = max(1, min(127, cues["drum_velocity"] + rng.randint(-6, 6)))
                    events.append((t0, 1, mido.Message("note_on", channel=9, note=p, velocity=v)))
                    events.append((t0 + TPB // 8, 0, mido.Message("note_off", channel=9, note=p, velocity=0)))
        loop += 1
    if cues["drums"] and not drums:
        for (b, p, v) in drum_pattern(beats_needed, cues["drum_velocity"], rng):
            t0 = int(b * TPB)
            events.append((t0, 1, mido.Message("note_on", channel=9, note=p, velocity=v)))
            events.append((t0 + TPB // 8, 0, mido.Message("note_off", channel=9, note=p, velocity=0)))
    events.sort(key=lambda e: (e[0], e[1]))
    mid = mido.MidiFile(ticks_per_beat=TPB)
    track = mido.MidiTrack()
    mid.tracks.append(track)
    track.append(mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm), time=0))
    track.append(mido.Message("program_change", channel=0, program=cues["program"], time=0))
    last = 0
    for (t, _, msg) in events:
        track.append(msg.copy(time=t - last))
        last = t
    mid.save(path)


def draw_cues(mood, rng):
    r = CUE_RULES[mood]
    drums = rng.random() < r["drums_p"]
    return dict(
        mode=r["mode"],
        bpm=rng.randint(*r["bpm"]),
        velocity=rng.randint(*r["velocity"]),
        program=rng.choice(r["programs"]),
        articulation=round(rng.uniform(*r["articulation"]), 3),
        drums=drums,
        drum_velocity=rng.randint(*r["drum_velocity"]) if drums else 0,
    )


def render(mid_path, raw_path):
    subprocess.run(["fluidsynth", "-ni", "-q", "-T", "raw", "-O", "s16", "-F", raw_path,
                    "-r", str(SAMPLE_RATE), "-g", "0.6", SOUNDFONT, mid_path], check=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--chorales", type=int, default=120)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--no-features", action="store_true")
    args = ap.parse_args()
    os.makedirs(OUT_AUDIO, exist_ok=True)
    os.makedirs(OUT_DATA, exist_ok=True)
    pieces = chorale_pieces(args.chorales) + blupi_pieces()
    print(f"{len(pieces)} pieces", file=sys.stderr)
    rows = []
    for i, piece in enumerate(pieces):
        pid, _, tonic, _, key_known = piece
        for mood in ("happy", "sad", "angry"):
            rng = random.Random(f"{SEED}-{pid}-{mood}")
            cues = draw_cues(mood, rng)
            stem = f"{pid}-{mood}"
            mid_path = os.path.join(OUT_AUDIO, stem + ".mid")
            raw_path = os.path.join(OUT_AUDIO, stem + ".s16")
            write_midi(mid_path, piece, mood, cues, rng, args.seconds)
            render(mid_path, raw_path)
            rows.append(dict(
                file=os.path.relpath(raw_path, ROOT), piece=pid, split=split_of(pid), label=mood,
                key=f"{PITCH_NAMES[tonic]} {cues['mode']}", key_known=int(key_known),
                bpm=cues["bpm"], velocity=cues["velocity"], program=cues["program"],
                articulation=cues["articulation"], drums=int(cues["drums"]),
                drum_velocity=cues["drum_velocity"]))
        print(f"[{i + 1}/{len(pieces)}] {pid}", file=sys.stderr)
    renders = os.path.join(OUT_DATA, "renders.csv")
    with open(renders, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    if not args.no_features:
        features = os.path.join(OUT_DATA, "features.csv")
        subprocess.run(["cargo", "run", "--quiet", "--", "mood", "features", renders,
                        "--out", features], cwd=ROOT, check=True)
        # The shipped model is exactly this training run (a test retrains and compares).
        subprocess.run(["cargo", "run", "--quiet", "--", "mood", "train", features,
                        "--out", os.path.join(ROOT, "server", "core", "src", "mood", "model.json")],
                       cwd=ROOT, check=True)


if __name__ == "__main__":
    main()
