"""MMA (Debian `mma` 21.09) accompaniment grooves -> MIDI + exact truth.

Each piece is one groove of MMA's libraries playing a four-bar chord progression (one chord a
bar, repeated) at a tempo drawn from the style's usual range (a fixed hash of the piece id),
in a key and mode drawn the same way. MMA's grooves humanise timing and velocity (RTime,
RVolume): `RndSeed` fixes its random numbers, so the same file comes out every time.

Truth, from the generated MIDI (cut after CLIP_S seconds by scripts/analysis/trim_midi.py):
  beats      every MMA beat (a quarter note in the MIDI file) from tick 0, where MMA starts the
             first bar, up to the last note onset; in 6/8 (68March: `Time 2`, `TimeSig 6 8`)
             MMA's beat is the dotted quarter, two to the bar
  downbeats  every `Time` beats (the groove's bar length, not the MIDI time signature meta
             event, which VieneseWaltz writes as 4/4 although its bars hold 3 beats)
  onsets     every note-on of the cut file, merged within MERGE_S (the humanised times,
             as played)
  key        the progression's key, by construction: the chords below are I-vi-IV-V7-like
             cadences in major or i-iv-V7-i-like ones in harmonic minor
The Zoom library's grooves are drums alone; REGG01 (the only reggae groove) gets a bass and
an off-beat guitar skank added here so that it has harmony (and a key); the other Zoom
grooves used stay drums alone and have no key (null).
"""
import math
import os
import pathlib
import subprocess
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from common import CLIP_S, MERGE_S, PITCH_NAMES, key_name, merge_onsets, midi_note_times, stable_int  # noqa: E402

import mido  # noqa: E402

# (piece name, MMA groove, genre group, meter, beats per bar, tempo range)
GROOVES = [
    ("50srock", "50sRock", "rock-pop", "4/4", 4, (140, 170)),
    ("basicrock", "BasicRock", "rock-pop", "4/4", 4, (100, 130)),
    ("softrock", "SoftRock", "rock-pop", "4/4", 4, (80, 100)),
    ("rock1", "Rock1", "rock-pop", "4/4", 4, (110, 140)),
    ("8beat", "8Beat", "rock-pop", "4/4", 4, (90, 120)),
    ("16beat1", "16Beat1", "rock-pop", "4/4", 4, (80, 100)),
    ("twist", "Twist", "rock-pop", "4/4", 4, (150, 170)),
    ("punk", "PUNK01", "rock-pop", "4/4", 4, (160, 180)),
    ("swing", "Swing", "swing-shuffle", "4/4", 4, (120, 160)),
    ("fastswing", "FastSwing", "swing-shuffle", "4/4", 4, (170, 180)),
    ("jazzcombo", "JazzCombo", "swing-shuffle", "4/4", 4, (100, 140)),
    ("bigband", "BigBand", "swing-shuffle", "4/4", 4, (130, 160)),
    ("shuffleboggie", "ShuffleBoggie", "swing-shuffle", "4/4", 4, (100, 130)),
    ("popshuffle1", "PopShuffle1", "swing-shuffle", "4/4", 4, (90, 120)),
    ("happyshuffle", "HappyshuffleA", "swing-shuffle", "4/4", 4, (100, 130)),
    ("shuffle-drums", "SHFL01", "swing-shuffle", "4/4", 4, (90, 120)),
    ("countryswing", "CountrySwing", "swing-shuffle", "4/4", 4, (140, 170)),
    ("jive", "Jive", "swing-shuffle", "4/4", 4, (150, 175)),
    ("bossanova", "BossaNova", "latin", "4/4", 4, (120, 140)),
    ("bossa-drums", "BOSSA01", "latin", "4/4", 4, (120, 140)),
    ("samba", "Samba", "latin", "4/4", 4, (90, 110)),
    ("rhumba", "Rhumba", "latin", "4/4", 4, (100, 120)),
    ("mambo", "Mambo", "latin", "4/4", 4, (160, 180)),
    ("chacha", "ChaCha", "latin", "4/4", 4, (110, 125)),
    ("merengue", "Merengue", "latin", "4/4", 4, (120, 150)),
    ("tango", "Tango", "latin", "4/4", 4, (110, 130)),
    ("beguine", "Beguine", "latin", "4/4", 4, (110, 130)),
    ("bolero", "Bolero", "latin", "4/4", 4, (90, 110)),
    ("calypso", "Calypso", "latin", "4/4", 4, (100, 130)),
    ("reggae", "REGG01", "reggae-ska", "4/4", 4, (70, 90)),
    ("ska", "Ska", "reggae-ska", "4/4", 4, (140, 170)),
    ("bvfunk", "BVFunk", "funk-dance", "4/4", 4, (95, 115)),
    ("funk1", "Funk1", "funk-dance", "4/4", 4, (95, 110)),
    ("kfunk", "Kfunk1A", "funk-dance", "4/4", 4, (90, 110)),
    ("discosoul", "DiscoSoul", "funk-dance", "4/4", 4, (115, 125)),
    ("boneym", "BoneyM", "funk-dance", "4/4", 4, (125, 135)),
    ("trance", "Trance", "funk-dance", "4/4", 4, (130, 140)),
    ("house", "House", "funk-dance", "4/4", 4, (120, 128)),
    ("hiphop-drums", "HIP01", "funk-dance", "4/4", 4, (85, 100)),
    ("ballad", "Ballad", "ballad", "4/4", 4, (60, 75)),
    ("popballad", "PopBallad", "ballad", "4/4", 4, (65, 80)),
    ("pianoballad", "PianoBallad", "ballad", "4/4", 4, (60, 72)),
    ("rockballad", "RockBallad", "ballad", "4/4", 4, (65, 80)),
    ("slowblues", "SlowBlues", "ballad", "4/4", 4, (60, 70)),
    ("lullaby", "Lullaby", "ballad", "4/4", 4, (60, 70)),
    ("waltz", "Waltz", "waltz", "3/4", 3, (90, 120)),
    ("jazzwaltz", "JazzWaltz", "waltz", "3/4", 3, (120, 160)),
    ("countrywaltz", "CountryWaltz", "waltz", "3/4", 3, (90, 120)),
    ("vienesewaltz", "VieneseWaltz", "waltz", "3/4", 3, (160, 180)),
    ("march", "March", "march", "4/4", 4, (110, 120)),
    ("68march", "68March", "march", "6/8", 2, (100, 120)),
    ("dixiemarch", "DixieMarch", "march", "4/4", 4, (100, 120)),
    ("polka", "Polka", "march", "4/4", 4, (110, 130)),
    ("germanmarch", "GermanMarch", "march", "4/4", 4, (110, 125)),
]
DRUMS_ONLY = {"PUNK01", "SHFL01", "BOSSA01", "HIP01"}

# (semitones above the tonic, chord suffix), one chord a bar
PROGRESSIONS = {
    "major": [[(0, ""), (9, "m"), (5, ""), (7, "7")], [(0, ""), (5, ""), (7, "7"), (0, "")],
              [(0, "maj7"), (2, "m7"), (7, "7"), (0, "maj7")]],
    "minor": [[(0, "m"), (5, "m"), (7, "7"), (0, "m")], [(0, "m"), (8, ""), (5, "m"), (7, "7")],
              [(0, "m7"), (5, "m7"), (7, "7"), (0, "m7")]],
}

REGGAE_EXTRA = """
Begin Bass-Added
  Voice FingeredBass
  Octave 3
  Articulate 85
  Volume f
  Sequence { 1 4. 1 100 ; 2.5 8 5 90 ; 3 4 1 100 ; 4 8 3 85 }
End
Begin Chord-Skank
  Voice CleanGuitar
  Octave 5
  Articulate 40
  Volume mf
  Sequence { 2 8 90 ; 4 8 90 }
End
"""


def pieces():
    out = []
    for (name, groove, group, meter, per_bar, (lo, hi)) in GROOVES:
        pid = f"mma-{name}"
        bpm = lo + stable_int(pid + "/tempo", hi - lo + 1)
        tonic = stable_int(pid + "/tonic", 12)
        mode = "minor" if stable_int(pid + "/mode", 5) < 2 else "major"
        prog = PROGRESSIONS[mode][stable_int(pid + "/progression", 3)]
        out.append({"id": pid, "groove": groove, "group": group, "meter": meter, "beats_per_bar": per_bar,
                    "tempo_bpm": bpm, "tonic": tonic, "mode": mode, "chords": [PITCH_NAMES[(tonic + o) % 12] + q for o, q in prog],
                    "key": None if groove in DRUMS_ONLY else key_name(tonic, mode)})
    return out


def mma_source(p):
    bars = math.ceil(CLIP_S * p["tempo_bpm"] / 60.0 / p["beats_per_bar"]) + 2
    lines = [f"// {p['id']}: generated by scripts/corpus/mma_grooves.py", f"RndSeed {stable_int(p['id'], 10000)}",
             f"Tempo {p['tempo_bpm']}", f"Groove {p['groove']}"]
    if p["groove"] == "REGG01":
        lines.append(REGGAE_EXTRA)
    for b in range(bars):
        lines.append(f"{b + 1} {p['chords'][b % 4]}")
    return "\n".join(lines) + "\n"


def make(p, mid_path):
    """Writes the cut MIDI file; returns the truth."""
    from trim_midi import trim  # scripts/analysis/trim_midi.py, on sys.path via common
    with tempfile.TemporaryDirectory() as tmp:
        src, full = os.path.join(tmp, "groove.mma"), os.path.join(tmp, "full.mid")
        pathlib.Path(src).write_text(mma_source(p))
        r = subprocess.run(["mma", "-w", "-f", full, src], capture_output=True, text=True)
        if r.returncode != 0 or not os.path.exists(full):
            raise RuntimeError(f"mma failed on {p['id']}: {r.stdout[-500:]} {r.stderr[-500:]}")
        cut = trim(mido.MidiFile(full), CLIP_S)
        tmp_mid = str(mid_path) + ".tmp"
        cut.save(tmp_mid)
        os.replace(tmp_mid, mid_path)
    mid = mido.MidiFile(str(mid_path))
    tempos = [m.tempo for tr in mid.tracks for m in tr if m.type == "set_tempo"]
    if len(set(tempos)) != 1:
        raise RuntimeError(f"{p['id']}: expected one tempo, found {sorted(set(tempos))}")
    sec_per_beat = tempos[0] / 1e6
    if abs(60.0 / sec_per_beat - p["tempo_bpm"]) > 0.01:
        raise RuntimeError(f"{p['id']}: MIDI tempo {60 / sec_per_beat} is not {p['tempo_bpm']}")
    notes = midi_note_times(mid_path)
    if not notes:
        raise RuntimeError(f"{p['id']}: no notes")
    last = max(t for t, _ in notes)
    nbeats = int(last / sec_per_beat + 1e-6) + 1
    beats = [k * sec_per_beat for k in range(nbeats)]
    downbeats = beats[::p["beats_per_bar"]]
    return {"beats": beats, "downbeats": downbeats, "onsets": merge_onsets([t for t, _ in notes], MERGE_S),
            "key": p["key"], "key_source": "MMA chord progression (by construction)" if p["key"] else "unknown: drums only",
            "meter": p["meter"], "tempo_bpm": float(p["tempo_bpm"]), "beats_per_bar": p["beats_per_bar"],
            "mma": {"groove": p["groove"], "chords": p["chords"]}}


if __name__ == "__main__":
    for p in pieces():
        print(p["id"], p["groove"], p["group"], p["meter"], p["tempo_bpm"], p["key"], " ".join(p["chords"]))
