//! The Verilator model against the bit-exact software model, and the service around it.
//! Needs `verilator` (Debian package); models are built once into target/fpga-sim
//! (quick C++ builds, shared with `make -C rtl test`).

use raybeat_fpga::float::FP27;
use raybeat_fpga::gpu::{records, render_fp, stats_line};
use raybeat_fpga::latency;
use raybeat_fpga::model::{build, default_cache_dir, Harness, ModelSpec};
use raybeat_fpga::registers::{look_at, Registers};
use raybeat_fpga::sdf::FpgaScene;
use raybeat_fpga::FpgaService;
use raybeat_core::Error;

fn quick(scene: FpgaScene, cores: u32) -> ModelSpec {
    ModelSpec { scene, cores, frac: 18, quick_build: true }
}

fn camera(scene: FpgaScene, eye: [f32; 3], w: u32, h: u32) -> Registers {
    let mut r = Registers::source_camera(scene, w, h);
    r.eye = eye;
    r.look_at = look_at(eye, [0.0; 3], [0.0, 1.0, 0.0]).unwrap();
    r.zplane = h as f32 * 0.8;
    r
}

#[test]
fn verilator_frames_match_the_software_model_pixel_for_pixel_and_cycle_for_cycle() {
    // a different camera and size from the committed vectors, so both paths are exercised
    for (scene, eye) in [(FpgaScene::Box, [2.0f32, 2.5, -3.0]), (FpgaScene::Crosses, [1.0, -3.0, -6.0])] {
        let exe = build(quick(scene, 4), &default_cache_dir()).expect("build the Verilator model (is verilator installed?)");
        let mut h = Harness::spawn(&exe).unwrap();
        let bits = camera(scene, eye, 36, 20).bits(FP27);
        let dir = tempfile::tempdir().unwrap();
        let rec = dir.path().join("px.txt");
        let sim = h.render(&bits, Some(rec.as_path())).unwrap();
        let model = render_fp(scene, &bits, 4);
        let got = std::fs::read_to_string(&rec).unwrap();
        let want = records(&model);
        assert_eq!(got.lines().count(), 36 * 20);
        for (i, (g, w)) in got.lines().zip(want.lines()).enumerate() {
            assert_eq!(g, w, "{} pixel {i} (x y status iter depth rgb)", scene.name());
        }
        let line = format!("{} {} {} {} {} {} {}", sim.width, sim.height, sim.cycles, sim.reentries, sim.iter_sum, sim.hits, sim.trip);
        assert_eq!(line, stats_line(&model), "{} statistics", scene.name());
        assert_eq!(sim.rgb, model.rgb());
        assert!(model.hits > 0 && model.hits < 36 * 20, "the camera sees both the shape and the background");
        assert!(sim.reentries > 0, "some pixels needed more than one trip");
    }
}

#[test]
fn rtl_trip_length_equals_the_latencies_the_model_derives() {
    let exe = build(quick(FpgaScene::Box, 4), &default_cache_dir()).unwrap();
    let mut h = Harness::spawn(&exe).unwrap();
    let f = h.render(&Registers::source_camera(FpgaScene::Box, 8, 6).bits(FP27), None).unwrap();
    assert_eq!(f.trip, latency::trip(FpgaScene::Box, 4));
}

#[test]
fn the_same_harness_renders_frames_of_different_sizes_back_to_back() {
    let exe = build(quick(FpgaScene::Box, 4), &default_cache_dir()).unwrap();
    let mut h = Harness::spawn(&exe).unwrap();
    for (w, ht) in [(16, 12), (30, 7), (16, 12)] {
        let bits = Registers::source_camera(FpgaScene::Box, w, ht).bits(FP27);
        let f = h.render(&bits, None).unwrap();
        assert_eq!((f.width, f.height), (w, ht));
        assert_eq!(f.rgb, render_fp(FpgaScene::Box, &bits, 4).rgb());
    }
}

#[tokio::test]
async fn a_killed_model_is_restarted_by_the_service() {
    let svc = std::sync::Arc::new(FpgaService::with_model(default_cache_dir(), 4, true));
    let regs = Registers::source_camera(FpgaScene::Box, 24, 18);
    let first = svc.render("box", &regs).await.unwrap();
    assert!(svc.kill_model("box").unwrap());
    // the frame in flight when the model died reports it; the service then starts a new one
    let mut recovered = None;
    for _ in 0..2 {
        match svc.render("box", &regs).await {
            Ok(f) => {
                recovered = Some(f);
                break;
            }
            Err(e) => assert!(matches!(e, Error::Unavailable(_)), "a crash is Unavailable, got {e}"),
        }
    }
    let again = recovered.expect("the service restarted the model");
    assert_eq!((again.rgb, again.cycles, again.reentries), (first.rgb, first.cycles, first.reentries));
}

#[tokio::test]
async fn bad_scene_and_bad_size_are_bad_input() {
    let svc = std::sync::Arc::new(FpgaService::with_model(default_cache_dir(), 4, true));
    let regs = Registers::source_camera(FpgaScene::Box, 24, 18);
    assert!(svc.render("teapot", &regs).await.unwrap_err().is_bad_input());
    let mut big = regs.clone();
    big.width = 1000;
    assert!(svc.render("box", &big).await.unwrap_err().is_bad_input());
    let mut nan = regs;
    nan.eye[0] = f32::NAN;
    assert!(svc.render("box", &nan).await.unwrap_err().is_bad_input());
}
