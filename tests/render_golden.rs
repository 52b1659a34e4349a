//! Golden images: every scene at two song times at 160x90 on the software adapter, and
//! cone marching on against off for every scene. Metrics are stated in golden/support.rs
//! (goldens) and below (cone on/off).

#[path = "golden/support.rs"]
mod support;

use raybeat::render::{compare, RenderOptions};
use support::{check_golden, frame, renderer, H, W};

/// Cone on against off, two criteria:
/// * geometry (what cone marching must guarantee): a cone that skipped surfaces makes rays
///   hit further than without it. Rays started elsewhere also take different samples, which
///   decides grazing hits either way, so "further by more than 1%" may exceed "nearer by
///   more than 1%" by at most 0.5% of the pixels; at most 0.5% may flip between hit and miss;
/// * image: mean absolute difference at most 12/255 (a regression bound: the largest measured
///   when this was written was 9.7, menger at t=7.6; the geometric criterion above is the one
///   that detects a non-conservative cone). Pixel-exact equality is not reachable:
///   starting a ray elsewhere moves its hit point by a fraction of a footprint, and fine
///   fractal detail, discontinuous material ids and reflections turn that into different
///   pixel colours. The benchmark reports the 640x360 pixel statistics against the issue's
///   0.1% target (docs/render.md).
const CONE_MAX_EXCESS_FURTHER: f64 = 0.005;
const CONE_MAX_FLIP: f64 = 0.005;
const CONE_MAX_MEAN: f64 = 12.0;

const TIMES: [f64; 2] = [1.25, 7.6];

fn golden_and_cone(scene: &str) {
    let Some(mut r) = renderer() else { return };
    for t in TIMES {
        let f = frame(scene, t);
        let on = r.render(scene, &f, W, H, &RenderOptions { read_hdr: true, ..Default::default() }).unwrap();
        check_golden(&format!("{scene}-t{t}"), W, H, &on.rgba);
        let off = r.render(scene, &f, W, H, &RenderOptions { cone: false, read_hdr: true, ..Default::default() }).unwrap();
        let (a, b) = (on.hdr.as_ref().unwrap(), off.hdr.as_ref().unwrap());
        let n = a.len() as f64;
        let flips = a.iter().zip(b).filter(|(x, y)| (x[3] < 0.0) != (y[3] < 0.0)).count() as f64 / n;
        let further = a.iter().zip(b).filter(|(x, y)| x[3] >= 0.0 && y[3] >= 0.0 && x[3] > y[3] * 1.01 + 1e-3).count() as f64 / n;
        let nearer = a.iter().zip(b).filter(|(x, y)| x[3] >= 0.0 && y[3] >= 0.0 && x[3] < y[3] * 0.99 - 1e-3).count() as f64 / n;
        let d = compare::diff(&on.rgba, &off.rgba, 2);
        eprintln!(
            "{scene} t={t}: cone further {:.3}%, nearer {:.3}%, hit/miss flips {:.3}%, image mean {:.3}, {:.2}% px > 2/255",
            100.0 * further,
            100.0 * nearer,
            100.0 * flips,
            d.mean_abs,
            100.0 * d.frac_over
        );
        assert!(
            further <= nearer + CONE_MAX_EXCESS_FURTHER,
            "{scene} t={t}: {:.3}% of pixels hit further with the cone, {:.3}% nearer",
            100.0 * further,
            100.0 * nearer
        );
        assert!(flips <= CONE_MAX_FLIP, "{scene} t={t}: {:.3}% hit/miss flips", 100.0 * flips);
        assert!(d.mean_abs <= CONE_MAX_MEAN, "{scene} t={t}: cone on/off image mean abs {:.3}", d.mean_abs);
        assert!(on.stats.cone > 0 && off.stats.cone == 0, "{scene}: cone pass counted only when on");
        assert!(on.stats.primary > 0 && on.stats.normal > 0, "{scene}: passes counted");
        assert!(on.stats.primary < off.stats.primary, "{scene}: the cone saves primary evaluations");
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
