//! The bar's length and start from the music (issue 21: downbeats across metres). A synthetic
//! piece with exact truth: a chord struck on every beat, a new chord and a louder bass root on
//! every bar's first beat, in 3/4 and in 4/4. The tracker must find the bar's length (the
//! frames' `bar_phase` then runs over 3 or 4 beats) and put the downbeats on the bar starts
//! once it has heard a few bars.

use raybeat_core::audio::{run_analyzer, AnalyzerConfig, DecodedAudio};
use raybeat_core::frame::ParamFrame;

const SR: u32 = 44_100;
const BPM: f64 = 120.0;

/// `secs` of a piece in `beats_per_bar`, bars of chords C F G Am; the first bar line is at
/// `offset` beats (so bar 1 does not start with the file).
fn piece(beats_per_bar: usize, offset: usize, secs: f64) -> (DecodedAudio, Vec<f64>) {
    let n = (secs * SR as f64) as usize;
    let mut v = vec![0.0f32; n];
    let period = 60.0 / BPM;
    // MIDI notes of each chord (triad around middle C) and its bass root two octaves down
    let chords: [([f64; 3], f64); 4] = [([60.0, 64.0, 67.0], 36.0), ([65.0, 69.0, 72.0], 41.0), ([67.0, 71.0, 74.0], 43.0), ([69.0, 72.0, 76.0], 45.0)];
    let hz = |m: f64| 440.0 * 2f64.powf((m - 69.0) / 12.0);
    let mut downbeats = Vec::new();
    let beats = (secs / period) as usize;
    for b in 0..beats {
        let t0 = b as f64 * period;
        // beats since the bar line before the first one
        let since = b + beats_per_bar - offset % beats_per_bar;
        let (bar, pos) = (since / beats_per_bar, since % beats_per_bar);
        let (notes, root) = chords[bar % 4];
        if pos == 0 {
            downbeats.push(t0);
        }
        let start = (t0 * SR as f64) as usize;
        let len = ((0.9 * period) * SR as f64) as usize;
        for i in 0..len.min(n.saturating_sub(start)) {
            let x = i as f64 / SR as f64;
            let env = (-x / 0.25).exp() * (1.0 - (-x / 0.004).exp());
            let mut s = 0.0;
            for &m in &notes {
                s += 0.12 * (std::f64::consts::TAU * hz(m) * x).sin();
            }
            if pos == 0 {
                s += 0.35 * (std::f64::consts::TAU * hz(root) * x).sin() * (-x / 0.4).exp();
            }
            v[start + i] += (env * s) as f32;
        }
    }
    (DecodedAudio { sample_rate: SR, channels: 1, interleaved: v }, downbeats)
}

/// Fraction of the truth's downbeats after `from` s that the estimate has within 70 ms, and
/// the fraction of the estimate's from `from` to the last true one that are true.
fn recall_precision(truth: &[f64], est: &[f64], from: f64) -> (f64, f64) {
    let near = |t: f64, set: &[f64]| set.iter().any(|e| (e - t).abs() <= 0.07);
    let last = truth.last().copied().unwrap_or(0.0) + 0.07;
    let tr: Vec<f64> = truth.iter().copied().filter(|&t| t >= from).collect();
    let es: Vec<f64> = est.iter().copied().filter(|&t| t >= from && t <= last).collect();
    let r = tr.iter().filter(|&&t| near(t, est)).count() as f64 / tr.len().max(1) as f64;
    let p = es.iter().filter(|&&t| near(t, truth)).count() as f64 / es.len().max(1) as f64;
    (r, p)
}

/// The bar length the frames' `bar_phase` describes: beats between two of its wraps.
fn bar_beats(frames: &[ParamFrame]) -> Vec<i64> {
    let wraps: Vec<i64> = frames.windows(2).filter(|w| w[1].beat.bar_phase < w[0].beat.bar_phase - 0.5).map(|w| w[1].beat.index).collect();
    wraps.windows(2).map(|w| w[1] - w[0]).collect()
}

fn check(beats_per_bar: usize, offset: usize) {
    let (audio, truth) = piece(beats_per_bar, offset, 30.0);
    let s = run_analyzer(&audio, &AnalyzerConfig::default(), &mut |_| {}).unwrap();
    let (r, p) = recall_precision(&truth, &s.downbeats, 12.0);
    let lengths = bar_beats(&s.frames);
    let late = &lengths[lengths.len() / 2..];
    println!("{beats_per_bar}/4, first bar line at beat {offset}: downbeats after 12 s recall {r:.2} precision {p:.2}; bar lengths (beats) {lengths:?}");
    assert!(late.iter().all(|&l| l == beats_per_bar as i64), "{beats_per_bar}/4: bar_phase wraps every {late:?} beats in the second half");
    assert!(r >= 0.9 && p >= 0.9, "{beats_per_bar}/4 offset {offset}: downbeat recall {r:.2}, precision {p:.2}");
}

#[test]
fn a_waltz_gets_three_beat_bars_on_its_bar_lines() {
    check(3, 0);
    check(3, 2);
}

#[test]
fn a_four_four_piece_keeps_four_beat_bars_on_its_bar_lines() {
    check(4, 0);
    check(4, 1);
}

/// The tracker before this change knew only 4/4: with the metre priors off it cannot follow
/// the waltz, which shows the test above can fail.
#[test]
fn without_the_metre_priors_the_waltz_is_read_in_four() {
    let (audio, truth) = piece(3, 0, 30.0);
    let mut cfg = AnalyzerConfig::default();
    cfg.downbeat.prior_2 = 0.0;
    cfg.downbeat.prior_3 = 0.0;
    let s = run_analyzer(&audio, &cfg, &mut |_| {}).unwrap();
    let (r, _) = recall_precision(&truth, &s.downbeats, 12.0);
    assert!(r < 0.5, "4/4-only tracker found {r:.2} of the waltz's downbeats");
}
