//! The streaming whole-song analysis (what the library runs as a file decodes) makes what
//! the in-memory song analysis makes: every frame, the beat, downbeat and onset lists, the
//! tempo and the song mood with its timeline, for any packet size.

use raybeat_core::audio::{demo_song, AnalyzerConfig};
use raybeat_core::pipeline::analyze_song;
use raybeat_core::SongAnalyzer;

#[test]
fn streaming_song_analysis_equals_the_in_memory_analysis() {
    // 26 s of the demo: a mood timeline of three sections, beats, downbeats and onsets.
    let part = demo_song().audio.first_seconds(26.0);
    let cfg = AnalyzerConfig::default();
    let whole = analyze_song(&part, &cfg, &mut |_| {}).expect("in-memory analysis");
    let mut an = SongAnalyzer::new(part.sample_rate, part.channels, &cfg).expect("analyzer");
    let mut frames = Vec::new();
    // Ragged packet sizes, odd ones included so that stereo sample frames are split.
    let (mut i, mut k) = (0usize, 1usize);
    while i < part.interleaved.len() {
        let n = (k * 104_729 % 9_001 + 1).min(part.interleaved.len() - i);
        an.push(&part.interleaved[i..i + n], &mut |f| frames.push(f));
        i += n;
        k += 1;
    }
    let sum = an.finish(&mut |f| frames.push(f));
    let a = &whole.analysis;
    assert_eq!(frames.len(), a.frames.len());
    assert_eq!(sum.frames as usize, a.frames.len());
    for (x, y) in frames.iter().zip(&a.frames) {
        assert_eq!(x, y, "frame {} differs", x.index);
    }
    assert!(a.beats.len() > 30 && a.downbeats.len() > 5 && a.onsets.len() > 30, "the comparison must include beats, bars and onsets");
    assert_eq!(sum.beats, a.beats);
    assert_eq!(sum.downbeats, a.downbeats);
    assert_eq!(sum.onsets, a.onsets);
    assert_eq!(sum.tempo_bpm, a.tempo_bpm);
    assert_eq!(sum.confidence, a.confidence);
    assert_eq!(sum.duration_s, a.duration_s);
    let (m, n) = (sum.mood.expect("streamed mood"), whole.mood.expect("in-memory mood"));
    assert_eq!(m.timeline.len(), 3);
    assert_eq!(m, n);
}

#[test]
fn a_song_under_two_seconds_has_frames_and_no_mood() {
    let part = demo_song().audio.first_seconds(1.5);
    let mut an = SongAnalyzer::new(part.sample_rate, part.channels, &AnalyzerConfig::default()).unwrap();
    let mut n = 0;
    an.push(&part.interleaved, &mut |_| n += 1);
    let sum = an.finish(&mut |_| n += 1);
    assert_eq!(sum.frames, n);
    assert!(n >= 89, "{n} frames for 1.5 s");
    assert!(sum.mood.is_none());
}
