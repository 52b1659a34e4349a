//! Features on short synthetic signals whose answers are known: key and mode of harmonic
//! chords, tempo and onset rate of a click track, loudness, and the direction of energy
//! and valence.

use raybeat_core::mood::affect::{energy, valence};
use raybeat_core::mood::mood_of_mono;
use raybeat_core::mood::features::Features;
use raybeat_core::mood::song::features_of;

const SR: u32 = 22050;

fn midi_hz(n: f32) -> f32 {
    440.0 * 2f32.powf((n - 69.0) / 12.0)
}

/// Notes with four harmonics (1/k amplitudes), each lasting `dur` seconds, in sequence.
fn notes(seq: &[&[f32]], dur: f32, amp: f32) -> Vec<f32> {
    let n = (dur * SR as f32) as usize;
    let mut out = Vec::new();
    for chord in seq {
        for i in 0..n {
            let t = i as f32 / SR as f32;
            let env = (1.0 - (-t * 60.0).exp()) * (-t * 1.5).exp();
            let mut v = 0.0;
            for &m in *chord {
                for k in 1..=4 {
                    v += (2.0 * std::f32::consts::PI * midi_hz(m) * k as f32 * t).sin() / k as f32;
                }
            }
            out.push(amp * env * v / chord.len() as f32);
        }
    }
    out
}

fn features(x: &[f32]) -> Features {
    features_of(x, SR).expect("features")
}

/// I-IV-V-I cadences in C major (C4 E4 G4 / F3 A3 C4 / G3 B3 D4), repeated.
fn c_major() -> Vec<f32> {
    let c: &[f32] = &[60.0, 64.0, 67.0, 48.0];
    let f: &[f32] = &[53.0, 57.0, 60.0, 41.0];
    let g: &[f32] = &[55.0, 59.0, 62.0, 43.0];
    notes(&[c, f, g, c, c, f, g, c], 0.5, 0.3)
}

/// i-iv-V-i in A minor (A3 C4 E4 / D4 F4 A4 / E3 G#3 B3), repeated.
fn a_minor() -> Vec<f32> {
    let a: &[f32] = &[57.0, 60.0, 64.0, 45.0];
    let d: &[f32] = &[62.0, 65.0, 69.0, 50.0];
    let e: &[f32] = &[52.0, 56.0, 59.0, 40.0];
    notes(&[a, d, e, a, a, d, e, a], 0.5, 0.3)
}

#[test]
fn a_c_major_cadence_reads_as_c_major() {
    let f = features(&c_major());
    let k = f.key.expect("a key");
    assert_eq!(k.key.name(), "C major", "{:?} chroma {:?}", k, f.chroma);
    assert!(k.mode_margin > 0.0);
}

#[test]
fn an_a_minor_cadence_reads_as_a_minor() {
    let f = features(&a_minor());
    let k = f.key.expect("a key");
    assert_eq!(k.key.name(), "A minor", "{:?} chroma {:?}", k, f.chroma);
    assert!(k.mode_margin < 0.0);
}

#[test]
fn major_harmony_has_the_higher_valence_at_equal_tempo_and_level() {
    let (maj, min) = (features(&c_major()), features(&a_minor()));
    assert!(valence(&maj) > valence(&min) + 0.2, "major {} minor {}", valence(&maj), valence(&min));
}

/// Clicks: 5 ms decaying noise-free bursts of a 2 kHz tone every `period` seconds.
fn clicks(period: f32, secs: f32, amp: f32) -> Vec<f32> {
    let p = (period * SR as f32) as usize;
    (0..(secs * SR as f32) as usize)
        .map(|i| {
            let t = (i % p) as f32 / SR as f32;
            amp * (-t / 0.005).exp() * (2.0 * std::f32::consts::PI * 2000.0 * t).sin()
        })
        .collect()
}

/// Regression for the integer-lag tempo defect: at 22050 Hz (43.07 frames/s) the beat period
/// of 120 BPM is 21.53 frames and the old autocorrelation read this track as 60 BPM.
#[test]
fn a_click_track_at_120_bpm_has_its_tempo_and_two_onsets_a_second() {
    let f = features(&clicks(0.5, 12.0, 0.8));
    assert!((f.tempo_bpm - 120.0).abs() < 3.0, "tempo {}", f.tempo_bpm);
    assert!(f.tempo_confidence > 0.5, "confidence {}", f.tempo_confidence);
    assert!((f.onset_rate - 2.0).abs() < 0.25, "onset rate {}", f.onset_rate);
}

#[test]
fn a_full_scale_sine_is_minus_three_dbfs_and_a_quieter_one_has_less_energy() {
    let sine = |amp: f32| -> Vec<f32> { (0..SR as usize * 6).map(|i| amp * (i as f32 * 0.1).sin()).collect() };
    let loud = features(&sine(1.0));
    assert!((loud.loudness_db + 3.01).abs() < 0.1, "{}", loud.loudness_db);
    let quiet = features(&sine(0.05));
    assert!((quiet.loudness_db - (loud.loudness_db - 26.02)).abs() < 0.1);
    assert!(energy(&loud) > energy(&quiet));
}

#[test]
fn fast_loud_clicks_have_more_energy_than_slow_soft_ones() {
    let fast = features(&clicks(0.2, 12.0, 0.9));
    let slow = features(&clicks(1.0, 12.0, 0.05));
    assert!(fast.percussiveness > 0.0 && fast.onset_rate > slow.onset_rate);
    assert!(energy(&fast) > energy(&slow) + 0.3, "fast {} slow {}", energy(&fast), energy(&slow));
}

#[test]
fn a_song_analysis_has_a_timeline_of_ten_second_sections() {
    let mut x = c_major();
    while x.len() < SR as usize * 25 {
        let more = x.clone();
        x.extend(more);
    }
    x.truncate(SR as usize * 25);
    let m = mood_of_mono(&x, SR).unwrap();
    assert_eq!(m.timeline.len(), 3, "0-10, 10-20, 20-25 s");
    assert_eq!(m.timeline[2].start_s, 20.0);
    assert!((m.timeline[2].end_s - 25.0).abs() < 0.1);
    assert_eq!(m.key, "C major");
    assert!((m.probs.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    assert!(serde_json::to_string(&m).unwrap().contains("\"timeline\""));
}

#[test]
fn too_short_or_too_coarse_audio_is_a_bad_input_error() {
    assert!(mood_of_mono(&vec![0.0; 1000], SR).unwrap_err().is_bad_input());
    assert!(mood_of_mono(&vec![0.0; 100_000], 4000).unwrap_err().is_bad_input());
}

/// Regression for the mood tempo's octave error: the window autocorrelation read the demo
/// song (120 then 140 BPM, kick every two beats) at 60 and 70 BPM, which lowered its valence.
/// Every timeline section that lies inside one tempo section of the demo must read that tempo.
#[test]
fn the_demo_timeline_reads_the_demo_tempo_in_every_section() {
    let demo = raybeat_core::audio::demo_song();
    let m = raybeat_core::mood::mood_of_song(&demo.audio).expect("mood of the demo");
    let segs = &demo.tempo_segments;
    let mut checked = 0;
    for s in &m.timeline {
        // The tempo section holding the section's start, and the start of the next one.
        let i = segs.iter().rposition(|g| g.0 <= s.start_s as f64 + 1e-6).expect("a tempo section");
        let next = segs.get(i + 1).map_or(f64::INFINITY, |g| g.0);
        // The tracker needs a few seconds to follow a change: skip sections that start
        // less than 4 s after one, and sections a change falls inside.
        if (s.end_s as f64) > next || (i > 0 && (s.start_s as f64) < segs[i].0 + 4.0) {
            continue;
        }
        let want = segs[i].1;
        assert!((s.tempo_bpm / want - 1.0).abs() < 0.02, "section {:.0}-{:.0} s read {} BPM, demo plays {want}", s.start_s, s.end_s, s.tempo_bpm);
        checked += 1;
    }
    assert!(checked >= 4, "only {checked} sections checked");
}
