"""Shared pieces of the development corpus (issue 21): paths, soundfonts, the split, the
truth files and the MIDI -> audio rendering.

Every piece has one truth file (JSON, times in seconds):
  beats, downbeats   the notated beat and bar grid (beat = quarter note in 2/4, 3/4, 4/4,
                     dotted quarter in 6/8), from the score or the generating program
  onsets             note starts of every part, merged within MERGE_S (null: not known)
  key                "C major" / "A minor", or null where no exact key is known
  key_source         how the key was obtained (see the source modules)
  meter, tempo_bpm   the meter as written and the beat tempo (beats per minute)
"""
import hashlib
import json
import os
import pathlib
import subprocess
import sys

import mido

ROOT = pathlib.Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests/data/corpus"
sys.path.insert(0, str(ROOT / "scripts/analysis"))

# Soundfonts the corpus is rendered with (Debian packages). FluidR3_GM is reserved for the
# held-out evaluation of issue 21: it is never used for the tune/report renderings.
SOUNDFONTS = {
    "timgm6mb": "/usr/share/sounds/sf2/TimGM6mb.sf2",                    # timgm6mb-soundfont
    "musescore": "/usr/share/sounds/sf3/MuseScore_General_Full.sf3",     # musescore-general-soundfont
    "opl3": "/usr/share/sounds/sf2/OPL-3_FM_128M.sf2",                   # opl3-soundfont
}
HELDOUT_SOUNDFONTS = {"fluidr3": "/usr/share/sounds/sf2/FluidR3_GM.sf2"}  # fluid-soundfont-gm, --heldout only

SAMPLE_RATE = 44100
CLIP_S = 30.0
TAIL_S = 2.0  # of the rendering kept after the clip (reverb and release)
# Onsets closer than this are one onset: a chord's notes and a strum are one attack. 30 ms is
# what raybeat's own MIDI truth uses (server/lab/src/midi_truth.rs, 0.03 in analyze.rs) and
# what onset annotation usually merges (Boeck et al. 2012 combine onsets within 30 ms).
MERGE_S = 0.03
PITCH_NAMES = ["C", "C#", "D", "Eb", "E", "F", "F#", "G", "Ab", "A", "Bb", "B"]


def split_of(piece_id, forced=None):
    """'tune' or 'report', half and half by a stable hash of the piece id (never of a
    rendering: all soundfonts of one piece fall in the same half)."""
    if forced:
        return forced
    h = int(hashlib.sha1(piece_id.encode()).hexdigest()[:8], 16)
    return "report" if h % 2 else "tune"


def stable_int(text, n):
    """A deterministic choice in range(n) from a text (for tempi, keys, programs)."""
    return int(hashlib.sha1(text.encode()).hexdigest()[:8], 16) % n


def merge_onsets(times, merge_s=MERGE_S):
    out = []
    for t in sorted(times):
        if not out or t - out[-1] > merge_s:
            out.append(t)
    return out


def key_name(tonic_pc, mode):
    return f"{PITCH_NAMES[tonic_pc % 12]} {mode}"


def midi_note_times(path):
    """(seconds, channel) of every note-on with velocity > 0, following the tempo map."""
    mid = mido.MidiFile(str(path))
    out, t = [], 0.0
    for msg in mid:  # iterating a MidiFile merges the tracks and yields delta seconds
        t += msg.time
        if msg.type == "note_on" and msg.velocity > 0:
            out.append((t, msg.channel))
    return out


def write_json(path, obj):
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=1))
    os.replace(tmp, path)


def render(mid, wav, soundfont):
    """fluidsynth MIDI -> 44.1 kHz 16-bit stereo WAV, the way scripts/analysis/render_songs.sh
    renders the planetblupi songs (-g 0.6). Dynamic sample loading: MuseScore General is an
    SF3 whose samples would otherwise all be decoded at every start (5 s instead of 2 s, the
    audio is the same, checked bit for bit)."""
    wav = pathlib.Path(wav)
    if wav.exists():
        return
    wav.parent.mkdir(parents=True, exist_ok=True)
    tmp = wav.with_name(wav.stem + ".tmp.wav")
    # the timeout: a note left on makes fluidsynth render for ever (see m21.write_midi)
    subprocess.run(["fluidsynth", "-ni", "-q", "-o", "synth.dynamic-sample-loading=1", "-F", str(tmp),
                    "-r", str(SAMPLE_RATE), "-g", "0.6", soundfont, str(mid)],
                   check=True, stdout=subprocess.DEVNULL, timeout=300)
    # fluidsynth plays until the last voice has died away: some MuseScore General voices
    # linger 25 s at -94 dB after the music. The render keeps TAIL_S after the clip.
    cut = wav.with_name(wav.stem + ".cut.wav")
    subprocess.run(["sox", str(tmp), str(cut), "trim", "0", str(CLIP_S + TAIL_S)], check=True)
    tmp.unlink()
    os.replace(cut, wav)


def rel(path):
    return os.path.relpath(path, ROOT)
