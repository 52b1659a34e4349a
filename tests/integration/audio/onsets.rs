//! Onsets: clicks are found within one onset hop of their true time at every sample rate,
//! exactly once each; the times do not depend on the frame rate; the causal latency is
//! within the documented bound; whitening finds soft notes between loud clicks.

use crate::support::signals as audio_support;

use audio_support::clicks;
use raybeat_core::audio::{onset_hop, OnsetConfig};
use raybeat_lab::score::onset_f;
use raybeat_core::audio::{run_analyzer, demo_song, Analyzer, AnalyzerConfig};

/// Irregular click times (no tempo to lean on), 150-700 ms apart.
fn click_times() -> Vec<f64> {
    let gaps = [0.31, 0.52, 0.15, 0.7, 0.22, 0.43, 0.6, 0.18, 0.35, 0.5, 0.27, 0.65];
    let mut t = 0.4;
    let mut v = Vec::new();
    for g in gaps.iter().cycle().take(30) {
        v.push(t);
        t += g;
    }
    v
}

#[test]
fn clicks_give_one_onset_each_within_one_hop_at_every_sample_rate() {
    let truth = click_times();
    for sr in [8_000u32, 22_050, 44_100, 48_000, 96_000] {
        let secs = truth.last().unwrap() + 1.0;
        let s = run_analyzer(&clicks(sr, secs, &truth, 0.5), &AnalyzerConfig::default(), &mut |_| {}).unwrap();
        let hop_s = onset_hop(sr, OnsetConfig::default().hops_per_window) as f64 / sr as f64;
        let errs: Vec<f64> = s.onsets.iter().zip(&truth).map(|(o, t)| o - t).collect();
        println!("{sr} Hz: {} onsets, mean error {:.2} ms", s.onsets.len(), errs.iter().sum::<f64>() / errs.len().max(1) as f64 * 1e3);
        assert_eq!(s.onsets.len(), truth.len(), "{sr} Hz: {:?}", s.onsets);
        for (o, t) in s.onsets.iter().zip(&truth) {
            assert!((o - t).abs() <= hop_s, "{sr} Hz: onset {o:.4} for click {t:.4} (hop {hop_s:.4})");
        }
    }
}

#[test]
fn onset_times_do_not_depend_on_the_frame_rate() {
    let truth = click_times();
    let a = clicks(44_100, 12.0, &truth, 0.5);
    let at = |fps| run_analyzer(&a, &AnalyzerConfig { fps, ..Default::default() }, &mut |_| {}).unwrap().onsets;
    assert_eq!(at(30.0), at(120.0));
}

#[test]
fn quiet_clicks_at_minus_40_db_are_still_found() {
    let truth = click_times();
    let s = run_analyzer(&clicks(44_100, 12.0, &truth, 0.01), &AnalyzerConfig::default(), &mut |_| {}).unwrap();
    assert!(onset_f(&truth, &s.onsets).f_measure > 0.95, "{:?}", s.onsets);
}

/// Causal path: each onset's delay = end time of the first frame that reports it minus the
/// true time. The detector itself confirms an onset `latency_s()` after it; frames add up to
/// one frame period. Measured values are printed (docs/analysis.md quotes them).
#[test]
fn causal_onset_reports_arrive_within_detection_latency_plus_one_frame() {
    let truth = click_times();
    let a = clicks(44_100, 12.0, &truth, 0.5);
    for fps in [60.0f32, 120.0] {
        let mut an = Analyzer::new(44_100, 1, AnalyzerConfig { fps, ..Default::default() }).unwrap();
        let lat = an.latency_s();
        let mut delays = Vec::new();
        for chunk in a.interleaved.chunks(128) {
            for f in an.push(chunk) {
                let frame_end = f.time + 1.0 / fps as f64;
                for o in &f.onset_times {
                    let t = truth.iter().cloned().min_by(|x, y| (x - o).abs().total_cmp(&(y - o).abs())).unwrap();
                    delays.push(frame_end - t);
                }
            }
        }
        delays.sort_by(|x, y| x.total_cmp(y));
        let (med, max) = (delays[delays.len() / 2], *delays.last().unwrap());
        println!("fps {fps}: detection latency {:.1} ms, report delay median {:.1} ms, max {:.1} ms", lat * 1e3, med * 1e3, max * 1e3);
        assert!(lat < 0.025, "detection latency {lat}");
        assert!(max <= lat + 1.0 / fps as f64 + 0.006, "max report delay {max}");
    }
}

#[test]
fn demo_song_onsets_score_above_0_9() {
    let d = demo_song();
    let s = run_analyzer(&d.audio, &AnalyzerConfig::default(), &mut |_| {}).unwrap();
    let p = onset_f(&d.onsets, &s.onsets);
    println!("demo onsets: {p:?}");
    assert!(p.f_measure > 0.9, "{p:?}");
}

/// Soft pitched notes (harmonics 1-5 of 200-800 Hz, 5 ms attack, 0.12 s decay) at `amp`,
/// each 110-190 ms after one of the loud (0.5) clicks of [`click_times`]. Returns the audio,
/// the note times and all true onset times.
fn soft_notes_between_loud_clicks(sr: u32, amp: f32) -> (raybeat_core::audio::DecodedAudio, Vec<f64>, Vec<f64>) {
    let clicks_at = click_times();
    let secs = clicks_at.last().unwrap() + 1.0;
    let mut audio = clicks(sr, secs, &clicks_at, 0.5);
    let mut notes = Vec::new();
    for (i, w) in clicks_at.windows(2).enumerate() {
        let t = w[0] + 0.11 + 0.02 * (i % 5) as f64;
        if w[1] - t < 0.1 {
            continue;
        }
        notes.push(t);
        let f0 = 200.0 * 2f64.powf((i * 7 % 24) as f64 / 12.0);
        let start = (t * sr as f64).round() as usize;
        for (j, x) in audio.interleaved[start..].iter_mut().take((0.5 * sr as f64) as usize).enumerate() {
            let s = j as f64 / sr as f64;
            // 5 ms attack, 0.12 s decay, and a 20 ms fade before the note is cut at 0.5 s: a
            // tone cut off mid-wave is a click (1.5% of the note's level at the cut), which a
            // detector rightly reports.
            let env = (s / 0.005).min(1.0) * (-s / 0.12).exp() * ((0.5 - s) / 0.02).clamp(0.0, 1.0);
            let tone: f64 = (1..=5).map(|h| (std::f64::consts::TAU * f0 * h as f64 * s).sin() / h as f64).sum();
            *x += amp * (env * tone) as f32;
        }
    }
    let mut truth = clicks_at;
    truth.extend(&notes);
    truth.sort_by(f64::total_cmp);
    (audio, notes, truth)
}

/// Whitening (`onset.whiten_s`) lets notes 34-44 dB below the clicks rise as far as the
/// clicks do in their own bins; the plain log flux loses them in the mean over all bins.
/// Louder notes are found either way, with no false onsets. (With the fixed threshold floor
/// of 0.05 the plain flux lost the notes from 38 dB down; since the floor follows the flux's
/// own level, tuning round 3, it keeps them to 38 dB and loses them at 44.)
#[test]
fn whitening_finds_soft_notes_between_loud_clicks() {
    let run = |amp: f32, whiten_s: f32| {
        let (audio, notes, truth) = soft_notes_between_loud_clicks(44_100, amp);
        let mut cfg = AnalyzerConfig::default();
        cfg.onset.whiten_s = whiten_s;
        let s = run_analyzer(&audio, &cfg, &mut |_| {}).unwrap();
        let found = notes.iter().filter(|t| s.onsets.iter().any(|o| (o - *t).abs() < 0.025)).count();
        let extra: Vec<f64> = s.onsets.iter().copied().filter(|o| !truth.iter().any(|t| (o - t).abs() < 0.05)).collect();
        if !extra.is_empty() {
            println!("notes at {amp}, whiten_s {whiten_s}: onsets with no click or note within 50 ms: {extra:.3?}");
        }
        (found, notes.len(), onset_f(&truth, &s.onsets).precision)
    };
    for amp in [0.1f32, 0.03, 0.01, 0.006, 0.003] {
        let (white, plain) = (run(amp, 3.0), run(amp, 0.0));
        println!("notes at {amp} (clicks 0.5): whitened finds {} of {} (precision {:.3}), plain {} (precision {:.3})", white.0, white.1, white.2, plain.0, plain.2);
        assert_eq!(white.2, 1.0, "whitened: false onsets at {amp}");
        let share = white.0 as f64 / white.1 as f64;
        if amp >= 0.03 {
            assert!(share >= 0.9, "whitened, notes at {amp}: {share}");
        } else {
            assert!(share >= 0.6, "whitened, notes at {amp}: {share}");
        }
        if amp == 0.003 {
            assert!(plain.0 * 2 < white.0, "plain finds {} of the notes at {amp}, whitened {}", plain.0, white.0);
        }
    }
}
