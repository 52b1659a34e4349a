"""The Planet Blupi MIDI songs (Debian planetblupi-music-midi) -> cut MIDI + truth.

The same extraction as the project's ten development songs (scripts/analysis/render_songs.sh):
each song is cut with scripts/analysis/trim_midi.py, here after CLIP_S seconds instead of 90,
and its beats, downbeats and onsets are raybeat's own MIDI truth (server/lab/src/midi_truth.rs,
read from `raybeat analyze --json --truth-midi`; only its "truth" field is used). That truth
follows the notes' grid offset (six of the songs put every note 20 ticks late) and merges
onsets within 30 ms. The songs have no score key: the mood data set's key for them is only
estimated from the notes, so here the key is unknown (null) and they are out of the key score.

These ten songs are the ones the beat tracker was tuned on, so they all go to the `tune` half.
"""
import json
import os
import pathlib
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from common import CLIP_S  # noqa: E402

import mido  # noqa: E402

MUSIC = pathlib.Path("/usr/share/planetblupi/music")


def pieces():
    return [{"id": f"blupi-{p.stem}", "src": str(p), "group": "game-midi"} for p in sorted(MUSIC.glob("*.mid"))]


def make(p, mid_path, raybeat):
    from trim_midi import trim  # scripts/analysis/trim_midi.py
    tmp = str(mid_path) + ".tmp"
    trim(mido.MidiFile(p["src"]), CLIP_S).save(tmp)
    os.replace(tmp, mid_path)
    # The truth needs no audio, but `analyze` wants a file to analyse: a second of silence.
    silence = pathlib.Path(str(mid_path) + ".silence.wav")
    subprocess.run(["sox", "-n", "-r", "44100", "-c", "1", "-b", "16", str(silence), "trim", "0", "1"], check=True)
    try:
        out = subprocess.run([raybeat, "analyze", str(silence), "--json", "--truth-midi", str(mid_path)],
                             check=True, capture_output=True, text=True).stdout
    finally:
        silence.unlink(missing_ok=True)
    t = json.loads(out)["truth"]
    mid = mido.MidiFile(str(mid_path))
    ts = next((m for tr in mid.tracks for m in tr if m.type == "time_signature"), None)
    meter = f"{ts.numerator}/{ts.denominator}" if ts else "4/4"
    tempi = t["tempi"]
    return {"beats": t["beats"], "downbeats": t["downbeats"], "onsets": t["onsets"], "key": None,
            "key_source": "unknown: no score key", "meter": meter, "tempo_bpm": float(tempi[0][1]),
            "tempi": tempi, "beats_per_bar": ts.numerator if ts else 4}
