//! Real recordings with exact ground truth (see docs/analysis.md):
//! * the ten Debian `planetblupi-music-midi` songs rendered by fluidsynth with the
//!   TimGM6mb soundfont; beats and note onsets come from the MIDI files (midly);
//! * the CC0 Amen break from npm `supersonic-scsynth-samples`, tiled: 4 beats per 1.753311 s.
//!
//! Renders are cached under tests/data/generated/. When fluidsynth, the soundfont, the MIDI
//! package or the npm sample is missing, the test prints why and skips (the project's test
//! command installs all of them, so CI runs these).


use raybeat_core::audio::decode::decode_file;
use raybeat_lab::midi_truth::midi_truth;
use raybeat_lab::score::{beat_f, continuity, onset_f};
use raybeat_core::audio::{run_analyzer, AnalyzerConfig, DecodedAudio};
use std::path::{Path, PathBuf};
use std::process::Command;

const MIDI_DIR: &str = "/usr/share/planetblupi/music";
const SOUNDFONT: &str = "/usr/share/sounds/sf2/TimGM6mb.sf2";

fn generated() -> PathBuf {
    crate::support::repo("tests/data/generated")
}

fn have_fluidsynth() -> bool {
    Command::new("fluidsynth").arg("--version").output().map(|o| o.status.success()).unwrap_or(false)
}

/// The songs cut to their first 90 s and rendered by scripts/analysis/render_songs.sh
/// (about a minute on two cores; cached): (cut MIDI, wav) pairs.
pub(crate) fn rendered_songs() -> Result<Vec<(PathBuf, PathBuf)>, String> {
    rendered_songs_with(&[])
}

/// [`rendered_songs`], with `flags` passed to render_songs.sh (`--soundfonts` also renders
/// the songs with the corpus's other soundfonts).
pub(crate) fn rendered_songs_with(flags: &[&str]) -> Result<Vec<(PathBuf, PathBuf)>, String> {
    if !Path::new(MIDI_DIR).is_dir() {
        return Err(format!("{MIDI_DIR} missing (apt-get install planetblupi-music-midi)"));
    }
    if !Path::new(SOUNDFONT).is_file() || !have_fluidsynth() {
        return Err("fluidsynth or TimGM6mb.sf2 missing (apt-get install fluidsynth timgm6mb-soundfont)".into());
    }
    // Several tests ask for the songs at once (real_music, monotonic): one render at a time,
    // or two scripts write the same temporary files.
    static ONE_RENDER: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = ONE_RENDER.lock().unwrap_or_else(|e| e.into_inner());
    let script = crate::support::repo("scripts/analysis/render_songs.sh");
    let out = Command::new("bash").arg(&script).args(flags).output().map_err(|e| format!("cannot run {}: {e}", script.display()))?;
    if !out.status.success() {
        return Err(format!("render_songs.sh {} failed: {}", flags.join(" "), String::from_utf8_lossy(&out.stderr).trim()));
    }
    let dir = generated().join("planetblupi");
    let mut pairs: Vec<(PathBuf, PathBuf)> = std::fs::read_dir(&dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mid"))
        .map(|m| {
            let w = m.with_extension("wav");
            (m, w)
        })
        .collect();
    pairs.sort();
    Ok(pairs)
}

/// Skips (with the reason printed) unless RAYBEAT_REQUIRE_MUSIC=1, which scripts/test.sh
/// sets because it installs every tool: there a missing tool is a failure, not a skip.
pub(crate) fn skip_or_fail(what: &str, why: String) {
    if std::env::var("RAYBEAT_REQUIRE_MUSIC").is_ok_and(|v| v == "1") {
        panic!("{what}: {why}");
    }
    println!("SKIPPED {what}: {why}");
}

#[test]
fn rendered_midi_songs_score_against_their_midi_ground_truth() {
    let songs = match rendered_songs() {
        Ok(s) => s,
        Err(why) => return skip_or_fail("rendered_midi_songs", why),
    };
    assert_eq!(songs.len(), 10, "planetblupi-music-midi ships 10 songs");
    let cfg = AnalyzerConfig::default();
    let mut beat_fs = Vec::new();
    let mut onset_fs = Vec::new();
    let mut amlts = Vec::new();
    let mut downbeat_fs = Vec::new();
    println!("| song | MIDI BPM | est BPM | beat F | CMLt | AMLt | downbeat F | onset F |");
    for (mid, wav) in &songs {
        let truth = midi_truth(&std::fs::read(mid).unwrap(), 0.03).unwrap();
        let audio = decode_file(wav).unwrap();
        let s = run_analyzer(&audio, &cfg, &mut |_| {}).unwrap();
        let bf = beat_f(&truth.beats, &s.beats);
        let c = continuity(&truth.beats, &s.beats);
        let of = onset_f(&truth.onsets, &s.onsets).f_measure;
        let df = beat_f(&truth.downbeats, &s.downbeats);
        println!(
            "| {} | {:.1} | {:.1} | {bf:.3} | {:.3} | {:.3} | {df:.3} | {of:.3} |",
            mid.file_stem().unwrap().to_string_lossy(),
            truth.tempi[0].1,
            s.tempo_bpm,
            c.cml_t,
            c.aml_t
        );
        downbeat_fs.push(df);
        assert!(s.frames.iter().all(|f| f.all_finite()));
        beat_fs.push(bf);
        onset_fs.push(of);
        amlts.push(c.aml_t);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let at_target = beat_fs.iter().filter(|f| **f >= 0.95).count();
    println!(
        "beat F >= 0.95 on {at_target}/10 songs, mean beat F {:.3}, mean AMLt {:.3}, mean onset F {:.3}",
        mean(&beat_fs),
        mean(&amlts),
        mean(&onset_fs)
    );
    // The onset target (>= 0.85) holds on the mean. Beat F >= 0.95 holds on 9 of the
    // 10 songs (0.976-1.000): 8 since the beat list ends with the music, and music006 since
    // the harmonic check on the octave doubling (0.662 -> 0.976: its kick and bass sit on the
    // notated off-beats, its chords change on the beats). music008 (0.562) is still tracked
    // at twice its tempo in stretches (docs/analysis.md, "Harmonic change"). AMLt accepts
    // double tempo and off-beat phase: music008 (kick on the sixteenths) fails it. The floors
    // pin this version; a regression fails.
    assert!(mean(&onset_fs) >= 0.85, "mean onset F {}", mean(&onset_fs));
    assert!(at_target >= 9, "beat F >= 0.95 on only {at_target} songs: {beat_fs:?}");
    // Downbeats: counting bars from the first tracked beat (the first version) scored a mean
    // downbeat F of 0.10 here; the whole-spectrum change at the bar line 0.45-0.64; the
    // chroma change with the low accent and the 2/3/4 metre choice (audio/downbeat.rs,
    // session 19) 0.763. Pinned below that.
    println!("mean downbeat F {:.3}", mean(&downbeat_fs));
    assert!(mean(&downbeat_fs) >= 0.7, "mean downbeat F {}", mean(&downbeat_fs));
    let aml_ok = amlts.iter().filter(|a| **a >= 0.9).count();
    assert!(aml_ok >= 9, "AMLt >= 0.9 on only {aml_ok} songs: {amlts:?}");
}

fn amen() -> Result<DecodedAudio, String> {
    // package.json installs the samples at the root (scripts/setup.sh runs npm ci);
    // render_songs.sh may also have put them under tests/data/generated/npm.
    let rel = "node_modules/supersonic-scsynth-samples/samples/loop_amen.flac";
    let root = crate::support::repo(rel);
    let p = if root.is_file() { root } else { generated().join("npm").join(rel) };
    if !p.is_file() {
        return Err(format!("{} missing (run npm ci at the repository root)", p.display()));
    }
    decode_file(&p).map_err(|e| e.to_string())
}

#[test]
fn tiled_amen_break_gives_its_tempo_and_beats() {
    let a = match amen() {
        Ok(a) => a,
        Err(why) => return skip_or_fail("amen", why),
    };
    // The loop is exactly 4 beats long; tile it 20 times.
    let loop_s = a.duration_s();
    assert!((loop_s - 1.753311).abs() < 0.002, "loop length {loop_s}");
    let mut interleaved = Vec::new();
    for _ in 0..20 {
        interleaved.extend_from_slice(&a.interleaved);
    }
    let tiled = DecodedAudio { interleaved, ..a.clone() };
    let beat = loop_s / 4.0;
    let truth: Vec<f64> = (0..80).map(|i| i as f64 * beat).collect();
    let s = run_analyzer(&tiled, &AnalyzerConfig::default(), &mut |_| {}).unwrap();
    let bpm = 60.0 / beat;
    let f = beat_f(&truth, &s.beats);
    let c = continuity(&truth, &s.beats);
    println!("amen: true {bpm:.2} BPM, estimated {:.2}, beat F {f:.3}, CMLt {:.3}", s.tempo_bpm, c.cml_t);
    assert!(((s.tempo_bpm as f64 - bpm) / bpm).abs() < 0.02);
    assert!(f >= 0.95, "amen beat F {f}");
}
