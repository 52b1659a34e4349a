#!/usr/bin/env python3
"""Note-ons per sixteenth position of the notated quarter note, per instrument, for the cut
planetblupi MIDI files: which metrical position each instrument pushes (docs/analysis.md,
"Metrical level"). Positions count from the truth's grid offset (midi_truth::grid_offset_ticks:
20 ticks for music004-009, 0 before); the notes straddle the sixteenth grid, so a note counts
for the sixteenth it is nearest.

    python3 scripts/analysis/midi_positions.py music006 music008
"""
import collections, pathlib, sys

import mido

SONGS = pathlib.Path(__file__).resolve().parents[2] / "tests/data/generated/planetblupi"


def main():
    for song in sys.argv[1:]:
        mid = mido.MidiFile(str(SONGS / f"{song}.mid"))
        tpq = mid.ticks_per_beat
        offset = 20 if int(song[-3:]) >= 4 else 0
        count = collections.defaultdict(collections.Counter)
        for track in mid.tracks:
            tick = 0
            for msg in track:
                tick += msg.time
                if msg.type == "note_on" and msg.velocity > 0:
                    pos = round(((tick - offset) % tpq) * 4 / tpq) % 4
                    name = f"drum{msg.note}" if msg.channel == 9 else f"ch{msg.channel}"
                    count[name][pos] += 1
        print(f"{song} ({tpq} ticks per quarter): note-ons at 0, 1/4, 1/2, 3/4 of the quarter")
        for name in sorted(count):
            print(f"  {name:8s}" + "".join(f"{count[name][p]:6d}" for p in range(4)))


if __name__ == "__main__":
    main()
