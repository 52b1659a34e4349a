//! Golden images: every scene at two song times at 160x90 on the software adapter (cone
//! marching on, the default). Metrics are stated in golden/support.rs. Cone on against off
//! is tests/integration/render/cone.rs.

use crate::support::render as support;

use raybeat_render::png;
use raybeat_render::RenderOptions;
use support::{check_golden, frame, renderer, H, W};

const TIMES: [f64; 2] = [1.25, 7.6];

fn golden(scene: &str) {
    let Some(mut r) = renderer() else { return };
    for t in TIMES {
        let on = r.render(scene, &frame(scene, t), W, H, &RenderOptions::default()).unwrap();
        check_golden(&format!("{scene}-t{t}"), W, H, &on.rgba);
    }
}

macro_rules! scene_tests {
    ($($name:ident),*) => {$(
        #[test]
        fn $name() {
            golden(stringify!($name));
        }
    )*};
}

scene_tests!(menger, sierpinski, mandelbulb, lattice, cube_minus_sphere, synthwave, spectrum_bars, metaballs, twisted_tower);

#[test]
fn golden_images_are_lit_not_flat() {
    // Guards against blessing a black or uniform frame: every golden has real contrast.
    for s in &raybeat_core::scene::catalog().scenes {
        for t in TIMES {
            let path = support::golden_dir().join(format!("{}-t{t}.png", s.name));
            let Ok((_, _, px)) = png::read_png(&path) else { continue };
            let lum: Vec<f64> = px.chunks(4).map(|p| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64).collect();
            let mean = lum.iter().sum::<f64>() / lum.len() as f64;
            let sd = (lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len() as f64).sqrt();
            assert!(mean > 8.0 && sd > 8.0, "{}: mean luminance {mean:.1}, sd {sd:.1}", path.display());
        }
    }
}
