//! One song as the library keeps it: what the file is, where it came from, and the
//! analysis results the list shows (BPM, key, mood) — the `songs` table's columns.

use raybeat_core::audio::decode::Container;
use raybeat_core::SongSummary;
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SongKind {
    Demo,
    Library,
    Upload,
}

impl SongKind {
    pub fn as_str(self) -> &'static str {
        match self {
            SongKind::Demo => "demo",
            SongKind::Library => "library",
            SongKind::Upload => "upload",
        }
    }
    pub fn parse(s: &str) -> Option<SongKind> {
        [SongKind::Demo, SongKind::Library, SongKind::Upload].into_iter().find(|k| k.as_str() == s)
    }
}

/// Where a song stands.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// Waiting for an analysis worker.
    Queued,
    /// Being analysed: the fraction done.
    Analyzing(f32),
    Ready,
    Failed,
}

impl Status {
    /// The stored form: a song queued or in analysis when the server stopped is queued again.
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Queued | Status::Analyzing(_) => "pending",
            Status::Ready => "ready",
            Status::Failed => "failed",
        }
    }
    pub fn parse(s: &str) -> Status {
        match s {
            "ready" => Status::Ready,
            "failed" => Status::Failed,
            _ => Status::Queued,
        }
    }
    /// The name a client sees.
    pub fn label(&self) -> &'static str {
        match self {
            Status::Queued => "queued",
            Status::Analyzing(_) => "analyzing",
            Status::Ready => "ready",
            Status::Failed => "failed",
        }
    }
    pub fn progress(&self) -> f32 {
        match self {
            Status::Analyzing(p) => *p,
            Status::Ready => 1.0,
            _ => 0.0,
        }
    }
}

/// The analysis results kept in the row (the list sorts and searches on them).
#[derive(Debug, Clone, PartialEq)]
pub struct ResultColumns {
    pub tempo_bpm: f32,
    pub tempo_confidence: f32,
    /// "A minor"
    pub key: Option<String>,
    /// "8A"
    pub camelot: Option<String>,
    /// "happy", "sad" or "angry"
    pub mood: Option<String>,
    pub energy: Option<f32>,
    pub valence: Option<f32>,
    pub beats: u32,
    pub onsets: u32,
}

impl ResultColumns {
    pub fn of(s: &SongSummary) -> ResultColumns {
        let m = s.mood.as_ref();
        let key = m.map(|m| m.key.clone()).filter(|k| k != "unknown");
        let camelot = key.as_deref().and_then(raybeat_core::mood::key::Key::parse).map(|k| k.camelot());
        ResultColumns {
            tempo_bpm: s.tempo_bpm,
            tempo_confidence: s.confidence,
            key,
            camelot,
            mood: m.map(|m| m.label.clone()),
            energy: m.map(|m| m.energy),
            valence: m.map(|m| m.valence),
            beats: s.beats.len() as u32,
            onsets: s.onsets.len() as u32,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct SongRow {
    pub id: String,
    pub kind: SongKind,
    /// The playable file (the demo's WAV in the data folder for the demo).
    pub path: PathBuf,
    pub size: u64,
    /// Modification time, ns since the Unix epoch.
    pub mtime_ns: i64,
    /// blake3 of the file's bytes (hex), once computed.
    pub hash: Option<String>,
    pub title: String,
    pub artist: Option<String>,
    pub album: Option<String>,
    pub track: Option<u32>,
    pub container: Option<Container>,
    pub duration_s: Option<f64>,
    pub sample_rate: Option<u32>,
    pub channels: Option<u16>,
    pub status: Status,
    pub error: Option<String>,
    /// When the song joined the library, s since the Unix epoch.
    pub added_at: i64,
    /// The analyser version that made the stored result ([`crate::analysis_key`]).
    pub analysis_key: Option<String>,
    pub result: Option<ResultColumns>,
}

impl SongRow {
    /// A song just found or uploaded, waiting for analysis.
    pub fn new(id: String, kind: SongKind, path: PathBuf, title: String) -> SongRow {
        let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs() as i64).unwrap_or(0);
        SongRow {
            id,
            kind,
            path,
            size: 0,
            mtime_ns: 0,
            hash: None,
            title,
            artist: None,
            album: None,
            track: None,
            container: None,
            duration_s: None,
            sample_rate: None,
            channels: None,
            status: Status::Queued,
            error: None,
            added_at: now,
            analysis_key: None,
            result: None,
        }
    }
}
