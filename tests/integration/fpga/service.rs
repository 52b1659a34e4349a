//! The FPGA service's limits (issue 23): a process cap with a `busy` error, idle models
//! stopped, builds cancelled when nobody waits; and the defect of issue 22: the server
//! started as scripts/run.sh starts it (relative data folder) builds its model where it
//! looks for it.

use crate::support::repo;
use super::verilator_or_skip;
use raybeat_core::Error;
use raybeat_fpga::model::{build_unless, default_cache_dir, ModelSpec};
use raybeat_fpga::sdf::FpgaScene;
use raybeat_fpga::{FpgaService, Registers};
use std::sync::Arc;
use std::time::{Duration, Instant};

#[tokio::test]
async fn over_the_process_cap_a_client_hears_busy_and_idle_models_are_stopped() {
    if !verilator_or_skip() {
        return;
    }
    let svc = Arc::new(FpgaService::with_model(default_cache_dir(), 4, true).with_max_processes(1));
    let regs = Registers::source_camera(FpgaScene::Box, 16, 12);
    svc.render("box", &regs).await.unwrap();
    assert_eq!(svc.processes(), 1);
    let crosses = Registers::source_camera(FpgaScene::parse("crosses").unwrap(), 16, 12);
    let t0 = Instant::now();
    let e = svc.render("crosses", &crosses).await.unwrap_err();
    assert!(matches!(e, Error::Busy(_)), "{e}");
    assert!(t0.elapsed() < Duration::from_secs(2), "busy at once, no build started: {:?}", t0.elapsed());
    // the page switched scenes: once box has been unused for SWITCH_IDLE it makes room
    tokio::time::sleep(raybeat_fpga::service::SWITCH_IDLE + Duration::from_millis(200)).await;
    svc.render("crosses", &crosses).await.expect("the idle box model made room");
    assert_eq!(svc.processes(), 1);
    assert_eq!(svc.reap_idle(Duration::from_secs(3600)), 0, "a model used just now stays");
    assert_eq!(svc.reap_idle(Duration::ZERO), 1);
    assert_eq!(svc.processes(), 0);
    svc.render("box", &regs).await.expect("a stopped model starts again on the next frame");
}

/// Processes whose command line mentions `needle`.
fn processes_mentioning(needle: &str) -> Vec<String> {
    let mut found = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        if let Ok(cmd) = std::fs::read(e.path().join("cmdline")) {
            let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
            if cmd.contains(needle) {
                found.push(cmd);
            }
        }
    }
    found
}

#[test]
fn a_build_nobody_waits_for_is_killed_with_its_compilers() {
    if !verilator_or_skip() {
        return;
    }
    let cache = tempfile::tempdir().unwrap();
    let spec = ModelSpec { scene: FpgaScene::Box, cores: 3, frac: 18, quick_build: true };
    let t0 = Instant::now();
    let r = build_unless(spec, cache.path(), &|| t0.elapsed() > Duration::from_millis(1500));
    let e = r.expect_err("cancelled before it could finish");
    assert!(e.to_string().contains("cancelled"), "{e}");
    assert!(t0.elapsed() < Duration::from_secs(4), "{:?}", t0.elapsed());
    std::thread::sleep(Duration::from_millis(300));
    let left = processes_mentioning(&cache.path().display().to_string());
    assert!(left.is_empty(), "processes of the cancelled build remain: {left:?}");
}

#[test]
fn the_server_started_as_run_sh_does_shows_an_fpga_frame() {
    if !verilator_or_skip() {
        return;
    }
    // scripts/run.sh: `raybeat serve` from the repository root with its relative defaults
    // (--data raybeat-data). The model was built under rtl/raybeat-data/ and never found.
    // Only the C++ optimisation differs (RAYBEAT_FPGA_QUICK_BUILD: minutes less to build).
    let stale_before = repo("rtl/raybeat-data").exists();
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let mut server = std::process::Command::new(env!("CARGO_BIN_EXE_raybeat"))
        .args(["serve", "--addr", &format!("127.0.0.1:{port}")])
        .current_dir(repo(""))
        .env("RAYBEAT_FPGA_QUICK_BUILD", "1")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let result = std::panic::catch_unwind(|| {
        let rt = tokio::runtime::Runtime::new().unwrap();
        rt.block_on(async {
            use futures_util::StreamExt;
            let url = format!("ws://127.0.0.1:{port}/api/fpga/ws?scene=box");
            let t0 = Instant::now();
            let mut ws = loop {
                match tokio_tungstenite::connect_async(&url).await {
                    Ok((ws, _)) => break ws,
                    Err(_) if t0.elapsed() < Duration::from_secs(30) => tokio::time::sleep(Duration::from_millis(100)).await,
                    Err(e) => panic!("server did not start: {e}"),
                }
            };
            // the model builds on first use (about a minute unoptimised on 2 cores)
            let deadline = Instant::now() + Duration::from_secs(400);
            loop {
                let m = tokio::time::timeout(deadline.saturating_duration_since(Instant::now()), ws.next()).await.expect("no FPGA frame in time");
                match m {
                    Some(Ok(tokio_tungstenite::tungstenite::Message::Binary(b))) => {
                        assert_eq!(&b[..4], b"RBF1");
                        return;
                    }
                    Some(Ok(tokio_tungstenite::tungstenite::Message::Text(t))) => assert!(!t.contains("\"error\""), "{t}"),
                    Some(Ok(_)) => {}
                    other => panic!("socket ended: {other:?}"),
                }
            }
        })
    });
    let _ = server.kill();
    let _ = server.wait();
    assert!(stale_before || !repo("rtl/raybeat-data").exists(), "nothing is built under rtl/");
    if let Err(p) = result {
        std::panic::resume_unwind(p);
    }
}
