//! Choosing and blending the six configurations: dwell, hysteresis, beat-aligned blends,
//! and the live tracker on short synthetic signals.

use raybeat_core::frame::{Beat, ParamFrame};
use raybeat_core::mood::configs::{config_id, configuration};
use raybeat_core::mood::mlp::{Class, Mlp};
use raybeat_core::mood::selector::{blend_beats, Selector, DWELL_S, FALLBACK_BLEND_S};
use raybeat_core::mood::MoodTracker;

const HAPPY: [f32; 3] = [0.8, 0.1, 0.1];
const SAD: [f32; 3] = [0.1, 0.8, 0.1];

fn beat(index: i64, phase: f32) -> Beat {
    Beat { bpm: 120.0, index, phase, ..Default::default() }
}

#[test]
fn a_new_configuration_waits_out_the_minimum_dwell() {
    let mut s = Selector::default();
    assert_eq!(s.update(0.0, HAPPY, 0.8), config_id(Class::Happy, true));
    for t in [2.0, 4.0, 6.0, 7.9] {
        assert_eq!(s.update(t, SAD, 0.2), 0, "changed at {t} s, before the {DWELL_S} s dwell");
    }
    assert_eq!(s.update(8.0, SAD, 0.2), config_id(Class::Sad, false));
    assert_eq!(s.changes, 1);
}

#[test]
fn estimates_flipping_every_two_seconds_do_not_flicker_the_configuration() {
    let mut s = Selector::default();
    s.update(0.0, HAPPY, 0.8);
    for i in 1..=30 {
        let (p, e) = if i % 2 == 0 { (HAPPY, 0.8) } else { (SAD, 0.2) };
        s.update(2.0 * i as f64, p, e);
    }
    // 60 s of song: at most one change per dwell.
    assert!(s.changes <= (60.0 / DWELL_S) as u32, "{} changes", s.changes);
    assert!(s.changes >= 1, "the configuration must still follow the music");
}

#[test]
fn energy_between_the_hysteresis_thresholds_keeps_the_current_side() {
    let mut s = Selector::default();
    let t = |i: u32| 10.0 * i as f64; // each step past the dwell
    assert_eq!(s.update(t(0), HAPPY, 0.6), 0);
    assert_eq!(s.update(t(1), HAPPY, 0.48), 0, "0.48 is above the low threshold 0.45");
    assert_eq!(s.update(t(2), HAPPY, 0.44), 1, "below 0.45: low energy");
    assert_eq!(s.update(t(3), HAPPY, 0.53), 1, "0.53 is below the high threshold 0.55");
    assert_eq!(s.update(t(4), HAPPY, 0.56), 0);
}

#[test]
fn a_mood_must_win_by_the_margin_to_replace_the_shown_one() {
    let mut s = Selector::default();
    s.update(0.0, HAPPY, 0.8);
    assert_eq!(s.update(10.0, [0.45, 0.0, 0.55], 0.8), 0, "angry ahead by 0.10 only");
    assert_eq!(s.update(20.0, [0.40, 0.0, 0.60], 0.8), config_id(Class::Angry, true));
}

#[test]
fn a_change_blends_in_from_the_next_beat_over_two_seconds_at_120_bpm() {
    let mut s = Selector::default();
    s.update(0.0, HAPPY, 0.8);
    s.update(9.0, SAD, 0.2);
    // The change is noticed mid-beat 10: nothing moves until beat 11; at 120 BPM the
    // blend takes 4 beats (2 s), the choice closest to 3 s.
    assert_eq!(blend_beats(120.0), 4.0);
    assert_eq!(s.blend_weight(9.0, &beat(10, 0.3)), 0.0);
    assert_eq!(s.blend_weight(9.2, &beat(10, 0.9)), 0.0);
    assert_eq!(s.blend_weight(9.35, &beat(11, 0.0)), 0.0);
    let quarter = s.blend_weight(9.85, &beat(12, 0.0));
    assert!((quarter - 0.15625).abs() < 1e-6, "smoothstep(1/4) after one of four beats: {quarter}");
    let mid = s.blend_weight(10.35, &beat(13, 0.0));
    assert!((mid - 0.5).abs() < 1e-6, "half way after two of four beats: {mid}");
    assert_eq!(s.blend_weight(11.35, &beat(15, 0.0)), 1.0);
    assert_eq!(s.visual(1.0), configuration(config_id(Class::Sad, false)));
    assert_eq!(s.visual(0.0), configuration(config_id(Class::Happy, true)));
    // Finished blends stay finished.
    assert_eq!(s.blend_weight(12.0, &beat(16, 0.5)), 1.0);
}

#[test]
fn blends_last_two_to_four_seconds_at_every_tempo() {
    for bpm in 50..=200 {
        let secs = blend_beats(bpm as f32) * 60.0 / bpm as f64;
        assert!((2.0..=4.0).contains(&secs), "{bpm} BPM: {} beats = {secs:.2} s", blend_beats(bpm as f32));
    }
}

#[test]
fn a_blend_that_loses_its_beat_goes_on_from_where_it_was() {
    let mut s = Selector::default();
    s.update(0.0, HAPPY, 0.8);
    s.update(9.0, SAD, 0.2);
    s.blend_weight(9.0, &beat(10, 0.5));
    let mid = s.blend_weight(10.5, &beat(13, 0.0));
    assert!((mid - 0.5).abs() < 1e-6);
    let none = Beat { index: -1, ..Default::default() };
    let after = s.blend_weight(10.6, &none);
    assert!((after - 0.5).abs() < 1e-6, "no jump when the beat is lost: {after}");
    assert!(s.blend_weight(10.6 + FALLBACK_BLEND_S / 2.0, &none) == 1.0);
}

#[test]
fn without_a_beat_clock_the_blend_takes_three_seconds() {
    let mut s = Selector::default();
    s.update(0.0, HAPPY, 0.8);
    s.update(9.0, SAD, 0.2);
    let none = Beat { index: -1, ..Default::default() };
    assert_eq!(FALLBACK_BLEND_S, 3.0);
    assert_eq!(s.blend_weight(20.0, &none), 0.0);
    assert!((s.blend_weight(21.5, &none) - 0.5).abs() < 1e-6);
    assert_eq!(s.blend_weight(23.0, &none), 1.0);
}

fn tone(freq: f32, amp: f32, secs: f32, sr: u32) -> Vec<f32> {
    (0..(secs * sr as f32) as usize).map(|i| amp * (2.0 * std::f32::consts::PI * freq * i as f32 / sr as f32).sin()).collect()
}

/// Loud white-noise bursts, `rate` per second (xorshift noise, fixed seed).
fn bursts(rate: f32, secs: f32, sr: u32) -> Vec<f32> {
    let mut state = 0x2545F4914F6CDD1Du64;
    let period = (sr as f32 / rate) as usize;
    (0..(secs * sr as f32) as usize)
        .map(|i| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let noise = (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0;
            let env = (-((i % period) as f32) / (0.03 * sr as f32)).exp();
            0.9 * noise * env
        })
        .collect()
}

/// A model that reads energy only: happy below 0.5, angry above, never sad.
fn energy_model() -> Mlp {
    let mut m = Mlp { w1: [[0.0; 2]; 10], b1: [0.0; 10], w2: [[0.0; 10]; 3], b2: [5.0, -100.0, -5.0] };
    m.w1[0] = [1.0, 0.0];
    m.w2[0][0] = -10.0;
    m.w2[2][0] = 10.0;
    m
}

#[test]
fn the_tracker_says_unknown_until_it_has_heard_enough() {
    let sr = 22050;
    let mut t = MoodTracker::new(sr);
    t.push(&tone(440.0, 0.1, 3.0, sr));
    let mut f = ParamFrame::silent(3.0);
    t.apply(&mut f);
    assert_eq!(f.mood.label, "unknown");
    assert_eq!(f.mood.probs, [1.0 / 3.0; 3]);
    t.push(&tone(440.0, 0.1, 3.0, sr));
    t.apply(&mut f);
    assert_ne!(f.mood.label, "unknown");
    assert!(f.all_finite());
}

/// Regression for the FPGA source: its visual thread copied the mood once before its loop,
/// so a new song never changed the visuals. Here a quiet passage and then a loud,
/// percussive one must change the configuration the frames carry.
#[test]
fn a_new_passage_changes_the_visuals_the_frames_carry() {
    let sr = 22050;
    let mut t = MoodTracker::with_model(sr, energy_model());
    t.push(&tone(330.0, 0.02, 12.0, sr));
    let mut f = ParamFrame::silent(12.0);
    t.apply(&mut f);
    let quiet = t.latest().unwrap().energy;
    assert!(quiet < 0.45, "quiet tone energy {quiet}");
    assert_eq!((f.mood.label.as_str(), f.mood.config_id), ("happy", config_id(Class::Happy, false)));
    let before = f.visual.clone();
    t.push(&bursts(6.0, 14.0, sr));
    let loud = t.latest().unwrap().energy;
    assert!(loud > 0.55, "noise bursts energy {loud}");
    let mut g = ParamFrame::silent(26.0);
    g.beat = beat(40, 0.5);
    t.apply(&mut g);
    assert_eq!(g.mood.label, "angry");
    assert_eq!(g.mood.config_id, config_id(Class::Angry, true));
    assert_eq!(g.mood.blend, 0.0, "blend waits for the next beat");
    // Anchored at beat 41; at 120 BPM the blend takes 4 beats.
    g.beat = beat(45, 0.0);
    t.apply(&mut g);
    assert_eq!(g.mood.blend, 1.0);
    assert_ne!(g.visual, before);
    assert_eq!(g.visual, configuration(config_id(Class::Angry, true)));
    assert!(g.all_finite());
}

#[test]
fn the_tracker_memory_stays_bounded_to_one_window() {
    let sr = 16000;
    let mut t = MoodTracker::new(sr);
    let mut frame = ParamFrame::default();
    for i in 0..30 {
        // 60 Analyzer frames a second hand over their tempo, as the pipeline does.
        for k in 0..120 {
            frame.time = (i * 120 + k) as f64 / 60.0;
            frame.beat.bpm = 100.0;
            frame.beat.confidence = 0.5;
            t.observe(&frame);
        }
        t.push(&tone(220.0, 0.3, 2.0, sr));
    }
    assert!((t.time() - 60.0).abs() < 0.1);
    assert_eq!(t.window_len(), t.window_capacity());
    assert!(t.window_capacity() <= (10.5 * sr as f32 / 512.0) as usize);
    assert!(t.tempo_len() <= 10 * 60 + 1, "{} tempo readings held", t.tempo_len());
    assert!(t.tempo_len() >= 10 * 60 - 1, "{} tempo readings held", t.tempo_len());
}

#[test]
fn nan_and_silence_in_the_stream_give_finite_frames() {
    let sr = 22050;
    let mut t = MoodTracker::new(sr);
    let mut x = vec![0.0f32; sr as usize * 12];
    for v in x.iter_mut().step_by(97) {
        *v = f32::NAN;
    }
    t.push(&x);
    let mut f = ParamFrame::silent(12.0);
    t.apply(&mut f);
    assert!(f.all_finite());
    assert!(f.mood.probs.iter().all(|p| (0.0..=1.0).contains(p)));
}
