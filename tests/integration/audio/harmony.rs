//! The harmonic-change check on octave doubling (`audio::harmony`): where the onsets are an
//! even eighth-note pulse (so the tempo estimator doubles the tempo) but the chords change
//! only on the quarter notes, the beat clock follows the quarter notes, on the chord changes.

use crate::support::signals as audio_support;

use audio_support::{beat_times, clicks};
use raybeat_lab::score::beat_f;
use raybeat_core::audio::{run_analyzer, AnalyzerConfig, DecodedAudio};

/// Clicks on every eighth note of 100 BPM (`on_amp` on the quarter notes, `off_amp` between
/// them), plus soft held tones whose pitch changes on every quarter note (crossfaded over
/// 10 ms, so the changes add little onset strength). Returns the audio and the quarter notes.
fn eighth_clicks_with_chord_changes_on_the_beat(sr: u32, secs: f64, start: f64, on_amp: f32, off_amp: f32) -> (DecodedAudio, Vec<f64>) {
    let quarters = beat_times(100.0, start, secs);
    let offbeats: Vec<f64> = quarters.iter().map(|t| t + 0.3).filter(|t| *t < secs - 0.05).collect();
    let mut audio = clicks(sr, secs, &quarters, on_amp);
    let off = clicks(sr, secs, &offbeats, off_amp);
    audio.interleaved.iter_mut().zip(&off.interleaved).for_each(|(a, b)| *a += b);
    let notes = [220.0f64, 293.66, 246.94, 329.63, 261.63, 196.0];
    let fade = 0.01;
    for (i, x) in audio.interleaved.iter_mut().enumerate() {
        let t = i as f64 / sr as f64;
        let k = (((t - start) / 0.6).floor().max(0.0)) as usize;
        let into = (t - start) - k as f64 * 0.6;
        let tone = |n: usize| (std::f64::consts::TAU * notes[n % notes.len()] * t).sin();
        let w = (into / fade).clamp(0.0, 1.0);
        let y = if k == 0 { tone(0) } else { w * tone(k) + (1.0 - w) * tone(k - 1) };
        *x += (0.15 * y) as f32;
    }
    (audio, quarters)
}

fn check(on_amp: f32, off_amp: f32) {
    let (audio, quarters) = eighth_clicks_with_chord_changes_on_the_beat(44_100, 30.0, 0.25, on_amp, off_amp);
    let on = run_analyzer(&audio, &AnalyzerConfig::default(), &mut |_| {}).unwrap();
    let mut cfg = AnalyzerConfig::default();
    cfg.harmony.enabled = false;
    let off = run_analyzer(&audio, &cfg, &mut |_| {}).unwrap();
    // the scored span: after the 10 s the estimator and the cue need to settle
    let late = |b: &[f64]| b.iter().copied().filter(|t| *t > 10.0).collect::<Vec<_>>();
    let truth = late(&quarters);
    let (f_on, f_off) = (beat_f(&truth, &late(&on.beats)), beat_f(&truth, &late(&off.beats)));
    println!("clicks {on_amp} on / {off_amp} off the beat: beat F against the chord changes: harmony on {f_on:.3} ({:.1} BPM), off {f_off:.3} ({:.1} BPM)", on.tempo_bpm, off.tempo_bpm);
    // without the cue the clock ticks every eighth (precision 1/2): the test can fail
    assert!((off.tempo_bpm - 200.0).abs() < 4.0, "harmony off: {} BPM, expected the doubled 200", off.tempo_bpm);
    assert!(f_off < 0.8, "harmony off: beat F {f_off}");
    assert!(f_on >= 0.95, "harmony on: beat F {f_on}");
    let last = on.frames.last().unwrap();
    assert!((last.beat.bpm - 100.0).abs() < 2.0, "frame tempo {} BPM", last.beat.bpm);
}

#[test]
fn chord_changes_on_the_quarter_notes_keep_an_even_eighth_pulse_at_the_quarter_tempo_and_phase() {
    check(0.5, 0.5);
}

/// As in music006, where the kick and bass push the off-beat eighth harder than the beat: the
/// onset profile alone would put the beat on the off-beat; the chord changes move it back.
#[test]
fn chord_changes_on_the_beat_win_over_louder_off_beat_clicks() {
    check(0.4, 0.6);
    // the onsets alone, at the right tempo (a lock turns the harmonic cue off), pick the off-beat
    let (audio, quarters) = eighth_clicks_with_chord_changes_on_the_beat(44_100, 30.0, 0.25, 0.4, 0.6);
    let cfg = AnalyzerConfig { lock_bpm: Some(100.0), ..AnalyzerConfig::default() };
    let locked = run_analyzer(&audio, &cfg, &mut |_| {}).unwrap();
    let late: Vec<f64> = locked.beats.iter().copied().filter(|t| *t > 10.0).collect();
    let truth: Vec<f64> = quarters.into_iter().filter(|t| *t > 10.0).collect();
    let f = beat_f(&truth, &late);
    assert!(f < 0.1, "locked at 100 BPM, onsets only: beat F {f} against the chord changes");
}
