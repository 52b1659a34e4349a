//! `raybeat library scan DIR` / `raybeat library status`: the library store from the
//! command line (the same store `serve --data` uses), and the progress line both share.

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use raybeat_store::{Library, SongKind, Status, StoreConfig};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

#[derive(Args, Debug)]
pub struct LibraryArgs {
    #[command(subcommand)]
    pub cmd: LibraryCommand,
}

#[derive(Subcommand, Debug)]
pub enum LibraryCommand {
    /// Scan a music folder into the store and analyse what is new or changed, with progress.
    Scan(ScanArgs),
    /// Counts of the store: songs ready, queued, failed; the database's integrity check.
    Status(StatusArgs),
}

#[derive(Args, Debug)]
pub struct ScanArgs {
    /// The music folder (scanned recursively).
    pub dir: PathBuf,
    /// The data folder whose store to fill (what `serve --data` reads).
    #[arg(long, default_value = "raybeat-data")]
    pub data: PathBuf,
    /// Analysis worker threads (default: one per core).
    #[arg(long)]
    pub workers: Option<usize>,
}

#[derive(Args, Debug)]
pub struct StatusArgs {
    #[arg(long, default_value = "raybeat-data")]
    pub data: PathBuf,
}

pub fn run(a: LibraryArgs) -> anyhow::Result<()> {
    match a.cmd {
        LibraryCommand::Scan(s) => scan(s),
        LibraryCommand::Status(s) => status(s),
    }
}

fn open(data: PathBuf, workers: Option<usize>) -> anyhow::Result<Arc<Library>> {
    let mut cfg = StoreConfig::new(data, raybeat_core::audio::AnalyzerConfig::default());
    if let Some(n) = workers {
        anyhow::ensure!(n >= 1, "--workers must be at least 1");
        cfg.workers = n;
    }
    // The command line is the only thing running: no need to yield to frame streams.
    cfg.nice = 0;
    Ok(Library::open(cfg)?)
}

fn scan(a: ScanArgs) -> anyhow::Result<()> {
    if !a.dir.is_dir() {
        return Err(raybeat_core::Error::bad_input(a.dir.display().to_string(), "is not a folder").into());
    }
    let lib = open(a.data, a.workers)?;
    let report = raybeat_store::scan(&lib, &a.dir, SongKind::Library)?;
    println!("{}: {} audio files: {} new, {} changed, {} gone, {} unchanged", a.dir.display(), report.files, report.added, report.changed, report.removed, report.unchanged);
    follow(&lib, true);
    let s = lib.status();
    println!("library: {} songs, {} ready, {} failed", s.total, s.ready, s.failed);
    Ok(())
}

/// Reads the database alone: opening the library would start its workers on pending songs.
fn status(a: StatusArgs) -> anyhow::Result<()> {
    let path = a.data.join("library.sqlite");
    if !path.is_file() {
        return Err(raybeat_core::Error::bad_input(path.display().to_string(), "no library store here (run `raybeat serve` or `raybeat library scan` with this --data first)").into());
    }
    let db = raybeat_store::db::Db::open(&path)?;
    let rows = db.all_songs()?;
    let count = |s: Status| rows.iter().filter(|r| r.status == s).count();
    let (bytes, blocks) = db.frame_bytes()?;
    println!("{}: {} songs: {} ready, {} queued, {} failed", path.display(), rows.len(), count(Status::Ready), count(Status::Queued), count(Status::Failed));
    println!("frames: {blocks} blocks, {:.1} MB compressed", bytes as f64 / 1e6);
    println!("integrity_check: {}", db.integrity_check()?);
    Ok(())
}

/// Draws the library's progress on stderr (a terminal only) until nothing is queued or in
/// analysis; with `wait` false it returns at once and draws from a thread for as long as
/// the library lives (the server's start-up line).
pub fn follow(lib: &Arc<Library>, wait: bool) {
    let draw = move |lib: &Library, bar: &ProgressBar| {
        let s = lib.status();
        bar.set_length(s.total as u64);
        bar.set_position((s.ready + s.failed) as u64);
        bar.set_message(format!("{} analysing, {} queued, {} failed", s.analyzing, s.queued, s.failed));
        s.queued + s.analyzing == 0 && !s.scanning
    };
    let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
    bar.set_style(ProgressStyle::with_template("library {bar:32} {pos}/{len} ready ({msg}) {elapsed}").unwrap_or(ProgressStyle::default_bar()));
    if wait {
        while !draw(lib, &bar) {
            std::thread::sleep(Duration::from_millis(200));
        }
        bar.finish_and_clear();
        return;
    }
    let weak = Arc::downgrade(lib);
    let _ = std::thread::Builder::new().name("library-progress".into()).spawn(move || {
        let mut idle = true;
        loop {
            std::thread::sleep(Duration::from_millis(500));
            let Some(lib) = weak.upgrade() else { return };
            let done = draw(&lib, &bar);
            if done && !idle {
                bar.finish_and_clear();
                eprintln!("raybeat: library: {} songs ready, {} failed", lib.status().ready, lib.status().failed);
            }
            idle = done;
        }
    });
}
