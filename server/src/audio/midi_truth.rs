//! Ground truth from a Standard MIDI File: beat (quarter-note) times and note-onset times in
//! seconds, following the file's tempo map. Used to score the analysis on songs rendered
//! from MIDI with fluidsynth (tests/audio_real_music.rs, `raybeat bench analysis`).

use crate::{Error, Result};
use midly::{MetaMessage, MidiMessage, Smf, Timing, TrackEventKind};

/// Beats, onsets and tempi read from a MIDI file.
#[derive(Debug, Clone, PartialEq)]
pub struct MidiTruth {
    /// Every quarter note from tick 0 up to the last note onset, in seconds.
    pub beats: Vec<f64>,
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
    for track in &smf.tracks {
        let mut tick = 0u64;
        for ev in track {
            tick += ev.delta.as_int() as u64;
            match ev.kind {
                TrackEventKind::Meta(MetaMessage::Tempo(us)) => changes.push((tick, us.as_int())),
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
    let beats: Vec<f64> = (0..=last / tpq as u64).map(|k| map.seconds(k * tpq as u64)).collect();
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
    Ok(MidiTruth { beats, onsets, tempi })
}
