//! Attack/release envelopes and the dual-envelope transient ("hit") detector.
//!
//! Time constants are in seconds and converted per step with `1 - exp(-dt / tau)`, so the
//! response is the same at any frame rate (the source project's "0.1 per frame" fall was not).

use serde::{Deserialize, Serialize};

/// One-pole follower with separate attack (rising) and release (falling) time constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    pub attack_s: f32,
    pub release_s: f32,
    #[serde(skip)]
    pub value: f32,
}

/// Smoothing coefficient for a step of `dt` seconds towards a target with time constant `tau`.
pub fn coeff(dt: f32, tau: f32) -> f32 {
    if tau <= 0.0 {
        1.0
    } else {
        1.0 - (-dt / tau).exp()
    }
}

impl Envelope {
    pub fn new(attack_s: f32, release_s: f32) -> Self {
        Envelope { attack_s, release_s, value: 0.0 }
    }

    /// Moves towards `x` over `dt` seconds and returns the new value.
    pub fn step(&mut self, x: f32, dt: f32) -> f32 {
        let tau = if x > self.value { self.attack_s } else { self.release_s };
        self.value += (x - self.value) * coeff(dt, tau);
        self.value
    }
}

/// Settings of the transient detector (defaults are the source project's values).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TransientConfig {
    /// Fast follower (attack, release) in seconds.
    pub fast: (f32, f32),
    /// Slow follower (attack, release) in seconds.
    pub slow: (f32, f32),
    /// A hit fires while fast - slow exceeds this (levels are on the 0..1 display scale).
    pub threshold: f32,
    /// Output envelope attack and decay in seconds.
    pub out_attack_s: f32,
    pub out_decay_s: f32,
}

impl Default for TransientConfig {
    fn default() -> Self {
        TransientConfig { fast: (0.05, 0.05), slow: (0.3, 0.3), threshold: 0.1, out_attack_s: 0.01, out_decay_s: 0.3 }
    }
}

/// A fast and a slow envelope over the same level; while they part by more than the
/// threshold the output envelope attacks towards 1, otherwise it decays towards 0.
#[derive(Debug, Clone)]
pub struct Transient {
    cfg: TransientConfig,
    fast: Envelope,
    slow: Envelope,
    out: f32,
    /// Running integral of the output in hit-seconds.
    pub integral: f64,
}

impl Transient {
    pub fn new(cfg: TransientConfig) -> Self {
        Transient {
            fast: Envelope::new(cfg.fast.0, cfg.fast.1),
            slow: Envelope::new(cfg.slow.0, cfg.slow.1),
            cfg,
            out: 0.0,
            integral: 0.0,
        }
    }

    /// Feeds one level sample covering `dt` seconds; returns the hit envelope (0..1).
    pub fn step(&mut self, level: f32, dt: f32) -> f32 {
        let f = self.fast.step(level, dt);
        let s = self.slow.step(level, dt);
        if f - s > self.cfg.threshold {
            self.out += (1.0 - self.out) * coeff(dt, self.cfg.out_attack_s);
        } else {
            self.out *= 1.0 - coeff(dt, self.cfg.out_decay_s);
        }
        self.integral += self.out as f64 * dt as f64;
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_response_is_independent_of_frame_rate() {
        // 0.3 s of a unit step at 30 fps and at 240 fps must reach the same value.
        let mut a = Envelope::new(0.1, 0.5);
        let mut b = Envelope::new(0.1, 0.5);
        for _ in 0..9 {
            a.step(1.0, 1.0 / 30.0);
        }
        for _ in 0..72 {
            b.step(1.0, 1.0 / 240.0);
        }
        let want = 1.0 - (-3.0f32).exp();
        assert!((a.value - want).abs() < 1e-4 && (b.value - want).abs() < 1e-4, "{} {}", a.value, b.value);
    }

    #[test]
    fn step_up_fires_a_hit_and_steady_level_lets_it_decay() {
        let mut t = Transient::new(TransientConfig::default());
        let dt = 1.0 / 60.0;
        for _ in 0..180 {
            t.step(0.2, dt);
        }
        assert!(t.step(0.2, dt) < 0.05, "settled level must not be a hit");
        // then jump to 0.8
        let peak = (0..10).map(|_| t.step(0.8, dt)).fold(0.0f32, f32::max);
        assert!(peak > 0.9, "hit peak {peak}");
        for _ in 0..180 {
            t.step(0.8, dt);
        }
        assert!(t.step(0.8, dt) < 0.05, "hit should decay on a steady level");
        assert!(t.integral > 0.0);
    }
}
