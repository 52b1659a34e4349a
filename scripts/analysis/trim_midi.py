#!/usr/bin/env python3
"""Cut a Standard MIDI File after its first N seconds (following its tempo map).

The planetblupi songs loop for 10-28 minutes; rendering and analysing all of that adds
nothing but time. The cut keeps every event before N s, ends each channel's notes with
"all notes off" at N s and ends every track there, so the rendered audio, the MIDI
ground truth (beats up to the last kept note) and the analysis all cover the same span.

    trim_midi.py IN.mid OUT.mid [--seconds 90]
"""
import argparse

import mido


def cutoff_tick(mid, seconds):
    """Tick at which `seconds` of playback have passed, from the merged tempo map."""
    tempo_changes = []
    for track in mid.tracks:
        tick = 0
        for msg in track:
            tick += msg.time
            if msg.type == "set_tempo":
                tempo_changes.append((tick, msg.tempo))
    tempo_changes.sort()
    t, last_tick, tempo = 0.0, 0, 500_000
    for tick, new_tempo in tempo_changes:
        dt = mido.tick2second(tick - last_tick, mid.ticks_per_beat, tempo)
        if t + dt >= seconds:
            break
        t, last_tick, tempo = t + dt, tick, new_tempo
    rest = mido.second2tick(seconds - t, mid.ticks_per_beat, tempo)
    return last_tick + int(rest)


def trim(mid, seconds):
    end = cutoff_tick(mid, seconds)
    out = mido.MidiFile(type=mid.type, ticks_per_beat=mid.ticks_per_beat)
    for i, track in enumerate(mid.tracks):
        new = mido.MidiTrack()
        tick, last = 0, 0
        for msg in track:
            tick += msg.time
            if msg.type == "end_of_track" or tick >= end:
                continue
            new.append(msg.copy(time=tick - last))
            last = tick
        if i == 0:
            for ch in range(16):
                new.append(mido.Message("control_change", channel=ch, control=123, value=0, time=end - last))
                last = end
        new.append(mido.MetaMessage("end_of_track", time=end - last))
        out.tracks.append(new)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--seconds", type=float, default=90.0)
    a = ap.parse_args()
    trim(mido.MidiFile(a.src), a.seconds).save(a.dst)


if __name__ == "__main__":
    main()
