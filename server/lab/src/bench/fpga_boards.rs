//! `raybeat bench fpga --sections boards`: the FPGA view's frames a second against the
//! boards K (model processes, frame-interleaved) and the view's size, per scene, through
//! the server's own `FpgaService::watch`, with cycles per frame and each process's
//! Mcycles/s of wall time (K processes share the machine's cores).

use raybeat_core::ParamFrame;
use raybeat_fpga::model::{default_cache_dir, DEFAULT_CORES};
use raybeat_fpga::sdf::FpgaScene;
use raybeat_fpga::{BoardFrame, Clock, FpgaService, FrameAhead, ViewEvent, ViewKey};
use std::collections::BTreeSet;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::chart::{this_command, Chart, Point, Series};
use crate::stats::median;

/// A song playing from `t0` whose frames belong to another WebGPU scene, so every FPGA
/// scene shows its orbiting camera (what the page's view shows beside synthwave). `t0` is
/// reset when the counting starts, so every K renders the same stretch of camera path.
struct Orbit {
    t0: std::sync::Mutex<Instant>,
}

impl FrameAhead for Orbit {
    fn frame_at(&self, at: Instant) -> ParamFrame {
        let t0 = *self.t0.lock().expect("orbit clock");
        let t = at.saturating_duration_since(t0).as_secs_f64();
        let mut f = ParamFrame::silent(t);
        f.index = (t * 60.0) as u64;
        f.scene = "synthwave".into();
        f
    }
    fn advancing(&self) -> bool {
        true
    }
}

/// One measurement: frames a second and the frames' figures.
struct Run {
    fps: f64,
    frames: usize,
    cycles: u64,
    mcycles_per_s: f64,
    latency_ms: f64,
    boards_seen: usize,
    dropped: u64,
}

async fn next(sub: &mut raybeat_fpga::Subscription, within: Duration) -> anyhow::Result<Arc<BoardFrame>> {
    loop {
        match tokio::time::timeout(within, sub.next()).await? {
            ViewEvent::Frame(f) => return Ok(f),
            ViewEvent::Error(e) => anyhow::bail!("FPGA view: {e}"),
        }
    }
}

async fn measure(scene: FpgaScene, (width, height): (u32, u32), k: usize, seconds: f64) -> anyhow::Result<Run> {
    let svc = Arc::new(FpgaService::with_model(default_cache_dir(), DEFAULT_CORES, false).with_boards(k).with_max_processes(k));
    let orbit = Arc::new(Orbit { t0: std::sync::Mutex::new(Instant::now()) });
    let (_tx, clock) = tokio::sync::watch::channel(orbit.clone() as Clock);
    let mut sub = svc.watch(ViewKey { scene, width, height }, clock)?;
    // warm-up: every board started, the latency estimate and the dispatch spacing settled
    for _ in 0..(2 * k + 2) {
        next(&mut sub, Duration::from_secs(900)).await?;
    }
    // frames dispatched before this moment are still in flight: they are counted (they
    // finish inside the window) but their song time is from before the reset
    let t0 = Instant::now();
    *orbit.t0.lock().expect("orbit clock") = t0;
    let mut got = Vec::new();
    while t0.elapsed().as_secs_f64() < seconds || got.len() < 3 {
        got.push(next(&mut sub, Duration::from_secs(120)).await?);
    }
    let elapsed = t0.elapsed().as_secs_f64();
    drop(sub);
    // the view's task and the frame it was simulating let go of the service; then its
    // processes stop, before the next measurement starts
    while Arc::strong_count(&svc) > 1 {
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let cycles = median(got.iter().map(|f| f.frame.cycles as f64).collect()) as u64;
    let sim_s = median(got.iter().map(|f| f.frame.sim_ms / 1e3).collect());
    Ok(Run {
        fps: got.len() as f64 / elapsed,
        frames: got.len(),
        cycles,
        mcycles_per_s: cycles as f64 / sim_s.max(1e-9) / 1e6,
        latency_ms: median(got.iter().map(|f| f.latency_ms).collect()),
        boards_seen: got.iter().map(|f| f.board).collect::<BTreeSet<_>>().len(),
        dropped: got.last().map_or(0, |f| f.dropped),
    })
}

/// The table (and with `chart`, fps against K, one line per scene and size).
pub fn bench_boards(scenes: &[FpgaScene], sizes: &[(u32, u32)], ks: &[usize], seconds: f64, chart: Option<&std::path::Path>) -> anyhow::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build()?;
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    println!("## FPGA view: frames a second against boards (model processes) and size, {cores} cores, {DEFAULT_CORES} marching cores per model\n");
    println!("Each row: a view through `FpgaService::watch` (the server's path) with K boards, an orbiting camera, {seconds} s after warm-up. Mcycles/s is per process, of wall time while K processes share the machine.\n");
    println!("| scene | size | K | frames/s | frames | cycles/frame | Mcycles/s per process | latency ms (median) | boards seen | dropped |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut series = Vec::new();
    for &scene in scenes {
        for &size in sizes {
            let mut points = Vec::new();
            for &k in ks {
                let r = rt.block_on(measure(scene, size, k, seconds))?;
                println!(
                    "| {} | {}x{} | {k} | {:.2} | {} | {} | {:.3} | {:.0} | {} | {} |",
                    scene.name(),
                    size.0,
                    size.1,
                    r.fps,
                    r.frames,
                    r.cycles,
                    r.mcycles_per_s,
                    r.latency_ms,
                    r.boards_seen,
                    r.dropped
                );
                points.push(Point { x: k as f64, y: r.fps, label: format!("K={k}") });
            }
            series.push(Series { name: format!("{} {}x{}", scene.name(), size.0, size.1), points });
        }
    }
    println!();
    if let Some(path) = chart {
        Chart {
            title: format!("FPGA view frames per second against boards K ({cores} cores)"),
            x_label: "boards K (model processes)".into(),
            y_label: "frames per second".into(),
            label_name: "boards".into(),
            source: this_command(),
            series,
        }
        .write(path)?;
    }
    Ok(())
}
