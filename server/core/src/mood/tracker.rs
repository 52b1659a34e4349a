//! Live mood: push mono samples, read the mood and the blended visual configuration.
//!
//! Every `EVAL_HOP_S` seconds of pushed audio the last `WINDOW_S` seconds of frame
//! features are summarised, turned into energy and valence, and classified. The tempo of
//! the window comes from the Analyzer frames the pipeline hands over ([`MoodTracker::observe`]).
//! Memory is bounded: the tracker keeps only one window of frame features and of tempo
//! readings (not samples).

use super::affect::{energy, valence};
use super::window_tempo::{window_tempo, TempoReading};
use super::features::summarize;
use super::frames::{FrameExtractor, FrameFeatures};
use super::configs::config_class;
use super::mlp::Mlp;
use super::model::ModelFile;
use super::selector::Selector;
use crate::frame::{Mood, ParamFrame};
use std::collections::VecDeque;

pub const WINDOW_S: f32 = 10.0;
pub const EVAL_HOP_S: f32 = 2.0;
/// No estimate before this much audio was heard (the label stays "unknown").
pub const MIN_AUDIO_S: f32 = 4.0;

/// The latest window estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Song time (seconds pushed) at the end of the window.
    pub time: f64,
    pub energy: f32,
    pub valence: f32,
    pub probs: [f32; 3],
}

pub struct MoodTracker {
    extractor: FrameExtractor,
    model: Mlp,
    window: VecDeque<FrameFeatures>,
    window_frames: usize,
    /// Tempo of the Analyzer frames of the last `WINDOW_S` seconds.
    tempo: VecDeque<(f64, TempoReading)>,
    eval_frames: usize,
    frames_since_eval: usize,
    frames_total: u64,
    latest: Option<Estimate>,
    selector: Selector,
    /// Every frame's features since the last [`take_features`](Self::take_features), when
    /// recording (the song mood reads the same features: computing them once saves a
    /// quarter of a song's analysis).
    recorded: Option<Vec<FrameFeatures>>,
}

impl MoodTracker {
    /// A tracker with the shipped model.
    pub fn new(sample_rate: u32) -> MoodTracker {
        MoodTracker::with_model(sample_rate, ModelFile::shipped().weights)
    }

    pub fn with_model(sample_rate: u32, model: Mlp) -> MoodTracker {
        let extractor = FrameExtractor::new(sample_rate);
        let fr = extractor.frame_rate();
        MoodTracker {
            window_frames: (WINDOW_S * fr).round().max(1.0) as usize,
            eval_frames: (EVAL_HOP_S * fr).round().max(1.0) as usize,
            extractor,
            model,
            window: VecDeque::new(),
            tempo: VecDeque::new(),
            frames_since_eval: 0,
            frames_total: 0,
            latest: None,
            selector: Selector::default(),
            recorded: None,
        }
    }

    /// Song time heard so far, seconds.
    pub fn time(&self) -> f64 {
        self.frames_total as f64 / self.extractor.frame_rate() as f64
    }

    pub fn latest(&self) -> Option<Estimate> {
        self.latest
    }

    /// Frame features held (bounded by one window).
    pub fn window_len(&self) -> usize {
        self.window.len()
    }

    /// The most frames `window_len` can reach.
    pub fn window_capacity(&self) -> usize {
        self.window_frames
    }

    pub fn selector(&self) -> &Selector {
        &self.selector
    }

    /// Tempo readings held (bounded by one window of Analyzer frames).
    pub fn tempo_len(&self) -> usize {
        self.tempo.len()
    }

    /// Hand over an Analyzer frame (its time and tempo), before the audio it closes is
    /// pushed. Without any, a window reads the fallback tempo with confidence 0.
    pub fn observe(&mut self, frame: &ParamFrame) {
        self.tempo.push_back((frame.time, TempoReading::of(frame)));
        while self.tempo.front().is_some_and(|(t, _)| *t < frame.time - WINDOW_S as f64) {
            self.tempo.pop_front();
        }
    }

    /// Keep every frame's features for [`take_features`](Self::take_features).
    pub fn record_features(&mut self) {
        self.recorded.get_or_insert_with(Vec::new);
    }

    /// The features recorded since the last call (empty unless recording).
    pub fn take_features(&mut self) -> Vec<FrameFeatures> {
        self.recorded.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// Frames per second of the features.
    pub fn frame_rate(&self) -> f32 {
        self.extractor.frame_rate()
    }

    /// Feed mono samples (any chunk size).
    pub fn push(&mut self, mono: &[f32]) {
        let mut new_frames = Vec::new();
        self.extractor.push(mono, |f| new_frames.push(f));
        if let Some(r) = self.recorded.as_mut() {
            r.extend_from_slice(&new_frames);
        }
        for f in new_frames {
            self.window.push_back(f);
            if self.window.len() > self.window_frames {
                self.window.pop_front();
            }
            self.frames_total += 1;
            self.frames_since_eval += 1;
            let heard = self.frames_total as f32 / self.extractor.frame_rate();
            if self.frames_since_eval >= self.eval_frames && heard >= MIN_AUDIO_S {
                self.frames_since_eval = 0;
                self.evaluate();
            }
        }
    }

    fn evaluate(&mut self) {
        let frames: Vec<FrameFeatures> = self.window.iter().copied().collect();
        let tempo = window_tempo(self.tempo.iter().map(|(_, r)| r));
        let feats = summarize(&frames, self.extractor.frame_rate(), tempo);
        let (e, v) = (energy(&feats), valence(&feats));
        let probs = self.model.probs([e, v]);
        let time = self.time();
        self.latest = Some(Estimate { time, energy: e, valence: v, probs });
        self.selector.update(time, probs, e);
    }

    /// Write the mood and the blended configuration into `frame`, using `frame.time` and
    /// `frame.beat` to place the blend on the beat.
    pub fn apply(&mut self, frame: &mut ParamFrame) {
        let Some(est) = self.latest else {
            frame.mood = Mood { label: "unknown".into(), probs: [1.0 / 3.0; 3], ..Default::default() };
            frame.visual = self.selector.visual(1.0);
            return;
        };
        let weight = self.selector.blend_weight(frame.time, &frame.beat);
        let id = self.selector.current().unwrap_or(0);
        frame.mood = Mood {
            // The shown mood (after hysteresis), so label and visuals agree.
            label: config_class(id).name().into(),
            energy: est.energy,
            valence: est.valence,
            probs: est.probs,
            config_id: id,
            blend: weight,
        };
        frame.visual = self.selector.visual(weight);
    }
}
