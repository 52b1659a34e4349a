//! `/api/fpga/ws?scene=S`: frames of the Verilator GPU model, driven by the live
//! ParamFrames. Each finished frame goes out as one binary message and one JSON message:
//!
//! * binary: `b"RBF1"`, width (u16 LE), height (u16 LE), frame index (u64 LE), then
//!   width x height x 3 bytes of RGB, rows top to bottom;
//! * text: `{"type":"stats","scene","index","time","width","height","cycles","reentries",
//!   "mean_iterations","render_ms"}`.
//!
//! On an error the client gets `{"type":"error","code":..,"message":..}` and the loop goes
//! on with the next frame (a crashed model is restarted by the service). A client that
//! vanished ends the loop quietly.

use raybeat_fpga::{FpgaService, Registers};
use raybeat_core::{Error, ParamFrame};
use axum::extract::ws::{Message, WebSocket};
use futures_util::{SinkExt, StreamExt};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::watch;

/// Magic of the binary frame message.
pub const FRAME_MAGIC: &[u8; 4] = b"RBF1";
/// Bytes before the RGB payload.
pub const HEADER_LEN: usize = 16;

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
pub async fn serve_socket(socket: WebSocket, scene: String, mut frames: watch::Receiver<Arc<ParamFrame>>, service: Arc<FpgaService>) {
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
    if let Err(e) = raybeat_fpga::sdf::FpgaScene::parse(&scene) {
        let _ = tx.send(Message::Text(error_json(&e).into())).await;
        let _ = tx.close().await;
        gone.abort();
        return;
    }
    let mut first = true;
    loop {
        if !first {
            tokio::select! {
                changed = frames.changed() => if changed.is_err() { break },
                _ = &mut gone => break,
            }
        }
        first = false;
        let frame = frames.borrow_and_update().clone();
        let regs = Registers::from_frame(&frame, &scene);
        let t0 = Instant::now();
        let result = tokio::select! {
            r = service.render(&scene, &regs) => r,
            _ = &mut gone => break,
        };
        match result {
            Ok(f) => {
                let stats = serde_json::json!({
                    "type": "stats", "scene": scene, "index": frame.index, "time": frame.time,
                    "width": f.width, "height": f.height, "cycles": f.cycles, "reentries": f.reentries,
                    "mean_iterations": f.mean_iterations, "render_ms": t0.elapsed().as_secs_f64() * 1e3,
                });
                if tx.send(Message::Binary(frame_message(f.width, f.height, frame.index, &f.rgb).into())).await.is_err() {
                    break;
                }
                if tx.send(Message::Text(stats.to_string().into())).await.is_err() {
                    break;
                }
            }
            Err(e) => {
                if tx.send(Message::Text(error_json(&e).into())).await.is_err() {
                    break;
                }
                // a missing simulator will not appear by itself: do not spin on it
                tokio::select! {
                    _ = tokio::time::sleep(Duration::from_millis(500)) => {},
                    _ = &mut gone => break,
                }
            }
        }
    }
    gone.abort();
}
