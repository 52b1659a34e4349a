//! `/api/fpga/ws?scene=S&size=WxH`: frames of the Verilator GPU model, from the view of
//! that scene and size (`raybeat_fpga::view`: K boards frame-interleaved, shared by every
//! client of the same view, each frame rendered for the song time it will be shown at).
//! Each frame goes out as one binary message and one JSON message:
//!
//! * binary: `b"RBF1"`, width (u16 LE), height (u16 LE), frame index (u64 LE), then
//!   width x height x 3 bytes of RGB, rows top to bottom;
//! * text: `{"type":"stats","scene","index","time","width","height","cycles","reentries",
//!   "mean_iterations","render_ms","sim_ms","board","boards","seq","ahead_ms","latency_ms",
//!   "dropped"}`: `time` is the song time the frame shows, `board` the process that made it.
//!
//! On an error the client gets `{"type":"error","code":..,"message":..}` and the frames go
//! on (a crashed model is restarted by the service). `busy` (every model process of the
//! cap is in use) carries `retry_after_s` and closes the socket. A client that vanished
//! ends the loop quietly.

use raybeat_fpga::sdf::FpgaScene;
use raybeat_fpga::{Clock, FpgaService, ViewEvent, ViewKey};
use raybeat_core::Error;
use axum::extract::ws::{Message, WebSocket};
use futures_util::{SinkExt, StreamExt};
use std::sync::Arc;
use tokio::sync::watch;

/// Magic of the binary frame message.
pub const FRAME_MAGIC: &[u8; 4] = b"RBF1";
/// Bytes before the RGB payload.
pub const HEADER_LEN: usize = 16;
/// The view's size when the client names none.
pub const DEFAULT_SIZE: &str = "320x240";

/// The binary message of one frame.
pub fn frame_message(width: u32, height: u32, index: u64, rgb: &[u8]) -> Vec<u8> {
    let mut b = Vec::with_capacity(HEADER_LEN + rgb.len());
    b.extend_from_slice(FRAME_MAGIC);
    b.extend_from_slice(&(width as u16).to_le_bytes());
    b.extend_from_slice(&(height as u16).to_le_bytes());
    b.extend_from_slice(&index.to_le_bytes());
    b.extend_from_slice(rgb);
    b
}

/// A stable error code for the client.
pub fn error_code(e: &Error) -> &'static str {
    match e {
        Error::BadInput { .. } => "bad_input",
        Error::OverLimit { code, .. } => code,
        Error::Unavailable(_) => "unavailable",
        Error::Busy(_) => "busy",
        Error::Io { .. } | Error::Internal(_) => "internal",
    }
}

/// Seconds a client told `busy` should wait before it tries again.
pub const BUSY_RETRY_S: u32 = 5;

fn error_json(e: &Error) -> String {
    let mut v = serde_json::json!({"type": "error", "code": error_code(e), "message": e.to_string()});
    if matches!(e, Error::Busy(_)) {
        v["retry_after_s"] = BUSY_RETRY_S.into();
    }
    v.to_string()
}

/// Aborts a task when dropped (the pinger ends with its socket).
struct AbortOnDrop(tokio::task::JoinHandle<()>);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}

type Sink = futures_util::stream::SplitSink<WebSocket, Message>;

/// The socket's send half, shared with the pinger.
struct OwnedSink(Arc<tokio::sync::Mutex<Sink>>);

impl OwnedSink {
    async fn send(&mut self, m: Message) -> Result<(), axum::Error> {
        self.0.lock().await.send(m).await
    }
    async fn close(&mut self) -> Result<(), axum::Error> {
        self.0.lock().await.close().await
    }
}

/// Serve one client until it leaves.
pub async fn serve_socket(socket: WebSocket, scene: String, size: (u32, u32), clock: watch::Receiver<Clock>, service: Arc<FpgaService>) {
    let (tx, mut rx) = socket.split();
    // Shared with the pinger: a first frame can wait minutes for its model to build, and
    // a socket on which nothing moves for the idle timeout is closed (net.rs).
    let tx = Arc::new(tokio::sync::Mutex::new(tx));
    let pinger = {
        let tx = tx.clone();
        tokio::spawn(async move {
            let mut every = tokio::time::interval_at(tokio::time::Instant::now() + super::ws::PING_EVERY, super::ws::PING_EVERY);
            loop {
                every.tick().await;
                if tx.lock().await.send(Message::Ping(Default::default())).await.is_err() {
                    return;
                }
            }
        })
    };
    let _stop_pinger = AbortOnDrop(pinger);
    let mut tx = OwnedSink(tx);
    // receive side: only watches for the client leaving
    let mut gone = tokio::spawn(async move {
        while let Some(Ok(msg)) = rx.next().await {
            if matches!(msg, Message::Close(_)) {
                break;
            }
        }
    });
    let view = FpgaScene::parse(&scene).and_then(|s| service.watch(ViewKey { scene: s, width: size.0, height: size.1 }, clock));
    let mut view = match view {
        Ok(v) => v,
        Err(e) => {
            let _ = tx.send(Message::Text(error_json(&e).into())).await;
            let _ = tx.close().await;
            gone.abort();
            return;
        }
    };
    loop {
        let event = tokio::select! {
            e = view.next() => e,
            _ = &mut gone => break,
        };
        match event {
            ViewEvent::Frame(f) => {
                let mut stats = serde_json::to_value(&*f).unwrap_or_default();
                stats["type"] = "stats".into();
                stats["scene"] = scene.clone().into();
                stats["render_ms"] = f.latency_ms.into();
                if tx.send(Message::Binary(frame_message(f.frame.width, f.frame.height, f.index, &f.frame.rgb).into())).await.is_err() {
                    break;
                }
                if tx.send(Message::Text(stats.to_string().into())).await.is_err() {
                    break;
                }
            }
            ViewEvent::Error(e) => {
                if tx.send(Message::Text(error_json(&e).into())).await.is_err() {
                    break;
                }
                // over the cap: the client is told when to come back, and this view lets go
                if matches!(*e, Error::Busy(_)) {
                    let _ = tx.close().await;
                    break;
                }
            }
        }
    }
    gone.abort();
}
