//! The held-out failure of issue 21's FluidR3 run, built from its parts: a disco groove whose
//! off-beats carry a long, bright open hi-hat that outscores the kick on the beat in the
//! broadband flux. The phase profile alone taps the hi-hat; the bass band's vote
//! (server/core/src/audio/bass_phase.rs) moves the grid onto the kick.

use rand::{Rng, SeedableRng};
use raybeat_core::audio::{run_analyzer, AnalyzerConfig, BassPhaseConfig, DecodedAudio};
use raybeat_lab::score::{beat_f, continuity};

const SR: u32 = 44_100;

/// Kick (a 55 Hz sine falling from 90 Hz, 150 ms) on every beat, open hi-hat (white noise,
/// 180 ms, louder) on every off-beat, at `bpm` for `secs`. Returns the audio and the beats.
fn disco(bpm: f64, secs: f64) -> (DecodedAudio, Vec<f64>) {
    let n = (secs * SR as f64) as usize;
    let mut v = vec![0.0f32; n];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let period = 60.0 / bpm;
    let beats: Vec<f64> = (0..).map(|k| 0.5 + k as f64 * period).take_while(|t| *t < secs - 1.0).collect();
    for &b in &beats {
        let start = (b * SR as f64) as usize;
        let mut phase = 0.0f64;
        for i in 0..(0.15 * SR as f64) as usize {
            let t = i as f64 / SR as f64;
            phase += std::f64::consts::TAU * (55.0 + 35.0 * (-t / 0.02).exp()) / SR as f64;
            v[start + i] += (0.5 * phase.sin() * (-t / 0.06).exp()) as f32;
        }
        // the hat: white noise differenced twice (a cymbal has next to nothing below 200 Hz,
        // where the kick is; the second difference is -70 dB at 100 Hz)
        let hat = ((b + 0.5 * period) * SR as f64) as usize;
        let (mut x1, mut x2) = (0.0f32, 0.0f32);
        for i in 0..(0.18 * SR as f64) as usize {
            let x0: f32 = rng.random_range(-1.0f32..1.0);
            let hp = 0.25 * (x0 - 2.0 * x1 + x2);
            (x2, x1) = (x1, x0);
            if hat + i < n {
                let t = i as f32 / SR as f32;
                v[hat + i] += 0.35 * hp * (-t / 0.08).exp();
            }
        }
    }
    (DecodedAudio { sample_rate: SR, channels: 1, interleaved: v }, beats)
}

#[test]
fn a_loud_open_hi_hat_on_the_off_beat_does_not_take_the_beat_from_the_kick() {
    let (audio, truth) = disco(120.0, 30.0);
    let score = |cfg: &AnalyzerConfig| {
        let s = run_analyzer(&audio, cfg, &mut |_| {}).unwrap();
        let c = continuity(&truth, &s.beats);
        (s.tempo_bpm, beat_f(&truth, &s.beats), c.cml_t, c.aml_t)
    };
    let off = AnalyzerConfig { bass_phase: BassPhaseConfig { enabled: false, ..Default::default() }, ..Default::default() };
    let (bpm0, f0, cml0, aml0) = score(&off);
    let (bpm1, f1, cml1, aml1) = score(&AnalyzerConfig::default());
    println!("without the bass vote: {bpm0:.1} BPM, beat F {f0:.3}, CMLt {cml0:.3}, AMLt {aml0:.3}");
    println!("with it (default):     {bpm1:.1} BPM, beat F {f1:.3}, CMLt {cml1:.3}, AMLt {aml1:.3}");
    // the case the cue is for: the right tempo on the wrong half without it ...
    assert!((bpm0 - 120.0).abs() < 1.0 && f0 < 0.2 && aml0 > 0.8, "the hi-hat should win without the vote");
    // ... and the kick's half with it
    assert!((bpm1 - 120.0).abs() < 1.0 && f1 > 0.9, "beat F {f1} with the bass vote");
}
