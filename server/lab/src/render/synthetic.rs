//! Deterministic synthetic frames (no audio needed) for golden images, tests and the
//! benchmark: plausible levels, hits, beat clock and spectrum as smooth functions of time.

use raybeat_core::frame::{ParamFrame, NUM_BANDS};

/// A frame at song time `t` of a 120 BPM "song" whose bass hits on every beat.
pub fn synthetic_frame(t: f64) -> ParamFrame {
    let mut f = ParamFrame::silent(t);
    let beat_len = 0.5;
    let phase = (t / beat_len).fract() as f32;
    let tf = t as f32;
    f.beat.bpm = 120.0;
    f.beat.confidence = 0.9;
    f.beat.phase = phase;
    f.beat.bar_phase = ((t / (4.0 * beat_len)).fract()) as f32;
    f.beat.index = (t / beat_len).floor() as i64;
    f.beat.pulse = (-phase * 6.0).exp();
    let swell = 0.5 + 0.5 * (tf * 0.7).sin();
    f.levels.bass = 0.35 + 0.3 * f.beat.pulse;
    f.levels.mid = 0.3 + 0.25 * swell;
    f.levels.high = 0.2 + 0.15 * (tf * 1.9).sin().abs();
    f.levels.all = (f.levels.bass + f.levels.mid + f.levels.high) / 3.0;
    f.hits.bass = f.beat.pulse;
    f.hits.mid = 0.5 * (-(((t / beat_len + 0.5).fract()) as f32) * 5.0).exp();
    f.hits.high = 0.3 * swell;
    f.hits.all = (f.hits.bass + f.hits.mid + f.hits.high) / 3.0;
    // Integral of the mean hit: about 0.3 hit-seconds per second.
    f.hit_integrals.bass = 0.33 * tf;
    f.hit_integrals.mid = 0.2 * tf;
    f.hit_integrals.high = 0.15 * tf;
    f.hit_integrals.all = 0.23 * tf;
    for (i, b) in f.bands.iter_mut().enumerate().take(NUM_BANDS) {
        let x = i as f32 / NUM_BANDS as f32;
        let tilt = 1.0 - 0.6 * x;
        let wiggle = 0.5 + 0.5 * (tf * (1.0 + 3.0 * x) + i as f32 * 0.9).sin();
        *b = (tilt * (0.25 + 0.6 * wiggle) * if i < 8 { 0.6 + 0.4 * f.beat.pulse } else { 1.0 }).clamp(0.0, 1.0);
    }
    f
}
