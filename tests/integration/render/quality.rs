//! Issue 20's quality switches do what their names say, read from the exact evaluation
//! counts: the aa pass's extra samples skip the bounces of surfaces reflecting at most
//! `aa_reflection_min` (menger reflects 0.08; the lattice's rods 0.15 and spheres 0.35), and
//! a pixel's samples split over several dispatches (`aa_chunk`) sum to the same image.

use crate::support::render as support;

use raybeat_lab::bench::render_quality::reference_options;
use raybeat_render::RenderOptions;
use support::{frame, renderer};

/// Every pixel supersampled (negative contrast), 4 samples, so the extra samples' share is
/// large and fixed.
fn every_pixel_aa(aa_reflection_min: f32) -> RenderOptions {
    RenderOptions { aa: 4, aa_contrast: -1.0, aa_reflection_min, ..Default::default() }
}

#[test]
fn extra_aa_samples_skip_only_the_bounces_below_their_reflectivity_floor() {
    let Some(mut r) = renderer() else { return };
    let (w, h) = (96, 54);
    for (scene, skipped) in [("menger", true), ("lattice", false)] {
        let f = frame(scene, 4.0);
        let plain = r.render(scene, &f, w, h, &RenderOptions::default()).unwrap().stats;
        let all = r.render(scene, &f, w, h, &every_pixel_aa(0.0)).unwrap().stats;
        let floor = r.render(scene, &f, w, h, &every_pixel_aa(0.1)).unwrap().stats;
        let never = r.render(scene, &f, w, h, &every_pixel_aa(1.0)).unwrap().stats;
        eprintln!("{scene}: reflection evaluations no AA {}, AA 4 {}, floor 0.1 {}, never {}", plain.reflection, all.reflection, floor.reflection, never.reflection);
        assert!(plain.reflection > 0, "{scene}: no reflections to skip");
        // The centre rays keep theirs in every case (the march pass is the same).
        assert_eq!(never.reflection, plain.reflection, "{scene}: samples that never reflect");
        assert!(all.reflection > 2 * plain.reflection, "{scene}: 3 extra samples a pixel reflect too");
        if skipped {
            assert_eq!(floor.reflection, plain.reflection, "{scene}: every surface reflects <= 0.1");
        } else {
            assert_eq!(floor.reflection, all.reflection, "{scene}: every surface reflects > 0.1");
        }
        // The primary rays of the samples are traced either way.
        assert_eq!(floor.primary, all.primary, "{scene}");
    }
}

/// The converged reference's settings (16 samples in every pixel, 1024 small steps, a fine
/// hit threshold) with `aa_chunk` samples a dispatch.
fn reference_like(aa_chunk: u32) -> RenderOptions {
    RenderOptions { aa_chunk, ..reference_options("menger") }
}

/// Why `aa_chunk` exists: lavapipe ends all loops of an invocation once 65535 iterations have
/// run in it (per group of 8 lanes), which cut 16-sample menger pixels short. Traced one
/// sample per dispatch or three (the default), the image and every evaluation count are the
/// same: the running sum carries exactly between dispatches. The 15-at-once count is printed
/// beside them (on lavapipe it is lower: evaluations that never ran), not asserted, since the
/// budget is one adapter's.
#[test]
fn aa_samples_split_over_dispatches_give_the_same_image_and_counts() {
    let Some(mut r) = renderer() else { return };
    let (w, h) = (64, 36);
    let f = frame("menger", 4.0);
    let one = r.render("menger", &f, w, h, &reference_like(1)).unwrap();
    let three = r.render("menger", &f, w, h, &reference_like(3)).unwrap();
    let all = r.render("menger", &f, w, h, &reference_like(15)).unwrap();
    let differ = one.rgba.chunks(4).zip(all.rgba.chunks(4)).filter(|(a, b)| a != b).count();
    eprintln!(
        "menger 16 samples, {w}x{h}: evaluations per pixel, 1 sample a dispatch {:.1}, 3 {:.1}, 15 {:.1} ({differ} pixels differ)",
        one.stats.total_per_pixel(),
        three.stats.total_per_pixel(),
        all.stats.total_per_pixel()
    );
    assert_eq!(one.stats, three.stats, "evaluation counts");
    assert!(one.rgba == three.rgba, "the image: 1 against 3 samples a dispatch");
    // The split changed nothing but the dispatches: the default chunk runs 16 samples in 5.
    assert!(one.stats.primary > 15 * (w * h) as u64, "every pixel traced its 15 extra samples");
}
