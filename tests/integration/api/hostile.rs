//! Hostile input and the open network (issue 23): each test reproduces one attack that
//! worked against the server before and checks it no longer does. The heavier ones
//! (peak memory, 1,000 sockets, slowloris at scale) are scripts in scripts/robustness/.

use crate::support::server::{self as common, call, get, json, json_req, multipart, with_headers};
use axum::body::Body;
use axum::http::{Request, StatusCode};
use raybeat_core::audio::decode::{encode_wav_i16, DecodedAudio};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

/// A FLAC of a tone from ffmpeg (None, skipped, without ffmpeg unless RAYBEAT_REQUIRE_MUSIC).
fn flac(seconds: f32) -> Option<Vec<u8>> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.flac");
    let ok = std::process::Command::new("ffmpeg")
        .args(["-loglevel", "error", "-y", "-f", "lavfi", "-i", &format!("sine=frequency=440:sample_rate=44100:duration={seconds}"), "-ac", "2", "-c:a", "flac"])
        .arg(&out)
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(std::env::var_os("RAYBEAT_REQUIRE_MUSIC").is_none(), "ffmpeg is needed (RAYBEAT_REQUIRE_MUSIC is set)");
        eprintln!("SKIPPED: ffmpeg not installed");
        return None;
    }
    Some(std::fs::read(out).unwrap())
}

/// Rewrites the total-samples field of a FLAC's STREAMINFO (36 bits at byte 21.4).
fn with_total_samples(mut f: Vec<u8>, total: u64) -> Vec<u8> {
    assert_eq!(&f[..4], b"fLaC");
    let mut word = u64::from_be_bytes(f[18..26].try_into().unwrap());
    word = (word & !((1u64 << 36) - 1)) | (total & ((1u64 << 36) - 1));
    f[18..26].copy_from_slice(&word.to_be_bytes());
    f
}

fn uploads_in(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir.join("uploads")).map(|rd| rd.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect()).unwrap_or_default();
    v.sort();
    v
}

#[tokio::test]
async fn a_flac_whose_header_says_ten_hours_is_refused_413_naming_the_limit_and_nothing_is_kept() {
    let Some(f) = flac(1.0) else { return };
    let ten_hours = with_total_samples(f, 36_000 * 44_100);
    let t = common::state_with(64 << 20, false);
    let t0 = Instant::now();
    let (status, _, body) = call(&t.state, multipart("s.flac", &ten_hours)).await;
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE, "{}", String::from_utf8_lossy(&body));
    let e = &json(&body)["error"];
    assert_eq!(e["code"], "too_long");
    let msg = e["message"].as_str().unwrap();
    assert!(msg.contains("10:00:00") && msg.contains("2:00:00") && msg.contains("--max-song-minutes"), "{msg}");
    assert!(t0.elapsed() < Duration::from_secs(5), "refused from the header, not after decoding: {:?}", t0.elapsed());
    assert!(uploads_in(t.dir.path()).is_empty(), "a refused upload leaves no file: {:?}", uploads_in(t.dir.path()));
}

#[tokio::test]
async fn a_song_longer_than_the_limit_without_a_stated_length_fails_while_decoding() {
    let Some(f) = flac(5.0) else { return };
    let unstated = with_total_samples(f, 0); // 0 = "unknown" in FLAC
    let dir = tempfile::tempdir().unwrap();
    let state = common::state_in(dir.path(), |c| c.limits = raybeat_core::audio::decode::DecodeLimits::with_duration(2.0));
    let (status, _, body) = call(&state, multipart("long.flac", &unstated)).await;
    assert_eq!(status, StatusCode::CREATED, "the first packets decode: {}", String::from_utf8_lossy(&body));
    let id = json(&body)["id"].as_str().unwrap().to_string();
    let t0 = Instant::now();
    let err = loop {
        if let Some(r) = state.library.row(&id).filter(|r| r.status == raybeat_api::SongStatus::Failed) {
            break r.error.unwrap_or_default();
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "the decode did not stop at the limit");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert!(err.contains("decoding found it at least") && err.contains("0:00:02"), "{err}");
}

/// A valid WAV with a RIFF chunk holding a script (what a browser would run if the server
/// served it as a page).
fn wav_with_script() -> Vec<u8> {
    let audio = DecodedAudio { sample_rate: 22_050, channels: 1, interleaved: (0..22_050).map(|i| (i as f32 * 0.125).sin() * 0.5).collect() };
    let mut w = encode_wav_i16(&audio);
    let payload = b"<html><script>fetch('/api/params',{method:'PUT',body:'{}'})</script></html> "; // even length: RIFF chunks are word-aligned
    let mut chunk = b"junk".to_vec();
    chunk.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    chunk.extend_from_slice(payload);
    w.splice(12..12, chunk); // before "fmt "
    let riff_len = (w.len() - 8) as u32;
    w[4..8].copy_from_slice(&riff_len.to_le_bytes());
    w
}

#[tokio::test]
async fn uploads_are_stored_under_the_detected_format_served_only_as_audio_and_found_again_at_restart() {
    let dir = tempfile::tempdir().unwrap();
    let state = common::state_in(dir.path(), |_| {});
    let wav = wav_with_script();
    let mut ids = Vec::new();
    for name in ["cover.html", "script.sh", "noext", "x.aiff", "page.html", "a.verylongextension"] {
        let (status, _, body) = call(&state, multipart(name, &wav)).await;
        assert_eq!(status, StatusCode::CREATED, "{name}: {}", String::from_utf8_lossy(&body));
        let info = json(&body);
        let (status, headers, _) = call(&state, get(info["audio_url"].as_str().unwrap())).await;
        assert_eq!(status, StatusCode::OK);
        assert_eq!(headers["content-type"], "audio/wav", "{name}");
        assert_eq!(headers["x-content-type-options"], "nosniff");
        ids.push(info["id"].as_str().unwrap().to_string());
    }
    let files = uploads_in(dir.path());
    assert!(files.iter().all(|f| f.ends_with(".wav")), "stored by the detected container, not the given name: {files:?}");
    let (_, headers, _) = call(&state, get("/")).await;
    assert!(headers["content-security-policy"].to_str().unwrap().contains("script-src 'self'"));
    drop(state);
    let restarted = common::state_in(dir.path(), |_| {});
    let listed: Vec<String> = restarted.library.rows().into_iter().map(|s| s.id).collect();
    for id in &ids {
        assert!(listed.contains(id), "{id} lost at restart: {listed:?}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn twenty_concurrent_uploads_of_the_same_name_become_twenty_songs() {
    let t = common::state_with(4 << 20, false);
    let wav = common::small_wav(0.5);
    let calls = (0..20).map(|_| {
        let (state, wav) = (t.state.clone(), wav.clone());
        tokio::spawn(async move { call(&state, multipart("same.wav", &wav)).await })
    });
    let mut ids = std::collections::BTreeSet::new();
    for c in calls {
        let (status, _, body) = c.await.unwrap();
        assert_eq!(status, StatusCode::CREATED);
        ids.insert(json(&body)["id"].as_str().unwrap().to_string());
    }
    assert_eq!(ids.len(), 20, "{ids:?}");
    let uploads = t.state.library.rows().into_iter().filter(|s| s.kind == raybeat_api::SongKind::Upload).count();
    assert_eq!(uploads, 20);
    assert_eq!(uploads_in(t.dir.path()).len(), 20);
}

fn ws_upgrade(origin: &str) -> Request<Body> {
    with_headers(
        get("/api/ws"),
        &[("host", "127.0.0.1:8080"), ("origin", origin), ("connection", "upgrade"), ("upgrade", "websocket"), ("sec-websocket-version", "13"), ("sec-websocket-key", "dGhlIHNhbXBsZSBub25jZQ==")],
    )
}

#[tokio::test]
async fn another_sites_page_can_neither_change_the_server_nor_join_its_stream() {
    let t = common::state_with(4 << 20, false);
    let evil = "http://evil.example";
    let (status, _, body) = call(&t.state, ws_upgrade(evil)).await;
    assert_eq!(status, StatusCode::FORBIDDEN, "{}", String::from_utf8_lossy(&body));
    assert_eq!(json(&body)["error"]["code"], "forbidden_origin");
    let put = |origin: &str| with_headers(json_req("PATCH", "/api/params", serde_json::json!({})), &[("host", "127.0.0.1:8080"), ("origin", origin)]);
    assert_eq!(call(&t.state, put(evil)).await.0, StatusCode::FORBIDDEN);
    assert_eq!(call(&t.state, put("http://127.0.0.1:8080")).await.0, StatusCode::OK, "the page's own origin may");
    let upload = with_headers(multipart("a.wav", &common::small_wav(0.2)), &[("host", "127.0.0.1:8080"), ("origin", evil)]);
    assert_eq!(call(&t.state, upload).await.0, StatusCode::FORBIDDEN);
    // DNS rebinding: the attacker's name resolves to 127.0.0.1, the Host header still says it
    let (status, _, body) = call(&t.state, with_headers(get("/api/songs"), &[("host", "evil.example:8080")])).await;
    assert_eq!(status, StatusCode::FORBIDDEN);
    assert_eq!(json(&body)["error"]["code"], "forbidden_host");
    assert_eq!(call(&t.state, with_headers(get("/api/songs"), &[("host", "localhost:8080")])).await.0, StatusCode::OK);
}

#[tokio::test]
async fn a_network_server_needs_its_token_by_header_cookie_or_link_and_public_view_only_watches() {
    let dir = tempfile::tempdir().unwrap();
    let state = common::state_in(dir.path(), |c| c.access = raybeat_api::security::Access::for_addr("0.0.0.0:8080".parse().unwrap(), Some("0123456789abcdef0123".into())));
    let lan = |req: Request<Body>| with_headers(req, &[("host", "192.168.1.5:8080")]);
    for req in [get("/api/songs"), json_req("PUT", "/api/params", serde_json::json!({"scene": "menger"})), multipart("a.wav", &common::small_wav(0.2))] {
        let (status, _, body) = call(&state, lan(req)).await;
        assert_eq!(status, StatusCode::UNAUTHORIZED);
        assert_eq!(json(&body)["error"]["code"], "unauthorized");
    }
    let bearer = with_headers(lan(get("/api/songs")), &[("authorization", "Bearer 0123456789abcdef0123")]);
    assert_eq!(call(&state, bearer).await.0, StatusCode::OK);
    let (status, headers, _) = call(&state, lan(get("/?token=0123456789abcdef0123"))).await;
    assert_eq!(status, StatusCode::SEE_OTHER, "the link sets the cookie and drops the token from the address");
    let cookie = headers["set-cookie"].to_str().unwrap().split(';').next().unwrap().to_string();
    assert!(headers["set-cookie"].to_str().unwrap().contains("HttpOnly"));
    assert_eq!(call(&state, with_headers(lan(get("/api/songs")), &[("cookie", &cookie)])).await.0, StatusCode::OK);
    assert_eq!(call(&state, lan(get("/api/songs?token=wrong-token-000000"))).await.0, StatusCode::UNAUTHORIZED);

    let viewer = common::state_in(tempfile::tempdir().unwrap().path(), |c| {
        c.access = raybeat_api::security::Access::for_addr("0.0.0.0:8080".parse().unwrap(), None);
        c.access.public_view = true;
    });
    assert_eq!(call(&viewer, lan(get("/api/songs"))).await.0, StatusCode::OK, "public view: anyone may watch");
    assert_eq!(call(&viewer, lan(json_req("PATCH", "/api/params", serde_json::json!({})))).await.0, StatusCode::UNAUTHORIZED, "but not change");
}

#[tokio::test]
async fn long_strings_are_refused_short_and_unknown_patch_fields_named() {
    let t = common::state_with(4 << 20, false);
    let view = json(&call(&t.state, get("/api/params")).await.2);
    let scene = view["scene"].as_str().unwrap().to_string();
    let catalog = json(&call(&t.state, get("/api/scenes")).await.2);
    let p = catalog["scenes"].as_array().unwrap().iter().find(|s| s["name"] == scene.as_str()).unwrap()["params"][0].clone();
    let mapping = |source: String| serde_json::json!({"mappings": [{"param": p["name"], "source": source, "gain": 1, "offset": 0, "min": p["min"], "max": p["max"], "smoothing_s": 0}]});
    // 10 MB: over the 64 kB body limit
    let (status, _, body) = call(&t.state, json_req("PATCH", "/api/params", mapping(format!("lfo:{}", "x".repeat(10 << 20))))).await;
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE, "{}", String::from_utf8_lossy(&body[..body.len().min(300)]));
    assert!(body.len() < 1024);
    // 30 kB: within the body, over the source limit
    let (status, _, body) = call(&t.state, json_req("PATCH", "/api/params", mapping(format!("lfo:{}", "x".repeat(30_000))))).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(body.len() < 1024, "the error does not echo the source: {} bytes", body.len());
    let name = "n".repeat(30_000);
    let (status, _, body) = call(&t.state, json_req("PATCH", "/api/params", serde_json::json!({"overrides": {name: 1.0}}))).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(body.len() < 1024, "a long name is echoed clipped, once: {} bytes", body.len());
    let (status, _, body) = call(&t.state, json_req("PATCH", "/api/params", serde_json::json!({"overide": {}}))).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(json(&body)["error"]["message"].as_str().unwrap().contains("overide"));
    let after = json(&call(&t.state, get("/api/params")).await.2);
    assert_eq!(after["revision"], view["revision"], "nothing was accepted");
    assert!(serde_json::to_string(&after).unwrap().len() < 4096);
}

#[tokio::test]
async fn the_fpga_socket_without_a_scene_answers_json() {
    let t = common::state_with(4 << 20, false);
    let req = with_headers(get("/api/fpga/ws"), &[("connection", "upgrade"), ("upgrade", "websocket"), ("sec-websocket-version", "13"), ("sec-websocket-key", "dGhlIHNhbXBsZSBub25jZQ==")]);
    let (status, _, body) = call(&t.state, req).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(json(&body)["error"]["message"].as_str().unwrap().contains("scene"));
}

/// A real server (the accept loop of net.rs) with short timeouts and a small limit.
async fn serve_with(limits: raybeat_api::net::NetLimits) -> (common::TestServer, std::net::SocketAddr) {
    let t = common::state_with(4 << 20, false);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let app = raybeat_api::app(t.state.clone());
    tokio::spawn(raybeat_api::net::serve(listener, app, limits, std::future::pending()));
    (t, addr)
}

/// A blocking HTTP GET of /api/health on a fresh connection: the status line, or None.
fn health(addr: std::net::SocketAddr) -> Option<String> {
    let mut s = std::net::TcpStream::connect(addr).ok()?;
    s.set_read_timeout(Some(Duration::from_secs(2))).ok()?;
    s.write_all(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n").ok()?;
    let mut out = String::new();
    s.read_to_string(&mut out).ok()?;
    out.lines().next().map(str::to_string)
}

/// True when the server closed `s` (EOF or a reset; hyper may send a 408 first).
fn is_closed(mut s: &std::net::TcpStream) -> bool {
    s.set_read_timeout(Some(Duration::from_millis(300))).unwrap();
    let mut b = [0u8; 512];
    loop {
        match s.read(&mut b) {
            Ok(0) => return true,
            Ok(_) => continue,
            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => return false,
            Err(_) => return true,
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn slow_headers_are_cut_off_and_a_full_server_makes_room_for_a_real_request() {
    let limits = raybeat_api::net::NetLimits { header_read_timeout: Duration::from_secs(1), idle_timeout: Duration::from_secs(30), max_connections: 16 };
    let (_t, addr) = serve_with(limits).await;
    let result = tokio::task::spawn_blocking(move || {
        // 40 slowloris connections: more than the limit, each a partial request line
        let slow: Vec<std::net::TcpStream> = (0..40)
            .filter_map(|_| {
                let mut s = std::net::TcpStream::connect(addr).ok()?;
                s.write_all(b"GET /api/health HTTP/1.1\r\nX-a: ").ok()?;
                Some(s)
            })
            .collect();
        std::thread::sleep(Duration::from_millis(200));
        let answered = health(addr);
        // after the header timeout every slow connection has been closed by the server
        std::thread::sleep(Duration::from_millis(1500));
        let closed = slow.iter().filter(|s| is_closed(s)).count();
        (answered, closed)
    })
    .await
    .unwrap();
    assert_eq!(result.0.as_deref(), Some("HTTP/1.1 200 OK"), "a real request is served while 40 slow ones wait");
    assert_eq!(result.1, 40, "every slow connection was closed");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_connection_that_goes_quiet_is_closed_after_the_idle_timeout() {
    let limits = raybeat_api::net::NetLimits { header_read_timeout: Duration::from_secs(5), idle_timeout: Duration::from_secs(1), max_connections: 16 };
    let (_t, addr) = serve_with(limits).await;
    let closed_after = tokio::task::spawn_blocking(move || {
        let mut s = std::net::TcpStream::connect(addr).unwrap();
        s.write_all(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n").unwrap(); // keep-alive
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let t0 = Instant::now();
        let mut b = [0u8; 4096];
        loop {
            match s.read(&mut b) {
                Ok(0) | Err(_) => return t0.elapsed(),
                Ok(_) => {}
            }
        }
    })
    .await
    .unwrap();
    assert!(closed_after >= Duration::from_millis(900) && closed_after < Duration::from_secs(4), "{closed_after:?}");
}
