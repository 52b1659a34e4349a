//! The song library: the embedded demo song, the files of `--music DIR`, and uploads.
//! Each song is decoded and analysed in the background; its status and progress are
//! visible through the REST API and broadcast to WebSocket sessions.

use raybeat_core::audio::analyzer::AnalyzerConfig;
use raybeat_core::audio::decode::{self, DecodedAudio};
use raybeat_core::pipeline::{self, SongData};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};
use tokio::sync::broadcast;

/// Extensions picked up from `--music DIR`.
pub const AUDIO_EXTENSIONS: &[&str] = &["wav", "flac", "mp3", "ogg", "oga"];

#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SongKind {
    Demo,
    Library,
    Upload,
}

#[derive(Clone)]
pub enum SongStatus {
    Analyzing(f32),
    Ready(Arc<SongData>),
    Failed(String),
}

/// Runs a background decode or analysis so that a panic in it (a decoder bug on a hostile
/// file, say) marks that one song failed instead of leaving it "analyzing" for ever.
fn contain_panic<T>(what: &str, f: impl FnOnce() -> raybeat_core::Result<T>) -> raybeat_core::Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".into());
        Err(raybeat_core::Error::Internal(format!("{what} failed unexpectedly: {why}")))
    })
}

pub struct Song {
    pub id: String,
    pub title: String,
    pub kind: SongKind,
    /// The playable file served at `/api/songs/{id}/audio`.
    pub path: PathBuf,
    pub status: SongStatus,
    pub duration_s: Option<f64>,
    pub sample_rate: Option<u32>,
    pub channels: Option<u16>,
}

/// The JSON a client sees for a song.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct SongInfo {
    pub id: String,
    pub title: String,
    pub kind: SongKind,
    /// "analyzing", "ready" or "failed".
    #[cfg_attr(test, ts(type = "\"analyzing\" | \"ready\" | \"failed\""))]
    pub status: &'static str,
    /// 0..1 while analysing.
    pub progress: f32,
    pub duration_s: Option<f64>,
    pub sample_rate: Option<u32>,
    pub channels: Option<u16>,
    pub tempo_bpm: Option<f32>,
    pub tempo_confidence: Option<f32>,
    pub beats: Option<usize>,
    pub onsets: Option<usize>,
    #[schema(value_type = Option<Object>)]
    #[cfg_attr(test, ts(type = "unknown"))]
    pub mood: Option<serde_json::Value>,
    pub error: Option<String>,
    pub audio_url: String,
}

impl Song {
    pub fn info(&self) -> SongInfo {
        let (status, progress, error) = match &self.status {
            SongStatus::Analyzing(p) => ("analyzing", *p, None),
            SongStatus::Ready(_) => ("ready", 1.0, None),
            SongStatus::Failed(e) => ("failed", 0.0, Some(e.clone())),
        };
        let data = match &self.status {
            SongStatus::Ready(d) => Some(d.clone()),
            _ => None,
        };
        SongInfo {
            id: self.id.clone(),
            title: self.title.clone(),
            kind: self.kind,
            status,
            progress,
            duration_s: self.duration_s,
            sample_rate: self.sample_rate,
            channels: self.channels,
            tempo_bpm: data.as_ref().map(|d| d.analysis.tempo_bpm),
            tempo_confidence: data.as_ref().map(|d| d.analysis.confidence),
            beats: data.as_ref().map(|d| d.analysis.beats.len()),
            onsets: data.as_ref().map(|d| d.analysis.onsets.len()),
            mood: data.as_ref().and_then(|d| d.mood.as_ref()).and_then(|m| serde_json::to_value(m).ok()),
            error,
            audio_url: format!("/api/songs/{}/audio", self.id),
        }
    }
}

/// Progress events for sessions.
#[derive(Debug, Clone)]
pub struct ProgressEvent {
    pub song: String,
    pub progress: f32,
    pub status: &'static str,
}

pub struct Library {
    songs: RwLock<BTreeMap<String, Song>>,
    pub uploads_dir: PathBuf,
    pub cfg: AnalyzerConfig,
    pub progress_tx: broadcast::Sender<ProgressEvent>,
}

/// Song ids are `[a-z0-9][a-z0-9_-]*`, at most 96 bytes: safe in paths and URLs.
pub fn valid_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= 96
        && id.bytes().next().is_some_and(|b| b.is_ascii_lowercase() || b.is_ascii_digit())
        && id.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-' || b == b'_')
}

/// A readable id from a file name: lower-case ASCII letters and digits, dashes between.
pub fn slug(name: &str) -> String {
    let mut s = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            s.push(c.to_ascii_lowercase());
        } else if !s.ends_with('-') && !s.is_empty() {
            s.push('-');
        }
        if s.len() >= 60 {
            break;
        }
    }
    let s = s.trim_end_matches('-').to_string();
    if s.is_empty() { "song".into() } else { s }
}

impl Library {
    pub fn new(uploads_dir: PathBuf, cfg: AnalyzerConfig) -> Arc<Self> {
        let (progress_tx, _) = broadcast::channel(256);
        Arc::new(Library { songs: RwLock::new(BTreeMap::new()), uploads_dir, cfg, progress_tx })
    }

    pub fn list(&self) -> Vec<SongInfo> {
        self.songs.read().unwrap().values().map(Song::info).collect()
    }

    pub fn info(&self, id: &str) -> Option<SongInfo> {
        self.songs.read().unwrap().get(id).map(Song::info)
    }

    pub fn path(&self, id: &str) -> Option<PathBuf> {
        self.songs.read().unwrap().get(id).map(|s| s.path.clone())
    }

    pub fn data(&self, id: &str) -> Option<SongStatus> {
        self.songs.read().unwrap().get(id).map(|s| s.status.clone())
    }

    pub fn kind(&self, id: &str) -> Option<SongKind> {
        self.songs.read().unwrap().get(id).map(|s| s.kind)
    }

    /// A fresh id based on `base` that no song has yet.
    pub fn unique_id(&self, base: &str) -> String {
        let songs = self.songs.read().unwrap();
        let base = slug(base);
        if !songs.contains_key(&base) {
            return base;
        }
        (2..).map(|n| format!("{base}-{n}")).find(|id| !songs.contains_key(id)).unwrap()
    }

    pub fn remove(&self, id: &str) -> Option<Song> {
        self.songs.write().unwrap().remove(id)
    }

    /// Adds a decoded song and analyses it on a blocking thread. Returns its info.
    pub fn add_decoded(self: &Arc<Self>, id: String, title: String, kind: SongKind, path: PathBuf, audio: DecodedAudio) -> SongInfo {
        let song = Song {
            id: id.clone(),
            title,
            kind,
            path,
            status: SongStatus::Analyzing(0.0),
            duration_s: Some(audio.duration_s()),
            sample_rate: Some(audio.sample_rate),
            channels: Some(audio.channels),
        };
        let info = song.info();
        self.songs.write().unwrap().insert(id.clone(), song);
        let lib = Arc::clone(self);
        tokio::task::spawn_blocking(move || lib.analyze(&id, audio));
        info
    }

    /// Adds a file whose decoding happens in the background too (library scans at start-up).
    pub fn add_file(self: &Arc<Self>, id: String, title: String, kind: SongKind, path: PathBuf) {
        let song = Song {
            id: id.clone(),
            title,
            kind,
            path: path.clone(),
            status: SongStatus::Analyzing(0.0),
            duration_s: None,
            sample_rate: None,
            channels: None,
        };
        self.songs.write().unwrap().insert(id.clone(), song);
        let lib = Arc::clone(self);
        tokio::task::spawn_blocking(move || match contain_panic("decoding", || decode::decode_file(&path)) {
            Ok(audio) => {
                if let Some(s) = lib.songs.write().unwrap().get_mut(&id) {
                    s.duration_s = Some(audio.duration_s());
                    s.sample_rate = Some(audio.sample_rate);
                    s.channels = Some(audio.channels);
                }
                lib.analyze(&id, audio)
            }
            Err(e) => lib.set_status(&id, SongStatus::Failed(e.to_string())),
        });
    }

    fn set_status(&self, id: &str, status: SongStatus) {
        let label = match &status {
            SongStatus::Analyzing(_) => "analyzing",
            SongStatus::Ready(_) => "ready",
            SongStatus::Failed(_) => "failed",
        };
        let progress = match &status {
            SongStatus::Analyzing(p) => *p,
            SongStatus::Ready(_) => 1.0,
            SongStatus::Failed(_) => 0.0,
        };
        if let Some(s) = self.songs.write().unwrap().get_mut(id) {
            s.status = status;
        } else {
            return; // deleted while analysing
        }
        let _ = self.progress_tx.send(ProgressEvent { song: id.to_string(), progress, status: label });
    }

    fn analyze(&self, id: &str, audio: DecodedAudio) {
        let mut last = -1.0f32;
        let result = contain_panic("analysis", || {
            pipeline::analyze_song(&audio, &self.cfg, &mut |p| {
                if p - last >= 0.05 {
                    last = p;
                    self.set_status(id, SongStatus::Analyzing(p.min(0.99)));
                }
            })
        });
        match result {
            Ok(data) => self.set_status(id, SongStatus::Ready(Arc::new(data))),
            Err(e) => self.set_status(id, SongStatus::Failed(e.to_string())),
        }
    }

    /// Scans `dir` (not recursively) for audio files.
    pub fn scan_dir(self: &Arc<Self>, dir: &Path, kind: SongKind) -> raybeat_core::Result<usize> {
        let rd = std::fs::read_dir(dir).map_err(|e| raybeat_core::Error::io(dir, e))?;
        let mut paths: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file())
            .filter(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| AUDIO_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
            })
            .collect();
        paths.sort();
        for p in &paths {
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("song");
            let id = self.unique_id(stem);
            self.add_file(id, stem.to_string(), kind, p.clone());
        }
        Ok(paths.len())
    }
}

#[cfg(test)]
mod tests {
    use super::contain_panic;

    #[test]
    fn a_panicking_background_job_becomes_an_error_naming_the_job_and_the_cause() {
        let r: raybeat_core::Result<()> = contain_panic("analysis", || panic!("index out of bounds"));
        let msg = r.unwrap_err().to_string();
        assert!(msg.contains("analysis failed unexpectedly: index out of bounds"), "{msg}");
        assert_eq!(contain_panic("decoding", || Ok(7)).unwrap(), 7);
    }
}
