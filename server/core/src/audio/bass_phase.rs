//! The low band's vote on the beat against its off-beat. The phase profile
//! ([`super::beat`]) reads the broadband flux, where every linear frequency bin votes alike: a
//! bright open hi-hat or tambourine on every off-beat (disco, house, much pop) can outscore the
//! kick on the beat, and the tracker then taps the off-beat. Listeners take the beat from the
//! low accents (kick, bass) where those are periodic. At each beat this cue compares the bass
//! band's flux on the followed grid with its flux half a period away, over the last `beats`
//! beats; where the other half wins by `ratio` on `wins` beats in a row, the analyzer flips the
//! tracker's phase ([`super::beat::BeatTracker::flip_phase`]: the onset profile is read half a
//! period back from then on, so the flip holds against an off-beat accent of any strength).

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BassPhaseConfig {
    /// On by default (chosen on the tune half in session 23: docs/analysis.md, round 5).
    pub enabled: bool,
    /// Beats of bass flux compared, newest first.
    pub beats: usize,
    /// The off-beat half must score this many times the beat half.
    pub ratio: f32,
    /// Consecutive beats with that verdict before the grid moves.
    pub wins: u32,
}

impl Default for BassPhaseConfig {
    fn default() -> Self {
        // tune half: beats 8/16 x ratio 1.5/2.5/4, then ratio 3/4/6 x wins 2/4/8 at 16 beats;
        // the best mean beat F was 16/3/2 (0.761 -> 0.772; 7 renderings up, 2 down by > 0.05)
        BassPhaseConfig { enabled: true, beats: 16, ratio: 3.0, wins: 2 }
    }
}

pub struct BassPhase {
    cfg: BassPhaseConfig,
    hop_s: f64,
    offset_s: f64,
    /// Ring of the bass flux, a power of two long.
    ring: Vec<f32>,
    n: u64,
    streak: u32,
}

impl BassPhase {
    /// `hop_s`, `offset_s`: as [`super::beat::BeatTracker::new`] (value `j` is at time
    /// `(j + 1) * hop_s - offset_s`); `max_period_s` the longest beat period followed.
    pub fn new(hop_s: f64, offset_s: f64, max_period_s: f64, cfg: BassPhaseConfig) -> Self {
        let len = (((cfg.beats as f64 + 1.0) * max_period_s / hop_s).ceil() as usize + 8).next_power_of_two();
        BassPhase { cfg, hop_s, offset_s, ring: vec![0.0; if cfg.enabled { len } else { 1 }], n: 0, streak: 0 }
    }

    pub fn push(&mut self, bass: f32) {
        if self.cfg.enabled {
            let m = self.ring.len() - 1;
            self.ring[(self.n as usize) & m] = bass;
            self.n += 1;
        }
    }

    /// The largest bass flux within one hop of time `t` (0 outside the history).
    fn near(&self, t: f64) -> f32 {
        let j = ((t + self.offset_s) / self.hop_s - 1.0).round() as i64;
        let oldest = self.n as i64 - self.ring.len() as i64;
        let m = self.ring.len() - 1;
        (j - 1..=j + 1)
            .filter(|&i| i >= 0 && i > oldest && i < self.n as i64)
            .map(|i| self.ring[(i as usize) & m])
            .fold(0.0, f32::max)
    }

    /// Called at each beat `bt` of a grid with period `period_s`: true where the grid should
    /// move by half a period (the streak is then reset).
    pub fn judge(&mut self, bt: f64, period_s: f64) -> bool {
        if !self.cfg.enabled {
            return false;
        }
        let (mut on, mut off) = (0.0f64, 0.0f64);
        for k in 0..self.cfg.beats {
            let t = bt - k as f64 * period_s;
            on += self.near(t) as f64;
            off += self.near(t - 0.5 * period_s) as f64;
        }
        if off > 1e-6 && off > self.cfg.ratio as f64 * on {
            self.streak += 1;
        } else {
            self.streak = 0;
        }
        if self.streak >= self.cfg.wins {
            self.streak = 0;
            return true;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HOP_S: f64 = 256.0 / 44_100.0;

    /// Bass pulses every `period` starting at `phase`; judged on a grid at phase 0.
    fn verdicts(phase: f64, cfg: BassPhaseConfig) -> Vec<bool> {
        let period = 0.5;
        let mut b = BassPhase::new(HOP_S, 0.0, 2.0, cfg);
        let mut out = Vec::new();
        let mut next_beat = period;
        for h in 0..(12.0 / HOP_S) as u64 {
            let t = (h + 1) as f64 * HOP_S;
            let x = ((t - phase) / period).rem_euclid(1.0);
            b.push(if x.min(1.0 - x) * period < 0.5 * HOP_S { 1.0 } else { 0.0 });
            if t >= next_beat {
                out.push(b.judge(next_beat, period));
                next_beat += period;
            }
        }
        out
    }

    #[test]
    fn a_kick_on_the_off_beat_moves_the_grid_after_the_set_streak_and_on_the_beat_never() {
        let cfg = BassPhaseConfig { enabled: true, ..Default::default() };
        let off = verdicts(0.25, cfg);
        let first = off.iter().position(|&v| v).expect("the off-beat kick moves the grid");
        // `wins` verdicts in a row, and again `wins` beats later (the grid is not moved here)
        assert_eq!(first as u32 + 1, cfg.wins, "{off:?}");
        assert!(verdicts(0.0, cfg).iter().all(|&v| !v));
        let off_cfg = BassPhaseConfig { enabled: false, ..Default::default() };
        assert!(verdicts(0.25, off_cfg).iter().all(|&v| !v), "enabled: false turns it off");
    }
}
