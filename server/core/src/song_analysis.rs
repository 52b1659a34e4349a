//! A whole song analysed as it is decoded: [`SongAnalyzer`] takes the decoder's packets
//! one at a time and hands each finished frame on, so memory holds a packet, the analysers'
//! state and the song-level lists, never the song's samples or its frames. It makes exactly
//! what [`crate::analyze_song`] makes from the whole decoded song (frames, beat, downbeat
//! and onset lists, tempo, mood); tests/integration/pipeline/stream.rs checks that.

use crate::audio::analyzer::{is_downbeat, song_lists, AnalyzerConfig};
use crate::frame::ParamFrame;
use crate::mood::frames::FrameFeatures;
use crate::mood::window_tempo::TempoReading;
use crate::mood::SongMood;
use crate::pipeline::LivePipeline;
use crate::Result;
use serde::{Deserialize, Serialize};

/// The song-level results of an analysis (the frames went to the caller's sink).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SongSummary {
    /// Beat times up to the end of the music (see [`crate::audio::analyzer::trim_beats_after_the_music`]).
    pub beats: Vec<f64>,
    pub downbeats: Vec<f64>,
    pub onsets: Vec<f64>,
    /// 60 / median inter-beat interval (the last estimate when under 2 beats).
    pub tempo_bpm: f32,
    /// Median tempo confidence over the frames that had an estimate.
    pub confidence: f32,
    pub duration_s: f64,
    pub sample_rate: u32,
    pub channels: u16,
    /// None when the song is under the 2 s mood analysis needs.
    pub mood: Option<SongMood>,
    /// Frames made.
    pub frames: u64,
}

/// Streaming whole-song analysis; see the module comment.
pub struct SongAnalyzer {
    live: LivePipeline,
    fps: f32,
    channels: usize,
    sample_rate: u32,
    /// Song mood: the mood tracker's frame features of the mono mix (recorded, not computed
    /// twice), and each frame's tempo reading.
    mood_frames: Vec<FrameFeatures>,
    tempo: Vec<TempoReading>,
    /// Interleaved samples pushed.
    samples_in: u64,
    beats: Vec<f64>,
    onsets: Vec<f64>,
    /// Indices (into `beats`, before trimming) of the beats the tracker put at a bar start.
    downbeat_beats: Vec<usize>,
    confidences: Vec<f32>,
    last_bpm: Option<f32>,
    frames: u64,
}

impl SongAnalyzer {
    pub fn new(sample_rate: u32, channels: u16, cfg: &AnalyzerConfig) -> Result<Self> {
        let mut live = LivePipeline::new(sample_rate, channels, cfg.clone())?;
        live.mood_mut().record_features();
        Ok(SongAnalyzer {
            live,
            fps: cfg.fps,
            channels: channels.max(1) as usize,
            sample_rate,
            mood_frames: Vec::new(),
            tempo: Vec::new(),
            samples_in: 0,
            beats: Vec::new(),
            onsets: Vec::new(),
            downbeat_beats: Vec::new(),
            confidences: Vec::new(),
            last_bpm: None,
            frames: 0,
        })
    }

    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// Song seconds analysed so far.
    pub fn seconds(&self) -> f64 {
        self.mono_len() as f64 / self.sample_rate.max(1) as f64
    }

    /// Analyses the next interleaved samples (any chunk size); each frame they complete goes
    /// to `out`, in order.
    pub fn push(&mut self, interleaved: &[f32], out: &mut dyn FnMut(ParamFrame)) {
        let frames = self.live.push(interleaved);
        self.samples_in += interleaved.len() as u64;
        self.collect(frames, out);
    }

    /// Ends the song: the last frames go to `out`, and the song-level results come back.
    pub fn finish(mut self, out: &mut dyn FnMut(ParamFrame)) -> SongSummary {
        let frames = self.live.finish();
        self.collect(frames, out);
        // The tracker heard the audio up to the last frame's end; the song mood reads all of
        // it, as the in-memory analysis does.
        let tail = self.live.unfed_mono().to_vec();
        let tracker = self.live.mood_mut();
        tracker.push(&tail);
        self.mood_frames.extend(tracker.take_features());
        let frame_rate = tracker.frame_rate();
        let lists = song_lists(std::mem::take(&mut self.beats), &self.onsets, &self.downbeat_beats, std::mem::take(&mut self.confidences), self.last_bpm);
        // Mood needs 2 s of audio, as [`crate::mood::song::mood_with_tempo`] checks.
        let mood = if self.mono_len() >= (self.sample_rate as f32 * 2.0) as u64 {
            let model = &crate::mood::model::ModelFile::shipped().weights;
            crate::mood::song::mood_from_frames(&self.mood_frames, frame_rate, model, &self.tempo, self.fps).ok()
        } else {
            None
        };
        let duration_s = self.seconds();
        SongSummary {
            beats: lists.beats,
            downbeats: lists.downbeats,
            onsets: self.onsets,
            tempo_bpm: lists.tempo_bpm,
            confidence: lists.confidence,
            duration_s,
            sample_rate: self.sample_rate,
            channels: self.channels as u16,
            mood,
            frames: self.frames,
        }
    }

    /// Whole sample frames pushed (the mono mix's length).
    fn mono_len(&self) -> u64 {
        self.samples_in / self.channels as u64
    }

    /// Records what the song-level results need from each frame, then hands it on.
    fn collect(&mut self, frames: Vec<ParamFrame>, out: &mut dyn FnMut(ParamFrame)) {
        self.beats.extend(self.live.take_beats());
        self.mood_frames.extend(self.live.mood_mut().take_features());
        for f in frames {
            self.onsets.extend_from_slice(&f.onset_times);
            if is_downbeat(&f) {
                self.downbeat_beats.push(f.beat.index as usize);
            }
            if f.beat.confidence > 0.0 {
                self.confidences.push(f.beat.confidence);
            }
            self.last_bpm = Some(f.beat.bpm);
            self.tempo.push(TempoReading::of(&f));
            self.frames += 1;
            out(f);
        }
    }
}
