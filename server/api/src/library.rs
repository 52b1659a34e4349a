//! The song library: the embedded demo song, the files of `--music DIR`, and uploads.
//! Each song is decoded and analysed by a fixed number of worker threads (a queue, not a
//! thread per song: memory stays at workers x one song however many arrive), run at a lower
//! CPU priority than the frame streams; status and progress are visible through the REST
//! API and broadcast to WebSocket sessions.

use raybeat_core::audio::analyzer::AnalyzerConfig;
use raybeat_core::audio::decode::{self, Container, DecodeLimits, DecodedAudio, Probe};
use raybeat_core::pipeline::{self, SongData};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex, RwLock, Weak};
use tokio::sync::broadcast;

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
    /// Its container: from the content once probed or decoded, from the extension before.
    pub container: Option<Container>,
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

/// What is known of a song's format when it is added (all of it for the demo, the probe's
/// findings for an upload, the extension's container for a library file).
#[derive(Default)]
struct Format {
    container: Option<Container>,
    sample_rate: Option<u32>,
    channels: Option<u16>,
    duration_s: Option<f64>,
}

/// Work for an analysis worker.
enum Job {
    /// Decode the song's file, then analyse it.
    File { id: String, path: PathBuf },
    /// Analyse audio already in memory (the demo song).
    Decoded { id: String, audio: DecodedAudio },
}

/// How the library runs its background work.
#[derive(Debug, Clone)]
pub struct LibraryConfig {
    pub analyzer: AnalyzerConfig,
    /// Caps on every decode (duration, decoded size).
    pub limits: DecodeLimits,
    /// Analysis worker threads (each holds at most one song's audio).
    pub workers: usize,
    /// Niceness of the worker threads (0 = as the server; 10 leaves the frame streams first).
    pub nice: i32,
}

impl LibraryConfig {
    pub fn new(analyzer: AnalyzerConfig) -> Self {
        LibraryConfig { analyzer, limits: DecodeLimits::server_default(), workers: default_workers(), nice: 10 }
    }
}

/// Half the cores, 1 to 4: on 2 cores one worker leaves a core to the streams.
pub fn default_workers() -> usize {
    std::thread::available_parallelism().map(|n| n.get() / 2).unwrap_or(1).clamp(1, 4)
}

pub struct Library {
    songs: RwLock<BTreeMap<String, Song>>,
    pub uploads_dir: PathBuf,
    pub cfg: AnalyzerConfig,
    pub limits: DecodeLimits,
    pub progress_tx: broadcast::Sender<ProgressEvent>,
    jobs: Mutex<mpsc::Sender<Job>>,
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

/// A fresh id based on `base` that no song in `songs` has.
fn unique_id_in(songs: &BTreeMap<String, Song>, base: &str) -> String {
    let base = slug(base);
    if !songs.contains_key(&base) {
        return base;
    }
    (2..).map(|n| format!("{base}-{n}")).find(|id| !songs.contains_key(id)).expect("unbounded")
}

/// Lowers the calling thread's CPU priority (on Linux a thread id names one thread, so
/// only this worker is reniced). Failure only costs the priority, so it is ignored.
fn renice_this_thread(nice: i32) {
    let _ = rustix::process::setpriority_process(Some(rustix::thread::gettid()), nice);
}

impl Library {
    pub fn new(uploads_dir: PathBuf, cfg: LibraryConfig) -> Arc<Self> {
        let (progress_tx, _) = broadcast::channel(256);
        let (tx, rx) = mpsc::channel::<Job>();
        let rx = Arc::new(Mutex::new(rx));
        let lib = Arc::new(Library {
            songs: RwLock::new(BTreeMap::new()),
            uploads_dir,
            cfg: cfg.analyzer,
            limits: cfg.limits,
            progress_tx,
            jobs: Mutex::new(tx),
        });
        for n in 0..cfg.workers.max(1) {
            let rx = Arc::clone(&rx);
            let weak = Arc::downgrade(&lib);
            let nice = cfg.nice;
            // Workers hold the library weakly: when the last AppState goes, the queue's
            // sender goes with it and the workers end.
            let _ = std::thread::Builder::new().name(format!("analysis-{n}")).spawn(move || {
                renice_this_thread(nice);
                worker(&rx, &weak)
            });
        }
        lib
    }

    pub fn list(&self) -> Vec<SongInfo> {
        self.songs.read().unwrap().values().map(Song::info).collect()
    }

    pub fn info(&self, id: &str) -> Option<SongInfo> {
        self.songs.read().unwrap().get(id).map(Song::info)
    }

    /// The song's file and the media type to serve it as (always `audio/*`).
    pub fn audio_file(&self, id: &str) -> Option<(PathBuf, Option<&'static str>)> {
        self.songs.read().unwrap().get(id).map(|s| (s.path.clone(), s.container.map(Container::mime)))
    }

    pub fn data(&self, id: &str) -> Option<SongStatus> {
        self.songs.read().unwrap().get(id).map(|s| s.status.clone())
    }

    pub fn kind(&self, id: &str) -> Option<SongKind> {
        self.songs.read().unwrap().get(id).map(|s| s.kind)
    }

    pub fn remove(&self, id: &str) -> Option<Song> {
        self.songs.write().unwrap().remove(id)
    }

    fn queue(&self, job: Job) {
        // The workers end only when the library does, so a send cannot fail while we exist.
        let _ = self.jobs.lock().unwrap().send(job);
    }

    /// Inserts a song under a fresh id derived from `id_base`, all under one lock (two songs
    /// of the same name can never get the same id); `place` runs under that lock with the
    /// id and returns the song's path (an upload renames its file there).
    fn insert_new(
        &self,
        id_base: &str,
        title: &str,
        kind: SongKind,
        format: Format,
        place: impl FnOnce(&str) -> std::io::Result<PathBuf>,
    ) -> std::io::Result<(String, PathBuf, SongInfo)> {
        let mut songs = self.songs.write().unwrap();
        let id = unique_id_in(&songs, id_base);
        let path = place(&id)?;
        let song = Song {
            id: id.clone(),
            title: title.to_string(),
            kind,
            path: path.clone(),
            container: format.container,
            status: SongStatus::Analyzing(0.0),
            duration_s: format.duration_s,
            sample_rate: format.sample_rate,
            channels: format.channels,
        };
        let info = song.info();
        songs.insert(id.clone(), song);
        Ok((id, path, info))
    }

    /// Adds a decoded song (the demo) and queues its analysis. Returns its info.
    pub fn add_decoded(&self, id_base: &str, title: &str, kind: SongKind, path: PathBuf, audio: DecodedAudio) -> SongInfo {
        let format = Format { container: Some(Container::Wav), sample_rate: Some(audio.sample_rate), channels: Some(audio.channels), duration_s: Some(audio.duration_s()) };
        let (id, _, info) = self.insert_new(id_base, title, kind, format, |_| Ok(path)).expect("nothing to fail");
        self.queue(Job::Decoded { id, audio });
        info
    }

    /// Adds an upload that passed [`decode::probe_file`]: the file at `incoming` is renamed
    /// to `<id>.<extension of its detected container>` in the uploads folder, under the same
    /// lock that reserves the id, and its analysis is queued.
    pub fn add_upload(&self, title: &str, probe: &Probe, incoming: &Path) -> std::io::Result<SongInfo> {
        let dir = self.uploads_dir.clone();
        let ext = probe.container.extension();
        let format = Format { container: Some(probe.container), sample_rate: Some(probe.sample_rate), channels: Some(probe.channels), duration_s: probe.duration_s };
        let (id, path, info) = self.insert_new(title, title, SongKind::Upload, format, |id| {
            let path = dir.join(format!("{id}.{ext}"));
            std::fs::rename(incoming, &path)?;
            Ok(path)
        })?;
        self.queue(Job::File { id, path });
        Ok(info)
    }

    /// Adds a file whose decoding waits for a worker (library scans at start-up).
    pub fn add_file(&self, title: &str, kind: SongKind, path: PathBuf) {
        let container = path.extension().and_then(|e| e.to_str()).and_then(Container::from_extension);
        let format = Format { container, ..Format::default() };
        if let Ok((id, path, _)) = self.insert_new(title, title, kind, format, |_| Ok(path)) {
            self.queue(Job::File { id, path });
        }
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

    fn still_listed(&self, id: &str) -> bool {
        self.songs.read().unwrap().contains_key(id)
    }

    /// Runs one job on the calling worker thread.
    fn run_job(&self, job: Job) {
        let (id, audio) = match job {
            Job::Decoded { id, audio } => (id, audio),
            Job::File { id, path } => {
                if !self.still_listed(&id) {
                    return; // deleted while queued
                }
                match contain_panic("decoding", || decode::decode_file_limited(&path, &self.limits)) {
                    Ok(d) => {
                        if let Some(s) = self.songs.write().unwrap().get_mut(&id) {
                            s.container = Some(d.container);
                            s.sample_rate = Some(d.audio.sample_rate);
                            s.channels = Some(d.audio.channels);
                            s.duration_s = Some(d.audio.duration_s());
                        }
                        (id, d.audio)
                    }
                    Err(e) => return self.set_status(&id, SongStatus::Failed(e.to_string())),
                }
            }
        };
        self.analyze(&id, audio);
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

    /// Scans `dir` (not recursively) for audio files of every container the decoder reads
    /// (so every format an upload may be stored as is found again at restart).
    pub fn scan_dir(&self, dir: &Path, kind: SongKind) -> raybeat_core::Result<usize> {
        let rd = std::fs::read_dir(dir).map_err(|e| raybeat_core::Error::io(dir, e))?;
        let mut paths: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file())
            .filter(|p| p.extension().and_then(|e| e.to_str()).and_then(Container::from_extension).is_some())
            .collect();
        paths.sort();
        for p in &paths {
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("song");
            self.add_file(stem, kind, p.clone());
        }
        Ok(paths.len())
    }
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

/// A worker's loop: one job at a time until the library is gone.
fn worker(rx: &Mutex<mpsc::Receiver<Job>>, lib: &Weak<Library>) {
    loop {
        let job = match rx.lock() {
            Ok(r) => r.recv(),
            Err(_) => return,
        };
        let Ok(job) = job else { return };
        let Some(lib) = lib.upgrade() else { return };
        lib.run_job(job);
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
