//! The frame pipeline (Analyzer + mood tracker): live pushes of any size give the frames,
//! mood included, that the offline song analysis gives.

use raybeat_core::audio::{demo_song, AnalyzerConfig};
use raybeat_core::pipeline::{analyze_song, LivePipeline};

#[test]
fn live_pipeline_frames_with_mood_equal_the_offline_song_analysis() {
    // First 24 s of the demo: several mood evaluations (every 2 s after 4 s) with a tempo.
    let part = demo_song().audio.first_seconds(24.0);
    let cfg = AnalyzerConfig::default();
    let off = analyze_song(&part, &cfg, &mut |_| {}).expect("offline analysis");
    let mut live = LivePipeline::new(part.sample_rate, part.channels, cfg).expect("pipeline");
    let mut frames = Vec::new();
    // Ragged chunk sizes, odd ones included so that stereo sample frames are split.
    let (mut i, mut k) = (0usize, 1usize);
    while i < part.interleaved.len() {
        let n = (k * 7919 % 4093 + 1).min(part.interleaved.len() - i);
        frames.extend(live.push(&part.interleaved[i..i + n]));
        i += n;
        k += 1;
    }
    // The offline analysis also closes the stream with one padded frame; live has no end.
    assert!(frames.len() + 1 >= off.analysis.frames.len() && frames.len() <= off.analysis.frames.len());
    let known = frames.iter().filter(|f| f.mood.label != "unknown").count();
    assert!(known > 600, "only {known} frames carry a mood: the comparison must include mood");
    for (a, b) in frames.iter().zip(off.analysis.frames.iter()) {
        assert_eq!(a, b, "frame {} differs", a.index);
    }
}
