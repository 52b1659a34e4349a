//! `raybeat analyze` end to end through the binary: the JSON the issue names, the frame
//! file, and one-line errors with exit code 2 for bad files, settings and ground truth.

use std::process::{Command, Output};

fn raybeat(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raybeat")).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn analyze_demo_json_has_the_documented_fields_and_frames_file_has_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames.jsonl");
    let o = raybeat(&["analyze", "--demo", "--json", "--fps", "30", "--frames", frames.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let dur = v["duration_s"].as_f64().unwrap();
    assert!((60.0..=90.0).contains(&dur), "demo duration {dur}");
    assert_eq!(v["sample_rate"].as_u64(), Some(44100));
    let bpm = v["tempo_bpm"].as_f64().unwrap();
    assert!((110.0..=150.0).contains(&bpm), "tempo {bpm}");
    let beats = v["beats"].as_array().unwrap();
    let downbeats = v["downbeats"].as_array().unwrap();
    assert!(beats.len() > 100 && !v["onsets"].as_array().unwrap().is_empty());
    assert!(!downbeats.is_empty() && downbeats.len() < beats.len());
    let text = std::fs::read_to_string(&frames).unwrap();
    let lines = text.lines().count() as u64;
    assert_eq!(lines, v["frames"].as_u64().unwrap());
    assert!((lines as f64 - dur * 30.0).abs() <= 2.0, "{lines} frames for {dur} s at 30 fps");
    // The frames are the streamed ones: past the mood tracker's first window each has a label.
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    let label = last["mood"]["label"].as_str().unwrap();
    assert!(["happy", "sad", "angry"].contains(&label), "mood of the last frame: {label}");
}

/// Exit code 2 and a single line on stderr that names `what`.
fn assert_bad_input(o: &Output, what: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {e}");
    assert_eq!(e.trim().lines().count(), 1, "one line: {e}");
    assert!(e.contains(what), "{e:?} should name {what}");
}

#[test]
fn missing_and_non_audio_files_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.wav");
    assert_bad_input(&raybeat(&["analyze", missing.to_str().unwrap()]), "nope.wav");
    let text = dir.path().join("notes.wav");
    std::fs::write(&text, "not audio at all").unwrap();
    assert_bad_input(&raybeat(&["analyze", text.to_str().unwrap()]), "notes.wav");
}

#[test]
fn bad_config_and_bad_truth_midi_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("cfg.json");
    std::fs::write(&cfg, r#"{"beat": {"decay": "fast"}}"#).unwrap();
    assert_bad_input(&raybeat(&["analyze", "--demo", "--config", cfg.to_str().unwrap()]), "cfg.json");
    std::fs::write(&cfg, r#"{"fft_size": 1000}"#).unwrap();
    let o = raybeat(&["analyze", "--demo", "--config", cfg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "a non-power-of-two FFT is refused: {}", stderr(&o));
    let mid = dir.path().join("song.mid");
    std::fs::write(&mid, "MThd but not really").unwrap();
    assert_bad_input(&raybeat(&["analyze", "--demo", "--truth-midi", mid.to_str().unwrap()]), "song.mid");
}
