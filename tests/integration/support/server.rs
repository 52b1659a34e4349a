//! Shared helpers for the API tests: a server state in a temporary folder.

use raybeat_api::SongStatus;
use raybeat_api::{AppState, ServerConfig};
use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_body_util::BodyExt;
use std::time::{Duration, Instant};
use tower::ServiceExt;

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
        match state.library.row(id) {
            Some(r) if r.status == SongStatus::Ready => return,
            Some(r) if r.status == SongStatus::Failed => panic!("song {id} failed: {:?}", r.error),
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

/// One request through the router (no socket).
pub async fn call(state: &raybeat_api::AppState, req: Request<Body>) -> (StatusCode, axum::http::HeaderMap, Vec<u8>) {
    let res = raybeat_api::app(state.clone()).oneshot(req).await.unwrap();
    let status = res.status();
    let headers = res.headers().clone();
    let body = res.into_body().collect().await.unwrap().to_bytes().to_vec();
    (status, headers, body)
}

pub fn get(uri: &str) -> Request<Body> {
    Request::builder().uri(uri).body(Body::empty()).unwrap()
}

pub fn json_req(method: &str, uri: &str, body: serde_json::Value) -> Request<Body> {
    Request::builder().method(method).uri(uri).header("content-type", "application/json").body(Body::from(body.to_string())).unwrap()
}

/// A multipart upload of `bytes` as the field `file` named `file_name`.
pub fn multipart(file_name: &str, bytes: &[u8]) -> Request<Body> {
    let boundary = "raybeatboundary7MA4YWxkTrZu0gW";
    let mut body = Vec::new();
    body.extend_from_slice(format!("--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; filename=\"{file_name}\"\r\nContent-Type: application/octet-stream\r\n\r\n").as_bytes());
    body.extend_from_slice(bytes);
    body.extend_from_slice(format!("\r\n--{boundary}--\r\n").as_bytes());
    Request::builder()
        .method("POST")
        .uri("/api/songs")
        .header("content-type", format!("multipart/form-data; boundary={boundary}"))
        .body(Body::from(body))
        .unwrap()
}

pub fn json(body: &[u8]) -> serde_json::Value {
    serde_json::from_slice(body).unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(body)))
}


/// A state in `dir` (kept by the caller, so a second state can reopen it as a restart
/// does) with `adjust` applied to the default test configuration.
pub fn state_in(dir: &std::path::Path, adjust: impl FnOnce(&mut ServerConfig)) -> AppState {
    let mut cfg = ServerConfig::new("127.0.0.1:0".parse().unwrap(), dir.to_path_buf());
    cfg.web_dir = dir.join("no-page");
    cfg.params_file = None;
    adjust(&mut cfg);
    AppState::new(cfg).unwrap()
}

/// `req` with extra headers.
pub fn with_headers(mut req: Request<Body>, headers: &[(&str, &str)]) -> Request<Body> {
    for (k, v) in headers {
        req.headers_mut().insert(axum::http::HeaderName::from_bytes(k.as_bytes()).unwrap(), axum::http::HeaderValue::from_str(v).unwrap());
    }
    req
}
