//! Shared helpers for the audio tests: synthetic signals with exact ground truth.

use raybeat_core::audio::DecodedAudio;

/// Metronome click at each time: a 1.5 kHz tone plus noise, decaying over ~10 ms.
pub fn clicks(sr: u32, secs: f64, times: &[f64], amp: f32) -> DecodedAudio {
    let n = (secs * sr as f64) as usize;
    let mut v = vec![0.0f32; n];
    let mut seed = 0x9e37_79b9u32;
    for &t in times {
        let start = (t * sr as f64).round() as usize;
        let len = (0.03 * sr as f64) as usize;
        for i in 0..len {
            if start + i >= n {
                break;
            }
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            let noise = (seed as f64 / u32::MAX as f64) * 2.0 - 1.0;
            let x = i as f64 / sr as f64;
            let tone = (std::f64::consts::TAU * 1500.0 * x).sin();
            v[start + i] += amp * ((0.6 * tone + 0.4 * noise) * (-x / 0.008).exp()) as f32;
        }
    }
    DecodedAudio { sample_rate: sr, channels: 1, interleaved: v }
}

/// Beat times of a steady click track from `start` to `secs`.
pub fn beat_times(bpm: f64, start: f64, secs: f64) -> Vec<f64> {
    let p = 60.0 / bpm;
    (0..).map(|i| start + i as f64 * p).take_while(|t| *t < secs - 0.05).collect()
}

pub fn silence(sr: u32, channels: u16, secs: f64) -> DecodedAudio {
    DecodedAudio { sample_rate: sr, channels, interleaved: vec![0.0; (secs * sr as f64) as usize * channels as usize] }
}

pub fn sine(sr: u32, freq: f64, secs: f64, amp: f32) -> DecodedAudio {
    let n = (secs * sr as f64) as usize;
    let interleaved = (0..n).map(|i| amp * (std::f64::consts::TAU * freq * i as f64 / sr as f64).sin() as f32).collect();
    DecodedAudio { sample_rate: sr, channels: 1, interleaved }
}
