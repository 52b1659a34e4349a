//! The frame pipeline: Analyzer (audio features, beats) + MoodTracker (mood, visual config).
//! The rig (scene parameters, camera) is applied per consumer afterwards, because each
//! client or render can use its own scene and overrides.
//!
//! Offline and live run the same code: [`LivePipeline::push`] is what [`analyze_song`]
//! calls over the whole file.

use crate::audio::analyzer::{Analyzer, AnalyzerConfig, SongAnalysis};
use crate::audio::decode::DecodedAudio;
use crate::frame::ParamFrame;
use crate::mood::MoodTracker;

/// Streaming analysis for one input (a song played back or the page's microphone).
pub struct LivePipeline {
    analyzer: Analyzer,
    mood: MoodTracker,
    channels: usize,
    mono: Vec<f32>,
}

impl LivePipeline {
    pub fn new(sample_rate: u32, channels: u16, cfg: AnalyzerConfig) -> crate::Result<Self> {
        Ok(LivePipeline {
            analyzer: Analyzer::new(sample_rate, channels, cfg)?,
            mood: MoodTracker::new(sample_rate),
            channels: channels.max(1) as usize,
            mono: Vec::new(),
        })
    }

    /// Pushes interleaved samples; returns the frames completed by them, mood applied.
    pub fn push(&mut self, interleaved: &[f32]) -> Vec<ParamFrame> {
        let mut frames = self.analyzer.push(interleaved);
        self.mono.clear();
        self.mono.extend(interleaved.chunks(self.channels).map(|c| {
            let s = c.iter().sum::<f32>() / self.channels as f32;
            if s.is_finite() { s } else { 0.0 }
        }));
        self.mood.push(&self.mono);
        for f in &mut frames {
            self.mood.apply(f);
        }
        frames
    }

    pub fn set_lock_bpm(&mut self, bpm: Option<f32>) {
        self.analyzer.set_lock_bpm(bpm);
    }
}

/// A whole song's frames with mood filled in, plus the song-level mood summary.
pub struct SongData {
    pub analysis: SongAnalysis,
    pub mood: Option<crate::mood::SongMood>,
}

impl SongData {
    /// The frame for song time `t` (frame k covers [k/fps, (k+1)/fps)), clamped to the song.
    pub fn frame_at(&self, t: f64, fps: f32) -> Option<&ParamFrame> {
        let frames = &self.analysis.frames;
        if frames.is_empty() {
            return None;
        }
        let k = (t.max(0.0) * fps as f64).floor() as usize;
        Some(&frames[k.min(frames.len() - 1)])
    }
}

/// Offline analysis of a decoded song: the analyzer, then the mood tracker over the same
/// samples in frame-sized steps, so each frame's mood only depends on audio before it.
pub fn analyze_song(audio: &DecodedAudio, cfg: &AnalyzerConfig, progress: &mut dyn FnMut(f32)) -> crate::Result<SongData> {
    let mut analysis = crate::audio::analyzer::analyze(audio, cfg, &mut |p| progress(p * 0.8))?;
    let mono = audio.mono();
    let mut tracker = MoodTracker::new(audio.sample_rate);
    let hop = audio.sample_rate as f64 / cfg.fps as f64;
    let mut fed = 0usize;
    let n = analysis.frames.len().max(1);
    for (k, f) in analysis.frames.iter_mut().enumerate() {
        let end = (((k + 1) as f64 * hop).round() as usize).min(mono.len());
        if end > fed {
            tracker.push(&mono[fed..end]);
            fed = end;
        }
        tracker.apply(f);
        if k % 512 == 0 {
            progress(0.8 + 0.15 * k as f32 / n as f32);
        }
    }
    let mood = crate::mood::analyze_song(audio).ok();
    progress(1.0);
    Ok(SongData { analysis, mood })
}
