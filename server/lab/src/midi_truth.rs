//! Ground truth from a Standard MIDI File: beat (quarter-note) times and note-onset times in
//! seconds, following the file's tempo map. Used to score the analysis on songs rendered
//! from MIDI with fluidsynth (tests/integration/audio/real_music.rs, `raybeat bench analysis`).

use raybeat_core::{Error, Result};
use midly::{MetaMessage, MidiMessage, Smf, Timing, TrackEventKind};

/// Beats, onsets and tempi read from a MIDI file.
#[derive(Debug, Clone, PartialEq)]
pub struct MidiTruth {
    /// Every quarter note up to the last note onset, in seconds, on the grid the notes sit on
    /// (see [`grid_offset_ticks`]).
    pub beats: Vec<f64>,
    /// Bar starts on the same grid, from the file's first time signature (4/4 without one;
    /// later time-signature changes are not followed).
    pub downbeats: Vec<f64>,
    /// Ticks by which the notes' sixteenth grid is shifted from the file's grid (negative:
    /// the notes come early).
    pub grid_offset_ticks: i64,
    /// Note-on times (velocity > 0, all channels including drums), merged within `merge_s`.
    pub onsets: Vec<f64>,
    /// (time s, BPM) at every tempo change (the first at 0 s; 120 BPM when the file has none).
    pub tempi: Vec<(f64, f64)>,
}

/// Converts ticks to seconds with a sorted list of (tick, microseconds per quarter).
struct TempoMap {
    tpq: f64,
    changes: Vec<(u64, u32)>,
}

impl TempoMap {
    fn seconds(&self, tick: u64) -> f64 {
        let mut t = 0.0;
        let mut last_tick = 0u64;
        let mut uspq = 500_000u32;
        for &(ct, us) in &self.changes {
            if ct >= tick {
                break;
            }
            t += (ct - last_tick) as f64 * uspq as f64 / 1e6 / self.tpq;
            last_tick = ct;
            uspq = us;
        }
        t + (tick - last_tick) as f64 * uspq as f64 / 1e6 / self.tpq
    }
}

/// Parses MIDI bytes; onsets closer than `merge_s` are merged into the first.
pub fn midi_truth(bytes: &[u8], merge_s: f64) -> Result<MidiTruth> {
    let smf = Smf::parse(bytes).map_err(|e| Error::bad_input("midi", format!("not a MIDI file ({e})")))?;
    let tpq = match smf.header.timing {
        Timing::Metrical(t) => t.as_int() as f64,
        Timing::Timecode(..) => return Err(Error::bad_input("midi", "SMPTE timecode timing is not supported")),
    };
    let mut changes: Vec<(u64, u32)> = Vec::new();
    let mut notes: Vec<u64> = Vec::new();
    let mut time_sig: Option<(u8, u8)> = None;
    for track in &smf.tracks {
        let mut tick = 0u64;
        for ev in track {
            tick += ev.delta.as_int() as u64;
            match ev.kind {
                TrackEventKind::Meta(MetaMessage::Tempo(us)) => changes.push((tick, us.as_int())),
                TrackEventKind::Meta(MetaMessage::TimeSignature(num, denom_pow, _, _)) if time_sig.is_none() => {
                    time_sig = Some((num, denom_pow))
                }
                TrackEventKind::Midi { message: MidiMessage::NoteOn { vel, .. }, .. } if vel.as_int() > 0 => {
                    notes.push(tick)
                }
                _ => {}
            }
        }
    }
    changes.sort_by_key(|c| c.0);
    notes.sort_unstable();
    let map = TempoMap { tpq, changes };
    let last = notes.last().copied().unwrap_or(0);
    let offset = grid_offset_ticks(&notes, tpq as u64);
    let q = tpq as i64;
    let first = if offset < 0 { 1 } else { 0 };
    let beats: Vec<f64> = (first..=(last as i64 - offset).max(0) / q).map(|k| map.seconds((offset + k * q) as u64)).collect();
    let (num, denom_pow) = time_sig.unwrap_or((4, 2));
    let bar_ticks = ((num.max(1) as f64 * 4.0 / 2f64.powi(denom_pow.min(6) as i32)) * tpq).round().max(1.0) as i64;
    let downbeats: Vec<f64> = (0..)
        .map(|m: i64| offset + m * bar_ticks)
        .skip_while(|t| *t < 0)
        .take_while(|t| *t <= last as i64)
        .map(|t| map.seconds(t as u64))
        .collect();
    let mut onsets: Vec<f64> = Vec::new();
    for &n in &notes {
        let t = map.seconds(n);
        if onsets.last().is_none_or(|&p| t - p > merge_s) {
            onsets.push(t);
        }
    }
    let mut tempi = vec![(0.0, 120.0)];
    for &(tick, us) in &map.changes {
        let t = map.seconds(tick);
        let bpm = 60e6 / us as f64;
        if tick == 0 {
            tempi[0] = (0.0, bpm);
        } else if tempi.last().map(|x| x.1) != Some(bpm) {
            tempi.push((t, bpm));
        }
    }
    Ok(MidiTruth { beats, downbeats, onsets, tempi, grid_offset_ticks: offset })
}

/// Where the notes' sixteenth-note grid sits, in ticks after the file's grid (0 when the
/// notes are on the file's own grid).
///
/// Some files delay every note by a constant: six of the ten planetblupi songs put their
/// notes 20 ticks (about a tenth of a beat, 45-65 ms) after each grid position, so quarter
/// notes counted from tick 0 would sit that far ahead of every beat one hears. The offset is
/// the shift, less than a sixteenth, that puts the most note onsets within a 48th of a
/// quarter of a sixteenth-grid position. Being smaller than a sixteenth it never changes
/// which metrical position counts as the beat: it only removes a constant delay.
pub fn grid_offset_ticks(notes: &[u64], tpq: u64) -> i64 {
    let six = (tpq / 4).max(1);
    let tol = (tpq / 48) as i64;
    let mut hist = vec![0u64; six as usize];
    for &n in notes {
        hist[(n % six) as usize] += 1;
    }
    let score = |o: i64| -> u64 { (-tol..=tol).map(|d| hist[(o + d).rem_euclid(six as i64) as usize]).sum() };
    // ties go to the smaller shift (0 first)
    let mut best = (0i64, score(0));
    for o in 1..six as i64 {
        let s = score(o);
        if s > best.1 {
            best = (o, s);
        }
    }
    // more than half a sixteenth late is read as early
    if best.0 > six as i64 / 2 {
        best.0 - six as i64
    } else {
        best.0
    }
}
