//! Shared helpers for the API tests: a server state in a temporary folder.

use raybeat_api::SongStatus;
use raybeat_api::{AppState, ServerConfig};
use std::time::{Duration, Instant};

pub struct TestServer {
    pub state: AppState,
    pub dir: tempfile::TempDir,
}

/// A state whose data folder is temporary; `persist` keeps params in `params.json` there.
pub fn state_with(max_upload: usize, persist: bool) -> TestServer {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = ServerConfig::new("127.0.0.1:0".parse().unwrap(), dir.path().to_path_buf());
    cfg.web_dir = dir.path().join("no-page");
    cfg.max_upload_bytes = max_upload;
    if !persist {
        cfg.params_file = None;
    }
    TestServer { state: AppState::new(cfg).unwrap(), dir }
}

/// Waits until song `id` is analysed (or fails the test after `limit`).
pub async fn wait_ready(state: &AppState, id: &str, limit: Duration) {
    let t0 = Instant::now();
    loop {
        match state.library.data(id) {
            Some(SongStatus::Ready(_)) => return,
            Some(SongStatus::Failed(e)) => panic!("song {id} failed: {e}"),
            _ => {}
        }
        assert!(t0.elapsed() < limit, "song {id} not analysed within {limit:?}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// A short stereo WAV (a 440 Hz tone with clicks every 0.5 s), 16-bit PCM.
pub fn small_wav(seconds: f32) -> Vec<u8> {
    let sr = 22_050u32;
    let n = (seconds * sr as f32) as usize;
    let mut inter = Vec::with_capacity(n * 2);
    for i in 0..n {
        let t = i as f32 / sr as f32;
        let click = if (t % 0.5) < 0.004 { 0.8 } else { 0.0 };
        let s = 0.2 * (2.0 * std::f32::consts::PI * 440.0 * t).sin() + click;
        inter.push(s);
        inter.push(s * 0.5);
    }
    let audio = raybeat_core::audio::decode::DecodedAudio { sample_rate: sr, channels: 2, interleaved: inter };
    raybeat_core::audio::decode::encode_wav_i16(&audio)
}
