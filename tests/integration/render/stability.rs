//! Stability where ray marchers fail: the Lipschitz bound each scene declares is measured
//! by a compute shader built from the scene's own WGSL; the twisted tower has holes without
//! step relaxation and (but for silhouette grazes, at most 0.05%) none with it; grazing rays, a camera inside geometry, coordinates of
//! 10^4, radius 0 and smooth radius k = 0 give no NaN or infinity in the HDR buffer.

use crate::support::render as support;

use raybeat_render::RenderOptions;
use raybeat_core::rig::Rig;
use raybeat_core::scene::{catalog, SceneDef};
use raybeat_core::ParamFrame;
use std::collections::BTreeMap;
use support::{frame, renderer};

/// Frame with every parameter of `def` forced to min (`at = 0`), max (`at = 1`) or default.
fn frame_with_params(def: &SceneDef, t: f64, at: Option<f32>) -> ParamFrame {
    let mut f = raybeat_lab::render::synthetic::synthetic_frame(t);
    let overrides: BTreeMap<String, f32> = match at {
        Some(a) => def.params.iter().map(|p| (p.name.clone(), p.min + a * (p.max - p.min).min(1e3))).collect(),
        None => BTreeMap::new(),
    };
    Rig::for_scene(def).resolve(&mut f, &overrides);
    f
}

/// The probe may exceed the declared bound by 2% (f32 rounding of |f(a)-f(b)| at 1e-3).
const PROBE_SLACK: f32 = 1.02;

/// Known defect: the Mandelbulb's distance estimate jumps where the escape iteration
/// changes, so no finite bound holds (measured ~84 at 1e-3 separation). It is listed here,
/// and the test checks it still exceeds its bound, so this exemption goes when it is fixed.
const KNOWN_UNBOUNDED: &[&str] = &["mandelbulb"];

#[test]
fn every_scene_keeps_its_declared_lipschitz_bound_measured_on_the_gpu() {
    let Some(mut r) = renderer() else { return };
    let mut report = Vec::new();
    let mut over = Vec::new();
    for def in &catalog().scenes {
        let mut worst = 0f32;
        for (k, at) in [None, Some(0.0), Some(1.0)].into_iter().enumerate() {
            let f = frame_with_params(def, 3.3, at);
            for (j, sep) in [1e-3f32, 0.05].into_iter().enumerate() {
                let est = raybeat_lab::render::lipschitz_probe(&mut r, def, &f, sep, 2048, 64, (k * 2 + j) as u32 + 1).unwrap();
                assert_eq!(est.pairs, 2048 * 64);
                assert_eq!(est.non_finite, 0, "{}: non-finite distances", def.name);
                worst = worst.max(est.max_ratio);
            }
        }
        report.push(format!("{} {:.3} (declared {})", def.name, worst, def.lipschitz));
        if KNOWN_UNBOUNDED.contains(&def.name.as_str()) {
            assert!(worst > def.lipschitz * PROBE_SLACK, "{} now keeps its bound: drop it from KNOWN_UNBOUNDED", def.name);
        } else if worst > def.lipschitz * PROBE_SLACK {
            over.push(def.name.clone());
        }
        assert!(worst > 0.5, "{}: probe saw almost no variation ({worst})", def.name);
        if def.name == "twisted_tower" {
            assert!(worst > 1.2, "the tower is meant to break the bound, measured {worst}");
        }
    }
    eprintln!("measured Lipschitz constants: {}", report.join("; "));
    assert!(over.is_empty(), "measured above the declared bound: {over:?} ({})", report.join("; "));
}

/// A hole: the reference ray hit at t_ref, the tested ray missed or hit more than 0.1 units
/// further (it passed through a 0.06-unit plate to what lies behind).
fn holes(reference: &[[f32; 4]], test: &[[f32; 4]]) -> usize {
    reference
        .iter()
        .zip(test)
        .filter(|(r, t)| r[3] >= 0.0 && (t[3] < 0.0 || t[3] > r[3] + 0.1))
        .count()
}

#[test]
fn twisted_tower_has_holes_without_relaxation_and_none_with_it() {
    let Some(mut r) = renderer() else { return };
    let def = catalog().get("twisted_tower").unwrap();
    let (w, h) = (320, 180);
    let mut f = frame_with_params(def, 2.0, None);
    // Strongest twist and bend in range: the worst case for the bound.
    let mut ov = BTreeMap::new();
    ov.insert("twist".to_string(), 1.0);
    ov.insert("bend".to_string(), 0.1);
    Rig::for_scene(def).resolve(&mut f, &ov);
    let base = RenderOptions { cone: false, read_hdr: true, reflections: Some(0), ..Default::default() };
    let reference = r
        .render("twisted_tower", &f, w, h, &RenderOptions { step_scale: Some(0.1), max_steps: Some(4000), ..base.clone() })
        .unwrap();
    let plain = r.render("twisted_tower", &f, w, h, &RenderOptions { relaxation: false, max_steps: Some(400), ..base.clone() }).unwrap();
    let relaxed = r.render("twisted_tower", &f, w, h, &RenderOptions { relaxation: true, max_steps: Some(400), ..base.clone() }).unwrap();
    let (rh, ph, xh) = (reference.hdr.unwrap(), plain.hdr.unwrap(), relaxed.hdr.unwrap());
    let hit_px = rh.iter().filter(|p| p[3] >= 0.0).count();
    let without = holes(&rh, &ph);
    let with = holes(&rh, &xh);
    eprintln!("tower: {hit_px} reference hits; holes without relaxation {without}, with {with}");
    assert!(hit_px > (w * h / 10) as usize, "the tower fills the view");
    // Residual "holes" with relaxation are silhouette pixels where the tiny-step reference
    // counts a graze as a hit; they are bounded at 0.05% of the image.
    let n = (w * h) as usize;
    assert!(without * 2000 >= n * 2, "stepping by the raw distance should punch holes (>= 0.1%), got {without}");
    assert!(with * 2000 <= n, "relaxed steps (1/{}) left {with} holes (> 0.05%)", def.lipschitz);
    assert!(without >= 10 * with.max(1), "relaxation should remove the holes: {without} -> {with}");
}

fn assert_finite_hdr(scene: &str, f: &ParamFrame, what: &str) {
    let Some(mut r) = renderer() else { return };
    for cone in [true, false] {
        let out = r.render(scene, f, 96, 54, &RenderOptions { cone, read_hdr: true, ..Default::default() }).unwrap();
        assert_eq!(out.hdr_non_finite(), Some(0), "{scene} ({what}, cone {cone}): NaN/Inf in the HDR buffer");
    }
    // The fast level with AA: relaxed shadow and cone rays, the tighter threshold, and the
    // supersampled pixels (the HDR read back is the aa pass's output).
    let fast_aa = RenderOptions { read_hdr: true, ..RenderOptions::level("fast-aa").unwrap() };
    let out = r.render(scene, f, 96, 54, &fast_aa).unwrap();
    assert_eq!(out.hdr_non_finite(), Some(0), "{scene} ({what}, fast-aa): NaN/Inf in the HDR buffer");
}

fn with_camera(scene: &str, eye: [f32; 3], target: [f32; 3]) -> ParamFrame {
    let mut f = frame(scene, 2.0);
    f.camera.eye = eye;
    f.camera.target = target;
    f
}

#[test]
fn grazing_rays_at_a_planes_horizon_stay_finite() {
    assert_finite_hdr("cube_minus_sphere", &with_camera("cube_minus_sphere", [-6.0, -1.1999, 0.0], [10.0, -1.1999, 0.3]), "eye on the floor");
    assert_finite_hdr("synthwave", &with_camera("synthwave", [0.0, -0.199, 0.0], [0.0, -0.199, 10.0]), "eye on the valley floor");
}

#[test]
fn camera_inside_geometry_stays_finite() {
    assert_finite_hdr("cube_minus_sphere", &with_camera("cube_minus_sphere", [0.8, 0.8, 0.8], [0.0, 0.0, 0.0]), "inside the cube");
    assert_finite_hdr("menger", &with_camera("menger", [1.5, 1.5, 1.5], [0.0, 0.0, 5.0]), "inside the sponge");
    assert_finite_hdr("mandelbulb", &with_camera("mandelbulb", [0.0, 0.0, 0.1], [0.0, 0.0, 2.0]), "inside the bulb");
}

#[test]
fn coordinates_of_ten_thousand_stay_finite() {
    assert_finite_hdr("lattice", &with_camera("lattice", [1e4 + 2.0, 1e4 + 2.0, 1e4], [1e4 + 2.5, 1e4 + 2.3, 1e4 + 4.0]), "lattice at 1e4");
    assert_finite_hdr("menger", &with_camera("menger", [1e4, 1e4, 1e4], [1e4, 1e4, 1e4 + 1.0]), "menger at 1e4");
    assert_finite_hdr("metaballs", &with_camera("metaballs", [0.0, 1e4, 0.0], [0.0, 0.0, 0.1]), "metaballs from 1e4 away");
}

#[test]
fn radius_zero_and_smooth_radius_zero_stay_finite() {
    let cms = catalog().get("cube_minus_sphere").unwrap();
    let mut f = raybeat_lab::render::synthetic::synthetic_frame(2.0);
    let ov: BTreeMap<String, f32> = [("radius".to_string(), 0.0), ("smooth".to_string(), 0.0)].into();
    Rig::for_scene(cms).resolve(&mut f, &ov);
    assert_eq!((f.params["radius"], f.params["smooth"]), (0.0, 0.0));
    assert_finite_hdr("cube_minus_sphere", &f, "radius 0, k 0");
    let mb = catalog().get("metaballs").unwrap();
    let mut f = raybeat_lab::render::synthetic::synthetic_frame(2.0);
    let ov: BTreeMap<String, f32> = [("size".to_string(), 0.0), ("blend".to_string(), 0.0)].into();
    Rig::for_scene(mb).resolve(&mut f, &ov);
    assert_finite_hdr("metaballs", &f, "radius 0, k 0");
}

#[test]
fn every_scene_at_its_parameter_extremes_stays_finite() {
    for def in &catalog().scenes {
        for at in [0.0, 1.0] {
            assert_finite_hdr(&def.name, &frame_with_params(def, 5.0, Some(at)), if at == 0.0 { "params at min" } else { "params at max" });
        }
    }
}
