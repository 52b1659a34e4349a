//! Cone marching on against off for every scene at 160x90 on the software adapter, at the
//! golden images' two song times: the prepass must be conservative and the image the same
//! within the bound (<= 0.1% of pixels over 2/255). Two scenes do not meet that
//! bound yet (docs/render.md, "Cone marching", says why, measured): for them the test pins
//! the difference this version reaches (0.15-0.69% at 160x90), so a regression fails, and
//! the target stays open in the docs rather than being loosened there.

use crate::support::render as support;

use raybeat_lab::render::compare;
use raybeat_render::RenderOptions;
use support::{frame, renderer, H, W};

/// Cone on against off, two criteria:
/// * conservative start (what the prepass must guarantee): no pixel's cone-off hit lies
///   before the start distance its tile got from the prepass (hit distances are stored as
///   f16, hence the relative slack of 2e-3);
/// * same image (the bound): at most 0.1% of the pixels differ by more than 2/255
///   in any channel.
const CONE_MAX_FRAC_OVER: f64 = 0.001;
/// Regression floor for the scenes over the bound (measured maximum 0.68%, mandelbulb).
const CONE_PINNED_FRAC_OVER: f64 = 0.0075;
const CONE_OVER: u8 = 2;

const TIMES: [f64; 2] = [1.25, 7.6];

/// Pixels whose hit (in `off`, rendered with the cone off and read_hdr) lies before the start
/// distance its tile got from the prepass in `on` (read_cone); hit distances are f16.
fn hits_before_start(off: &raybeat_render::RenderOutput, on: &raybeat_render::RenderOutput) -> usize {
    let hits_off = off.hdr.as_ref().unwrap();
    let starts = on.cone.as_ref().unwrap();
    let k = RenderOptions::default().cone_tile as usize;
    let tiles_x = (W as usize).div_ceil(k);
    hits_off
        .iter()
        .enumerate()
        .filter(|(i, px)| {
            let start = starts[(i / W as usize / k) * tiles_x + (i % W as usize) / k];
            px[3] >= 0.0 && start > px[3] * 1.002 + 1e-3
        })
        .count()
}

/// The over-relaxed cone prepass (issue 20's `cone_omega`) keeps its start conservative for
/// every scene at both times: a relaxed step stands only where its ball reaches back to the
/// previous one. It must also still skip about as far as the plain prepass (a prepass that
/// started every ray at 0 would be conservative too).
#[test]
fn relaxed_cone_prepass_stays_conservative_and_skips_as_far() {
    let Some(mut r) = renderer() else { return };
    let mut failures = Vec::new();
    for def in &raybeat_core::scene::catalog().scenes {
        let scene = def.name.as_str();
        for t in TIMES {
            let f = frame(scene, t);
            let off = r.render(scene, &f, W, H, &RenderOptions { cone: false, read_hdr: true, ..Default::default() }).unwrap();
            let plain = r.render(scene, &f, W, H, &RenderOptions { read_cone: true, ..Default::default() }).unwrap();
            let relaxed = r.render(scene, &f, W, H, &RenderOptions { read_cone: true, cone_omega: 1.6, ..Default::default() }).unwrap();
            let before = hits_before_start(&off, &relaxed);
            let sum = |o: &raybeat_render::RenderOutput| o.cone.as_ref().unwrap().iter().map(|&v| v as f64).sum::<f64>();
            let (sp, sr) = (sum(&plain), sum(&relaxed));
            eprintln!(
                "{scene} t={t}: relaxed cone: {before} hits before the start; starts sum {sr:.1} (plain {sp:.1}); cone evals/px {:.3} (plain {:.3})",
                relaxed.stats.cone_per_pixel(),
                plain.stats.cone_per_pixel()
            );
            if before != 0 {
                failures.push(format!("{scene} t={t}: {before} pixels hit before the relaxed cone's start"));
            }
            if sr < 0.95 * sp {
                failures.push(format!("{scene} t={t}: the relaxed cone skips {sr:.1} in all, the plain one {sp:.1}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

fn cone_on_matches_off(scene: &str, bound: f64) {
    let Some(mut r) = renderer() else { return };
    let mut failures = Vec::new();
    for t in TIMES {
        let f = frame(scene, t);
        let on = r.render(scene, &f, W, H, &RenderOptions { read_hdr: true, read_cone: true, ..Default::default() }).unwrap();
        let off = r.render(scene, &f, W, H, &RenderOptions { cone: false, read_hdr: true, ..Default::default() }).unwrap();
        let before_start = hits_before_start(&off, &on);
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
        // Failures are collected so that both times are reported before failing.
        if before_start != 0 {
            failures.push(format!("t={t}: the cone started {before_start} pixels beyond their surface"));
        }
        if d.frac_over > bound {
            failures.push(format!("t={t}: cone on/off: {:.3}% of pixels differ by more than 2/255 (bound {:.2}%)", 100.0 * d.frac_over, 100.0 * bound));
        }
        assert!(on.stats.cone > 0 && off.stats.cone == 0, "{scene}: cone pass counted only when on");
        assert!(on.stats.primary > 0 && on.stats.normal > 0, "{scene}: passes counted");
        assert!(on.stats.primary < off.stats.primary, "{scene}: the cone saves primary evaluations");
    }
    assert!(failures.is_empty(), "{scene}: {}", failures.join("; "));
}

macro_rules! scene_tests {
    ($bound:expr => $($name:ident),*) => {$(
        #[test]
        fn $name() {
            cone_on_matches_off(stringify!($name), $bound);
        }
    )*};
}

// Within the bound. menger and lattice joined once the hit refinement converged
// inside its bracket, metaballs once a ray leaving through the far plane samples it (glow),
// synthwave once the step cap counted only samples near a surface; docs/render.md, "Why
// cone on and off differed", items 3 to 5.
scene_tests!(CONE_MAX_FRAC_OVER => sierpinski, cube_minus_sphere, twisted_tower, menger, lattice, metaballs, synthwave);
// Over it (target not met, see docs/render.md): pinned at what this version reaches.
scene_tests!(CONE_PINNED_FRAC_OVER => mandelbulb, spectrum_bars);
