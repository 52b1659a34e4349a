//! Live analysis memory is bounded by the analysis windows: pushing ten times more audio
//! does not grow the process. The test runs in a process of its own (support::in_own_process),
//! so no other test allocates beside it; resident memory from /proc/self/statm.

use raybeat_core::audio::{Analyzer, AnalyzerConfig};

fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm (Linux)");
    let pages: u64 = statm.split_whitespace().nth(1).and_then(|v| v.parse().ok()).expect("resident pages");
    pages * 4096
}

/// Pushes `seconds` of a stereo groove (kick every 0.5 s, a tone, noise) in 4096-sample
/// chunks, dropping the frames as a live client would after sending them.
fn push_song(a: &mut Analyzer, start_s: f64, seconds: f64, frames_seen: &mut usize) {
    let sr = 44_100.0;
    let n = (seconds * sr) as usize;
    let mut buf = Vec::with_capacity(2 * 4096);
    let mut seed = 0x9e37_79b9u32;
    let mut i = 0;
    while i < n {
        buf.clear();
        for k in i..(i + 4096).min(n) {
            let t = start_s + k as f64 / sr;
            let since_kick = t % 0.5;
            let kick = (-since_kick * 30.0).exp() * (std::f64::consts::TAU * 60.0 * since_kick).sin();
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            let noise = (seed as f64 / u32::MAX as f64 - 0.5) * 0.05;
            let tone = 0.1 * (std::f64::consts::TAU * 440.0 * t).sin();
            let s = (0.6 * kick + tone + noise) as f32;
            buf.push(s);
            buf.push(s * 0.8);
        }
        *frames_seen += a.push(&buf).len();
        i += 4096;
    }
}

#[test]
fn pushing_ten_times_more_audio_does_not_grow_the_process() {
    if !crate::support::in_own_process("audio::memory::pushing_ten_times_more_audio_does_not_grow_the_process", &[]) {
        return;
    }
    let mut a = Analyzer::new(44_100, 2, AnalyzerConfig::default()).unwrap();
    let mut frames = 0;
    // Warm up: every ring, history and the beat log's first entries are allocated by now.
    push_song(&mut a, 0.0, 30.0, &mut frames);
    let _ = a.take_beats();
    let before = resident_bytes();
    push_song(&mut a, 30.0, 300.0, &mut frames);
    let _ = a.take_beats();
    let after = resident_bytes();
    assert!(frames > 19_000, "{frames} frames: the audio was analysed");
    // 300 s of stereo f32 is 106 MB and its frames about 20 MB; growth proportional to the
    // song would show by far. The slack covers allocator and page-cache noise.
    let grown = after.saturating_sub(before);
    assert!(grown < 8 << 20, "resident memory grew by {} KiB over 300 s of audio", grown >> 10);
}
