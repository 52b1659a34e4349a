//! Which configuration is shown, and how a change blends in.
//!
//! * Hysteresis: energy counts as high from 0.55 up and as low from 0.45 down (between,
//!   the previous side holds); the shown mood only changes when the new mood's probability
//!   beats the shown one's by `LABEL_MARGIN`.
//! * Dwell: a configuration stays at least `DWELL_S` seconds of song time.
//! * Blend: a change starts on the next beat and takes the whole number of beats among
//!   [`BLEND_BEAT_CHOICES`] closest to `BLEND_TARGET_S` (so 2-4 s at 50-200 BPM: a slow fade
//!   reads as a change of mood, a cut as a glitch), or `FALLBACK_BLEND_S` seconds when no
//!   beat is tracked, eased by smoothstep.

use super::configs::{blend, config_class, config_id, configuration};
use super::mlp::{argmax, Class, CLASSES};
use crate::frame::{Beat, Visual};

pub const DWELL_S: f64 = 8.0;
pub const ENERGY_HIGH_ON: f32 = 0.55;
pub const ENERGY_HIGH_OFF: f32 = 0.45;
pub const LABEL_MARGIN: f32 = 0.15;
pub const BLEND_BEAT_CHOICES: [f64; 5] = [2.0, 4.0, 8.0, 12.0, 16.0];
pub const BLEND_TARGET_S: f64 = 3.0;
pub const FALLBACK_BLEND_S: f64 = 3.0;

/// Beats a blend takes at `bpm`: the choice whose length is closest to `BLEND_TARGET_S`.
pub fn blend_beats(bpm: f32) -> f64 {
    let period = 60.0 / (bpm as f64).clamp(20.0, 400.0);
    let err = |n: f64| (n * period - BLEND_TARGET_S).abs();
    BLEND_BEAT_CHOICES.into_iter().fold(BLEND_BEAT_CHOICES[0], |best, n| if err(n) < err(best) { n } else { best })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum BlendClock {
    /// Waiting for the first frame after the change to anchor the blend.
    Pending,
    /// Starts at this beat position (beat index + phase) and takes `len` beats.
    Beats { start: f64, len: f64 },
    /// No beat tracked: starts at this song time.
    Seconds { start: f64 },
    Done,
}

#[derive(Debug, Clone)]
pub struct Selector {
    current: Option<u8>,
    previous: u8,
    high_energy: bool,
    changed_at: f64,
    clock: BlendClock,
    /// Beat position of the last tracked frame (to carry a blend over a lost beat).
    last_pos: f64,
    /// Number of configuration changes so far (tests and diagnostics).
    pub changes: u32,
}

impl Default for Selector {
    fn default() -> Self {
        Selector { current: None, previous: 0, high_energy: false, changed_at: f64::NEG_INFINITY, clock: BlendClock::Done, last_pos: 0.0, changes: 0 }
    }
}

impl Selector {
    pub fn current(&self) -> Option<u8> {
        self.current
    }

    /// Offer a new estimate at song time `time`; returns the configuration now targeted.
    pub fn update(&mut self, time: f64, probs: [f32; 3], energy: f32) -> u8 {
        let Some(cur) = self.current else {
            // First estimate: show it at once, nothing to blend from.
            self.high_energy = energy >= 0.5;
            let id = config_id(CLASSES[argmax(&probs)], self.high_energy);
            self.current = Some(id);
            self.previous = id;
            self.changed_at = time;
            return id;
        };
        if self.high_energy && energy < ENERGY_HIGH_OFF {
            self.high_energy = false;
        } else if !self.high_energy && energy >= ENERGY_HIGH_ON {
            self.high_energy = true;
        }
        let shown: Class = config_class(cur);
        let best = CLASSES[argmax(&probs)];
        let class = if best != shown && probs[best.index()] >= probs[shown.index()] + LABEL_MARGIN { best } else { shown };
        let candidate = config_id(class, self.high_energy);
        if candidate != cur && time - self.changed_at >= DWELL_S {
            // Dwell (8 s) outlasts any blend (at most 16 beats at the tempo that picks 16, 4 s), so `cur` is fully shown.
            self.previous = cur;
            self.current = Some(candidate);
            self.changed_at = time;
            self.clock = BlendClock::Pending;
            self.changes += 1;
        }
        self.current.unwrap_or(candidate)
    }

    /// Blend weight 0..1 towards the current configuration for a frame at `time` with
    /// beat clock `beat`.
    pub fn blend_weight(&mut self, time: f64, beat: &Beat) -> f32 {
        let tracked = beat.index >= 0 && beat.bpm > 0.0 && beat.bpm.is_finite();
        let pos = beat.index as f64 + beat.phase.clamp(0.0, 1.0) as f64;
        if self.clock == BlendClock::Pending {
            // Anchor at the next beat boundary, or now when no beat is tracked.
            self.clock = if tracked { BlendClock::Beats { start: pos.floor() + 1.0, len: blend_beats(beat.bpm) } } else { BlendClock::Seconds { start: time } };
        }
        if tracked {
            self.last_pos = pos;
        }
        let progress = match self.clock {
            BlendClock::Done | BlendClock::Pending => return 1.0,
            BlendClock::Beats { start, len } if tracked => (pos - start) / len,
            // The beat was lost mid-blend: finish on the time clock from where it had got to.
            BlendClock::Beats { start, len } => {
                let done = ((self.last_pos - start) / len).clamp(0.0, 1.0);
                self.clock = BlendClock::Seconds { start: time - done * FALLBACK_BLEND_S };
                done
            }
            BlendClock::Seconds { start } => (time - start) / FALLBACK_BLEND_S,
        };
        let t = progress.clamp(0.0, 1.0) as f32;
        if t >= 1.0 {
            self.clock = BlendClock::Done;
        }
        t * t * (3.0 - 2.0 * t)
    }

    /// The visual for a blend weight: previous configuration blended towards the current.
    pub fn visual(&self, weight: f32) -> Visual {
        match self.current {
            None => Visual::default(),
            Some(cur) => blend(&configuration(self.previous), &configuration(cur), weight),
        }
    }

    pub fn previous(&self) -> u8 {
        self.previous
    }
}
