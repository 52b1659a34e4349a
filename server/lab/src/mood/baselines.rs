//! Smaller models to hold the MLP to account: nearest centroid (6 parameters) and
//! multinomial logistic regression (9 parameters), both on (energy, valence).

use raybeat_core::mood::mlp::{argmax, softmax};

/// Nearest class mean in the (energy, valence) plane.
#[derive(Debug, Clone, PartialEq)]
pub struct NearestCentroid {
    pub centroids: [[f32; 2]; 3],
}

impl NearestCentroid {
    pub const PARAMETERS: usize = 6;

    /// Class means; a class without samples gets a centroid far away, so it is never chosen.
    pub fn fit(data: &[([f32; 2], usize)]) -> Self {
        let mut sum = [[0.0f64; 2]; 3];
        let mut n = [0usize; 3];
        for (x, y) in data {
            sum[*y][0] += x[0] as f64;
            sum[*y][1] += x[1] as f64;
            n[*y] += 1;
        }
        let mut centroids = [[1e6f32; 2]; 3];
        for k in 0..3 {
            if n[k] > 0 {
                centroids[k] = [(sum[k][0] / n[k] as f64) as f32, (sum[k][1] / n[k] as f64) as f32];
            }
        }
        NearestCentroid { centroids }
    }

    pub fn predict(&self, x: [f32; 2]) -> usize {
        let d = |c: &[f32; 2]| (x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2);
        (0..3).fold(0, |b, k| if d(&self.centroids[k]) < d(&self.centroids[b]) { k } else { b })
    }
}

/// Softmax regression: logits = W x + b, full-batch gradient descent from zero weights
/// (deterministic; no seed needed).
#[derive(Debug, Clone, PartialEq)]
pub struct Logistic {
    pub w: [[f32; 2]; 3],
    pub b: [f32; 3],
}

impl Logistic {
    pub const PARAMETERS: usize = 9;

    pub fn fit(data: &[([f32; 2], usize)], epochs: usize, learning_rate: f32) -> Self {
        let mut m = Logistic { w: [[0.0; 2]; 3], b: [0.0; 3] };
        let n = data.len().max(1) as f32;
        for _ in 0..epochs {
            let mut gw = [[0.0f32; 2]; 3];
            let mut gb = [0.0f32; 3];
            for (x, y) in data {
                let mut dz = softmax(m.logits(*x));
                dz[*y] -= 1.0;
                for k in 0..3 {
                    gw[k][0] += dz[k] * x[0];
                    gw[k][1] += dz[k] * x[1];
                    gb[k] += dz[k];
                }
            }
            for k in 0..3 {
                m.w[k][0] -= learning_rate * gw[k][0] / n;
                m.w[k][1] -= learning_rate * gw[k][1] / n;
                m.b[k] -= learning_rate * gb[k] / n;
            }
        }
        m
    }

    pub fn logits(&self, x: [f32; 2]) -> [f32; 3] {
        [0, 1, 2].map(|k| self.w[k][0] * x[0] + self.w[k][1] * x[1] + self.b[k])
    }

    pub fn predict(&self, x: [f32; 2]) -> usize {
        argmax(&self.logits(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blobs() -> Vec<([f32; 2], usize)> {
        let centres = [[0.7, 0.8], [0.2, 0.2], [0.8, 0.2]];
        let mut v = Vec::new();
        for (k, c) in centres.iter().enumerate() {
            for i in 0..20 {
                let dx = ((i * 7) % 11) as f32 / 110.0 - 0.05;
                let dy = ((i * 3) % 13) as f32 / 130.0 - 0.05;
                v.push(([c[0] + dx, c[1] + dy], k));
            }
        }
        v
    }

    #[test]
    fn both_baselines_separate_three_well_apart_blobs() {
        let data = blobs();
        let nc = NearestCentroid::fit(&data);
        let lr = Logistic::fit(&data, 2000, 2.0);
        for (x, y) in &data {
            assert_eq!(nc.predict(*x), *y);
            assert_eq!(lr.predict(*x), *y);
        }
    }
}
