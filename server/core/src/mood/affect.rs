//! Energy (arousal) and valence in 0..1 from the audio features, by fixed formulas.
//!
//! Each input is mapped linearly onto 0..1 between two anchors and clamped; energy and
//! valence are weighted sums of those ramps. The anchors and weights are stated in
//! docs/mood.md; they were chosen from the cue literature and checked on the training split
//! only (never on the held-out pieces).

use super::features::Features;
use super::key::Mode;

/// Linear ramp: 0 at `lo`, 1 at `hi`, clamped.
pub fn ramp(x: f32, lo: f32, hi: f32) -> f32 {
    if !x.is_finite() {
        return 0.0;
    }
    ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
}

/// Energy: loudness, onset density, attack sharpness, tempo and brightness.
pub fn energy(f: &Features) -> f32 {
    let loud = ramp(f.loudness_db, -32.0, -10.0);
    let onsets = ramp(f.onset_rate, 1.0, 7.0);
    let attack = ramp(f.percussiveness, 0.02, 0.12);
    let tempo = ramp(f.tempo_bpm, 70.0, 160.0);
    let bright = ramp(f.centroid_hz, 600.0, 3000.0);
    (0.40 * loud + 0.20 * onsets + 0.15 * attack + 0.10 * tempo + 0.15 * bright).clamp(0.0, 1.0)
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

/// Valence: mode above all, then tempo; harsh, noisy, loud timbre pulls it down.
pub fn valence(f: &Features) -> f32 {
    let mode = 0.5 + 0.5 * mode_lean(f);
    let tempo = ramp(f.tempo_bpm, 60.0, 150.0);
    let harsh = ramp(f.rolloff_hz, 3000.0, 9000.0) * ramp(f.loudness_db, -24.0, -10.0);
    (0.70 * mode + 0.20 * tempo + 0.10 * (1.0 - harsh)).clamp(0.0, 1.0)
}
