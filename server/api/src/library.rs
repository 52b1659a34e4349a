//! What clients see of the library (`raybeat-store` keeps it): the JSON of a song row and
//! of the library's counts, and the temporary files of arriving uploads.

use raybeat_store::{LibraryStatus, SongRow, Status};
use serde::Serialize;
use std::path::{Path, PathBuf};

pub use raybeat_store::SongKind;

/// The JSON a client sees for a song (one row of the library list).
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct SongInfo {
    pub id: String,
    /// From the file's tags, else its name.
    pub title: String,
    pub artist: Option<String>,
    pub album: Option<String>,
    pub track: Option<u32>,
    #[cfg_attr(test, ts(type = "\"demo\" | \"library\" | \"upload\""))]
    #[schema(value_type = String)]
    pub kind: SongKind,
    /// "queued", "analyzing", "ready" or "failed".
    #[cfg_attr(test, ts(type = "\"queued\" | \"analyzing\" | \"ready\" | \"failed\""))]
    pub status: &'static str,
    /// 0..1 while analysing.
    pub progress: f32,
    pub duration_s: Option<f64>,
    pub sample_rate: Option<u32>,
    pub channels: Option<u16>,
    pub tempo_bpm: Option<f32>,
    pub tempo_confidence: Option<f32>,
    /// "A minor"
    pub key: Option<String>,
    /// The key on the Camelot wheel, "8A" (what DJ software shows).
    pub camelot: Option<String>,
    /// "happy", "sad" or "angry".
    #[cfg_attr(test, ts(type = "\"happy\" | \"sad\" | \"angry\" | null"))]
    pub mood: Option<String>,
    pub energy: Option<f32>,
    pub valence: Option<f32>,
    pub beats: Option<u32>,
    pub onsets: Option<u32>,
    pub error: Option<String>,
    pub audio_url: String,
}

impl SongInfo {
    pub fn of(row: &SongRow, status: &Status) -> SongInfo {
        let r = row.result.as_ref();
        SongInfo {
            id: row.id.clone(),
            title: row.title.clone(),
            artist: row.artist.clone(),
            album: row.album.clone(),
            track: row.track,
            kind: row.kind,
            status: status.label(),
            progress: status.progress(),
            duration_s: row.duration_s,
            sample_rate: row.sample_rate,
            channels: row.channels,
            tempo_bpm: r.map(|x| x.tempo_bpm),
            tempo_confidence: r.map(|x| x.tempo_confidence),
            key: r.and_then(|x| x.key.clone()),
            camelot: r.and_then(|x| x.camelot.clone()),
            mood: r.and_then(|x| x.mood.clone()),
            energy: r.and_then(|x| x.energy),
            valence: r.and_then(|x| x.valence),
            beats: r.map(|x| x.beats),
            onsets: r.map(|x| x.onsets),
            error: row.error.clone(),
            audio_url: format!("/api/songs/{}/audio", row.id),
        }
    }
}

/// One song with its full analysis summary (`GET /api/songs/{id}`).
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct SongDetail {
    #[serde(flatten)]
    pub info: SongInfo,
    /// The song's mood with its per-section timeline (null until analysed).
    #[schema(value_type = Option<Object>)]
    pub mood_detail: Option<serde_json::Value>,
    /// Beat and downbeat times, seconds (null until analysed).
    pub beat_times: Option<Vec<f64>>,
    pub downbeat_times: Option<Vec<f64>>,
}

/// A page of the library list.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct SongPage {
    /// Songs matching the query (all pages).
    pub total: usize,
    pub offset: usize,
    pub limit: usize,
    pub songs: Vec<SongInfo>,
    pub library: LibraryStatus,
}

/// Prefix of an upload's temporary file while its body arrives (`.incoming-*.part`).
pub const INCOMING_PREFIX: &str = ".incoming-";

/// A fresh temporary path in `dir` for an arriving upload.
pub fn incoming_path(dir: &Path) -> PathBuf {
    static SEQ: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = SEQ.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    dir.join(format!("{INCOMING_PREFIX}{}-{n}.part", std::process::id()))
}

/// Removes temporary upload files a previous run left (a crash mid-upload).
pub fn remove_stale_incoming(dir: &Path) {
    let Ok(rd) = std::fs::read_dir(dir) else { return };
    for e in rd.flatten() {
        if e.file_name().to_string_lossy().starts_with(INCOMING_PREFIX) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}
