//! The six visual configurations: mood x energy (high when energy >= 0.5).
//!
//! Colour shifts, channel enables and camera flight are the FPGA source's table; fog,
//! exposure, bloom and preferred scenes are raybeat's extension for the WebGPU renderer.
//! `config_id = 2 * class + (energy is low)`: 0 happy-high, 1 happy-low, 2 sad-high,
//! 3 sad-low, 4 angry-high, 5 angry-low.

use super::mlp::Class;
use crate::frame::Visual;

pub const CONFIG_COUNT: u8 = 6;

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

/// The configuration with the given id (ids >= 6 read as 5).
pub fn configuration(id: u8) -> Visual {
    // (shifts R,G,B,fog; channels R,G,B,fog; flight speed,turn,rate; fog; exposure; bloom; scenes)
    let (shift, ch, flight, fog, exposure, bloom, scenes): ([f32; 4], [bool; 4], [f32; 3], f32, f32, f32, &[&str]) = match id {
        0 => ([4.0, 5.0, 3.0, 2.0], [true, true, true, true], [0.34, 0.005, 0.001], 0.6, 1.2, 0.8, &["synthwave", "metaballs", "spectrum_bars"]),
        1 => ([5.0, 5.0, 8.0, 2.0], [true, true, true, false], [0.05, 0.01, 0.001], 0.8, 1.0, 0.5, &["metaballs", "sierpinski"]),
        2 => ([5.0, 4.0, 3.0, 2.0], [true, true, true, false], [0.2, 0.01, 0.005], 1.0, 0.9, 0.6, &["twisted_tower", "lattice"]),
        3 => ([5.0, 3.0, 3.0, 2.0], [false, true, true, true], [0.02, 0.005, 0.001], 1.6, 0.7, 0.3, &["menger", "cube_minus_sphere"]),
        4 => ([5.0, 4.0, 3.0, 2.0], [true, false, false, true], [0.2, 0.05, 0.015], 1.2, 1.3, 1.0, &["mandelbulb", "lattice"]),
        _ => ([7.0, 3.0, 3.0, 2.0], [true, false, true, true], [0.09, 0.05, 0.001], 1.4, 0.9, 0.6, &["menger", "mandelbulb"]),
    };
    Visual {
        color_shift: shift,
        channels: ch,
        fog,
        flight,
        exposure,
        bloom,
        preferred_scenes: scenes.iter().map(|s| s.to_string()).collect(),
    }
}

/// Blend two configurations: numbers interpolate; channels and scenes switch at the middle.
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
}
