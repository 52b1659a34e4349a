//! Causal downbeat estimate for 4/4: which of the four beat positions starts the bar.
//!
//! Harmony tends to change at bar lines. At every beat the tracker closes the beat interval
//! that just ended: the mean log spectrum of its onset hops (the onset detector's own
//! spectrum, no extra FFT) against the mean of the interval before it. That change belongs
//! to the beat between the two intervals; each of the four bar positions keeps a decaying
//! sum of the changes that fell on it, and the bar starts at the position with the largest
//! sum. A new position must beat the current one by `switch_margin`, so the bar does not
//! flip on one ambiguous bar. Measured on the rendered songs in docs/analysis.md.

use serde::{Deserialize, Serialize};

/// Beats per bar (4/4 is the only metre the frame's `bar_phase` describes).
pub const BEATS_PER_BAR: usize = 4;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DownbeatConfig {
    /// Memory of the evidence in bars (each position's sum decays by exp(-1/memory) per bar).
    pub memory_bars: f32,
    /// How much larger another position's evidence must be before the bar moves there.
    pub switch_margin: f32,
}

impl Default for DownbeatConfig {
    fn default() -> Self {
        DownbeatConfig { memory_bars: 8.0, switch_margin: 1.1 }
    }
}

pub struct DownbeatTracker {
    cfg: DownbeatConfig,
    decay: f64,
    /// Sum of the log spectra of the hops since the last beat, and their count.
    sum: Vec<f32>,
    count: u32,
    /// Mean spectrum of the previous beat interval (empty until one was closed).
    prev: Vec<f32>,
    evidence: [f64; BEATS_PER_BAR],
    /// Beats emitted so far (the next beat gets this index, as `Beat::index` does).
    beats: i64,
    /// Beat position (index mod 4) that starts a bar.
    slot: usize,
}

impl DownbeatTracker {
    pub fn new(bins: usize, cfg: DownbeatConfig) -> Self {
        DownbeatTracker {
            decay: (-1.0 / cfg.memory_bars.max(0.1) as f64).exp(),
            cfg,
            sum: vec![0.0; bins],
            count: 0,
            prev: Vec::with_capacity(bins),
            evidence: [0.0; BEATS_PER_BAR],
            beats: 0,
            slot: 0,
        }
    }

    /// One onset hop's log spectrum.
    pub fn hop(&mut self, log_spectrum: &[f32]) {
        for (s, &x) in self.sum.iter_mut().zip(log_spectrum) {
            *s += x;
        }
        self.count += 1;
    }

    /// A beat was emitted: closes the interval since the previous one.
    pub fn beat(&mut self) {
        let index = self.beats;
        self.beats += 1;
        if self.count == 0 {
            return;
        }
        let inv = 1.0 / self.count as f32;
        self.sum.iter_mut().for_each(|s| *s *= inv);
        if self.prev.len() == self.sum.len() && index >= 1 {
            let change = self.sum.iter().zip(&self.prev).map(|(a, b)| (a - b).abs() as f64).sum::<f64>() / self.sum.len().max(1) as f64;
            if change.is_finite() {
                // the boundary between the two intervals is the previous beat
                let k = (index - 1).rem_euclid(BEATS_PER_BAR as i64) as usize;
                self.evidence[k] = self.evidence[k] * self.decay + change;
                let (best, &b) = self.evidence.iter().enumerate().fold((0, &f64::MIN), |m, c| if c.1 > m.1 { c } else { m });
                if best != self.slot && b > self.cfg.switch_margin as f64 * self.evidence[self.slot] {
                    self.slot = best;
                }
            }
        }
        std::mem::swap(&mut self.prev, &mut self.sum);
        self.sum.resize(self.prev.len(), 0.0);
        self.sum.iter_mut().for_each(|s| *s = 0.0);
        self.count = 0;
    }

    /// Position of beat `index` inside its bar, 0 = downbeat.
    pub fn bar_position(&self, index: i64) -> i64 {
        (index - self.slot as i64).rem_euclid(BEATS_PER_BAR as i64)
    }

    /// Beat index mod 4 of the downbeats.
    pub fn slot(&self) -> usize {
        self.slot
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bar_starts_where_the_spectrum_changes_every_fourth_beat() {
        // As in the analyzer: beat b is emitted, then the hops of the interval [b, b+1)
        // arrive, then beat b+1 closes that interval. Chords change at beats 2, 6, 10, ...
        let mut d = DownbeatTracker::new(3, DownbeatConfig::default());
        let chords = [[1.0f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut chord = 0;
        d.beat(); // beat 0
        for b in 0..40i64 {
            if b % 4 == 2 {
                chord = (chord + 1) % 3;
            }
            for _ in 0..10 {
                d.hop(&chords[chord]);
            }
            d.beat(); // beat b + 1
        }
        assert_eq!(d.slot(), 2);
        assert_eq!(d.bar_position(42), 0);
        assert_eq!(d.bar_position(43), 1);
    }

    #[test]
    fn no_change_anywhere_keeps_the_first_beat_as_the_bar_start() {
        let mut d = DownbeatTracker::new(2, DownbeatConfig::default());
        for _ in 0..20 {
            d.hop(&[0.5, 0.5]);
            d.beat();
        }
        assert_eq!(d.slot(), 0);
    }
}
