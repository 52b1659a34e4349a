//! Image comparison (golden tests, cone on/off, the benchmark).

/// Differences between two RGBA8 images of the same size, over the RGB channels.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ImageDiff {
    /// Mean absolute difference per channel value, in 1/255 units.
    pub mean_abs: f64,
    /// Largest channel difference of any pixel (0..255).
    pub max: u8,
    /// Fraction of pixels whose largest channel difference exceeds `threshold`.
    pub frac_over: f64,
    pub threshold: u8,
}

/// Compare `a` and `b` (RGBA8, same length); `threshold` in 1/255 units.
pub fn diff(a: &[u8], b: &[u8], threshold: u8) -> ImageDiff {
    assert_eq!(a.len(), b.len(), "images differ in size");
    let mut sum = 0u64;
    let mut max = 0u8;
    let mut over = 0usize;
    let pixels = a.len() / 4;
    for (pa, pb) in a.chunks(4).zip(b.chunks(4)) {
        let mut worst = 0u8;
        for c in 0..3 {
            let d = pa[c].abs_diff(pb[c]);
            sum += d as u64;
            worst = worst.max(d);
        }
        max = max.max(worst);
        if worst > threshold {
            over += 1;
        }
    }
    ImageDiff { mean_abs: sum as f64 / (pixels.max(1) * 3) as f64, max, frac_over: over as f64 / pixels.max(1) as f64, threshold }
}

/// A visual difference image: |a - b| per channel, amplified 4x.
pub fn difference_image(a: &[u8], b: &[u8]) -> Vec<u8> {
    a.chunks(4)
        .zip(b.chunks(4))
        .flat_map(|(pa, pb)| {
            let d = |c: usize| pa[c].abs_diff(pb[c]).saturating_mul(4);
            [d(0), d(1), d(2), 255]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diff_counts_pixels_over_the_threshold_and_ignores_alpha() {
        let a = vec![10, 10, 10, 255, 0, 0, 0, 255];
        let b = vec![13, 10, 10, 0, 0, 1, 0, 255];
        let d = diff(&a, &b, 2);
        assert_eq!(d.max, 3);
        assert_eq!(d.frac_over, 0.5);
        assert!((d.mean_abs - 4.0 / 6.0).abs() < 1e-12);
    }
}
