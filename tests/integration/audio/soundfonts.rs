//! Soundfont invariance (issue 21): the same piece played by another instrument set must keep
//! its beats. The ten development songs (the 90-s cuts of real_music.rs) rendered with the
//! corpus's three soundfonts, TimGM6mb, MuseScore General and OPL3 FM
//! (scripts/analysis/render_songs.sh --soundfonts; FluidR3_GM stays reserved for the
//! held-out evaluation), scored against the same MIDI truth.
//!
//! What the issue asks: beat F within 0.05 across the three and the same tempo octave. The
//! held-out clip that started it was one of these songs under another soundfont tracked on
//! the off-beat (beat F 0.000, AMLt 0.96): a change of timbre flipped the phase choice.

use super::real_music::{rendered_songs_with, skip_or_fail};
use raybeat_core::audio::decode::decode_file;
use raybeat_core::audio::{run_analyzer, AnalyzerConfig};
use raybeat_lab::midi_truth::midi_truth;
use raybeat_lab::score::{beat_f, continuity};
use std::path::PathBuf;

/// The folders render_songs.sh --soundfonts renders into, after planetblupi/ (TimGM6mb).
const OTHER_SOUNDFONTS: [&str; 2] = ["musescore", "opl3"];

/// (song name, cut MIDI, [TimGM6mb wav, MuseScore wav, OPL3 wav]). The script checks for
/// the soundfonts and names the package that is missing.
fn songs_in_three_soundfonts() -> Result<Vec<(String, PathBuf, Vec<PathBuf>)>, String> {
    let songs = rendered_songs_with(&["--soundfonts"])?;
    let generated = crate::support::repo("tests/data/generated");
    Ok(songs
        .into_iter()
        .map(|(mid, wav)| {
            let name = mid.file_stem().unwrap().to_string_lossy().into_owned();
            let mut wavs = vec![wav];
            for sf in OTHER_SOUNDFONTS {
                wavs.push(generated.join(format!("planetblupi-{sf}")).join(format!("{name}.wav")));
            }
            (name, mid, wavs)
        })
        .collect())
}

/// One rendering's beat F, CMLt, AMLt and metrical level against the MIDI's tempo.
struct Scored {
    f: f64,
    cml_t: f64,
    aml_t: f64,
    level: Level,
}

/// The song tempo's metrical level: `Octave(k)` where it is within 4% of the MIDI's tempo
/// times 2^k (0 the notated beat, 1 twice it), `Other` for any other ratio (music008's 4:3).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Level {
    Octave(i32),
    Other,
}

fn level(estimated_bpm: f64, true_bpm: f64) -> Level {
    let r = (estimated_bpm / true_bpm).log2();
    let k = r.round();
    if (r - k).abs() < 1.04f64.log2() { Level::Octave(k as i32) } else { Level::Other }
}

#[test]
fn the_development_songs_keep_their_beats_under_three_soundfonts() {
    let songs = match songs_in_three_soundfonts() {
        Ok(s) => s,
        Err(why) => return skip_or_fail("soundfont invariance", why),
    };
    assert_eq!(songs.len(), 10);
    let cfg = AnalyzerConfig::default();
    println!("| song | beat F timgm6mb / musescore / opl3 | CMLt | AMLt | metrical level | beat F spread |");
    let mut within = Vec::new();
    let mut same_level = Vec::new();
    for (name, mid, wavs) in &songs {
        let truth = midi_truth(&std::fs::read(mid).unwrap(), 0.03).unwrap();
        let true_bpm = truth.tempi[0].1;
        let scored: Vec<Scored> = wavs
            .iter()
            .map(|w| {
                let s = run_analyzer(&decode_file(w).unwrap(), &cfg, &mut |_| {}).unwrap();
                let c = continuity(&truth.beats, &s.beats);
                Scored {
                    f: beat_f(&truth.beats, &s.beats),
                    cml_t: c.cml_t,
                    aml_t: c.aml_t,
                    level: level(s.tempo_bpm as f64, true_bpm),
                }
            })
            .collect();
        let fs: Vec<f64> = scored.iter().map(|s| s.f).collect();
        let spread = fs.iter().cloned().fold(f64::MIN, f64::max) - fs.iter().cloned().fold(f64::MAX, f64::min);
        let join = |v: Vec<String>| v.join(" / ");
        println!(
            "| {name} | {} | {} | {} | {} | {spread:.3} |",
            join(scored.iter().map(|s| format!("{:.3}", s.f)).collect()),
            join(scored.iter().map(|s| format!("{:.2}", s.cml_t)).collect()),
            join(scored.iter().map(|s| format!("{:.2}", s.aml_t)).collect()),
            join(scored.iter().map(|s| match s.level { Level::Octave(k) => k.to_string(), Level::Other => "other".into() }).collect()),
        );
        if spread <= 0.05 {
            within.push(name.clone());
        }
        if scored.iter().all(|s| s.level == scored[0].level) {
            same_level.push(name.clone());
        }
    }
    println!("beat F within 0.05 across the soundfonts: {}/10 {within:?}", within.len());
    println!("same metrical level across the soundfonts: {}/10 {same_level:?}", same_level.len());
    // The target is all ten on both counts; this version holds 5 and 8 (session 23,
    // this test's first run). The failures are the tracker's, not the renderings': music004
    // with MuseScore General sits a sixteenth early on every beat (its bass and kick push
    // the beat by a sixteenth and MuseScore's slap bass is the loudest part there: beat F
    // 0.000, onsets 0.99), music006 goes to the eighth-note level with MuseScore and OPL3,
    // music008 to the 4:3 level (128 BPM) with MuseScore, and music002 and music009 with
    // OPL3 lose the phase in stretches. The floors pin this version: a regression fails,
    // and so does a fix that moves one song while breaking another.
    assert!(within.len() >= 5, "beat F within 0.05 on only {} songs: {within:?}", within.len());
    assert!(same_level.len() >= 8, "same metrical level on only {} songs: {same_level:?}", same_level.len());
}
