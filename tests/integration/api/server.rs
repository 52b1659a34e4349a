//! A real server on 127.0.0.1:0 driven over WebSocket with tokio-tungstenite.

use crate::support::server as common;

use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::Message;

type Ws = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

async fn start() -> (common::TestServer, String) {
    let t = common::state_with(8 << 20, false);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let app = raybeat_api::app(t.state.clone());
    tokio::spawn(async move { axum::serve(listener, app).await.unwrap() });
    (t, format!("ws://{addr}/api/ws"))
}

async fn connect(url: &str) -> Ws {
    let (mut ws, _) = tokio_tungstenite::connect_async(url).await.unwrap();
    send(&mut ws, json!({"type": "hello", "v": 1})).await;
    ws
}

async fn send(ws: &mut Ws, v: Value) {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
}

/// Next JSON message of type `ty`, skipping others, within `limit`.
async fn next_of(ws: &mut Ws, ty: &str, limit: Duration) -> Value {
    let deadline = Instant::now() + limit;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let msg = tokio::time::timeout(left, ws.next()).await.unwrap_or_else(|_| panic!("no '{ty}' message within {limit:?}"));
        if let Some(Ok(Message::Text(t))) = msg {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            if v["type"] == ty {
                return v;
            }
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_arrive_at_60_fps_and_follow_the_playback_position() {
    let (t, url) = start().await;
    common::wait_ready(&t.state, "demo", Duration::from_secs(120)).await;
    let mut ws = connect(&url).await;
    next_of(&mut ws, "hello", Duration::from_secs(5)).await;
    send(&mut ws, json!({"type": "play", "song": "demo", "position": 10.0})).await;
    let first = next_of(&mut ws, "frame", Duration::from_secs(5)).await;
    let t0 = Instant::now();
    let mut n = 0;
    let mut last_time = first["frame"]["time"].as_f64().unwrap();
    assert!((10.0..10.3).contains(&last_time), "first frame at {last_time}");
    while t0.elapsed() < Duration::from_secs(3) {
        let f = next_of(&mut ws, "frame", Duration::from_secs(2)).await;
        let time = f["frame"]["time"].as_f64().unwrap();
        assert!(time >= last_time, "song time never goes back while playing ({time} < {last_time})");
        last_time = time;
        n += 1;
    }
    let fps = n as f64 / t0.elapsed().as_secs_f64();
    assert!(fps >= 55.0, "{fps:.1} frames/s");
    let expected = 10.0 + t0.elapsed().as_secs_f64();
    assert!((last_time - expected).abs() < 0.25, "frame time {last_time} vs playback {expected}");

    // The page reports a position (the audio clock): frames jump there.
    send(&mut ws, json!({"type": "position", "t": 40.0})).await;
    let deadline = Instant::now() + Duration::from_secs(2);
    loop {
        let f = next_of(&mut ws, "frame", Duration::from_secs(2)).await;
        let time = f["frame"]["time"].as_f64().unwrap();
        if (40.0..40.4).contains(&time) {
            break;
        }
        assert!(Instant::now() < deadline, "frames did not follow the reported position (last {time})");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_parameter_change_reaches_every_client() {
    let (_t, url) = start().await;
    let mut a = connect(&url).await;
    let mut b = connect(&url).await;
    let pa = next_of(&mut a, "params_changed", Duration::from_secs(5)).await;
    next_of(&mut b, "params_changed", Duration::from_secs(5)).await;
    let scene = pa["params"]["scene"].as_str().unwrap().to_string();
    let def = raybeat_core::scene::catalog().get(&scene).unwrap();
    let p = &def.params[0];
    let value = p.min + 0.25 * (p.max - p.min);
    send(&mut a, json!({"type": "set_params", "overrides": {p.name.clone(): value}})).await;
    for ws in [&mut a, &mut b] {
        let m = next_of(ws, "params_changed", Duration::from_secs(5)).await;
        assert_eq!(m["params"]["overrides"][&p.name].as_f64().unwrap() as f32, value);
        assert_eq!(m["params"]["revision"].as_u64().unwrap(), pa["params"]["revision"].as_u64().unwrap() + 1);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_messages_get_an_error_and_the_socket_stays_open() {
    let (_t, url) = start().await;
    let mut ws = connect(&url).await;
    next_of(&mut ws, "hello", Duration::from_secs(5)).await;
    for bad in ["{nope", r#"{"type":"warp"}"#, r#"{"type":"play"}"#, r#"{"type":"seek","t":"soon"}"#, "[]"] {
        ws.send(Message::Text(bad.into())).await.unwrap();
        let e = next_of(&mut ws, "error", Duration::from_secs(5)).await;
        assert_eq!(e["code"], "bad_message", "{bad}");
    }
    send(&mut ws, json!({"type": "play", "song": "../../etc/passwd"})).await;
    assert_eq!(next_of(&mut ws, "error", Duration::from_secs(5)).await["code"], "unknown_song");
    ws.send(Message::Binary(vec![1u8, 2, 3].into())).await.unwrap();
    assert_eq!(next_of(&mut ws, "error", Duration::from_secs(5)).await["code"], "not_live");
    send(&mut ws, json!({"type": "hello", "v": 1})).await;
    next_of(&mut ws, "hello", Duration::from_secs(5)).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_never_reads_does_not_slow_another() {
    let (t, url) = start().await;
    common::wait_ready(&t.state, "demo", Duration::from_secs(120)).await;
    let mut stalled = connect(&url).await;
    send(&mut stalled, json!({"type": "play", "song": "demo", "position": 0.0})).await;
    let mut ws = connect(&url).await;
    send(&mut ws, json!({"type": "play", "song": "demo", "position": 0.0})).await;
    next_of(&mut ws, "frame", Duration::from_secs(5)).await;
    let t0 = Instant::now();
    let mut n = 0;
    while t0.elapsed() < Duration::from_secs(3) {
        next_of(&mut ws, "frame", Duration::from_secs(2)).await;
        n += 1;
    }
    let fps = n as f64 / t0.elapsed().as_secs_f64();
    assert!(fps >= 55.0, "reader got {fps:.1} frames/s beside a stalled client");
    drop(stalled);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn live_pcm_is_analysed_online() {
    let (_t, url) = start().await;
    let mut ws = connect(&url).await;
    send(&mut ws, json!({"type": "live_start", "sample_rate": 48000})).await;
    // 2 s of clicks at 120 BPM, sent in 20 ms chunks like a microphone would.
    let sr = 48_000usize;
    let samples: Vec<f32> = (0..2 * sr).map(|i| if i % (sr / 2) < 96 { 0.9 } else { 0.0 }).collect();
    for chunk in samples.chunks(960) {
        let bytes: Vec<u8> = chunk.iter().flat_map(|s| s.to_le_bytes()).collect();
        ws.send(Message::Binary(bytes.into())).await.unwrap();
    }
    let mut got_onset = false;
    let deadline = Instant::now() + Duration::from_secs(5);
    while Instant::now() < deadline && !got_onset {
        let f = next_of(&mut ws, "frame", Duration::from_secs(5)).await;
        assert_eq!(f["song"], "live");
        got_onset |= f["frame"]["onset"] == true || f["frame"]["levels"]["all"].as_f64().unwrap() > 0.0;
    }
    assert!(got_onset, "live frames carry the analysis of the PCM that was sent");
    send(&mut ws, json!({"type": "live_start", "sample_rate": 5})).await;
    assert_eq!(next_of(&mut ws, "error", Duration::from_secs(5)).await["code"], "bad_sample_rate");
}

/// Frames received in `window` (other messages skipped).
async fn frames_within(ws: &mut Ws, window: Duration) -> usize {
    let deadline = Instant::now() + window;
    let mut n = 0;
    while let Ok(Some(Ok(m))) = tokio::time::timeout(deadline.saturating_duration_since(Instant::now()), ws.next()).await {
        if let Message::Text(t) = m {
            if serde_json::from_str::<Value>(t.as_str()).is_ok_and(|v| v["type"] == "frame") {
                n += 1;
            }
        }
    }
    n
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_paused_or_idle_session_sends_one_frame_per_change_not_sixty_a_second() {
    let (t, url) = start().await;
    common::wait_ready(&t.state, "demo", Duration::from_secs(120)).await;
    let mut idle = connect(&url).await;
    assert_eq!(frames_within(&mut idle, Duration::from_millis(700)).await, 0, "no song: no frames");
    let mut ws = connect(&url).await;
    send(&mut ws, json!({"type": "play", "song": "demo", "position": 5.0})).await;
    next_of(&mut ws, "frame", Duration::from_secs(5)).await;
    send(&mut ws, json!({"type": "pause"})).await;
    tokio::time::sleep(Duration::from_millis(100)).await;
    let _ = frames_within(&mut ws, Duration::from_millis(100)).await; // frames in flight at the pause
    assert_eq!(frames_within(&mut ws, Duration::from_secs(1)).await, 0, "paused: the server computes nothing");
    send(&mut ws, json!({"type": "seek", "t": 30.0})).await;
    let f = next_of(&mut ws, "frame", Duration::from_secs(2)).await;
    assert!((30.0..30.2).contains(&f["frame"]["time"].as_f64().unwrap()), "a seek while paused shows its frame: {}", f["frame"]["time"]);
    assert!(!f["playing"].as_bool().unwrap());
    assert_eq!(frames_within(&mut ws, Duration::from_millis(500)).await, 0, "one frame per change");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_message_over_the_limit_gets_close_1009_with_a_reason() {
    let (_t, url) = start().await;
    let mut ws = connect(&url).await;
    next_of(&mut ws, "hello", Duration::from_secs(5)).await;
    let _ = ws.send(Message::Binary(vec![0u8; 3 << 20].into())).await;
    let deadline = Instant::now() + Duration::from_secs(5);
    let frame = loop {
        match tokio::time::timeout(deadline.saturating_duration_since(Instant::now()), ws.next()).await {
            Ok(Some(Ok(Message::Close(f)))) => break f,
            Ok(Some(Ok(_))) => continue,
            other => panic!("no close frame: {other:?}"),
        }
    };
    let frame = frame.expect("a close frame with a code");
    assert_eq!(u16::from(frame.code), 1009);
    assert!(frame.reason.contains("2 MB"), "{}", frame.reason);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_library_counts_reach_every_session_as_they_change() {
    let (t, url) = start().await;
    let mut ws = connect(&url).await;
    next_of(&mut ws, "hello", Duration::from_secs(5)).await;
    let (status, _, _) = common::call(&t.state, common::multipart("new song.wav", &common::small_wav(2.5))).await;
    assert_eq!(status, axum::http::StatusCode::CREATED);
    // The counts come as they change (at most twice a second) until the upload is ready.
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut seen = 0;
    loop {
        let m = next_of(&mut ws, "library", deadline.saturating_duration_since(Instant::now())).await;
        seen += 1;
        let l = &m["library"];
        // The demo joins the library as the server starts, the upload here; on a loaded
        // machine the upload's first counts can come before the demo is in (total 1).
        let total = l["total"].as_u64().unwrap();
        assert!((1..=2).contains(&total), "{m}");
        if total == 2 && l["ready"] == 2 {
            assert_eq!((l["queued"].as_u64(), l["analyzing"].as_u64()), (Some(0), Some(0)));
            break;
        }
    }
    assert!(seen >= 1);
}
