//! Issue 20's quality switches do what their names say, read from the exact evaluation
//! counts: the aa pass's extra samples skip the bounces of surfaces reflecting at most
//! `aa_reflection_min` (menger reflects 0.08; the lattice's rods 0.15 and spheres 0.35).

use crate::support::render as support;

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
