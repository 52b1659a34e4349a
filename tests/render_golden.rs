//! Golden images: every scene at two song times at 160x90 on the software adapter, and
//! cone marching on against off for every scene. Metrics are stated in golden/support.rs
//! (goldens) and below (cone on/off).

#[path = "golden/support.rs"]
mod support;

use raybeat::render::{compare, RenderOptions};
use support::{check_golden, frame, renderer, H, W};

/// Cone on against off: at most 1% of pixels may differ by more than 2/255, and the mean
/// absolute difference must stay below 0.5/255. (The benchmark reports the 640x360 numbers
/// against the 0.1% target.)
const CONE_OVER: u8 = 2;
const CONE_MAX_FRAC: f64 = 0.01;
const CONE_MAX_MEAN: f64 = 0.5;

const TIMES: [f64; 2] = [1.25, 7.6];

fn golden_and_cone(scene: &str) {
    let Some(mut r) = renderer() else { return };
    for t in TIMES {
        let f = frame(scene, t);
        let on = r.render(scene, &f, W, H, &RenderOptions::default()).unwrap();
        check_golden(&format!("{scene}-t{t}"), W, H, &on.rgba);
        let off = r.render(scene, &f, W, H, &RenderOptions { cone: false, ..Default::default() }).unwrap();
        let d = compare::diff(&on.rgba, &off.rgba, CONE_OVER);
        assert!(
            d.frac_over <= CONE_MAX_FRAC && d.mean_abs <= CONE_MAX_MEAN,
            "{scene} t={t}: cone on/off differ: {:.3}% of pixels over {CONE_OVER}/255, mean {:.3}, worst {}",
            100.0 * d.frac_over,
            d.mean_abs,
            d.max
        );
        assert!(on.stats.cone > 0 && off.stats.cone == 0, "{scene}: cone pass counted only when on");
        assert!(on.stats.primary > 0 && on.stats.normal > 0, "{scene}: passes counted");
    }
}

macro_rules! scene_tests {
    ($($name:ident),*) => {$(
        #[test]
        fn $name() {
            golden_and_cone(stringify!($name));
        }
    )*};
}

scene_tests!(menger, sierpinski, mandelbulb, lattice, cube_minus_sphere, synthwave, spectrum_bars, metaballs, twisted_tower);

#[test]
fn golden_images_are_lit_not_flat() {
    // Guards against blessing a black or uniform frame: every golden has real contrast.
    for s in &raybeat::scene::catalog().scenes {
        for t in TIMES {
            let path = support::golden_dir().join(format!("{}-t{t}.png", s.name));
            let Ok((_, _, px)) = compare::read_png(&path) else { continue };
            let lum: Vec<f64> = px.chunks(4).map(|p| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64).collect();
            let mean = lum.iter().sum::<f64>() / lum.len() as f64;
            let sd = (lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / lum.len() as f64).sqrt();
            assert!(mean > 8.0 && sd > 8.0, "{}: mean luminance {mean:.1}, sd {sd:.1}", path.display());
        }
    }
}
