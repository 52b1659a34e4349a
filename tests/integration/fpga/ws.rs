//! The FPGA frame WebSocket: frames and statistics for each new ParamFrame, errors as JSON.

use axum::extract::ws::WebSocketUpgrade;
use axum::routing::get;
use axum::Router;
use futures_util::StreamExt;
use raybeat_api::fpga_ws::{serve_socket, FRAME_MAGIC, HEADER_LEN};
use raybeat_fpga::model::default_cache_dir;
use raybeat_fpga::{Clock, FpgaService};
use raybeat_core::ParamFrame;
use std::sync::Arc;
use tokio::sync::watch;
use tokio_tungstenite::tungstenite::Message;

async fn server(scene: &'static str, rx: watch::Receiver<Clock>) -> String {
    let svc = Arc::new(FpgaService::with_model(default_cache_dir(), 4, true));
    let app = Router::new().route(
        "/ws",
        get(move |ws: WebSocketUpgrade| {
            let (rx, svc) = (rx.clone(), svc.clone());
            async move { ws.on_upgrade(move |s| serve_socket(s, scene.to_string(), (320, 240), rx, svc)) }
        }),
    );
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move { axum::serve(listener, app).await.unwrap() });
    format!("ws://{addr}/ws")
}

/// The next data message: pings and pongs are the socket's keep-alive (the server pings a
/// client while a slow build or frame keeps it quiet), which a client answers and skips.
async fn next(ws: &mut (impl StreamExt<Item = Result<Message, tokio_tungstenite::tungstenite::Error>> + Unpin)) -> Message {
    loop {
        let m = tokio::time::timeout(std::time::Duration::from_secs(300), ws.next()).await.expect("message in time").expect("open").expect("ok");
        if !matches!(m, Message::Ping(_) | Message::Pong(_)) {
            return m;
        }
    }
}

#[tokio::test]
async fn each_new_param_frame_yields_an_rgb_frame_and_its_statistics() {
    let mut f = ParamFrame::silent(0.0);
    f.index = 7;
    let (tx, rx) = watch::channel(Arc::new(f) as Clock);
    let url = server("box", rx).await;
    let (mut ws, _) = tokio_tungstenite::connect_async(url).await.unwrap();
    let b = match next(&mut ws).await {
        Message::Binary(b) => b,
        other => panic!("binary frame first, got {other:?}"),
    };
    assert_eq!(&b[..4], FRAME_MAGIC);
    let (w, h) = (u16::from_le_bytes([b[4], b[5]]) as usize, u16::from_le_bytes([b[6], b[7]]) as usize);
    assert_eq!(u64::from_le_bytes(b[8..16].try_into().unwrap()), 7);
    assert_eq!(b.len(), HEADER_LEN + w * h * 3);
    assert!(b[HEADER_LEN..].iter().any(|&v| v != 0), "the box is in view");
    let Message::Text(t) = next(&mut ws).await else { panic!("stats after the frame") };
    let stats: serde_json::Value = serde_json::from_str(&t).unwrap();
    assert_eq!(stats["type"], "stats");
    assert!(stats["cycles"].as_u64().unwrap() >= (w * h) as u64);
    assert!(stats["mean_iterations"].as_f64().unwrap() > 1.0);
    assert_eq!((stats["width"].as_u64(), stats["height"].as_u64()), (Some(320), Some(240)), "the size asked for");
    assert_eq!(stats["board"], 0);
    // a newer frame gives a new image
    let mut g = ParamFrame::silent(1.0);
    g.index = 8;
    g.visual.color_shift = [6.0, 2.0, 1.0, 2.0];
    tx.send(Arc::new(g) as Clock).unwrap();
    let Message::Binary(b2) = next(&mut ws).await else { panic!("second frame") };
    assert_eq!(u64::from_le_bytes(b2[8..16].try_into().unwrap()), 8);
    assert_ne!(&b2[HEADER_LEN..], &b[HEADER_LEN..], "the palette changed");
}

#[tokio::test]
async fn an_unknown_scene_gets_a_json_error() {
    let (_tx, rx) = watch::channel(Arc::new(ParamFrame::silent(0.0)) as Clock);
    let url = server("teapot", rx).await;
    let (mut ws, _) = tokio_tungstenite::connect_async(url).await.unwrap();
    let Message::Text(t) = next(&mut ws).await else { panic!("error message") };
    let v: serde_json::Value = serde_json::from_str(&t).unwrap();
    assert_eq!(v["type"], "error");
    assert_eq!(v["code"], "bad_input");
    assert!(v["message"].as_str().unwrap().contains("teapot"));
}
