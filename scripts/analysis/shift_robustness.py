#!/usr/bin/env python3
"""Beat F of the rendered songs with a few samples of silence prepended: a sub-frame shift of
everything, which moves where the analysis frames fall and nothing a listener hears (the
audio moves against the MIDI truth by at most 11.6 ms at 512 samples, well inside the 70 ms
window). A result that changes under it was luck, not method.

    python3 scripts/analysis/shift_robustness.py target/release/raybeat music006,music008 0,13,26,53,106,256,512
"""
import json, subprocess, sys, pathlib, tempfile, wave
ROOT = pathlib.Path(__file__).resolve().parents[2]
GEN = ROOT / "tests/data/generated/planetblupi"
b = sys.argv[1]; songs = sys.argv[2].split(","); shifts = [int(x) for x in sys.argv[3].split(",")]
for song in songs:
    src = GEN / f"{song}.wav"
    w = wave.open(str(src)); params = w.getparams(); data = w.readframes(w.getnframes()); w.close()
    row = []
    for k in shifts:
        dst = pathlib.Path(tempfile.gettempdir()) / f"raybeat_shift_{song}_{k}.wav"
        o = wave.open(str(dst), "wb"); o.setparams(params)
        o.writeframes(b"\0" * (k * params.sampwidth * params.nchannels) + data); o.close()
        out = subprocess.run([b, "analyze", str(dst), "--json", "--truth-midi", str(GEN / f"{song}.mid")], capture_output=True, text=True, check=True).stdout
        row.append(json.loads(out)["scores"]["beat_f"])
    print(f"{song} " + " ".join(f"{v:.3f}" for v in row) + f"   min {min(row):.3f} max {max(row):.3f}", flush=True)
