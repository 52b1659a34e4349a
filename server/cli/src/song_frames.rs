//! The frames of a song for the offline commands (`render`, `fpga render`): the same
//! pipeline as the server (Analyzer, then the mood tracker), so a rendered frame carries the
//! mood's visual configuration exactly as the page's does.

use indicatif::{ProgressBar, ProgressStyle};
use raybeat_core::audio::analyzer::{AnalyzerConfig, SongAnalysis};
use raybeat_core::rig::Rig;
use raybeat_core::ParamFrame;
use std::collections::BTreeMap;
use std::path::Path;

pub struct Song {
    pub analysis: SongAnalysis,
    pub fps: f32,
    /// WAV bytes of the audio, for muxing into a video.
    pub wav: Vec<u8>,
}

impl Song {
    pub fn duration(&self) -> f64 {
        self.analysis.duration_s
    }

    /// The analysis frame for song time t: frames[floor(t * fps)], clamped to the song.
    pub fn frame_at(&self, t: f64) -> ParamFrame {
        let n = self.analysis.frames.len();
        if n == 0 {
            return ParamFrame::silent(t);
        }
        let i = ((t.max(0.0) * self.fps as f64).floor() as usize).min(n - 1);
        self.analysis.frames[i].clone()
    }
}

/// Decode and analyse `song`, or the demo song; `None` when neither is asked for.
pub fn load_song(song: Option<&Path>, demo: bool) -> anyhow::Result<Option<Song>> {
    let audio = if let Some(path) = song {
        raybeat_core::audio::decode::decode_file(path)?
    } else if demo {
        raybeat_core::audio::demo::demo_song().audio.clone()
    } else {
        return Ok(None);
    };
    let cfg = AnalyzerConfig::default();
    let bar = ProgressBar::new(100).with_message("analysing");
    bar.set_style(ProgressStyle::with_template("{msg} {bar:40} {percent}%").expect("static template"));
    let analysis = raybeat_core::pipeline::frames_with_mood(&audio, &cfg, &mut |p| bar.set_position((p.clamp(0.0, 1.0) * 100.0) as u64))?;
    bar.finish_and_clear();
    let wav = raybeat_core::audio::decode::encode_wav_i16(&audio);
    Ok(Some(Song { analysis, fps: cfg.fps, wav }))
}

/// Seconds of frames a rig is run over before a single frame, so its smoothing is settled.
const RIG_WARMUP_S: f64 = 2.0;

/// The frame at `time`, resolved by `rig` after it has run over the 2 s of frames before it
/// at 60 fps (a single rendered frame then looks as it does in playback).
pub fn settled_frame(rig: &mut Rig, frame_at: impl Fn(f64) -> ParamFrame, time: f64, overrides: &BTreeMap<String, f32>) -> ParamFrame {
    let mut t = (time - RIG_WARMUP_S).max(0.0);
    while t < time {
        rig.resolve(&mut frame_at(t), overrides);
        t += 1.0 / 60.0;
    }
    let mut f = frame_at(time);
    rig.resolve(&mut f, overrides);
    f
}
