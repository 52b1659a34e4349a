//! The source's classifier shape, done right: Linear(2,10) -> ReLU -> Linear(10,3) giving
//! logits; training minimises softmax cross-entropy on those logits (the source applied a
//! softmax inside the model and again inside its loss, flattening the gradients).
//! Plain SGD, batch 1, with the sample order shuffled each epoch by a seeded ChaCha8 RNG:
//! the same data and seed give bit-identical weights.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

pub const HIDDEN: usize = 10;

/// The three moods, in the order of `probs` everywhere (frame, model file, CSV).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    Happy = 0,
    Sad = 1,
    Angry = 2,
}

pub const CLASSES: [Class; 3] = [Class::Happy, Class::Sad, Class::Angry];

impl Class {
    pub fn name(self) -> &'static str {
        match self {
            Class::Happy => "happy",
            Class::Sad => "sad",
            Class::Angry => "angry",
        }
    }
    /// Accepts the lower-case names and the source's "positive" for happy.
    pub fn parse(s: &str) -> Option<Class> {
        match s.trim().to_ascii_lowercase().as_str() {
            "happy" | "positive" => Some(Class::Happy),
            "sad" => Some(Class::Sad),
            "angry" => Some(Class::Angry),
            _ => None,
        }
    }
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Weights of the 2-10-3 network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    /// Hidden layer: `w1[j] = [w_energy, w_valence]`.
    pub w1: [[f32; 2]; HIDDEN],
    pub b1: [f32; HIDDEN],
    /// Output layer: `w2[k][j]` from hidden unit j to class k.
    pub w2: [[f32; HIDDEN]; 3],
    pub b2: [f32; 3],
}

/// Training settings; the defaults are the ones the shipped model was trained with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    pub seed: u64,
    pub epochs: usize,
    pub learning_rate: f32,
    /// Train on the circumplex rule's grid ([`super::affect::prior_rows`]) as well as the
    /// data, so the model follows the rule where the data set has no renderings.
    #[serde(default)]
    pub prior: bool,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig { seed: 5, epochs: 2000, learning_rate: 0.05, prior: true }
    }
}

/// Softmax of logits (max-subtracted, so large logits cannot overflow).
pub fn softmax(z: [f32; 3]) -> [f32; 3] {
    let m = z.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
    let e = z.map(|v| (v - m).exp());
    let s: f32 = e.iter().sum();
    e.map(|v| v / s)
}

pub fn argmax(p: &[f32; 3]) -> usize {
    (0..3).fold(0, |b, i| if p[i] > p[b] { i } else { b })
}

impl Mlp {
    pub const PARAMETERS: usize = HIDDEN * 2 + HIDDEN + 3 * HIDDEN + 3;

    fn hidden(&self, x: [f32; 2]) -> [f32; HIDDEN] {
        let mut h = [0.0; HIDDEN];
        for j in 0..HIDDEN {
            h[j] = (self.w1[j][0] * x[0] + self.w1[j][1] * x[1] + self.b1[j]).max(0.0);
        }
        h
    }

    pub fn logits(&self, x: [f32; 2]) -> [f32; 3] {
        let h = self.hidden(x);
        let mut z = self.b2;
        for k in 0..3 {
            for j in 0..HIDDEN {
                z[k] += self.w2[k][j] * h[j];
            }
        }
        z
    }

    /// Class probabilities [happy, sad, angry].
    pub fn probs(&self, x: [f32; 2]) -> [f32; 3] {
        softmax(self.logits(x))
    }

    /// He-initialised weights from the seed.
    pub fn init(seed: u64) -> Mlp {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut u = |scale: f32| (rng.random::<f32>() * 2.0 - 1.0) * scale;
        let s1 = (6.0f32 / 2.0).sqrt();
        let s2 = (6.0f32 / HIDDEN as f32).sqrt();
        let mut m = Mlp { w1: [[0.0; 2]; HIDDEN], b1: [0.0; HIDDEN], w2: [[0.0; HIDDEN]; 3], b2: [0.0; 3] };
        for row in m.w1.iter_mut() {
            *row = [u(s1), u(s1)];
        }
        for row in m.w2.iter_mut() {
            for w in row.iter_mut() {
                *w = u(s2);
            }
        }
        m
    }

    /// Mean cross-entropy of the softmax of the logits.
    pub fn loss(&self, data: &[([f32; 2], usize)]) -> f32 {
        let total: f32 = data.iter().map(|(x, y)| -(self.probs(*x)[*y].max(1e-12)).ln()).sum();
        total / data.len().max(1) as f32
    }

    /// Train from scratch. Inputs are (energy, valence) in 0..1, targets class indices.
    pub fn train(data: &[([f32; 2], usize)], cfg: &TrainConfig) -> Mlp {
        let with_prior: Vec<([f32; 2], usize)>;
        let data = if cfg.prior {
            with_prior = data.iter().copied().chain(super::affect::prior_rows()).collect();
            &with_prior[..]
        } else {
            data
        };
        let mut m = Mlp::init(cfg.seed);
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed ^ 0x5eed);
        let mut order: Vec<usize> = (0..data.len()).collect();
        for _ in 0..cfg.epochs {
            order.shuffle(&mut rng);
            for &i in &order {
                m.sgd_step(data[i].0, data[i].1, cfg.learning_rate);
            }
        }
        m
    }

    fn sgd_step(&mut self, x: [f32; 2], y: usize, lr: f32) {
        let h = self.hidden(x);
        let p = self.probs(x);
        // d loss / d logits = softmax - one_hot: the gradient of cross-entropy on logits.
        let mut dz = p;
        dz[y] -= 1.0;
        let mut dh = [0.0f32; HIDDEN];
        for k in 0..3 {
            for j in 0..HIDDEN {
                dh[j] += self.w2[k][j] * dz[k];
                self.w2[k][j] -= lr * dz[k] * h[j];
            }
            self.b2[k] -= lr * dz[k];
        }
        for j in 0..HIDDEN {
            if h[j] > 0.0 {
                self.w1[j][0] -= lr * dh[j] * x[0];
                self.w1[j][1] -= lr * dh[j] * x[1];
                self.b1[j] -= lr * dh[j];
            }
        }
    }

    pub fn all_finite(&self) -> bool {
        self.w1.iter().flatten().chain(&self.b1).chain(self.w2.iter().flatten()).chain(&self.b2).all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_logit_gradient_matches_finite_differences() {
        let m = Mlp::init(3);
        let (x, y) = ([0.7f32, 0.2f32], 2usize);
        let mut stepped = m.clone();
        stepped.sgd_step(x, y, 1.0);
        // analytic gradient of b2[0] is -(change); compare with a central difference
        let g = m.b2[0] - stepped.b2[0];
        let eps = 1e-3;
        let (mut a, mut b) = (m.clone(), m.clone());
        a.b2[0] += eps;
        b.b2[0] -= eps;
        let fd = (a.loss(&[(x, y)]) - b.loss(&[(x, y)])) / (2.0 * eps);
        assert!((g - fd).abs() < 1e-3, "analytic {g} vs numeric {fd}");
    }

    #[test]
    fn softmax_survives_huge_logits() {
        let p = softmax([1e30, 0.0, -1e30]);
        assert!(p.iter().all(|v| v.is_finite()));
        assert_eq!(argmax(&p), 0);
    }
}
