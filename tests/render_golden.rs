//! Golden images: every scene at two song times at 160x90 on the software adapter, and
//! cone marching on against off for every scene. Metrics are stated in golden/support.rs
//! (goldens) and below (cone on/off).

#[path = "golden/support.rs"]
mod support;

use raybeat::render::{compare, RenderOptions};
use support::{check_golden, frame, renderer, H, W};

/// Cone on against off, two criteria:
/// * conservative start (what the prepass must guarantee): no pixel's cone-off hit lies
///   before the start distance its tile got from the prepass (hit distances are stored as
///   f16, hence the relative slack of 2e-3);
/// * same image (the bound): at most 0.1% of the pixels differ by more than 2/255
///   in any channel.
const CONE_MAX_FRAC_OVER: f64 = 0.001;
const CONE_OVER: u8 = 2;

const TIMES: [f64; 2] = [1.25, 7.6];

fn golden_and_cone(scene: &str) {
    let Some(mut r) = renderer() else { return };
    let mut failures = Vec::new();
    for t in TIMES {
        let f = frame(scene, t);
        let on = r.render(scene, &f, W, H, &RenderOptions { read_hdr: true, read_cone: true, ..Default::default() }).unwrap();
        check_golden(&format!("{scene}-t{t}"), W, H, &on.rgba);
        let off = r.render(scene, &f, W, H, &RenderOptions { cone: false, read_hdr: true, ..Default::default() }).unwrap();
        let hits_off = off.hdr.as_ref().unwrap();
        let starts = on.cone.as_ref().unwrap();
        let k = RenderOptions::default().cone_tile as usize;
        let tiles_x = (W as usize).div_ceil(k);
        let before_start = hits_off
            .iter()
            .enumerate()
            .filter(|(i, px)| {
                let start = starts[(i / W as usize / k) * tiles_x + (i % W as usize) / k];
                px[3] >= 0.0 && start > px[3] * 1.002 + 1e-3
            })
            .count();
        let d = compare::diff(&on.rgba, &off.rgba, CONE_OVER);
        eprintln!(
            "{scene} t={t}: cone on/off {:.3}% px > 2/255 ({} px), mean abs {:.3}, max {}; hits before the cone start {before_start}; primary evals/px off {:.1}, on {:.1} + cone {:.2}",
            100.0 * d.frac_over,
            (d.frac_over * (W * H) as f64).round(),
            d.mean_abs,
            d.max,
            off.stats.primary_per_pixel(),
            on.stats.primary_per_pixel(),
            on.stats.cone_per_pixel()
        );
        // Failures are collected so that both times are checked (and blessed) before failing.
        if before_start != 0 {
            failures.push(format!("t={t}: the cone started {before_start} pixels beyond their surface"));
        }
        if d.frac_over > CONE_MAX_FRAC_OVER {
            failures.push(format!("t={t}: cone on/off: {:.3}% of pixels differ by more than 2/255 (bound 0.1%)", 100.0 * d.frac_over));
        }
        assert!(on.stats.cone > 0 && off.stats.cone == 0, "{scene}: cone pass counted only when on");
        assert!(on.stats.primary > 0 && on.stats.normal > 0, "{scene}: passes counted");
        assert!(on.stats.primary < off.stats.primary, "{scene}: the cone saves primary evaluations");
    }
    assert!(failures.is_empty(), "{scene}: {}", failures.join("; "));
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
