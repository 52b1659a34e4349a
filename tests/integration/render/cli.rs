//! `raybeat scenes` and `raybeat render` end to end through the binary: a PNG frame, a
//! PNG sequence, an mp4 with audio via ffmpeg, and clear errors (exit 2 for bad input, a
//! named missing ffmpeg).

use std::path::Path;
use std::process::{Command, Output};

fn raybeat(args: &[&str], envs: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_raybeat"));
    c.args(args).env("NODEVICE_SELECT", "1");
    for (k, v) in envs {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// True when the run failed only because there is no adapter (then the test says so).
fn no_adapter(o: &Output) -> bool {
    let e = stderr(o);
    if !o.status.success() && e.contains("adapter") && std::env::var("RAYBEAT_REQUIRE_GPU").as_deref() != Ok("1") {
        eprintln!("SKIPPED: {e}");
        return true;
    }
    false
}

#[test]
fn scenes_lists_every_catalog_scene_with_its_parameters() {
    let o = raybeat(&["scenes"], &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for s in &raybeat_core::scene::catalog().scenes {
        assert!(out.contains(&s.name), "{} missing", s.name);
        for p in &s.params {
            assert!(out.contains(&p.name), "{}.{} missing", s.name, p.name);
        }
    }
    let j = raybeat(&["scenes", "--json"], &[]);
    let parsed: raybeat_core::scene::Catalog = serde_json::from_slice(&j.stdout).unwrap();
    assert_eq!(&parsed, raybeat_core::scene::catalog());
}

#[test]
fn render_writes_one_png_frame_of_the_requested_size() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frame.png");
    let o = raybeat(&["render", "--scene", "metaballs", "--time", "1.5", "--size", "64x36", "--out", out.to_str().unwrap()], &[]);
    if no_adapter(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (64, 36));
}

/// `--quality` and `--aa` reach the shaders: the fast level with 4 AA samples draws another
/// frame than the defaults (fewer shadow steps, AO taps, reflections; supersampled edges).
#[test]
fn render_quality_and_aa_change_the_frame() {
    let dir = tempfile::tempdir().unwrap();
    let png = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["render", "--scene", "lattice", "--time", "1.5", "--size", "64x36", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = raybeat(&args, &[]);
        (o, out)
    };
    let (o, plain) = png("default.png", &[]);
    if no_adapter(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let (o, fast) = png("fast.png", &["--quality", "fast", "--aa", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (image::open(&plain).unwrap().to_rgba8(), image::open(&fast).unwrap().to_rgba8());
    assert_eq!(a.dimensions(), b.dimensions());
    let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(differing > 0, "--quality fast --aa 4 drew the default frame");
}

#[test]
fn render_writes_a_png_sequence_into_a_directory() {
    let dir = tempfile::tempdir().unwrap();
    let seq = format!("{}/seq/", dir.path().display());
    let o = raybeat(&["render", "--scene", "lattice", "--size", "32x18", "--fps", "10", "--duration", "0.3", "--out", &seq], &[]);
    if no_adapter(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let n = std::fs::read_dir(Path::new(&seq)).unwrap().count();
    assert_eq!(n, 3);
    assert!(Path::new(&seq).join("frame_000002.png").exists());
}

#[test]
fn render_mp4_muxes_the_demo_song_audio_through_ffmpeg() {
    if Command::new("ffmpeg").arg("-version").output().is_err() {
        eprintln!("SKIPPED: ffmpeg not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v.mp4");
    let o = raybeat(&["render", "--scene", "synthwave", "--demo", "--size", "64x36", "--fps", "10", "--duration", "1.0", "--out", out.to_str().unwrap()], &[]);
    if no_adapter(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-show_entries", "stream=codec_type,nb_frames", "-of", "csv=p=0"])
        .arg(&out)
        .output();
    if let Ok(p) = probe {
        let s = String::from_utf8_lossy(&p.stdout);
        assert!(s.contains("video,10"), "ffprobe: {s}");
        assert!(s.contains("audio"), "no audio stream: {s}");
    }
}

#[test]
fn missing_ffmpeg_is_reported_by_name_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v.mp4");
    let o = raybeat(&["render", "--duration", "0.1", "--out", out.to_str().unwrap()], &[("RAYBEAT_FFMPEG", "/nonexistent/ffmpeg")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("install the Debian package ffmpeg"), "{}", stderr(&o));
}

#[test]
fn bad_render_arguments_exit_with_code_2_and_say_why() {
    let cases: [(&[&str], &str); 7] = [
        (&["render", "--scene", "nope", "--out", "x.png"], "unknown scene"),
        (&["render", "--quality", "nope", "--out", "x.png"], "--quality"),
        (&["render", "--aa", "0", "--out", "x.png"], "--aa"),
        (&["render", "--size", "12", "--out", "x.png"], "--size"),
        (&["render", "--size", "0x10", "--out", "x.png"], "--size"),
        (&["render", "--out", "x.gif"], "--out"),
        (&["render", "--param", "glow", "--out", "x.png"], "--param"),
    ];
    for (args, needle) in cases {
        let o = raybeat(args, &[]);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

/// Best normalised correlation of `clip` against `song` starting within `max_lag` samples of `at`.
fn best_correlation(clip: &[f32], song: &[f32], at: usize, max_lag: usize) -> f64 {
    let energy = |x: &[f32]| x.iter().map(|v| (*v as f64).powi(2)).sum::<f64>().sqrt();
    let ec = energy(clip);
    (at.saturating_sub(max_lag)..at + max_lag)
        .step_by(2)
        .filter(|s| s + clip.len() <= song.len())
        .map(|s| {
            let part = &song[s..s + clip.len()];
            let dot: f64 = clip.iter().zip(part).map(|(a, b)| *a as f64 * *b as f64).sum();
            dot / (ec * energy(part)).max(1e-12)
        })
        .fold(f64::MIN, f64::max)
}

#[test]
fn a_clip_from_the_middle_of_a_song_carries_the_sound_of_its_own_interval() {
    if Command::new("ffmpeg").arg("-version").output().is_err() {
        eprintln!("SKIPPED: ffmpeg not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("clip.mp4");
    let o = raybeat(&["render", "--scene", "synthwave", "--demo", "--size", "32x18", "--fps", "10", "--start", "40", "--duration", "1.5", "--out", out.to_str().unwrap()], &[]);
    if no_adapter(&o) {
        return;
    }
    assert!(o.status.success(), "{}", stderr(&o));
    // The clip's sound, as mono 44.1 kHz f32.
    let pcm = Command::new("ffmpeg").args(["-v", "error", "-i"]).arg(&out).args(["-ac", "1", "-ar", "44100", "-f", "f32le", "-"]).output().unwrap();
    assert!(pcm.status.success());
    let clip: Vec<f32> = pcm.stdout.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    assert!(clip.len() > 44_100, "{} samples of sound", clip.len());
    let song = raybeat_core::audio::demo_song().audio.mono();
    // Half a second from 0.2 s into the clip (past the AAC encoder's priming).
    let piece = &clip[8_820..8_820 + 22_050];
    let at_40 = best_correlation(piece, &song, (40.2 * 44_100.0) as usize, 4_096);
    let at_0 = best_correlation(piece, &song, (0.2 * 44_100.0) as usize, 4_096);
    assert!(at_40 > 0.9, "the clip does not sound like the song at 40 s (correlation {at_40:.3})");
    assert!(at_0 < 0.5, "the clip sounds like the song's beginning (correlation {at_0:.3})");
}
