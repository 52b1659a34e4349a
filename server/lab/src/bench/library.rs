//! `raybeat bench library --songs N`: a music folder of N songs (hard links to one file, so
//! the disk holds one song) served by a real `raybeat serve` child process, as a user's
//! `--music` would be. Measures, on this machine:
//!
//! * the single-song analysis time (one worker, in this process, the same store code);
//! * the first scan: time until every song is ready, songs per second against single-song
//!   speed x workers, the server's peak and steady resident memory, sampled over time;
//! * a song played before its analysis is done: time from `play` to its first analysed
//!   frame (non-zero spectrum);
//! * a restart: time until the API answers and until every song is ready, and how many
//!   songs the restart analysed (should be none);
//! * search and sort through the REST API: p50/p99 over many requests;
//! * the store's size on disk.
//!
//! Prints a table and writes the data (and the memory/ready-over-time charts) for
//! docs/library.md. Only 127.0.0.1 is contacted.

use super::chart::{Chart, Point, Series};
use anyhow::{bail, Context};
use clap::Args;
use futures_util::{SinkExt, StreamExt};
use raybeat_store::{Library, SongKind, StoreConfig};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::Message;

#[derive(Args, Debug)]
pub struct BenchLibraryArgs {
    /// Songs in the folder.
    #[arg(long, default_value_t = 200)]
    pub songs: usize,
    /// The song every entry links to (default: the first --seconds of the demo, as WAV).
    #[arg(long)]
    pub source: Option<PathBuf>,
    /// Length of the default source song, seconds.
    #[arg(long, default_value_t = 180.0)]
    pub seconds: f64,
    /// Analysis workers of the server (default: its default, one per core).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Search and sort requests of each kind.
    #[arg(long, default_value_t = 200)]
    pub queries: usize,
    /// Where to keep the folder and the store (default: a temporary folder, removed after).
    #[arg(long)]
    pub dir: Option<PathBuf>,
    /// Write the results (JSON) and the charts' data here, e.g. docs/data/library-10000.json.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// (resident MB now, peak resident MB) of a process.
fn memory_mb(pid: u32) -> Option<(f64, f64)> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let field = |name: &str| -> Option<f64> { status.lines().find(|l| l.starts_with(name))?.split_whitespace().nth(1)?.parse::<f64>().ok().map(|kb| kb / 1024.0) };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// A plain HTTP/1.1 GET on loopback: (status, body).
fn http_get(addr: &str, path: &str) -> std::io::Result<(u16, String)> {
    let mut s = std::net::TcpStream::connect(addr)?;
    s.set_read_timeout(Some(Duration::from_secs(30)))?;
    write!(s, "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n")?;
    let mut buf = Vec::new();
    s.read_to_end(&mut buf)?;
    let text = String::from_utf8_lossy(&buf).to_string();
    let status = text.split_whitespace().nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    let body = text.split_once("\r\n\r\n").map(|(_, b)| b.to_string()).unwrap_or_default();
    // The body may be chunked; the JSON inside is what callers look for.
    Ok((status, body))
}

fn library_status(addr: &str) -> Option<serde_json::Value> {
    let (code, body) = http_get(addr, "/api/library").ok()?;
    if code != 200 {
        return None;
    }
    let start = body.find('{')?;
    let end = body.rfind('}')?;
    serde_json::from_str(&body[start..=end]).ok()
}

struct Server {
    child: Child,
    addr: String,
    started: Instant,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start_server(music: &Path, data: &Path, workers: Option<usize>) -> anyhow::Result<Server> {
    let exe = std::env::current_exe()?;
    let mut cmd = Command::new(exe);
    cmd.args(["serve", "--addr", "127.0.0.1:0", "--music"]).arg(music).arg("--data").arg(data);
    if let Some(w) = workers {
        cmd.args(["--analysis-workers", &w.to_string()]);
    }
    let started = Instant::now();
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::null()).spawn().context("starting raybeat serve")?;
    let mut line = String::new();
    BufReader::new(child.stdout.take().context("no stdout")?).read_line(&mut line)?;
    let url = line.split_whitespace().find(|w| w.starts_with("http://")).context("the server did not print its URL")?;
    let addr = url.trim_start_matches("http://").trim_end_matches('/').to_string();
    Ok(Server { child, addr, started })
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Seconds from `play` of `song` until a frame with a non-zero spectrum arrives.
async fn first_frame_s(addr: &str, song: &str) -> anyhow::Result<f64> {
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/api/ws")).await?;
    ws.send(Message::Text(r#"{"type":"hello","v":1}"#.into())).await?;
    let t0 = Instant::now();
    ws.send(Message::Text(format!(r#"{{"type":"play","song":"{song}","position":0.5}}"#).into())).await?;
    while t0.elapsed() < Duration::from_secs(60) {
        let Ok(Some(Ok(m))) = tokio::time::timeout(Duration::from_secs(5), ws.next()).await else { continue };
        let Message::Text(t) = m else { continue };
        let v: serde_json::Value = match serde_json::from_str(t.as_str()) {
            Ok(v) => v,
            Err(_) => continue,
        };
        if v["type"] == "frame" && v["frame"]["bands"].as_array().is_some_and(|b| b.iter().any(|x| x.as_f64().unwrap_or(0.0) > 0.0)) {
            return Ok(t0.elapsed().as_secs_f64());
        }
    }
    bail!("no analysed frame of {song} within 60 s")
}

/// The folder: N hard links to `source`, 500 to a sub-folder (as artist/album folders nest).
fn make_folder(music: &Path, source: &Path, n: usize) -> anyhow::Result<()> {
    let ext = source.extension().and_then(|e| e.to_str()).unwrap_or("wav");
    for i in 0..n {
        let sub = music.join(format!("artist-{:03}", i / 500));
        std::fs::create_dir_all(&sub)?;
        let p = sub.join(format!("song-{i:05}.{ext}"));
        if !p.exists() {
            std::fs::hard_link(source, &p).or_else(|_| std::fs::copy(source, &p).map(|_| ()))?;
        }
    }
    Ok(())
}

/// Songs the one-worker baseline analyses (its time per song is the median gap between
/// songs finishing, so the store's start-up is not counted as analysis).
const BASELINE_SONGS: usize = 9;

/// Seconds per song of a one-worker store in this process (the same code the server runs).
fn single_song_s(source: &Path, root: &Path) -> anyhow::Result<f64> {
    let music = root.join("single-music");
    std::fs::create_dir_all(&music)?;
    let ext = source.extension().and_then(|e| e.to_str()).unwrap_or("wav");
    for i in 0..BASELINE_SONGS {
        let p = music.join(format!("baseline-{i}.{ext}"));
        if !p.exists() {
            std::fs::hard_link(source, &p).or_else(|_| std::fs::copy(source, &p).map(|_| ()))?;
        }
    }
    let mut cfg = StoreConfig::new(root.join("single-data"), raybeat_core::audio::AnalyzerConfig::default());
    cfg.workers = 1;
    let lib = Library::open(cfg)?;
    let t0 = Instant::now();
    raybeat_store::scan(&lib, &music, SongKind::Library)?;
    let mut finished = Vec::new();
    loop {
        let s = lib.status();
        let done = s.ready + s.failed;
        while finished.len() < done {
            finished.push(t0.elapsed().as_secs_f64());
        }
        if done == s.total {
            break;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    anyhow::ensure!(lib.status().failed == 0, "the source song failed to analyse: {:?}", lib.rows().first().and_then(|r| r.error.clone()));
    let mut gaps: Vec<f64> = finished.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_by(|a, b| a.total_cmp(b));
    Ok(if gaps.is_empty() { finished[0] } else { gaps[gaps.len() / 2] })
}

pub fn run(a: BenchLibraryArgs) -> anyhow::Result<()> {
    anyhow::ensure!(a.songs >= 1, "--songs must be at least 1");
    let tmp = tempfile::tempdir()?;
    let root = a.dir.clone().unwrap_or_else(|| tmp.path().to_path_buf());
    std::fs::create_dir_all(&root)?;
    let source = match &a.source {
        Some(s) => s.clone(),
        None => {
            let p = root.join("source.wav");
            let part = raybeat_core::audio::demo_song().audio.first_seconds(a.seconds);
            std::fs::write(&p, raybeat_core::audio::decode::encode_wav_i16(&part))?;
            p
        }
    };
    let (music, data) = (root.join("music"), root.join("data"));
    make_folder(&music, &source, a.songs)?;
    let workers = a.workers.unwrap_or_else(raybeat_store::default_workers);
    eprintln!("single-song analysis (one worker) ...");
    let single = single_song_s(&source, &root)?;

    eprintln!("first scan of {} songs ...", a.songs);
    let server = start_server(&music, &data, a.workers)?;
    let pid = server.child.id();
    let answer_first = server.started.elapsed().as_secs_f64();
    let rt = tokio::runtime::Runtime::new()?;
    // A song at the end of the queue, played as soon as the scan has listed it (a user can
    // only click what the list shows): how many songs were queued before it, and how long
    // from `play` to its first analysed frame.
    let last = format!("song-{:05}", a.songs - 1);
    while http_get(&server.addr, &format!("/api/songs/{last}")).map(|r| r.0 != 200).unwrap_or(true) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let queued_ahead = library_status(&server.addr).and_then(|s| s["queued"].as_u64()).unwrap_or(0);
    let played = rt.block_on(first_frame_s(&server.addr, &last)).ok();
    let mut memory = Vec::new();
    let mut ready_curve = Vec::new();
    let mut peak = 0.0f64;
    let total = a.songs + 1; // + the demo
    let all_ready_s = loop {
        let t = server.started.elapsed().as_secs_f64();
        if let Some((rss, hwm)) = memory_mb(pid) {
            memory.push(Point { x: t, y: rss, label: String::new() });
            peak = peak.max(hwm);
        }
        if let Some(s) = library_status(&server.addr) {
            let done = s["ready"].as_u64().unwrap_or(0) + s["failed"].as_u64().unwrap_or(0);
            ready_curve.push(Point { x: t, y: done as f64, label: String::new() });
            if s["total"].as_u64() == Some(total as u64) && done == total as u64 && s["scanning"] == false {
                break t;
            }
        }
        if t > 24.0 * 3600.0 {
            bail!("not all songs ready after a day");
        }
        std::thread::sleep(Duration::from_millis(if t < 60.0 { 250 } else { 1000 }));
    };
    std::thread::sleep(Duration::from_secs(3));
    let (steady, hwm) = memory_mb(pid).unwrap_or((f64::NAN, f64::NAN));
    peak = peak.max(hwm);
    let failed = library_status(&server.addr).and_then(|s| s["failed"].as_u64()).unwrap_or(0);

    eprintln!("queries ...");
    let mut timings: Vec<(&str, Vec<f64>)> = Vec::new();
    type PathOf<'a> = Box<dyn Fn(usize) -> String + 'a>;
    let kinds: [(&str, PathOf); 4] = [
        ("search", Box::new(|i| format!("/api/songs?q=song-{:03}&limit=100", i % 1000))),
        ("sort by BPM", Box::new(|i| format!("/api/songs?sort=bpm&order=desc&offset={}&limit=100", (i * 97) % a.songs.max(1)))),
        ("sort by key", Box::new(|i| format!("/api/songs?sort=key&offset={}&limit=100", (i * 89) % a.songs.max(1)))),
        ("sort by title", Box::new(|i| format!("/api/songs?sort=title&offset={}&limit=100", (i * 83) % a.songs.max(1)))),
    ];
    for (name, path) in &kinds {
        let mut v = Vec::with_capacity(a.queries);
        for i in 0..a.queries {
            let t0 = Instant::now();
            let (code, _) = http_get(&server.addr, &path(i))?;
            anyhow::ensure!(code == 200, "{} answered {code}", path(i));
            v.push(t0.elapsed().as_secs_f64() * 1000.0);
        }
        v.sort_by(|x, y| x.total_cmp(y));
        timings.push((name, v));
    }
    drop(server);

    eprintln!("restart ...");
    let server = start_server(&music, &data, a.workers)?;
    let mut restart_answer = None;
    let restart_ready = loop {
        let t = server.started.elapsed().as_secs_f64();
        if let Some(s) = library_status(&server.addr) {
            restart_answer.get_or_insert(t);
            let done = s["ready"].as_u64().unwrap_or(0) + s["failed"].as_u64().unwrap_or(0);
            if done == total as u64 && s["scanning"] == false {
                break (t, s["analysed_since_start"].as_u64().unwrap_or(u64::MAX));
            }
        }
        if t > 3600.0 {
            bail!("not ready an hour after the restart");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let restart_rss = memory_mb(server.child.id()).map(|m| m.0).unwrap_or(f64::NAN);
    drop(server);
    let db_mb = ["library.sqlite", "library.sqlite-wal"].iter().filter_map(|f| std::fs::metadata(data.join(f)).ok()).map(|m| m.len() as f64 / 1e6).sum::<f64>();

    // Throughput over the scan itself (from the API's first answer, when the scan starts, to
    // the last song ready), in seconds of audio analysed per second, the demo included.
    let song_s = raybeat_core::audio::decode::probe_file(&source, &raybeat_core::audio::decode::DecodeLimits::NONE)
        .ok()
        .and_then(|p| p.duration_s)
        .unwrap_or(a.seconds);
    let demo_s = raybeat_core::audio::demo_song().audio.duration_s();
    let audio_per_s = (a.songs as f64 * song_s + demo_s) / (all_ready_s - answer_first).max(1e-3);
    let songs_per_s = audio_per_s / song_s;
    let ideal = workers as f64 / single;
    // Its file name only: the data files are committed.
    let source_name = source.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    println!("raybeat bench library: {} songs ({source_name} each, hard links), {workers} workers, {} cores", a.songs, std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    println!("| measure | value |");
    println!("|---|---|");
    println!("| single-song analysis (1 worker, median of {} in a row) | {single:.3} s |", BASELINE_SONGS - 1);
    println!("| first scan: API answering | {answer_first:.2} s |");
    println!("| first scan: all {} songs ready (+ the demo) | {all_ready_s:.1} s |", a.songs);
    println!("| throughput during the scan | {songs_per_s:.2} songs/s ({audio_per_s:.0} s of audio a second) = {:.0}% of single-song speed x {workers} workers ({ideal:.2}/s) |", 100.0 * songs_per_s / ideal);
    println!("| resident memory: peak during the scan | {peak:.0} MB |");
    println!("| resident memory: steady after the scan | {steady:.0} MB |");
    match played {
        Some(s) => println!("| song at the end of the queue ({queued_ahead} queued), played: first analysed frame | {s:.2} s |"),
        None => println!("| song at the end of the queue ({queued_ahead} queued), played: first analysed frame | none within 60 s |"),
    }
    println!("| restart: API answering | {:.2} s |", restart_answer.unwrap_or(f64::NAN));
    println!("| restart: every song ready | {:.2} s, {} songs analysed |", restart_ready.0, restart_ready.1);
    println!("| restart: resident memory | {restart_rss:.0} MB |");
    for (name, v) in &timings {
        println!("| {name} (REST, limit 100) p50 / p99 | {:.1} / {:.1} ms |", percentile(v, 0.5), percentile(v, 0.99));
    }
    println!("| store on disk | {db_mb:.0} MB ({:.2} MB a song) |", db_mb / total as f64);
    println!("| failed songs | {failed} |");

    if let Some(out) = &a.out {
        let result = serde_json::json!({
            "songs": a.songs, "workers": workers, "source": source_name, "single_song_s": single,
            "first_answer_s": answer_first, "all_ready_s": all_ready_s, "songs_per_s": songs_per_s, "throughput_ratio": songs_per_s / ideal,
            "peak_rss_mb": peak, "steady_rss_mb": steady, "played_first_frame_s": played, "played_queued_ahead": queued_ahead,
            "restart_answer_s": restart_answer, "restart_ready_s": restart_ready.0, "restart_analysed": restart_ready.1, "restart_rss_mb": restart_rss,
            "queries_ms": timings.iter().map(|(n, v)| serde_json::json!({"kind": n, "p50": percentile(v, 0.5), "p99": percentile(v, 0.99)})).collect::<Vec<_>>(),
            "db_mb": db_mb, "failed": failed, "command": super::chart::this_command(),
        });
        if let Some(d) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d)?;
        }
        std::fs::write(out, serde_json::to_string_pretty(&result)? + "\n")?;
        let stem = out.with_extension("");
        let chart = |title: &str, y: &str, name: &str, points: Vec<Point>| Chart {
            title: title.into(),
            x_label: "seconds since the server started".into(),
            y_label: y.into(),
            label_name: String::new(),
            source: super::chart::this_command(),
            series: vec![Series { name: name.into(), points }],
        };
        chart(&format!("First scan of {} songs: server memory", a.songs), "resident MB", "resident memory", memory).write(&PathBuf::from(format!("{}-memory.svg", stem.display())))?;
        chart(&format!("First scan of {} songs: songs ready", a.songs), "songs ready", "ready", ready_curve).write(&PathBuf::from(format!("{}-ready.svg", stem.display())))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}
