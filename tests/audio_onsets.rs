//! Onsets: clicks are found within one onset hop of their true time at every sample rate,
//! exactly once each; the times do not depend on the frame rate; the causal latency is
//! within the documented bound.

mod audio_support;

use audio_support::clicks;
use raybeat::audio::onset::onset_hop;
use raybeat::audio::score::onset_f;
use raybeat::audio::{analyze, demo_song, Analyzer, AnalyzerConfig};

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
        let s = analyze(&clicks(sr, secs, &truth, 0.5), &AnalyzerConfig::default(), &mut |_| {}).unwrap();
        let hop_s = onset_hop(sr) as f64 / sr as f64;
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
    let at = |fps| analyze(&a, &AnalyzerConfig { fps, ..Default::default() }, &mut |_| {}).unwrap().onsets;
    assert_eq!(at(30.0), at(120.0));
}

#[test]
fn quiet_clicks_at_minus_40_db_are_still_found() {
    let truth = click_times();
    let s = analyze(&clicks(44_100, 12.0, &truth, 0.01), &AnalyzerConfig::default(), &mut |_| {}).unwrap();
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
    let s = analyze(&d.audio, &AnalyzerConfig::default(), &mut |_| {}).unwrap();
    let p = onset_f(&d.onsets, &s.onsets);
    println!("demo onsets: {p:?}");
    assert!(p.f_measure > 0.9, "{p:?}");
}
