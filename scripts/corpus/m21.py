"""music21's bundled corpus (PyPI music21==10.5.1) -> MIDI at the score's tempo + exact truth.

Which pieces: the survey parses every corpus file whose text carries a tempo (a MusicXML
<metronome>/<sound tempo>, a Humdrum *MM, an ABC Q: field, or a tempo word) and keeps those
whose first CLIP_S seconds (at the first metronome mark) stay in one of 2/4, 3/4, 4/4, 6/8
and whose bars keep one beat grid (see bar_grid). The selection (select) takes beat tempi
40-180 BPM in a fixed hash order, with caps per corpus folder, per folder and meter, and on
slow pieces, so that collections, meters and tempi are spread. The survey result is cached
in the corpus folder (the corpus files do not change within one music21 version).

Rendering: every note of every part, ties merged, at ONE constant tempo (the first mark's
quarter-note BPM; later marks, fermatas and ritardandi are not played, so the truth grid is
exact). Repeats are not expanded. Grace notes (no duration) are left out of both the MIDI and
the truth. Each part gets a General MIDI program from its instrument or its name.

Truth: beats and downbeats from the bars of the first part (bar_grid: a pickup bar counts its
beats back from its end, a short bar at a repeat sign continues the bar phase); onsets = the
starts of the rendered notes (merged within MERGE_S).
Key: for ABC tunes the K: field, which names the mode (K:Em). Otherwise the key signature
gives two candidates (major and relative minor) and music21's key analysis of the clip's
notes (`analyze('key')`: Krumhansl-Schmuckler with Aarden-Essen weights, music21's default)
picks one; where the analysis names neither, the key is unknown (null) and the piece is left
out of the key score. (A MusicXML <mode> is not used: it is optional, often missing, and not
checked against the music by its exporter.)

    python3 scripts/corpus/m21.py        # print the survey and the selection
"""
import hashlib
import json
import multiprocessing
import os
import pathlib
import re
import sys
import zipfile

import mido

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from common import CLIP_S, CORPUS, MERGE_S, key_name, merge_onsets, write_json  # noqa: E402

METERS = {"2/4": (1.0, 2), "3/4": (1.0, 3), "4/4": (1.0, 4), "6/8": (1.5, 2)}  # beat (quarter lengths), beats per bar
PER_COLLECTION = 3          # per corpus folder and meter
PER_FOLDER = 5              # per corpus folder
MAX_SLOW = 12               # beat tempo under 72 BPM
TOTAL = 45
MIN_SECONDS = 20.0          # a clip shorter than this is not worth a piece
TPB = 480
SURVEY_CACHE = CORPUS / "cache/music21_survey.json"

TEMPO_TEXT = re.compile(r"<metronome|<sound[^>]*tempo=|\*MM\d|^Q:|\b(allegro|andante|adagio|largo|lento|grave|moderato|presto|vivace|allegretto|andantino|larghetto)\b",
                        re.I | re.M)

# General MIDI programs (0-based) by instrument/part name, first match wins. Voices sing
# on "choir aahs": a sung part has no attack a piano would give it.
PROGRAMS = [
    (r"violoncell|cello|vc\b", 42), (r"viola|vla\b", 41), (r"violin|violino|vln|fiddle", 40),
    (r"contrabass|violone|double bass|kontrabass", 43), (r"flaut|flute|fl\b|piccolo", 73),
    (r"oboe|ob\b", 68), (r"clarinet|clarinetto|cl\b", 71), (r"bassoon|fagott", 70),
    (r"horn|corno", 60), (r"trumpet|tromba|clarino", 56), (r"trombone", 57),
    (r"harpsichord|cembalo", 6), (r"organ|organo", 19), (r"guitar|lute|liuto", 24), (r"harp", 46),
    (r"soprano|alto|tenor|bass|voice|vox|canto|cantus|choir|coro|quintus|sextus|altus|bassus", 52),
    (r"piano|klavier|keyboard|pianoforte", 0),
]
FOLK_PROGRAMS = [0, 21, 24, 73, 40]  # piano, accordion, nylon guitar, flute, violin: single-line tunes


def program_for(part):
    inst = part.getInstrument(returnDefault=False)
    if inst is not None and inst.midiProgram is not None:
        return int(inst.midiProgram)
    names = " ".join(x for x in [part.partName, inst.instrumentName if inst else None, inst.partName if inst else None] if x).lower()
    for pattern, prog in PROGRAMS:
        if re.search(pattern, names):
            return prog
    return None


def candidates():
    from music21 import corpus
    out = []
    for p in sorted(corpus.getPaths(), key=str):
        if p.suffix not in (".mxl", ".xml", ".musicxml", ".krn", ".abc"):
            continue
        try:
            if p.suffix == ".mxl":
                z = zipfile.ZipFile(p)
                text = " ".join(z.read(n).decode("utf8", "ignore") for n in z.namelist() if not n.startswith("META"))
            else:
                text = p.read_text("utf8", "ignore")
        except (OSError, zipfile.BadZipFile):
            continue
        if TEMPO_TEXT.search(text):
            out.append(p)
    return out


def corpus_rel(p):
    from music21 import corpus
    base = pathlib.Path(corpus.__file__).parent
    return str(pathlib.Path(p).relative_to(base))


def scores_of(path):
    """(index, score) pairs: an ABC file holding many tunes is an Opus."""
    from music21 import corpus, stream
    s = corpus.parse(str(path))
    if isinstance(s, stream.Opus):
        return list(enumerate(s.scores))
    return [(0, s)]


def describe(score, rel, index):
    """Everything the selection needs about one score, or a reason to skip it."""
    from music21 import meter, tempo, key as m21key
    info = {"path": rel, "index": index}
    mms = list(score.recurse().getElementsByClass(tempo.MetronomeMark))
    if not mms:
        return {**info, "skip": "no metronome mark"}
    mm = mms[0]
    try:
        qbpm = float(mm.getQuarterBPM())
    except Exception:
        return {**info, "skip": "metronome mark without a tempo"}
    if not (30 <= qbpm <= 300):
        return {**info, "skip": f"quarter BPM {qbpm:.0f} out of range"}
    parts = list(score.parts)
    if not parts:
        return {**info, "skip": "no parts"}
    ts_all = list(parts[0].recurse().getElementsByClass(meter.TimeSignature))
    if not ts_all:
        return {**info, "skip": "no time signature"}
    ratio = ts_all[0].ratioString
    if ratio not in METERS:
        return {**info, "skip": f"meter {ratio}"}
    beat_ql, per_bar = METERS[ratio]
    bar_ql = beat_ql * per_bar
    clip_ql = CLIP_S * qbpm / 60.0
    if any(t.ratioString != ratio and t.getOffsetInHierarchy(parts[0]) < clip_ql for t in ts_all):
        return {**info, "skip": "meter changes within the clip"}
    measures = list(parts[0].getElementsByClass("Measure"))
    if not measures:
        return {**info, "skip": "no bars"}
    bars = []
    for m in measures:
        off, dur = float(m.offset), float(m.duration.quarterLength)
        if off >= clip_ql:
            break
        bars.append((off, dur))
    try:
        bar_grid(bars, beat_ql, per_bar)
    except ValueError as e:
        return {**info, "skip": str(e)}
    notes = []
    programs = []
    folk = rel.endswith(".abc")
    for pi, part in enumerate(parts):
        prog = program_for(part)
        if folk:
            prog = FOLK_PROGRAMS[int(hashlib.sha1(f"{rel}#{index}".encode()).hexdigest()[:8], 16) % len(FOLK_PROGRAMS)]
        programs.append(0 if prog is None else prog)
        for n in part.flatten().stripTies().notes:
            dur = float(n.duration.quarterLength)
            off = float(n.offset)
            if dur <= 0 or off >= clip_ql:
                continue  # grace notes, and what the clip does not reach
            vel = n.volume.velocity if n.volume.velocity is not None else 88
            for p in n.pitches:
                notes.append((off, min(dur, clip_ql - off), int(p.midi), pi, int(vel)))
    if not notes:
        return {**info, "skip": "no notes"}
    first = min(n[0] for n in notes)
    last_end = max(n[0] + n[1] for n in notes)
    seconds = (last_end - first) * 60.0 / qbpm
    if seconds < MIN_SECONDS:
        return {**info, "skip": f"only {seconds:.0f} s of music"}
    # key
    ks = [k for k in parts[0].recurse().getElementsByClass(m21key.KeySignature) if k.getOffsetInHierarchy(parts[0]) <= first + 1e-6]
    written = ks[0] if ks else None
    from music21 import stream, note as m21note
    st = stream.Stream()
    for (off, dur, midi, _, _) in notes:
        x = m21note.Note(midi)
        x.quarterLength = dur
        st.insert(off, x)
    analysed = st.analyze("key")
    key, key_source = None, None
    if folk and isinstance(written, m21key.Key) and written.mode in ("major", "minor"):
        # an ABC K: field names the mode on purpose (K:Em); elsewhere the signature +
        # analysis decide (see the module's docstring)
        key, key_source = key_name(written.tonic.pitchClass, written.mode), "score key (ABC K: field)"
    elif written is not None:
        maj, mnr = written.asKey("major"), written.asKey("minor")
        if analysed.mode == "major" and analysed.tonic.pitchClass == maj.tonic.pitchClass:
            key, key_source = key_name(maj.tonic.pitchClass, "major"), "key signature + music21 analysis (major)"
        elif analysed.mode == "minor" and analysed.tonic.pitchClass == mnr.tonic.pitchClass:
            key, key_source = key_name(mnr.tonic.pitchClass, "minor"), "key signature + music21 analysis (minor)"
        else:
            key_source = f"unknown: analysis says {analysed.tonic.name} {analysed.mode}, signature has {written.sharps} sharps"
    else:
        key_source = "unknown: no key signature"
    vocal = all(p == 52 for p in programs)
    strings = all(p in (40, 41, 42, 43) for p in programs)
    keyboard = all(p in (0, 6, 19) for p in programs)
    group = "folk-tune" if folk else "choral" if vocal else "bowed-strings" if strings else "keyboard" if keyboard else "ensemble"
    return {**info, "meter": ratio, "beat_ql": beat_ql, "beats_per_bar": per_bar, "quarter_bpm": qbpm,
            "tempo_bpm": qbpm / beat_ql, "mark": {"number": mm.number, "text": mm.text, "implicit": bool(mm.numberImplicit)},
            "bars": bars, "notes": notes, "programs": programs, "seconds": seconds, "first_ql": first,
            "key": key, "key_source": key_source, "group": group, "parts": len(parts)}


def survey_file(path):
    rel = corpus_rel(path)
    try:
        scores = scores_of(path)
    except Exception as e:  # a file music21 cannot read: skipped, and said so
        return [{"path": rel, "index": 0, "skip": f"music21 cannot parse it: {type(e).__name__}"}]
    out = []
    for index, score in scores:
        try:
            out.append(describe(score, rel, index))
        except Exception as e:
            out.append({"path": rel, "index": index, "skip": f"{type(e).__name__}: {e}"})
    return out


def survey(jobs):
    if SURVEY_CACHE.exists():
        return json.loads(SURVEY_CACHE.read_text())
    paths = candidates()
    print(f"music21 survey: {len(paths)} corpus files mention a tempo; parsing them on {jobs} processes", file=sys.stderr)
    with multiprocessing.Pool(jobs) as pool:
        rows = [r for rs in pool.imap(survey_file, paths, chunksize=1) for r in rs]
    write_json(SURVEY_CACHE, rows)
    return rows


def piece_id(row):
    stem = re.sub(r"[^A-Za-z0-9]+", "-", row["path"].rsplit(".", 1)[0]).strip("-")
    return f"m21-{stem}" + (f"-{row['index']}" if row["path"].endswith(".abc") else "")


def select(rows):
    """Beat tempi 40-180 BPM; at most PER_COLLECTION per (corpus folder, meter), PER_FOLDER per
    folder and MAX_SLOW slow pieces (beat tempo under 72), in a fixed hash order, up to TOTAL."""
    ok = [r for r in rows if "skip" not in r and 40 <= r["tempo_bpm"] <= 180]
    ok.sort(key=lambda r: hashlib.sha1(piece_id(r).encode()).hexdigest())
    taken, count, folders, slow = [], {}, {}, 0
    for r in ok:
        folder = r["path"].split("/")[0]
        k = (folder, r["meter"])
        is_slow = r["tempo_bpm"] < 72
        if count.get(k, 0) >= PER_COLLECTION or folders.get(folder, 0) >= PER_FOLDER or (is_slow and slow >= MAX_SLOW):
            continue
        count[k] = count.get(k, 0) + 1
        folders[folder] = folders.get(folder, 0) + 1
        slow += is_slow
        taken.append(r)
        if len(taken) >= TOTAL:
            break
    return sorted(taken, key=piece_id)


def playable(row):
    """The notes that sound: a note the clip cuts to under one MIDI tick is neither rendered
    nor in the truth (its note-off would sort before its note-on and leave it sounding for
    ever: fluidsynth then never finishes)."""
    return [n for n in row["notes"] if round((n[0] + n[1]) * TPB) > round(n[0] * TPB)]


def write_midi(row, path):
    mid = mido.MidiFile(ticks_per_beat=TPB)
    track = mido.MidiTrack()
    mid.tracks.append(track)
    track.append(mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(row["quarter_bpm"]), time=0))
    num, den = row["meter"].split("/")
    track.append(mido.MetaMessage("time_signature", numerator=int(num), denominator=int(den), time=0))
    channels = [c for c in range(16) if c != 9]
    events = []
    for pi, prog in enumerate(row["programs"]):
        events.append((0, 0, mido.Message("program_change", channel=channels[pi % 15], program=prog)))
    for (off, dur, midi, pi, vel) in playable(row):
        ch = channels[pi % 15]
        t0, t1 = round(off * TPB), round((off + dur) * TPB)
        events.append((t1, 1, mido.Message("note_off", channel=ch, note=midi, velocity=0)))
        events.append((t0, 2, mido.Message("note_on", channel=ch, note=midi, velocity=max(1, min(127, vel)))))
    events.sort(key=lambda e: (e[0], e[1]))
    last = 0
    for (t, _, msg) in events:
        track.append(msg.copy(time=t - last))
        last = t
    for ch in channels[:len(row["programs"])]:
        track.append(mido.Message("control_change", channel=ch, control=123, value=0, time=0))  # all notes off
    track.append(mido.MetaMessage("end_of_track", time=0))
    tmp = str(path) + ".tmp"
    mid.save(tmp)
    os.replace(tmp, path)


def bar_grid(bars, beat, per_bar):
    """(beats, downbeats) in quarter lengths from the bars (offset, length) of the first part.

    A bar of the full length starts on a downbeat. A shorter one continues the bar phase
    where the previous bar left it: the first bar, when short, is a pickup ending on a bar
    line, and a short bar at a repeat sign (the score is played straight through, repeats not
    expanded) may be completed by a short bar after it. Where the beats this gives are not
    evenly spaced (a half bar at a repeat followed by a full bar; a bar of 1.625 quarters),
    the piece has no single beat grid and is not used (ValueError)."""
    bar = beat * per_bar
    eps = 1e-6
    beats, downbeats = [], []
    pos = None  # quarters since the last downbeat, at the current bar's start
    for i, (off, dur) in enumerate(bars):
        if dur > bar + eps:
            raise ValueError(f"overlong bar {i} ({dur} quarters)")
        if abs(dur - bar) < eps:
            pos = 0.0
        elif pos is None:
            if i > 0:
                raise ValueError(f"short bar {i} ({dur} quarters) without a bar phase")
            pos = bar - dur  # pickup
        x = (beat - pos % beat) % beat
        if x > beat - eps:
            x = 0.0
        while x < dur - eps:
            if abs((pos + x) % bar) < eps or abs((pos + x) % bar - bar) < eps:
                downbeats.append(off + x)
            beats.append(off + x)
            x += beat
        pos = (pos + dur) % bar
    gaps = [b - a for a, b in zip(beats, beats[1:])]
    if any(abs(g - beat) > eps for g in gaps):
        raise ValueError("the beat grid breaks (a short bar)")
    return beats, downbeats


def truth(row):
    s = 60.0 / row["quarter_bpm"]
    starts = sorted(n[0] for n in playable(row))
    last_onset = starts[-1]
    beats, downbeats = bar_grid(row["bars"], row["beat_ql"], row["beats_per_bar"])
    beats = [b * s for b in beats if b <= last_onset + 1e-6]
    downbeats = [d * s for d in downbeats if d <= last_onset + 1e-6]
    return {"beats": beats, "downbeats": downbeats, "onsets": merge_onsets([t * s for t in starts], MERGE_S),
            "key": row["key"], "key_source": row["key_source"], "meter": row["meter"], "tempo_bpm": row["tempo_bpm"],
            "beats_per_bar": row["beats_per_bar"]}


def main():
    rows = survey(max(1, os.cpu_count() or 1))
    skips = {}
    for r in rows:
        if "skip" in r:
            skips[r["skip"].split(" (")[0].split(":")[0]] = skips.get(r["skip"].split(" (")[0].split(":")[0], 0) + 1
    print(f"{len(rows)} scores surveyed, {sum('skip' not in r for r in rows)} usable")
    for k, v in sorted(skips.items(), key=lambda x: -x[1])[:15]:
        print(f"  skipped {v:4d}: {k}")
    for r in select(rows):
        print(f"{piece_id(r):55s} {r['meter']} {r['tempo_bpm']:6.1f} {r['group']:13s} {r['key'] or '-':9s} {r['key_source']}")


if __name__ == "__main__":
    main()
