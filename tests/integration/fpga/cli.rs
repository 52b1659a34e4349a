//! `raybeat fpga render` end to end through the binary (software model, no Verilator
//! needed): a song's frame drives the registers, the camera frames the scene, bad input is
//! one line with exit code 2.

use raybeat_render::png::read_png;
use std::process::{Command, Output};

fn raybeat(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raybeat")).args(args).output().unwrap()
}

/// Renders `scene` at `time` of the demo song; returns the RGBA pixels.
fn demo_frame(dir: &std::path::Path, scene: &str, time: &str) -> Vec<u8> {
    let out = dir.join(format!("{scene}-{time}.png"));
    let o = raybeat(&["fpga", "render", "--scene", scene, "--demo", "--time", time, "--software", "--size", "96x72", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("cycles"), "the cycle count is printed");
    let (w, h, rgba) = read_png(&out).unwrap();
    assert_eq!((w, h), (96, 72));
    rgba
}

fn lit(rgba: &[u8]) -> usize {
    rgba.chunks(4).filter(|p| p[0] as u32 + p[1] as u32 + p[2] as u32 > 0).count()
}

/// Regression: `--demo` answered "not merged yet" although the README shows it.
#[test]
fn the_demo_song_drives_every_scene_and_each_shows_its_geometry() {
    let dir = tempfile::tempdir().unwrap();
    for scene in raybeat_fpga::sdf::FpgaScene::ALL.map(|s| s.name()) {
        let px = demo_frame(dir.path(), scene, "20");
        // the scene is in view: a visible share of the pixels hit something
        assert!(lit(&px) > 96 * 72 / 50, "{scene}: only {} lit pixels", lit(&px));
    }
}

#[test]
fn later_song_time_moves_the_camera() {
    let dir = tempfile::tempdir().unwrap();
    assert_ne!(demo_frame(dir.path(), "box", "10"), demo_frame(dir.path(), "box", "14"));
}

#[test]
fn a_missing_song_is_bad_input_naming_the_file() {
    let o = raybeat(&["fpga", "render", "--scene", "box", "--song", "/no/such/song.wav", "--software", "--out", "/tmp/x.png"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("/no/such/song.wav") && err.lines().count() == 1, "{err}");
}
