//! The library store (server/store): analysed once and kept, restarts, changed and
//! corrupt files, the play queue, kill -9.

mod follow;
mod kill;
mod restart;

use raybeat_core::audio::decode::encode_wav_i16;
use raybeat_core::audio::demo_song;
use raybeat_store::{Library, StoreConfig};
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Writes `seconds` of the demo from `start_s` as a WAV (different starts: different songs).
pub fn write_song(path: &Path, start_s: f64, seconds: f64) {
    let demo = &demo_song().audio;
    let skip = (start_s * demo.sample_rate as f64) as usize * demo.channels as usize;
    let mut part = demo.first_seconds(start_s + seconds);
    part.interleaved.drain(..skip.min(part.interleaved.len()));
    std::fs::write(path, encode_wav_i16(&part)).unwrap();
}

pub fn open(data: &Path, workers: usize) -> Arc<Library> {
    let mut cfg = StoreConfig::new(data.to_path_buf(), raybeat_core::audio::AnalyzerConfig::default());
    cfg.workers = workers;
    cfg.nice = 0;
    Library::open(cfg).unwrap()
}

/// Waits until nothing is queued or in analysis.
pub fn settle(lib: &Library, limit: Duration) {
    let t0 = Instant::now();
    loop {
        let s = lib.status();
        if s.queued + s.analyzing == 0 && !s.scanning {
            return;
        }
        assert!(t0.elapsed() < limit, "library not settled within {limit:?}: {s:?}");
        std::thread::sleep(Duration::from_millis(25));
    }
}
