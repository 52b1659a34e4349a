//! Energy (arousal) and valence in 0..1 from the audio features, and the circumplex rule
//! the mood classes follow.
//!
//! Each axis is a fixed weighted sum of cue ramps (the *raw* score; anchors and weights from
//! the cue literature, stated in docs/mood.md), then calibrated: `sigmoid(scale * (raw -
//! center))`, with `scale` and `center` fitted by one-dimensional logistic regression on
//! the TRAINING split of the data set (`raybeat mood calibrate`; a test refits them from the
//! committed CSV). So each axis reads as a probability: valence 0.5 is the boundary between
//! happy and the two negative moods, energy 0.5 the boundary between angry and sad.
//!
//! The classes follow Russell's circumplex: positive valence is happy whatever the energy;
//! negative valence is angry with high energy and sad with low. [`quadrant`] states that
//! rule with a margin, the MLP is trained with it ([`prior_rows`]), and a test holds the
//! shipped model to it over a grid.

use super::features::Features;
use super::key::Mode;
use super::mlp::Class;

/// Linear ramp: 0 at `lo`, 1 at `hi`, clamped.
pub fn ramp(x: f32, lo: f32, hi: f32) -> f32 {
    if !x.is_finite() {
        return 0.0;
    }
    ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
}

/// `sigmoid(scale * (raw - center))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    pub scale: f32,
    pub center: f32,
}

impl Calibration {
    pub fn apply(&self, raw: f32) -> f32 {
        let z = self.scale * (raw - self.center);
        if !z.is_finite() {
            return 0.5;
        }
        1.0 / (1.0 + (-z).exp())
    }
}

/// Fitted on the training split of data/mood/features.csv (`raybeat mood calibrate
/// data/mood/features.csv` prints these; `mood::calibration` in the integration tests refits).
pub const ENERGY_CALIBRATION: Calibration = Calibration { scale: 18.341, center: 0.3935 };
pub const VALENCE_CALIBRATION: Calibration = Calibration { scale: 9.972, center: 0.5470 };

/// Roughness ramp anchors: the 5th and 95th percentile of the training renderings.
pub const ROUGHNESS_LO: f32 = 0.033;
pub const ROUGHNESS_HI: f32 = 0.087;

/// Raw energy: loudness, onset density, attack sharpness, tempo and brightness.
pub fn energy_raw(f: &Features) -> f32 {
    let loud = ramp(f.loudness_db, -32.0, -10.0);
    let onsets = ramp(f.onset_rate, 1.0, 7.0);
    let attack = ramp(f.percussiveness, 0.02, 0.12);
    let tempo = ramp(f.tempo_bpm, 70.0, 160.0);
    let bright = ramp(f.centroid_hz, 600.0, 3000.0);
    0.35 * loud + 0.20 * onsets + 0.15 * attack + 0.15 * tempo + 0.15 * bright
}

/// Signed mode strength: +1 clearly major, -1 clearly minor, 0 unknown.
pub fn mode_lean(f: &Features) -> f32 {
    match f.key {
        None => 0.0,
        Some(k) => {
            let sign = if k.key.mode == Mode::Major { 1.0 } else { -1.0 };
            // The winning mode counts more the more it beats the best key of the other mode.
            sign * ramp(k.mode_margin.abs(), 0.0, 0.15).max(0.25)
        }
    }
}

/// Raw valence: mode above all, then consonance (low roughness), brightness and tempo.
pub fn valence_raw(f: &Features) -> f32 {
    let mode = 0.5 + 0.5 * mode_lean(f);
    let consonance = 1.0 - ramp(f.roughness, ROUGHNESS_LO, ROUGHNESS_HI);
    let bright = ramp(f.centroid_hz, 600.0, 3000.0);
    let tempo = ramp(f.tempo_bpm, 60.0, 150.0);
    0.55 * mode + 0.15 * consonance + 0.15 * bright + 0.15 * tempo
}

/// Energy 0..1, calibrated (0.5 = the angry/sad boundary).
pub fn energy(f: &Features) -> f32 {
    ENERGY_CALIBRATION.apply(energy_raw(f))
}

/// Valence 0..1, calibrated (0.5 = the boundary between happy and the negative moods).
pub fn valence(f: &Features) -> f32 {
    VALENCE_CALIBRATION.apply(valence_raw(f))
}

/// Half-width of the band around the middle of each axis where the rule says nothing (the
/// selector's hysteresis decides there).
pub const QUADRANT_MARGIN: f32 = 0.05;

/// The circumplex rule outside the margin: valence above the middle is happy; below it,
/// energy above the middle is angry and below it sad. `None` inside the margin band, except
/// that an energy below the middle is never angry (then `Some` only when valence is clear).
pub fn quadrant(energy: f32, valence: f32) -> Option<Class> {
    let (lo, hi) = (0.5 - QUADRANT_MARGIN, 0.5 + QUADRANT_MARGIN);
    if valence >= hi {
        Some(Class::Happy)
    } else if valence <= lo && energy >= hi {
        Some(Class::Angry)
    } else if valence <= lo && energy <= lo {
        Some(Class::Sad)
    } else {
        None
    }
}

/// Classes a point may take under the rule (all three inside the band, where nothing is
/// forbidden except angry at low energy).
pub fn allowed(energy: f32, valence: f32, class: Class) -> bool {
    match quadrant(energy, valence) {
        Some(c) => c == class,
        None => !(class == Class::Angry && energy <= 0.5 - QUADRANT_MARGIN),
    }
}

/// The rule as training rows: a grid every 0.02 over the unit square (fine enough that the
/// learned boundary sits inside the margin band), each point outside the band labelled by
/// [`quadrant`]. The MLP learns from these and the data together, so
/// it follows the circumplex where the data set has no renderings (a bright, loud, major
/// song sits far from every happy training rendering: the old model called it angry).
pub fn prior_rows() -> Vec<([f32; 2], usize)> {
    let mut out = Vec::new();
    for i in 0..=50 {
        for j in 0..=50 {
            let (e, v) = (i as f32 * 0.02, j as f32 * 0.02);
            if let Some(c) = quadrant(e, v) {
                out.push(([e, v], c.index()));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_covers_each_quadrant_and_leaves_the_band_open() {
        assert_eq!(quadrant(0.9, 0.9), Some(Class::Happy));
        assert_eq!(quadrant(0.1, 0.9), Some(Class::Happy));
        assert_eq!(quadrant(0.9, 0.1), Some(Class::Angry));
        assert_eq!(quadrant(0.1, 0.1), Some(Class::Sad));
        assert_eq!(quadrant(0.5, 0.1), None);
        assert_eq!(quadrant(0.9, 0.5), None);
        assert!(!allowed(0.2, 0.5, Class::Angry), "low energy is never angry");
        assert!(allowed(0.2, 0.5, Class::Sad) && allowed(0.2, 0.5, Class::Happy));
        let rows = prior_rows();
        assert!(rows.len() > 300 && rows.iter().all(|(x, c)| quadrant(x[0], x[1]).map(|q| q.index()) == Some(*c)));
    }

    #[test]
    fn calibration_is_a_monotone_probability() {
        let c = Calibration { scale: 10.0, center: 0.4 };
        assert!((c.apply(0.4) - 0.5).abs() < 1e-6);
        assert!(c.apply(0.2) < c.apply(0.3) && c.apply(0.9) > 0.99 && c.apply(-5.0) >= 0.0);
        assert_eq!(Calibration { scale: f32::INFINITY, center: 0.0 }.apply(0.0), 0.5);
    }
}
