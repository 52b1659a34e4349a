//! The streaming Analyzer: frame layout and timing, live == offline bit for bit, levels and
//! stereo, and robustness (silence, NaN/Inf, sub-frame and zero-length audio, bad settings).

use crate::support::signals as audio_support;

use audio_support::{clicks, silence, sine};
use raybeat_core::audio::{run_analyzer, demo_song, Analyzer, AnalyzerConfig, DecodedAudio};
use raybeat_core::audio::HarmonyConfig;
use raybeat_core::audio::OnsetConfig;
use raybeat_core::audio::TempoConfig;
use raybeat_core::audio::BeatConfig;
use raybeat_core::frame::{FRAME_VERSION, NUM_BANDS, WAVEFORM_POINTS};
use raybeat_core::Error;

fn offline(a: &DecodedAudio, cfg: &AnalyzerConfig) -> raybeat_core::audio::SongAnalysis {
    run_analyzer(a, cfg, &mut |_| {}).unwrap()
}

#[test]
fn frames_have_documented_lengths_versions_and_times() {
    let a = sine(44_100, 440.0, 1.0, 0.5);
    for fps in [30.0f32, 60.0, 144.0] {
        let s = offline(&a, &AnalyzerConfig { fps, ..Default::default() });
        assert_eq!(s.frames.len(), (fps as f64).ceil() as usize, "fps {fps}");
        for (k, f) in s.frames.iter().enumerate() {
            assert_eq!((f.version, f.index), (FRAME_VERSION, k as u64));
            assert_eq!(f.time, k as f64 / fps as f64);
            assert_eq!((f.bands.len(), f.waveform.len()), (NUM_BANDS, WAVEFORM_POINTS));
            assert!(f.all_finite());
            assert!(f.bands.iter().all(|b| (0.0..=1.0).contains(b)));
        }
    }
}

#[test]
fn live_pushes_of_any_size_equal_offline_frames_bit_for_bit() {
    // First 20 s of the demo (tempo tracking and beats included).
    let part = demo_song().audio.first_seconds(20.0);
    let cfg = AnalyzerConfig::default();
    let off = offline(&part, &cfg);
    assert!(off.beats.len() > 20 && off.onsets.len() > 40, "the comparison must include beats and onsets");
    let mut live = Analyzer::new(part.sample_rate, part.channels, cfg).unwrap();
    let mut frames = Vec::new();
    // Deterministic ragged chunk sizes, including odd sizes that split stereo sample frames.
    let (mut i, mut k) = (0usize, 1usize);
    while i < part.interleaved.len() {
        let n = (k * 7919 % 1013 + 1).min(part.interleaved.len() - i);
        frames.extend(live.push(&part.interleaved[i..i + n]));
        i += n;
        k += 1;
    }
    frames.extend(live.finish());
    assert_eq!(frames.len(), off.frames.len());
    for (a, b) in frames.iter().zip(off.frames.iter()) {
        assert_eq!(a, b, "frame {} differs", a.index);
    }
}

#[test]
fn silence_gives_no_onsets_no_beats_and_finite_frames() {
    for (sr, ch) in [(44_100, 2u16), (8_000, 1), (192_000, 1)] {
        let s = offline(&silence(sr, ch, 12.0), &AnalyzerConfig::default());
        assert!(s.onsets.is_empty() && s.beats.is_empty(), "{sr} Hz: {} onsets, {} beats", s.onsets.len(), s.beats.len());
        assert!(s.frames.iter().all(|f| f.all_finite() && !f.onset && !f.beat.on_beat && f.beat.index == -1));
        assert!(s.frames.iter().all(|f| f.levels.all == 0.0 && f.hits.all == 0.0));
    }
}

#[test]
fn nan_and_inf_samples_are_sanitised_and_never_reach_a_frame() {
    let mut a = clicks(44_100, 6.0, &[0.5, 1.0, 1.5, 2.0], 0.5);
    for (i, s) in a.interleaved.iter_mut().enumerate() {
        match i % 97 {
            0 => *s = f32::NAN,
            1 => *s = f32::INFINITY,
            2 => *s = f32::NEG_INFINITY,
            3 => *s = 1e30,
            _ => {}
        }
    }
    let mut an = Analyzer::new(44_100, 1, AnalyzerConfig::default()).unwrap();
    let mut frames = an.push(&a.interleaved);
    frames.extend(an.finish());
    assert!(an.sanitised_samples() > 4 * (a.interleaved.len() as u64 / 97) - 4);
    assert!(frames.iter().all(|f| f.all_finite()));
    assert!(frames.len() >= 359);
}

#[test]
fn sub_frame_audio_gives_one_padded_frame() {
    let a = sine(44_100, 440.0, 100.0 / 44_100.0, 0.5);
    let s = offline(&a, &AnalyzerConfig::default());
    assert_eq!(s.frames.len(), 1);
    assert!(s.frames[0].all_finite());
    // Pushing it live returns nothing until the stream is finished.
    let mut an = Analyzer::new(44_100, 1, AnalyzerConfig::default()).unwrap();
    assert!(an.push(&a.interleaved).is_empty());
    assert_eq!(an.finish(), s.frames);
}

#[test]
fn zero_length_audio_is_bad_input() {
    let r = run_analyzer(&silence(44_100, 2, 0.0), &AnalyzerConfig::default(), &mut |_| {});
    assert!(matches!(r, Err(Error::BadInput { .. })), "{r:?}");
}

#[test]
fn absurd_sample_rates_and_channel_counts_are_refused() {
    for (sr, ch) in [(0u32, 1u16), (100, 1), (7_999, 2), (192_001, 2), (10_000_000, 1), (44_100, 0), (44_100, 200)] {
        let r = Analyzer::new(sr, ch, AnalyzerConfig::default());
        assert!(matches!(r, Err(Error::BadInput { .. })), "{sr} Hz {ch} ch accepted");
    }
}

#[test]
fn bad_settings_are_refused_naming_the_setting() {
    let bad = [
        AnalyzerConfig { fps: 0.0, ..Default::default() },
        AnalyzerConfig { fps: f32::NAN, ..Default::default() },
        AnalyzerConfig { fft_size: 1000, ..Default::default() },
        AnalyzerConfig { fft_size: 1 << 20, ..Default::default() },
        AnalyzerConfig { lock_bpm: Some(5000.0), ..Default::default() },
        AnalyzerConfig { harmony: HarmonyConfig { contrast: 0.5, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { harmony: HarmonyConfig { beats: 0, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { harmony: HarmonyConfig { release: f32::NAN, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { harmony: HarmonyConfig { min_wins: 1.5, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { tempo: TempoConfig { switch_margin: f32::NAN, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { tempo: TempoConfig { double_hold: -0.1, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { onset: OnsetConfig { log_gain: 0.0, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { onset: OnsetConfig { hops_per_window: 3, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { onset: OnsetConfig { hops_per_window: 32, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { onset: OnsetConfig { whiten_s: -1.0, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { onset: OnsetConfig { whiten_floor: 0.0, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { onset: OnsetConfig { whiten_gain: f32::INFINITY, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { beat: BeatConfig { half_weight: -0.5, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { onset: OnsetConfig { tilt: f32::INFINITY, ..Default::default() }, ..Default::default() },
        AnalyzerConfig { beat: BeatConfig { half_weight: f32::NAN, ..Default::default() }, ..Default::default() },
    ];
    for cfg in bad {
        match Analyzer::new(44_100, 2, cfg.clone()) {
            Err(Error::BadInput { what, .. }) => assert!(["fps", "fft_size", "lock_bpm", "harmony", "tempo", "onset.log_gain", "onset.hops_per_window", "onset.whiten_*", "onset.tilt", "beat.half_weight"].contains(&what.as_str()), "{what}"),
            Err(e) => panic!("{cfg:?}: wrong error {e:?}"),
            Ok(_) => panic!("{cfg:?} accepted"),
        }
    }
}

#[test]
fn a_bass_sine_raises_the_bass_level_not_the_high_level() {
    let s = offline(&sine(44_100, 80.0, 1.0, 0.5), &AnalyzerConfig::default());
    let f = s.frames.last().unwrap();
    assert!(f.levels.bass > 0.8 && f.levels.high < 0.2, "{:?}", f.levels);
    let s = offline(&sine(44_100, 6000.0, 1.0, 0.5), &AnalyzerConfig::default());
    let f = s.frames.last().unwrap();
    assert!(f.levels.high > 0.8 && f.levels.bass < 0.2, "{:?}", f.levels);
}

#[test]
fn left_only_signal_shows_in_the_left_stereo_level() {
    let m = sine(44_100, 440.0, 0.5, 0.5);
    let interleaved: Vec<f32> = m.interleaved.iter().flat_map(|s| [*s, 0.0]).collect();
    let s = offline(&DecodedAudio { sample_rate: 44_100, channels: 2, interleaved }, &AnalyzerConfig::default());
    let f = s.frames.last().unwrap();
    assert!(f.stereo[0] > 0.8 && f.stereo[1] == 0.0, "{:?}", f.stereo);
}

#[test]
fn waveform_follows_the_signal_peaks() {
    let s = offline(&sine(44_100, 441.0, 0.5, 0.5), &AnalyzerConfig::default());
    let w = &s.frames[10].waveform;
    let (mx, mn) = (w.iter().cloned().fold(-1.0, f32::max), w.iter().cloned().fold(1.0, f32::min));
    assert!(mx > 0.45 && mn < -0.45, "{mx} {mn}");
}

#[test]
fn clicks_fire_hits_and_their_integrals_grow() {
    let times: Vec<f64> = (0..8).map(|i| 0.5 + i as f64 * 0.5).collect();
    let s = offline(&clicks(44_100, 4.5, &times, 0.8), &AnalyzerConfig::default());
    let peak = s.frames.iter().map(|f| f.hits.all).fold(0.0, f32::max);
    assert!(peak > 0.5, "hit peak {peak}");
    let last = s.frames.last().unwrap().hit_integrals.all;
    assert!(last > 0.0);
    for w in s.frames.windows(2) {
        assert!(w[1].hit_integrals.all >= w[0].hit_integrals.all);
    }
}

#[test]
fn lfos_and_sequencers_are_present_in_range_and_move_with_beats() {
    let times: Vec<f64> = (0..40).map(|i| i as f64 * 0.5).collect();
    let s = offline(&clicks(44_100, 20.0, &times, 0.5), &AnalyzerConfig::default());
    let cfg = AnalyzerConfig::default();
    for f in &s.frames {
        assert_eq!(f.lfos.len(), cfg.lfos.len() + cfg.sequencers.len());
        assert!(f.lfos.values().all(|v| (-1.0..=1.0).contains(v)));
    }
    let late = &s.frames[s.frames.len() - 120..];
    let sine: Vec<f32> = late.iter().map(|f| f.lfos["sine_1bar"]).collect();
    let range = sine.iter().cloned().fold(0.0, f32::max) - sine.iter().cloned().fold(1.0, f32::min);
    assert!(range > 0.9, "a 1-bar sine over 2 s at 120 BPM spans its range; got {range}");
    assert!(late.iter().any(|f| f.lfos["seq_every_beat"] > 0.9));
}

#[test]
fn undrained_beat_log_stays_capped_over_a_40_minute_stream() {
    // Live mode keeps no per-song history: the one growing buffer, the beat log for
    // take_beats, is capped at 4096 entries even when a live consumer never drains it.
    let mut an = Analyzer::new(8_000, 1, AnalyzerConfig::default()).unwrap();
    let times: Vec<f64> = (0..4).map(|i| i as f64 * 0.5).collect();
    let clip = clicks(8_000, 2.0, &times, 0.5);
    let mut n = 0;
    for _ in 0..1200 {
        n += an.push(&clip.interleaved).len();
    }
    assert_eq!(n, 1200 * 2 * 60);
    let logged = an.take_beats().len();
    assert!((4000..=4096).contains(&logged), "{logged} beats logged");
}
