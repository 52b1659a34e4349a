//! The six visual configurations: mood x energy (high when energy >= 0.5).
//!
//! Colour shifts, channel enables and camera flight are the FPGA source's table (its 3-bit
//! colour path: the FPGA view keeps them). For the WebGPU renderer each configuration is a
//! designed palette (two hues, saturation, contrast, fog and glow colours) with exposure,
//! bloom, fog density and preferred scenes; a channel kill there turned every scene
//! monochrome red. `config_id = 2 * class + (energy is low)`: 0 happy-high, 1 happy-low,
//! 2 sad-high, 3 sad-low, 4 angry-high, 5 angry-low.

use super::mlp::Class;
use crate::frame::{Palette, Visual};

pub const CONFIG_COUNT: u8 = 6;

/// How much of a palette replaces the scene's own colours (a little of the scene's own
/// variation stays, so two scenes under one mood still look like themselves).
const STRENGTH: f32 = 0.9;

pub fn config_id(class: Class, high_energy: bool) -> u8 {
    2 * class.index() as u8 + u8::from(!high_energy)
}

pub fn config_class(id: u8) -> Class {
    match id / 2 {
        0 => Class::Happy,
        1 => Class::Sad,
        _ => Class::Angry,
    }
}

/// Short name of a configuration ("happy-high" ... "angry-low"), for labels and logs.
pub fn config_name(id: u8) -> String {
    let id = id.min(CONFIG_COUNT - 1);
    format!("{}-{}", config_class(id).name(), if id % 2 == 0 { "high" } else { "low" })
}

/// The palette of configuration `id` (ids >= 6 read as 5). Hues in turns, colours linear.
pub fn palette(id: u8) -> Palette {
    // (base hue, accent hue, saturation, contrast, fog colour, glow colour)
    let (base_hue, accent_hue, saturation, contrast, fog_color, glow_color) = match id {
        // Happy, high energy: gold and turquoise, saturated, a warm haze.
        0 => (0.11, 0.53, 1.15, 1.15, [0.42, 0.30, 0.18], [1.0, 0.75, 0.30]),
        // Happy, low energy: rose and sky blue, soft, a dusk-lavender haze.
        1 => (0.95, 0.58, 0.95, 1.12, [0.28, 0.22, 0.34], [1.0, 0.55, 0.70]),
        // Sad, high energy: teal and indigo, a cold dark-slate fog.
        2 => (0.50, 0.70, 0.90, 1.08, [0.06, 0.09, 0.15], [0.35, 0.70, 1.0]),
        // Sad, low energy: blue and violet, desaturated, a dark blue-grey fog.
        3 => (0.61, 0.78, 1.05, 1.05, [0.04, 0.05, 0.10], [0.40, 0.45, 0.90]),
        // Angry, high energy: crimson and amber, hard contrast, a near-black steel fog.
        4 => (0.99, 0.09, 1.25, 1.20, [0.05, 0.05, 0.09], [1.0, 0.35, 0.10]),
        // Angry, low energy: purple and acid green, brooding.
        _ => (0.85, 0.22, 1.10, 1.15, [0.06, 0.01, 0.06], [0.70, 1.0, 0.20]),
    };
    Palette { base_hue, accent_hue, saturation, contrast, fog_color, glow_color, strength: STRENGTH }
}

/// The configuration with the given id (ids >= 6 read as 5).
pub fn configuration(id: u8) -> Visual {
    // (shifts R,G,B,fog; channels R,G,B,fog; flight speed,turn,rate; fog; exposure; bloom; scenes)
    let (shift, ch, flight, fog, exposure, bloom, scenes): ([f32; 4], [bool; 4], [f32; 3], f32, f32, f32, &[&str]) = match id {
        0 => ([4.0, 5.0, 3.0, 2.0], [true, true, true, true], [0.34, 0.005, 0.001], 0.6, 1.2, 0.8, &["synthwave", "metaballs", "spectrum_bars"]),
        1 => ([5.0, 5.0, 8.0, 2.0], [true, true, true, false], [0.05, 0.01, 0.001], 0.8, 1.05, 0.55, &["metaballs", "sierpinski"]),
        2 => ([5.0, 4.0, 3.0, 2.0], [true, true, true, false], [0.2, 0.01, 0.005], 1.0, 0.95, 0.6, &["twisted_tower", "lattice"]),
        3 => ([5.0, 3.0, 3.0, 2.0], [false, true, true, true], [0.02, 0.005, 0.001], 1.6, 0.8, 0.35, &["menger", "cube_minus_sphere"]),
        4 => ([5.0, 4.0, 3.0, 2.0], [true, false, false, true], [0.2, 0.05, 0.015], 1.2, 1.25, 1.0, &["mandelbulb", "lattice"]),
        _ => ([7.0, 3.0, 3.0, 2.0], [true, false, true, true], [0.09, 0.05, 0.001], 1.4, 0.95, 0.6, &["menger", "mandelbulb"]),
    };
    Visual {
        color_shift: shift,
        channels: ch,
        palette: palette(id),
        fog,
        flight,
        exposure,
        bloom,
        preferred_scenes: scenes.iter().map(|s| s.to_string()).collect(),
    }
}

/// Hue interpolation the short way round the colour wheel (hues in turns, result in 0..1).
fn mix_hue(a: f32, b: f32, t: f32) -> f32 {
    let d = (b - a + 0.5).rem_euclid(1.0) - 0.5;
    (a + d * t).rem_euclid(1.0)
}

fn blend_palette(a: &Palette, b: &Palette, t: f32) -> Palette {
    let mix = |x: f32, y: f32| x + (y - x) * t;
    Palette {
        base_hue: mix_hue(a.base_hue, b.base_hue, t),
        accent_hue: mix_hue(a.accent_hue, b.accent_hue, t),
        saturation: mix(a.saturation, b.saturation),
        contrast: mix(a.contrast, b.contrast),
        fog_color: [0, 1, 2].map(|i| mix(a.fog_color[i], b.fog_color[i])),
        glow_color: [0, 1, 2].map(|i| mix(a.glow_color[i], b.glow_color[i])),
        strength: mix(a.strength, b.strength),
    }
}

/// Blend two configurations: every number the WebGPU renderer reads interpolates (hues the
/// short way round), so the picture has no step. The FPGA's channel enables are 1-bit
/// hardware switches and the preferred scenes a choice: those two switch at the middle.
pub fn blend(from: &Visual, to: &Visual, t: f32) -> Visual {
    // The ends are exact, so a finished blend shows the configuration bit for bit.
    if !(t > 0.0) {
        return from.clone();
    }
    if t >= 1.0 {
        return to.clone();
    }
    let mix = |a: f32, b: f32| a + (b - a) * t;
    let late = t >= 0.5;
    Visual {
        color_shift: [0, 1, 2, 3].map(|i| mix(from.color_shift[i], to.color_shift[i])),
        channels: if late { to.channels } else { from.channels },
        palette: blend_palette(&from.palette, &to.palette, t),
        fog: mix(from.fog, to.fog),
        flight: [0, 1, 2].map(|i| mix(from.flight[i], to.flight[i])),
        exposure: mix(from.exposure, to.exposure),
        bloom: mix(from.bloom, to.bloom),
        preferred_scenes: if late { to.preferred_scenes.clone() } else { from.preferred_scenes.clone() },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mood::mlp::CLASSES;

    #[test]
    fn ids_cover_the_six_mood_energy_pairs_and_match_the_source_table() {
        let mut seen = Vec::new();
        for c in CLASSES {
            for high in [true, false] {
                let id = config_id(c, high);
                assert_eq!(config_class(id), c);
                seen.push(id);
            }
        }
        seen.sort();
        assert_eq!(seen, vec![0, 1, 2, 3, 4, 5]);
        // Angry-high in the source: shifts 5/4/3/2, red + fog, flight 0.2/0.05/0.015.
        let v = configuration(config_id(Class::Angry, true));
        assert_eq!(v.color_shift, [5.0, 4.0, 3.0, 2.0]);
        assert_eq!(v.channels, [true, false, false, true]);
        assert_eq!(v.flight, [0.2, 0.05, 0.015]);
        // Happy-low: 5/5/8/2, R G B.
        let v = configuration(config_id(Class::Happy, false));
        assert_eq!(v.color_shift, [5.0, 5.0, 8.0, 2.0]);
        assert_eq!(v.channels, [true, true, true, false]);
    }

    #[test]
    fn blending_interpolates_numbers_and_switches_flags_midway() {
        let (a, b) = (configuration(0), configuration(3));
        assert_eq!(blend(&a, &b, 0.0), a);
        assert_eq!(blend(&a, &b, 1.0), b);
        let m = blend(&a, &b, 0.25);
        assert!((m.fog - (0.6 + 0.25 * (1.6 - 0.6))).abs() < 1e-6);
        assert_eq!(m.channels, a.channels);
        assert_eq!(blend(&a, &b, 0.75).channels, b.channels);
    }

    /// No step anywhere in the picture's numbers: over a fine sweep of the blend weight,
    /// every palette number moves by at most its total change times a small multiple of
    /// the sweep step (hues measured round the wheel).
    #[test]
    fn palettes_blend_without_a_step() {
        let hue_d = |a: f32, b: f32| ((b - a + 0.5).rem_euclid(1.0) - 0.5).abs();
        for (i, j) in [(0u8, 5u8), (4, 1), (3, 0), (2, 4)] {
            let (a, b) = (configuration(i), configuration(j));
            let n = 200;
            let at = |k: usize| blend(&a, &b, k as f32 / n as f32).palette;
            let mut prev = at(0);
            for k in 1..=n {
                let p = at(k);
                assert!(hue_d(prev.base_hue, p.base_hue) <= hue_d(a.palette.base_hue, b.palette.base_hue) * 2.0 / n as f32 + 1e-6, "{i}->{j} base hue steps at {k}");
                assert!(hue_d(prev.accent_hue, p.accent_hue) <= hue_d(a.palette.accent_hue, b.palette.accent_hue) * 2.0 / n as f32 + 1e-6, "{i}->{j} accent hue steps at {k}");
                assert!((prev.saturation - p.saturation).abs() <= (a.palette.saturation - b.palette.saturation).abs() * 2.0 / n as f32 + 1e-6);
                for c in 0..3 {
                    assert!((prev.fog_color[c] - p.fog_color[c]).abs() <= (a.palette.fog_color[c] - b.palette.fog_color[c]).abs() * 2.0 / n as f32 + 1e-6);
                }
                prev = p;
            }
        }
    }

    #[test]
    fn every_configuration_has_a_full_colour_palette() {
        for id in 0..CONFIG_COUNT {
            let v = configuration(id);
            assert!(v.palette.strength > 0.5 && v.palette.all_finite(), "{}", config_name(id));
            assert!((0.0..1.0).contains(&v.palette.base_hue) && (0.0..1.0).contains(&v.palette.accent_hue));
        }
        assert_eq!(config_name(4), "angry-high");
        assert_eq!(config_name(1), "happy-low");
    }
}
