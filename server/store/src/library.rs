//! The song library: rows in memory (the index the API queries), the database behind them,
//! the analysis queue and its workers, and the frames of the songs being played.
//!
//! A song is analysed once: its frames and results go to the database in one transaction
//! and a restart serves them as they are. Workers (a fixed number, at a lower CPU priority
//! than the frame streams) take songs from the queue one at a time; each decodes its song
//! packet by packet into the streaming analysis, so a worker holds one packet, the
//! analysers' state and the song's compressed frames, whatever the song's length. The song
//! a client plays jumps the queue: if every worker is busy it runs on the play lane, one
//! extra thread kept for it, and its frames are served block by block as they are made.

use crate::columns::BLOCK_FORMAT;
use crate::db::Db;
use crate::frames::{FrameCursor, FrameWriter, SongFrames};
use crate::query::{self, Query};
use crate::row::{ResultColumns, SongKind, SongRow, Status};
use raybeat_core::audio::analyzer::AnalyzerConfig;
use raybeat_core::audio::decode::{self, DecodeLimits, DecodedAudio, Probe};
use raybeat_core::{Error, Result, SongAnalyzer, SongSummary};
use std::collections::{BTreeMap, HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, RwLock, Weak};
use tokio::sync::broadcast;

/// Bump when the analysis makes different results from the same audio (a new beat
/// tracker, say): every stored result with another key is redone in the background.
/// 2: downbeats from chroma change and low accent, bars of 2, 3 or 4 beats.
/// 3: the bass band's vote on the beat against its off-beat (audio/bass_phase.rs).
pub const ANALYSIS_VERSION: u32 = 3;

/// The key a stored result is valid under: analysis, frame layout, mood model, block
/// format and the analyser's settings.
pub fn analysis_key(cfg: &AnalyzerConfig) -> String {
    let settings = serde_json::to_string(cfg).unwrap_or_default();
    let h = blake3::hash(settings.as_bytes()).to_hex();
    format!(
        "a{ANALYSIS_VERSION}.f{}.m{}.b{BLOCK_FORMAT}.{}",
        raybeat_core::frame::FRAME_VERSION,
        raybeat_core::mood::model::MODEL_VERSION,
        &h[..12]
    )
}

/// How the library runs.
#[derive(Debug, Clone)]
pub struct StoreConfig {
    /// The database goes here (`library.sqlite`).
    pub data_dir: PathBuf,
    pub uploads_dir: PathBuf,
    pub analyzer: AnalyzerConfig,
    pub limits: DecodeLimits,
    /// Analysis worker threads.
    pub workers: usize,
    /// Niceness of the worker threads (0 = as the server; 10 leaves the frame streams first).
    pub nice: i32,
    /// Compressed frames kept in memory for played songs (least recently used go first).
    pub frame_cache_bytes: usize,
}

impl StoreConfig {
    pub fn new(data_dir: PathBuf, analyzer: AnalyzerConfig) -> Self {
        StoreConfig {
            uploads_dir: data_dir.join("uploads"),
            data_dir,
            analyzer,
            limits: DecodeLimits::server_default(),
            workers: default_workers(),
            nice: 10,
            frame_cache_bytes: 64 << 20,
        }
    }
}

/// As many workers as cores, 1 to 16 (the throughput target is per core); the
/// server's streams keep priority through the workers' niceness.
pub fn default_workers() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).clamp(1, 16)
}

/// Progress of one song, for sessions.
#[derive(Debug, Clone)]
pub struct ProgressEvent {
    pub song: String,
    pub progress: f32,
    pub status: &'static str,
}

/// The library's counts (`GET /api/library`, every page of `GET /api/songs`, the `library`
/// WebSocket message).
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, utoipa::ToSchema)]
pub struct LibraryStatus {
    pub total: usize,
    pub ready: usize,
    pub analyzing: usize,
    pub queued: usize,
    pub failed: usize,
    /// 0..1 over all songs (a song in analysis counts by its fraction).
    pub progress: f32,
    pub scanning: bool,
    /// Analyses started since the server started (0 after a restart with nothing new).
    pub analysed_since_start: usize,
}

struct Entry {
    row: SongRow,
    /// Frames of an analysis in progress (served while it runs).
    growing: Option<Arc<SongFrames>>,
    /// The stored result is of an older analysis version (or file): redo it, serve it meanwhile.
    redo: bool,
}

#[derive(Default)]
struct Index {
    songs: BTreeMap<String, Entry>,
    by_path: HashMap<PathBuf, String>,
}

impl Index {
    fn insert(&mut self, row: SongRow) {
        self.by_path.insert(row.path.clone(), row.id.clone());
        self.songs.insert(row.id.clone(), Entry { row, growing: None, redo: false });
    }
    fn remove(&mut self, id: &str) -> Option<Entry> {
        let e = self.songs.remove(id)?;
        self.by_path.remove(&e.row.path);
        Some(e)
    }
    /// A fresh id based on `base` that no song has.
    fn unique_id(&self, base: &str) -> String {
        let base = slug(base);
        if !self.songs.contains_key(&base) {
            return base;
        }
        (2..).map(|n| format!("{base}-{n}")).find(|id| !self.songs.contains_key(id)).expect("unbounded")
    }
}

#[derive(Default)]
struct Queue {
    ids: VecDeque<String>,
    /// The song the play lane should take next.
    urgent: Option<String>,
    closed: bool,
}

/// The queue the workers wait on. They hold it (not the library) while they wait, so the
/// library can be dropped, which closes the queue and ends them.
#[derive(Default)]
struct Jobs {
    queue: Mutex<Queue>,
    wake: Condvar,
    busy: AtomicUsize,
}

impl Jobs {
    /// The next job: the play lane takes only urgent songs, workers the queue (urgent first).
    fn next(&self, play_lane: bool) -> Option<String> {
        let mut q = self.queue.lock().unwrap();
        loop {
            if q.closed {
                return None;
            }
            if let Some(id) = q.urgent.take() {
                return Some(id);
            }
            if !play_lane {
                if let Some(id) = q.ids.pop_front() {
                    return Some(id);
                }
            }
            q = self.wake.wait(q).unwrap();
        }
    }
}

pub struct Library {
    index: RwLock<Index>,
    db: Db,
    pub cfg: StoreConfig,
    key: String,
    jobs: Arc<Jobs>,
    /// Songs whose analysis is running (so the play lane does not start a second one).
    running: Mutex<std::collections::HashSet<String>>,
    pub progress_tx: broadcast::Sender<ProgressEvent>,
    scanning: AtomicBool,
    /// Analyses started since the library opened (tests and the benchmark check that a
    /// restart starts none).
    analyses: AtomicUsize,
    cache: Mutex<VecDeque<(String, Arc<SongFrames>)>>,
    /// The embedded demo's samples (analysed from memory, not from its WAV).
    demo: Mutex<Option<&'static DecodedAudio>>,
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

/// Runs a background job so that a panic in it (a decoder bug on a hostile file, say)
/// marks that one song failed instead of leaving it "analyzing" for ever.
pub fn contain_panic<T>(what: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".into());
        Err(Error::Internal(format!("{what} failed unexpectedly: {why}")))
    })
}

/// Lowers the calling thread's CPU priority (on Linux a thread id names one thread, so
/// only this worker is reniced). Failure only costs the priority, so it is ignored.
fn renice_this_thread(nice: i32) {
    let _ = rustix::process::setpriority_process(Some(rustix::thread::gettid()), nice);
}

/// (size, mtime in ns) of a file.
pub fn stat(path: &Path) -> std::io::Result<(u64, i64)> {
    let m = std::fs::metadata(path)?;
    let mtime = m.modified().ok().and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok()).map(|d| d.as_nanos() as i64).unwrap_or(0);
    Ok((m.len(), mtime))
}

/// blake3 of a file's bytes, hex.
pub fn hash_file(path: &Path) -> std::io::Result<String> {
    let mut h = blake3::Hasher::new();
    h.update_reader(std::fs::File::open(path)?)?;
    Ok(h.finalize().to_hex().to_string())
}

/// Why an analysis stopped early on purpose.
const CANCELLED: &str = "the song left the library during its analysis";

impl Library {
    /// Opens the database under `cfg.data_dir` and starts the workers. Every stored song is
    /// served as stored; songs left pending by the last run, and results of an older
    /// analysis version, are queued.
    pub fn open(cfg: StoreConfig) -> Result<Arc<Library>> {
        std::fs::create_dir_all(&cfg.data_dir).map_err(|e| Error::io(&cfg.data_dir, e))?;
        let db = Db::open(&cfg.data_dir.join("library.sqlite"))?;
        let key = analysis_key(&cfg.analyzer);
        let (progress_tx, _) = broadcast::channel(1024);
        let mut index = Index::default();
        let mut todo = Vec::new();
        for row in db.all_songs()? {
            let stale = row.status == Status::Ready && row.analysis_key.as_deref() != Some(key.as_str());
            if row.status == Status::Queued || stale {
                todo.push(row.id.clone());
            }
            index.insert(row);
            if stale {
                if let Some(e) = index.songs.get_mut(todo.last().expect("pushed")) {
                    e.redo = true;
                }
            }
        }
        let workers = cfg.workers.max(1);
        let nice = cfg.nice;
        let lib = Arc::new(Library {
            index: RwLock::new(index),
            db,
            cfg,
            key,
            jobs: Arc::new(Jobs::default()),
            running: Mutex::new(Default::default()),
            progress_tx,
            scanning: AtomicBool::new(false),
            analyses: AtomicUsize::new(0),
            cache: Mutex::new(VecDeque::new()),
            demo: Mutex::new(None),
        });
        for id in todo {
            lib.enqueue(id);
        }
        for n in 0..workers {
            let (weak, jobs) = (Arc::downgrade(&lib), Arc::clone(&lib.jobs));
            let _ = std::thread::Builder::new().name(format!("analysis-{n}")).spawn(move || {
                renice_this_thread(nice);
                worker_loop(&jobs, &weak, false)
            });
        }
        let (weak, jobs) = (Arc::downgrade(&lib), Arc::clone(&lib.jobs));
        let _ = std::thread::Builder::new().name("analysis-play".into()).spawn(move || worker_loop(&jobs, &weak, true));
        Ok(lib)
    }

    pub fn db(&self) -> &Db {
        &self.db
    }

    /// Analyses started since the library opened.
    pub fn analyses_started(&self) -> usize {
        self.analyses.load(Ordering::Relaxed)
    }

    pub fn analysis_key(&self) -> &str {
        &self.key
    }

    /// Stops the workers after their current song (the server is shutting down).
    pub fn close(&self) {
        self.jobs.queue.lock().unwrap().closed = true;
        self.jobs.wake.notify_all();
    }

    fn enqueue(&self, id: String) {
        let mut q = self.jobs.queue.lock().unwrap();
        if !q.ids.contains(&id) {
            q.ids.push_back(id);
        }
        drop(q);
        self.jobs.wake.notify_all();
    }

    /// A client wants this song now: it goes to the front of the queue, and to the play
    /// lane when every worker is busy. No-op for a song ready or already in analysis.
    pub fn prioritise(&self, id: &str) {
        let queued = {
            let idx = self.index.read().unwrap();
            idx.songs.get(id).is_some_and(|e| e.row.status == Status::Queued || e.redo)
        };
        if !queued || self.running.lock().unwrap().contains(id) {
            return;
        }
        let mut q = self.jobs.queue.lock().unwrap();
        q.ids.retain(|x| x != id);
        if self.jobs.busy.load(Ordering::SeqCst) >= self.cfg.workers.max(1) && q.urgent.is_none() {
            q.urgent = Some(id.to_string());
        } else {
            q.ids.push_front(id.to_string());
        }
        drop(q);
        self.jobs.wake.notify_all();
    }

    /// The rows and statuses of a query's page, and how many rows match.
    pub fn query(&self, q: &Query) -> (usize, Vec<(SongRow, Status)>) {
        let idx = self.index.read().unwrap();
        let (total, page) = query::run(idx.songs.values().map(|e| (&e.row, &e.row.status)), q);
        (total, page.into_iter().map(|(r, s)| (r.clone(), s.clone())).collect())
    }

    /// Every row, by id.
    pub fn rows(&self) -> Vec<SongRow> {
        self.index.read().unwrap().songs.values().map(|e| e.row.clone()).collect()
    }

    pub fn row(&self, id: &str) -> Option<SongRow> {
        self.index.read().unwrap().songs.get(id).map(|e| e.row.clone())
    }

    pub fn len(&self) -> usize {
        self.index.read().unwrap().songs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn status(&self) -> LibraryStatus {
        let idx = self.index.read().unwrap();
        let mut s = LibraryStatus { total: idx.songs.len(), scanning: self.scanning.load(Ordering::Relaxed), analysed_since_start: self.analyses_started(), ..Default::default() };
        let mut done = 0.0f64;
        for e in idx.songs.values() {
            match e.row.status {
                Status::Queued => s.queued += 1,
                Status::Analyzing(p) => {
                    s.analyzing += 1;
                    done += p as f64;
                }
                Status::Ready => {
                    s.ready += 1;
                    done += 1.0;
                }
                Status::Failed => {
                    s.failed += 1;
                    done += 1.0;
                }
            }
        }
        s.progress = if s.total == 0 { 1.0 } else { (done / s.total as f64) as f32 };
        s
    }

    /// The stored summary of a ready song (beats, onsets, mood with its timeline).
    pub fn summary(&self, id: &str) -> Option<SongSummary> {
        self.db.load_summary(id).ok().flatten()
    }

    /// A cursor over the song's frames: the stored ones of a ready song (read from the
    /// database once and cached), or those of its analysis in progress. None when the song
    /// has none yet.
    pub fn frames(&self, id: &str) -> Option<FrameCursor> {
        {
            let idx = self.index.read().unwrap();
            let e = idx.songs.get(id)?;
            if e.row.status != Status::Ready {
                return e.growing.clone().map(FrameCursor::new);
            }
        }
        let mut cache = self.cache.lock().unwrap();
        if let Some(pos) = cache.iter().position(|(k, _)| k == id) {
            let hit = cache.remove(pos).expect("found");
            let frames = Arc::clone(&hit.1);
            cache.push_front(hit);
            return Some(FrameCursor::new(frames));
        }
        drop(cache);
        let blocks = self.db.load_blocks(id).ok()?;
        let frames = SongFrames::from_blocks(blocks);
        self.cache_frames(id, Arc::clone(&frames));
        Some(FrameCursor::new(frames))
    }

    fn cache_frames(&self, id: &str, frames: Arc<SongFrames>) {
        let mut cache = self.cache.lock().unwrap();
        cache.retain(|(k, _)| k != id);
        cache.push_front((id.to_string(), frames));
        let mut total: usize = cache.iter().map(|(_, f)| f.bytes()).sum();
        while total > self.cfg.frame_cache_bytes && cache.len() > 1 {
            if let Some((_, f)) = cache.pop_back() {
                total -= f.bytes();
            }
        }
    }

    fn send_progress(&self, id: &str, status: &Status) {
        let _ = self.progress_tx.send(ProgressEvent { song: id.to_string(), progress: status.progress(), status: status.label() });
    }

    /// Adds the embedded demo song (its WAV written to `wav_path` for the page's player).
    /// Analysed from memory, and only when its audio differs from what was stored.
    pub fn add_demo(&self, id: &str, title: &str, audio: &'static DecodedAudio, wav_path: PathBuf) -> Result<()> {
        let wav = decode::encode_wav_i16(audio);
        let hash = blake3::hash(&wav).to_hex().to_string();
        // The file on disk is this WAV when the stored row has its hash and size (no need
        // to read 15 MB back at every start).
        let stored = self.index.read().unwrap().songs.get(id).map(|e| (e.row.hash.clone(), e.row.size));
        let on_disk = std::fs::metadata(&wav_path).map(|m| m.len()).ok();
        if stored != Some((Some(hash.clone()), wav.len() as u64)) || on_disk != Some(wav.len() as u64) {
            std::fs::write(&wav_path, &wav).map_err(|e| Error::io(&wav_path, e))?;
        }
        *self.demo.lock().unwrap() = Some(audio);
        let (size, mtime) = stat(&wav_path).map_err(|e| Error::io(&wav_path, e))?;
        let mut idx = self.index.write().unwrap();
        let fresh = match idx.songs.get(id) {
            Some(e) => e.row.hash.as_deref() == Some(&hash) && e.row.status == Status::Ready && !e.redo,
            None => false,
        };
        if fresh {
            return Ok(());
        }
        let mut row = idx.songs.get(id).map(|e| e.row.clone()).unwrap_or_else(|| SongRow::new(id.into(), SongKind::Demo, wav_path.clone(), title.into()));
        let had_result = row.status == Status::Ready;
        (row.path, row.size, row.mtime_ns, row.hash) = (wav_path, size, mtime, Some(hash));
        row.container = Some(decode::Container::Wav);
        if !had_result {
            row.status = Status::Queued;
        }
        self.db.put_song(&row)?;
        idx.remove(id);
        idx.insert(row);
        if let Some(e) = idx.songs.get_mut(id) {
            e.redo = had_result;
        }
        drop(idx);
        self.enqueue(id.to_string());
        Ok(())
    }

    /// Adds an upload that passed [`decode::probe_file`]: the file at `incoming` is renamed
    /// to `<id>.<extension of its detected container>` in the uploads folder, under the lock
    /// that reserves the id (two uploads of one name never get one id), stored and queued.
    pub fn add_upload(&self, title: &str, probe: &Probe, incoming: &Path) -> Result<SongRow> {
        std::fs::create_dir_all(&self.cfg.uploads_dir).map_err(|e| Error::io(&self.cfg.uploads_dir, e))?;
        let mut idx = self.index.write().unwrap();
        let id = idx.unique_id(title);
        let path = self.cfg.uploads_dir.join(format!("{id}.{}", probe.container.extension()));
        std::fs::rename(incoming, &path).map_err(|e| Error::io(&path, e))?;
        let mut row = SongRow::new(id.clone(), SongKind::Upload, path.clone(), title.to_string());
        row.container = Some(probe.container);
        row.sample_rate = Some(probe.sample_rate);
        row.channels = Some(probe.channels);
        row.duration_s = probe.duration_s;
        if let Ok((size, mtime)) = stat(&path) {
            (row.size, row.mtime_ns) = (size, mtime);
        }
        if let Err(e) = self.db.put_song(&row) {
            let _ = std::fs::remove_file(&path);
            return Err(e.into());
        }
        idx.insert(row.clone());
        drop(idx);
        self.enqueue(id);
        Ok(row)
    }

    /// Removes a song from the library (and its upload file). The demo stays.
    pub fn remove(&self, id: &str) -> Result<Option<SongRow>> {
        let mut idx = self.index.write().unwrap();
        if idx.songs.get(id).is_some_and(|e| e.row.kind == SongKind::Demo) {
            return Ok(None);
        }
        let Some(e) = idx.remove(id) else { return Ok(None) };
        drop(idx);
        self.db.delete_song(id)?;
        self.cache.lock().unwrap().retain(|(k, _)| k != id);
        if e.row.kind == SongKind::Upload {
            let _ = std::fs::remove_file(&e.row.path);
        }
        Ok(Some(e.row))
    }

    pub(crate) fn set_scanning(&self, on: bool) {
        self.scanning.store(on, Ordering::Relaxed);
    }

    /// Applies a scan's findings: new rows, changed rows (re-analysed, the old result served
    /// until then), rows whose file is gone. One transaction for the database.
    ///
    /// The findings may be stale: the folder was listed without the index lock, so an upload
    /// (or the watcher) may have added a song since. Under the lock, a "new" file that already
    /// has a row is skipped, and a "gone" row whose file exists is kept (a scan that listed the
    /// uploads folder just before an upload landed would otherwise delete that upload's row).
    /// Returns how many rows were added and removed.
    pub(crate) fn apply_scan(&self, added: Vec<SongRow>, changed: Vec<SongRow>, touched: Vec<SongRow>, gone: Vec<String>) -> Result<(usize, usize)> {
        let mut idx = self.index.write().unwrap();
        let known: std::collections::HashSet<PathBuf> = idx.songs.values().map(|e| e.row.path.clone()).collect();
        let gone: Vec<String> = gone.into_iter().filter(|id| idx.songs.get(id).is_some_and(|e| !e.row.path.exists())).collect();
        let mut added_rows = Vec::with_capacity(added.len());
        for mut row in added {
            if known.contains(&row.path) {
                continue;
            }
            row.id = idx.unique_id(&row.id);
            idx.insert(row.clone());
            added_rows.push(row);
        }
        let mut requeue = Vec::new();
        for row in changed.iter().chain(&touched) {
            if let Some(e) = idx.songs.get_mut(&row.id) {
                let is_changed = changed.iter().any(|c| c.id == row.id);
                e.row = row.clone();
                if is_changed {
                    if e.row.status == Status::Ready {
                        e.redo = true;
                    } else {
                        e.row.status = Status::Queued;
                        e.row.error = None;
                    }
                    requeue.push(row.id.clone());
                }
            }
        }
        for id in &gone {
            idx.remove(id);
        }
        let mut rows: Vec<SongRow> = added_rows.clone();
        rows.extend(requeue.iter().chain(touched.iter().map(|r| &r.id)).filter_map(|id| idx.songs.get(id).map(|e| e.row.clone())));
        drop(idx);
        self.db.put_songs(&rows)?;
        for id in &gone {
            self.db.delete_song(id)?;
            self.cache.lock().unwrap().retain(|(k, _)| k != id);
        }
        let counts = (added_rows.len(), gone.len());
        for r in added_rows {
            self.enqueue(r.id);
        }
        for id in requeue {
            self.enqueue(id);
        }
        Ok(counts)
    }

    /// The rows whose file lies under `dir` (the scan compares them with the folder).
    pub(crate) fn rows_under(&self, dir: &Path, kind: SongKind) -> HashMap<PathBuf, SongRow> {
        let idx = self.index.read().unwrap();
        idx.songs.values().filter(|e| e.row.kind == kind && e.row.path.starts_with(dir)).map(|e| (e.row.path.clone(), e.row.clone())).collect()
    }

    /// Analyses one song on the calling thread and stores the result.
    fn run_job(&self, id: &str) {
        if !self.running.lock().unwrap().insert(id.to_string()) {
            return; // the play lane or another worker has it
        }
        let started = {
            let mut idx = self.index.write().unwrap();
            match idx.songs.get_mut(id) {
                Some(e) if e.row.status == Status::Queued || e.redo => {
                    let frames = SongFrames::growing();
                    if e.row.status != Status::Ready {
                        e.row.status = Status::Analyzing(0.0);
                        e.growing = Some(Arc::clone(&frames));
                    }
                    Some((e.row.clone(), frames))
                }
                _ => None,
            }
        };
        if let Some((row, frames)) = started {
            self.analyses.fetch_add(1, Ordering::Relaxed);
            if row.status != Status::Ready {
                self.send_progress(id, &row.status);
            }
            let outcome = contain_panic("analysis", || self.analyze(&row, Arc::clone(&frames)));
            self.finish_job(row, outcome, frames);
        }
        self.running.lock().unwrap().remove(id);
    }

    fn set_progress(&self, id: &str, p: f32) {
        let mut idx = self.index.write().unwrap();
        if let Some(e) = idx.songs.get_mut(id) {
            if let Status::Analyzing(_) = e.row.status {
                e.row.status = Status::Analyzing(p.clamp(0.0, 0.99));
                let st = e.row.status.clone();
                drop(idx);
                self.send_progress(id, &st);
            }
        }
    }

    /// Decodes and analyses `row`'s song into `frames`; the summary, and what the decode
    /// learnt of the file (tags, format, hash).
    fn analyze(&self, row: &SongRow, frames: Arc<SongFrames>) -> Result<(SongSummary, SongRow)> {
        let mut out = row.clone();
        let mut writer = FrameWriter::new(frames);
        let mut analyzer: Option<SongAnalyzer> = None;
        let mut last_progress = 0.0f32;
        let expected_s = std::cell::Cell::new(row.duration_s.unwrap_or(0.0));
        let cfg = &self.cfg.analyzer;
        let id = row.id.clone();
        let mut feed = |rate: u32, channels: u16, samples: &[f32], an: &mut Option<SongAnalyzer>| -> Result<()> {
            if an.is_none() {
                *an = Some(SongAnalyzer::new(rate, channels, cfg)?);
            }
            let a = an.as_mut().expect("made above");
            a.push(samples, &mut |f| writer.push(&f));
            if expected_s.get() > 0.0 {
                let p = (a.seconds() / expected_s.get()) as f32;
                if p - last_progress >= 0.05 {
                    last_progress = p;
                    if !self.index.read().unwrap().songs.contains_key(&id) {
                        return Err(Error::Internal(CANCELLED.into()));
                    }
                    self.set_progress(&id, p);
                }
            }
            Ok(())
        };
        let demo = if row.kind == SongKind::Demo { *self.demo.lock().unwrap() } else { None };
        if let Some(audio) = demo {
            expected_s.set(audio.duration_s());
            for c in audio.interleaved.chunks(1 << 14) {
                feed(audio.sample_rate, audio.channels, c, &mut analyzer)?;
            }
            out.duration_s = Some(audio.duration_s());
            out.sample_rate = Some(audio.sample_rate);
            out.channels = Some(audio.channels);
        } else {
            let (size, mtime) = stat(&row.path).map_err(|e| Error::user_file(&row.path, e))?;
            out.hash = Some(hash_file(&row.path).map_err(|e| Error::user_file(&row.path, e))?);
            (out.size, out.mtime_ns) = (size, mtime);
            let end = decode::stream_file(
                &row.path,
                &self.cfg.limits,
                &mut |h| {
                    if let Some(n) = h.stated_frames.filter(|_| h.sample_rate > 0) {
                        expected_s.set(n as f64 / h.sample_rate as f64);
                    }
                },
                &mut |c| feed(c.sample_rate, c.channels, c.samples, &mut analyzer),
            )?;
            let tags = end.tags.clone();
            out.container = Some(end.container);
            out.duration_s = Some(end.duration_s());
            out.sample_rate = Some(end.sample_rate);
            out.channels = Some(end.channels);
            if let Some(t) = tags.title {
                out.title = t;
            }
            (out.artist, out.album, out.track) = (tags.artist, tags.album, tags.track);
        }
        let analyzer = analyzer.ok_or_else(|| Error::bad_input(row.path.display().to_string(), "contains no audio samples"))?;
        let summary = analyzer.finish(&mut |f| writer.push(&f));
        writer.finish();
        Ok((summary, out))
    }

    fn finish_job(&self, row: SongRow, outcome: Result<(SongSummary, SongRow)>, frames: Arc<SongFrames>) {
        let id = row.id.clone();
        let mut stored = match outcome {
            Ok((summary, mut out)) => {
                out.status = Status::Ready;
                out.error = None;
                out.analysis_key = Some(self.key.clone());
                out.result = Some(ResultColumns::of(&summary));
                match self.db.save_analysis(&out, &summary, &frames.blocks()) {
                    Ok(()) => out,
                    Err(e) => failed(row, format!("could not store the analysis: {e}")),
                }
            }
            Err(e) if e.to_string().contains(CANCELLED) => return,
            Err(e) => {
                // A re-analysis that fails keeps the result it had.
                if row.status == Status::Ready {
                    tracing::warn!("re-analysis of {id} failed, keeping the stored result: {e}");
                    let mut idx = self.index.write().unwrap();
                    if let Some(en) = idx.songs.get_mut(&id) {
                        en.redo = false;
                    }
                    return;
                }
                let f = failed(row, e.to_string());
                if let Err(e) = self.db.put_song(&f) {
                    tracing::warn!("could not store the failure of {id}: {e}");
                }
                f
            }
        };
        let mut idx = self.index.write().unwrap();
        let Some(e) = idx.songs.get_mut(&id) else { return }; // deleted meanwhile
        // Keep what the API set since (nothing today), and the id.
        stored.id = id.clone();
        e.row = stored;
        e.growing = None;
        e.redo = false;
        let (st, kind) = (e.row.status.clone(), e.row.kind);
        drop(idx);
        // A session playing the song reads the stored frames back (one read) when it hears
        // "ready"; caching every analysed song here would fill the cache during a scan.
        drop(frames);
        if kind == SongKind::Demo && st == Status::Ready {
            // Nothing more to analyse from memory.
            self.demo.lock().unwrap().take();
        }
        self.send_progress(&id, &st);
    }
}

fn failed(mut row: SongRow, why: String) -> SongRow {
    row.status = Status::Failed;
    row.error = Some(why);
    row
}

/// A worker's loop: one song at a time until the library is gone or closed.
fn worker_loop(jobs: &Jobs, lib: &Weak<Library>, play_lane: bool) {
    while let Some(id) = jobs.next(play_lane) {
        let Some(l) = lib.upgrade() else { return };
        // The play lane counts as busy too, so while it runs a second urgent song waits in
        // the queue's front.
        jobs.busy.fetch_add(1, Ordering::SeqCst);
        l.run_job(&id);
        jobs.busy.fetch_sub(1, Ordering::SeqCst);
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        self.close();
    }
}
