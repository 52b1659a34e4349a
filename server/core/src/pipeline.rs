//! The frame pipeline: Analyzer (audio features, beats) + MoodTracker (mood, visual config).
//! The rig (scene parameters, camera) is applied per consumer afterwards, because each
//! client or render can use its own scene and overrides.
//!
//! [`analyze_song`] is the one entry point for a whole song (frames with mood, plus the
//! song's mood summary); [`frames_with_mood`] is its frames alone. Offline and live
//! ([`LivePipeline::push`]) step the mood tracker the same way: each frame's tempo, then
//! the audio up to the frame's end, then the mood read; tests/integration/pipeline/live.rs
//! checks that their frames are identical.

use crate::audio::analyzer::{Analyzer, AnalyzerConfig, SongAnalysis};
use crate::audio::decode::DecodedAudio;
use crate::frame::ParamFrame;
use crate::mood::window_tempo::TempoReading;
use crate::mood::MoodTracker;

/// Streaming analysis for one input (a song played back or the page's microphone).
pub struct LivePipeline {
    analyzer: Analyzer,
    mood: MoodTracker,
    channels: usize,
    sample_rate: u32,
    fps: f32,
    /// Interleaved samples of an incomplete sample frame, kept for the next push.
    carry: Vec<f32>,
    /// Mono samples not yet given to the mood tracker (less than one frame's worth).
    pending: Vec<f32>,
    frames_done: u64,
    mono_fed: u64,
}

impl LivePipeline {
    pub fn new(sample_rate: u32, channels: u16, cfg: AnalyzerConfig) -> crate::Result<Self> {
        let fps = cfg.fps;
        Ok(LivePipeline {
            analyzer: Analyzer::new(sample_rate, channels, cfg)?,
            mood: MoodTracker::new(sample_rate),
            channels: channels.max(1) as usize,
            sample_rate,
            fps,
            carry: Vec::new(),
            pending: Vec::new(),
            frames_done: 0,
            mono_fed: 0,
        })
    }

    /// Pushes interleaved samples (any chunk size); returns the frames completed by them,
    /// mood applied. The tracker is stepped frame by frame exactly as [`analyze_song`] steps
    /// it (each frame's tempo, then the audio up to the frame's end, then the mood read), so
    /// live and offline frames are identical for any chunking.
    pub fn push(&mut self, interleaved: &[f32]) -> Vec<ParamFrame> {
        let mut frames = self.analyzer.push(interleaved);
        let (c, inv) = (self.channels, 1.0 / self.channels as f32);
        self.carry.extend_from_slice(interleaved);
        let whole = self.carry.len() / c * c;
        self.pending.extend(self.carry[..whole].chunks_exact(c).map(|f| {
            let s = f.iter().sum::<f32>() * inv;
            if s.is_finite() { s } else { 0.0 }
        }));
        self.carry.drain(..whole);
        self.step_mood(&mut frames);
        frames
    }

    /// The frames still inside the analyzer at the end of the input (its look-ahead),
    /// mood applied: with [`push`](Self::push), every frame [`frames_with_mood`] makes.
    pub fn finish(&mut self) -> Vec<ParamFrame> {
        let mut frames = self.analyzer.finish();
        self.step_mood(&mut frames);
        frames
    }

    /// Beat times the analyzer placed since the last call.
    pub fn take_beats(&mut self) -> Vec<f64> {
        self.analyzer.take_beats()
    }

    /// Steps the mood tracker over new frames: each frame's tempo, then the audio up to the
    /// frame's end (what has arrived of it), then the mood read.
    fn step_mood(&mut self, frames: &mut [ParamFrame]) {
        let mut used = 0usize;
        for f in frames.iter_mut() {
            self.frames_done += 1;
            let end = frame_end(self.frames_done, self.sample_rate, self.fps);
            let take = (end.saturating_sub(self.mono_fed) as usize).min(self.pending.len() - used);
            self.mood.observe(f);
            self.mood.push(&self.pending[used..used + take]);
            used += take;
            self.mono_fed += take as u64;
            self.mood.apply(f);
        }
        self.pending.drain(..used);
    }

    /// The mood tracker (the whole-song analysis records its frame features).
    pub fn mood_mut(&mut self) -> &mut MoodTracker {
        &mut self.mood
    }

    /// Mono samples not yet given to the mood tracker (at most a frame's worth, and after
    /// [`finish`](Self::finish) what lies beyond the last frame's end).
    pub fn unfed_mono(&self) -> &[f32] {
        &self.pending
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

/// Sample count at the end of frame `k` (1-based), the Analyzer's own frame boundary.
fn frame_end(k: u64, sample_rate: u32, fps: f32) -> u64 {
    (k as f64 * sample_rate as f64 / fps as f64).floor() as u64
}

/// Offline frames of a decoded song: the analyzer, then the mood tracker over the same
/// samples in frame-sized steps, so each frame's mood only depends on audio before it.
pub fn frames_with_mood(audio: &DecodedAudio, cfg: &AnalyzerConfig, progress: &mut dyn FnMut(f32)) -> crate::Result<SongAnalysis> {
    let mut analysis = crate::audio::analyzer::run_analyzer(audio, cfg, &mut |p| progress(p * 0.8))?;
    let mono = audio.mono();
    let mut tracker = MoodTracker::new(audio.sample_rate);
    let mut fed = 0usize;
    let n = analysis.frames.len().max(1);
    for (k, f) in analysis.frames.iter_mut().enumerate() {
        let end = (frame_end(k as u64 + 1, audio.sample_rate, cfg.fps) as usize).min(mono.len());
        tracker.observe(f);
        if end > fed {
            tracker.push(&mono[fed..end]);
            fed = end;
        }
        tracker.apply(f);
        if k % 512 == 0 {
            progress(0.8 + 0.2 * k as f32 / n as f32);
        }
    }
    progress(1.0);
    Ok(analysis)
}

/// Analyse a whole song: [`frames_with_mood`] plus the song-level mood summary (the library
/// shows it per song). This is the entry point for a song; the live input is [`LivePipeline`].
pub fn analyze_song(audio: &DecodedAudio, cfg: &AnalyzerConfig, progress: &mut dyn FnMut(f32)) -> crate::Result<SongData> {
    let analysis = frames_with_mood(audio, cfg, &mut |p| progress(p * 0.95))?;
    let tempo: Vec<TempoReading> = analysis.frames.iter().map(TempoReading::of).collect();
    let model = &crate::mood::model::ModelFile::shipped().weights;
    let mood = crate::mood::song::mood_with_tempo(&audio.mono(), audio.sample_rate, model, &tempo, cfg.fps).ok();
    progress(1.0);
    Ok(SongData { analysis, mood })
}
