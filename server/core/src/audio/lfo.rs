//! LFOs and beat sequencers on the tracked beat clock (never on summed frame deltas).
//!
//! The clock is the continuous beat position `beat_index + beat_phase` from the tracker, in
//! bars of the tracked metre (2, 3 or 4 beats, `audio/downbeat.rs`). An LFO's cycle position
//! is `frac(bars / period_bars + phase_bars / period_bars)`. A sequencer has one step per
//! beat; an active step triggers an attack/release envelope at the beat's time.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Sine,
    Triangle,
    Saw,
    Square,
    /// Smooth deterministic value noise: a new random level each cycle, smoothstep-blended.
    Noise,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LfoConfig {
    pub name: String,
    pub shape: Shape,
    /// Length of one cycle in bars (must be > 0).
    pub period_bars: f32,
    /// Phase offset in bars.
    pub phase_bars: f32,
    /// Output range: the shape's 0..1 is mapped to min..max.
    pub min: f32,
    pub max: f32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SequencerConfig {
    pub name: String,
    /// One step per beat, repeating. A pattern whose length is a multiple of 4 is written in
    /// 4/4 bars and read bar by bar: in a shorter bar (2/4, 3/4) each bar's last steps are
    /// skipped, so `[1,0,0,0]` stays on the downbeat. Any other length repeats regardless of
    /// the bar (`[1]` is every beat).
    pub steps: Vec<bool>,
    pub attack_s: f32,
    pub release_s: f32,
}

impl LfoConfig {
    pub fn new(name: &str, shape: Shape, period_bars: f32) -> Self {
        LfoConfig { name: name.into(), shape, period_bars, phase_bars: 0.0, min: 0.0, max: 1.0 }
    }
}

/// The default set every frame carries.
pub fn default_lfos() -> Vec<LfoConfig> {
    vec![
        LfoConfig::new("sine_1bar", Shape::Sine, 1.0),
        LfoConfig::new("triangle_2bar", Shape::Triangle, 2.0),
        LfoConfig::new("saw_1bar", Shape::Saw, 1.0),
        LfoConfig::new("square_half_bar", Shape::Square, 0.5),
        LfoConfig::new("noise_4bar", Shape::Noise, 4.0),
        LfoConfig { phase_bars: 0.5, min: -1.0, ..LfoConfig::new("sine_4bar", Shape::Sine, 4.0) },
    ]
}

pub fn default_sequencers() -> Vec<SequencerConfig> {
    let seq = |name: &str, steps: &[u8]| SequencerConfig {
        name: name.into(),
        steps: steps.iter().map(|s| *s != 0).collect(),
        attack_s: 0.05,
        release_s: 0.2,
    };
    vec![seq("seq_downbeat", &[1, 0, 0, 0]), seq("seq_backbeat", &[0, 1, 0, 1]), seq("seq_every_beat", &[1])]
}

fn hash01(seed: u64, i: i64) -> f32 {
    // SplitMix64 finaliser: a fixed, platform-independent hash.
    let mut z = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 40) as f32 / (1u64 << 24) as f32
}

fn name_seed(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// Value of an LFO at `bars` (continuous position in bars), in its output range.
pub fn lfo_value(cfg: &LfoConfig, bars: f64) -> f32 {
    let period = cfg.period_bars.max(1e-3) as f64;
    let cycles = (bars + cfg.phase_bars as f64) / period;
    let x = cycles.rem_euclid(1.0) as f32;
    let u = match cfg.shape {
        Shape::Sine => 0.5 - 0.5 * (std::f32::consts::TAU * x).cos(),
        Shape::Triangle => 1.0 - (2.0 * x - 1.0).abs(),
        Shape::Saw => x,
        Shape::Square => {
            if x < 0.5 {
                1.0
            } else {
                0.0
            }
        }
        Shape::Noise => {
            let i = cycles.floor() as i64;
            let seed = name_seed(&cfg.name);
            let (a, b) = (hash01(seed, i), hash01(seed, i + 1));
            let s = x * x * (3.0 - 2.0 * x);
            a + (b - a) * s
        }
    };
    cfg.min + (cfg.max - cfg.min) * u
}

/// Envelope of a sequencer `since` seconds after its last trigger.
pub fn sequencer_env(cfg: &SequencerConfig, since: Option<f64>) -> f32 {
    let Some(t) = since else { return 0.0 };
    let t = t.max(0.0) as f32;
    let a = cfg.attack_s.max(1e-4);
    if t < a {
        t / a
    } else {
        (-(t - a) / cfg.release_s.max(1e-4)).exp()
    }
}

/// True when the sequencer's step for beat `pos` of bar `bar` (bars of `beats_per_bar`
/// beats, both counted from 0) is active.
pub fn sequencer_step_active(cfg: &SequencerConfig, bar: i64, pos: i64, beats_per_bar: i64) -> bool {
    let n = cfg.steps.len() as i64;
    if n == 0 || bar < 0 || pos < 0 {
        return false;
    }
    let step = if n % 4 == 0 { bar.rem_euclid(n / 4) * 4 + pos } else { (bar * beats_per_bar + pos).rem_euclid(n) };
    cfg.steps.get(step as usize).copied().unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lfo_shapes_hit_their_documented_values() {
        let sine = LfoConfig::new("s", Shape::Sine, 1.0);
        assert!(lfo_value(&sine, 0.0).abs() < 1e-6);
        assert!((lfo_value(&sine, 0.5) - 1.0).abs() < 1e-6); // half a bar
        let tri = LfoConfig::new("t", Shape::Triangle, 2.0);
        assert!((lfo_value(&tri, 1.0) - 1.0).abs() < 1e-6); // one bar into a 2-bar cycle
        let saw = LfoConfig { min: -2.0, max: 2.0, ..LfoConfig::new("w", Shape::Saw, 1.0) };
        assert!((lfo_value(&saw, 0.25) - -1.0).abs() < 1e-6);
        let sq = LfoConfig::new("q", Shape::Square, 1.0);
        assert_eq!((lfo_value(&sq, 0.25), lfo_value(&sq, 0.75)), (1.0, 0.0));
        let shifted = LfoConfig { phase_bars: 0.5, ..sine.clone() };
        assert!((lfo_value(&shifted, 0.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn noise_lfo_is_smooth_deterministic_and_in_range() {
        let n = LfoConfig::new("noise", Shape::Noise, 1.0);
        let mut prev = lfo_value(&n, 0.0);
        for i in 1..4000 {
            let v = lfo_value(&n, i as f64 * 0.001);
            assert!((0.0..=1.0).contains(&v));
            assert!((v - prev).abs() < 0.02, "jump at {i}");
            assert_eq!(v, lfo_value(&n, i as f64 * 0.001));
            prev = v;
        }
    }

    #[test]
    fn sequencer_follows_its_pattern_and_envelope() {
        let s = &default_sequencers()[1]; // backbeat 0 1 0 1
        assert!(!sequencer_step_active(s, 0, 0, 4) && sequencer_step_active(s, 0, 1, 4) && sequencer_step_active(s, 1, 1, 4));
        assert!(!sequencer_step_active(s, 0, 2, 4) && sequencer_step_active(s, 0, 3, 4));
        // in 3/4 the bar's fourth step is skipped: the downbeat pattern stays on beat one
        let down = &default_sequencers()[0];
        let fired: Vec<(i64, i64)> = (0..3).flat_map(|bar| (0..3).map(move |pos| (bar, pos))).filter(|&(b, p)| sequencer_step_active(down, b, p, 3)).collect();
        assert_eq!(fired, vec![(0, 0), (1, 0), (2, 0)]);
        let every = &default_sequencers()[2];
        assert!((0..3).all(|p| sequencer_step_active(every, 5, p, 3)));
        assert_eq!(sequencer_env(s, None), 0.0);
        assert!((sequencer_env(s, Some(0.05)) - 1.0).abs() < 1e-3);
        assert!(sequencer_env(s, Some(0.025)) > 0.4 && sequencer_env(s, Some(1.0)) < 0.05);
    }
}
