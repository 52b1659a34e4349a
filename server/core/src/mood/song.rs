//! Offline mood of a whole song, with a per-section timeline.

use super::affect::{energy, valence};
use super::window_tempo::{slice, song_readings, window_tempo, TempoReading};
use super::configs::config_id;
use super::features::{summarize, Features};
use super::frames::{FrameExtractor, FrameFeatures};
use super::mlp::{argmax, Mlp, CLASSES};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Length of a timeline section, seconds.
pub const SECTION_S: f32 = 10.0;

/// The mood of one stretch of audio.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Section {
    pub start_s: f32,
    pub end_s: f32,
    pub label: String,
    /// [happy, sad, angry]
    pub probs: [f32; 3],
    pub energy: f32,
    pub valence: f32,
    /// "A minor", or "unknown" for silence.
    pub key: String,
    pub tempo_bpm: f32,
    /// The configuration this section alone would pick (no dwell or hysteresis).
    pub config_id: u8,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SongMood {
    pub label: String,
    pub probs: [f32; 3],
    pub energy: f32,
    pub valence: f32,
    pub key: String,
    /// Correlation of the chroma with the winning key profile, -1..1 (0 when unknown).
    pub key_confidence: f32,
    pub config_id: u8,
    /// Whole-song features the scores were computed from.
    pub features: Features,
    pub timeline: Vec<Section>,
}

fn section(feats: &Features, model: &Mlp, start_s: f32, end_s: f32) -> Section {
    let (e, v) = (energy(feats), valence(feats));
    let probs = model.probs([e, v]);
    let class = CLASSES[argmax(&probs)];
    Section {
        start_s,
        end_s,
        label: class.name().into(),
        probs,
        energy: e,
        valence: v,
        key: feats.key.map_or_else(|| "unknown".into(), |k| k.key.name()),
        tempo_bpm: feats.tempo_bpm,
        config_id: config_id(class, e >= 0.5),
    }
}

/// Frame features of a whole mono signal.
pub fn frames_of(mono: &[f32], sample_rate: u32) -> (Vec<FrameFeatures>, f32) {
    let mut fx = FrameExtractor::new(sample_rate);
    let mut frames = Vec::with_capacity(mono.len() / super::frames::HOP + 1);
    fx.push(mono, |f| frames.push(f));
    (frames, fx.frame_rate())
}

/// Features of a whole mono signal: its frame features summarised, with the tempo the
/// Analyzer's beat tracker reads.
pub fn features_of(mono: &[f32], sample_rate: u32) -> Result<Features> {
    let (frames, fr) = frames_of(mono, sample_rate);
    let (tempo, _) = song_readings(mono, sample_rate)?;
    Ok(summarize(&frames, fr, window_tempo(&tempo)))
}

/// Mood of a mono signal with the given model.
pub fn mood_of_mono_with(mono: &[f32], sample_rate: u32, model: &Mlp) -> Result<SongMood> {
    check_input(mono, sample_rate)?;
    let (tempo, fps) = song_readings(mono, sample_rate)?;
    mood_with_tempo(mono, sample_rate, model, &tempo, fps)
}

fn check_input(mono: &[f32], sample_rate: u32) -> Result<()> {
    if sample_rate < 8000 {
        return Err(Error::bad_input("audio", format!("sample rate {sample_rate} Hz is below the 8000 Hz mood analysis needs")));
    }
    let min = (sample_rate as f32 * 2.0) as usize;
    if mono.len() < min {
        return Err(Error::bad_input("audio", format!("{:.2} s of audio is too short for mood analysis (need at least 2 s)", mono.len() as f32 / sample_rate as f32)));
    }
    Ok(())
}

/// Mood of a mono signal whose Analyzer frames were already computed (their tempo readings
/// at `tempo_fps` frames per second), so a song is not tracked twice.
pub fn mood_with_tempo(mono: &[f32], sample_rate: u32, model: &Mlp, tempo: &[TempoReading], tempo_fps: f32) -> Result<SongMood> {
    check_input(mono, sample_rate)?;
    let (frames, fr) = frames_of(mono, sample_rate);
    mood_from_frames(&frames, fr, model, tempo, tempo_fps)
}

/// Mood of a song from its frame features (a [`FrameExtractor`] run over it as it was
/// decoded, at `fr` frames per second) and its Analyzer tempo readings: what
/// [`mood_with_tempo`] computes, without the song's samples in memory.
pub fn mood_from_frames(frames: &[FrameFeatures], fr: f32, model: &Mlp, tempo: &[TempoReading], tempo_fps: f32) -> Result<SongMood> {
    if (frames.len() as f32) < 2.0 * fr {
        return Err(Error::bad_input("audio", format!("{:.2} s of audio is too short for mood analysis (need at least 2 s)", frames.len() as f32 / fr)));
    }
    let song = summarize(frames, fr, window_tempo(tempo));
    let whole = section(&song, model, 0.0, song.seconds);
    let per = (SECTION_S * fr).round() as usize;
    let mut timeline = Vec::new();
    for (i, chunk) in frames.chunks(per.max(1)).enumerate() {
        // A tail shorter than 2 s is too short for tempo and key, and is left out.
        if (chunk.len() as f32) < 2.0 * fr && i > 0 {
            break;
        }
        let start = i as f32 * SECTION_S;
        let end = start + chunk.len() as f32 / fr;
        let t = window_tempo(slice(tempo, tempo_fps, start, end));
        timeline.push(section(&summarize(chunk, fr, t), model, start, end));
    }
    Ok(SongMood {
        label: whole.label,
        probs: whole.probs,
        energy: whole.energy,
        valence: whole.valence,
        key: whole.key,
        key_confidence: song.key.map_or(0.0, |k| k.confidence),
        config_id: whole.config_id,
        features: song,
        timeline,
    })
}

/// Mood of a mono signal with the shipped model.
pub fn mood_of_mono(mono: &[f32], sample_rate: u32) -> Result<SongMood> {
    mood_of_mono_with(mono, sample_rate, &super::model::ModelFile::shipped().weights)
}

/// Mood of decoded audio (mixed to mono) with the shipped model.
pub fn mood_of_song(audio: &crate::audio::decode::DecodedAudio) -> Result<SongMood> {
    mood_of_mono(&audio.mono(), audio.sample_rate)
}
