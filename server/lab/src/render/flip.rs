//! FLIP (Andersson et al. 2020, "FLIP: A Difference Evaluator for Alternating Images"), the
//! image metric of the renderer's speed-against-accuracy bench, through the `nv-flip` crate
//! (NVIDIA's reference implementation; wgpu's own tests use it). FLIP models what a viewer
//! sees when flipping between two images at a given viewing distance: per pixel 0 (no
//! visible difference) to 1, so aliasing, noise and shifted edges all count, weighted as an
//! eye would weight them.

/// Per-pixel FLIP of `test` against `reference` (both RGBA8, sRGB, `w` x `h`), at the
/// default viewing condition (0.7 m from a 0.7 m wide 4K monitor: 67 pixels per degree).
pub fn flip_map(reference: &[u8], test: &[u8], w: u32, h: u32) -> Vec<f32> {
    assert_eq!(reference.len(), test.len(), "images differ in size");
    assert_eq!(reference.len(), (w * h * 4) as usize, "RGBA8 of w x h");
    let rgb = |rgba: &[u8]| -> Vec<u8> { rgba.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test));
    nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec()
}

/// Mean FLIP of `test` against `reference` (0 identical .. 1).
pub fn mean_flip(reference: &[u8], test: &[u8], w: u32, h: u32) -> f64 {
    let m = flip_map(reference, test, w, h);
    m.iter().map(|&v| v as f64).sum::<f64>() / m.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Vec<u8> {
        (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).flat_map(|(x, y)| {
            let [r, g, b] = f(x, y);
            [r, g, b, 255]
        }).collect()
    }

    #[test]
    fn identical_images_score_zero_and_error_grows_with_the_difference() {
        let (w, h) = (32, 32);
        let a = image(w, h, |x, y| [(x * 8) as u8, (y * 8) as u8, 128]);
        assert_eq!(mean_flip(&a, &a, w, h), 0.0);
        // A checkerboard of growing amplitude on top: a larger difference scores higher.
        let noisy = |amp: u8| image(w, h, |x, y| {
            let [r, g, b] = [(x * 8) as u8, (y * 8) as u8, 128];
            let s = if (x + y) % 2 == 0 { amp } else { 0 };
            [r.saturating_add(s), g.saturating_add(s), b.saturating_add(s)]
        });
        let small = mean_flip(&a, &noisy(8), w, h);
        let large = mean_flip(&a, &noisy(64), w, h);
        assert!(small > 0.0 && large > 2.0 * small, "small {small}, large {large}");
        assert!(large <= 1.0);
    }
}
