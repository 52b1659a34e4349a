//! `FpgaService`: the server's handle on the Verilator models, one per scene, built on first
//! use (cached on disk, one build at a time, cancelled when nobody waits), restarted when
//! they crash, stopped when idle, capped in number.

use super::float::FP27;
use super::model::{build_unless, check_verilator, Harness, ModelSpec, SimFrame};
use super::registers::Registers;
use super::sdf::FpgaScene;
use raybeat_core::{Error, Result};
use serde::Serialize;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A finished frame and its statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FpgaFrame {
    pub width: u32,
    pub height: u32,
    #[serde(skip)]
    pub rgb: Vec<u8>,
    pub cycles: u64,
    pub reentries: u64,
    pub mean_iterations: f32,
}

impl From<SimFrame> for FpgaFrame {
    fn from(f: SimFrame) -> FpgaFrame {
        let mean_iterations = f.mean_iterations();
        FpgaFrame { width: f.width, height: f.height, rgb: f.rgb, cycles: f.cycles, reentries: f.reentries, mean_iterations }
    }
}

/// One scene's model process and when it last rendered.
#[derive(Default)]
struct Model {
    harness: Option<Harness>,
    last_used: Option<Instant>,
}

type Slot = Arc<Mutex<Model>>;

/// Counts the callers waiting on a scene; each caller's guard says whether it still waits.
struct Waiting {
    count: Arc<AtomicUsize>,
    alive: Arc<AtomicBool>,
}

impl Drop for Waiting {
    fn drop(&mut self) {
        self.alive.store(false, Ordering::Relaxed);
        self.count.fetch_sub(1, Ordering::Relaxed);
    }
}

/// The server's Verilator models: one process per scene in use, built on first use (one
/// build at a time; a build nobody waits for any more is killed), restarted when it
/// crashes, stopped after [`FpgaService::reap_idle`] finds it unused, and at most
/// `max_processes` at once (a client beyond that gets [`Error::Busy`]).
pub struct FpgaService {
    cache_dir: PathBuf,
    cores: u32,
    quick_build: bool,
    max_processes: usize,
    models: Mutex<HashMap<FpgaScene, Slot>>,
    waiters: Mutex<HashMap<FpgaScene, Arc<AtomicUsize>>>,
    /// Held while a model builds: compilers take a core and hundreds of MB each.
    build_lock: Mutex<()>,
    running: AtomicUsize,
}

/// At the process cap, a model unused for this long is stopped to make room for another scene.
pub const SWITCH_IDLE: Duration = Duration::from_secs(3);

/// Model processes a server runs at once by default: one per core beyond the first.
pub fn default_max_processes() -> usize {
    std::thread::available_parallelism().map(|n| n.get().saturating_sub(1)).unwrap_or(1).max(1)
}

impl FpgaService {
    /// The served model; `RAYBEAT_FPGA_QUICK_BUILD=1` builds its C++ unoptimised (the
    /// end-to-end tests: minutes less to build, slower to run).
    pub fn new(cache_dir: impl Into<PathBuf>) -> FpgaService {
        let quick = std::env::var("RAYBEAT_FPGA_QUICK_BUILD").is_ok_and(|v| v == "1");
        FpgaService::with_model(cache_dir, super::model::DEFAULT_CORES, quick)
    }

    /// As [`FpgaService::new`] with a chosen core count and build mode (tests build quickly).
    pub fn with_model(cache_dir: impl Into<PathBuf>, cores: u32, quick_build: bool) -> FpgaService {
        FpgaService {
            cache_dir: cache_dir.into(),
            cores,
            quick_build,
            max_processes: default_max_processes(),
            models: Mutex::new(HashMap::new()),
            waiters: Mutex::new(HashMap::new()),
            build_lock: Mutex::new(()),
            running: AtomicUsize::new(0),
        }
    }

    /// Caps the model processes this service runs at once.
    pub fn with_max_processes(mut self, n: usize) -> FpgaService {
        self.max_processes = n.max(1);
        self
    }

    /// Model processes running now.
    pub fn processes(&self) -> usize {
        self.running.load(Ordering::Relaxed)
    }

    fn lock_err() -> Error {
        Error::Internal("fpga service lock poisoned".into())
    }

    /// Render one frame of `scene` with `regs` on its Verilator model. Errors: bad scene or
    /// registers (BadInput), Verilator missing (Unavailable), a model that crashed
    /// (Unavailable; the next call starts a fresh one), every process in use (Busy).
    /// Dropping the future gives up the frame; the last caller of a scene to give up also
    /// cancels its build.
    pub async fn render(self: &Arc<Self>, scene: &str, regs: &Registers) -> Result<FpgaFrame> {
        let scene = FpgaScene::parse(scene)?;
        regs.validate()?;
        let slot = self.models.lock().map_err(|_| Self::lock_err())?.entry(scene).or_default().clone();
        let count = self.waiters.lock().map_err(|_| Self::lock_err())?.entry(scene).or_default().clone();
        count.fetch_add(1, Ordering::Relaxed);
        let waiting = Waiting { count: count.clone(), alive: Arc::new(AtomicBool::new(true)) };
        let alive = waiting.alive.clone();
        let spec = ModelSpec { scene, cores: self.cores, frac: 18, quick_build: self.quick_build };
        let bits = regs.bits(FP27);
        let me = Arc::clone(self);
        let result = tokio::task::spawn_blocking(move || -> Result<FpgaFrame> {
            let mut model = slot.lock().map_err(|_| Self::lock_err())?;
            if !alive.load(Ordering::Relaxed) {
                return Err(Error::Unavailable("the client left".into()));
            }
            let cap = me.max_processes;
            if model.harness.is_none() {
                // Reserve a process slot before building (a build for a client that cannot
                // run it is waste). At the cap, a model nobody has rendered with for a few
                // seconds (a scene the page switched away from) makes room.
                let reserve = || me.running.fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| (n < cap).then_some(n + 1)).is_ok();
                if !reserve() && (me.reap_idle(SWITCH_IDLE) == 0 || !reserve()) {
                    return Err(Error::Busy(format!("all {cap} FPGA model processes are in use (other scenes are being watched); try again in a few seconds")));
                }
                let started = (|| {
                    let exe = {
                        let _one_build = me.build_lock.lock().map_err(|_| Self::lock_err())?;
                        check_verilator()?;
                        build_unless(spec, &me.cache_dir, &|| count.load(Ordering::Relaxed) == 0)?
                    };
                    Harness::spawn(&exe)
                })();
                match started {
                    Ok(h) => model.harness = Some(h),
                    Err(e) => {
                        me.running.fetch_sub(1, Ordering::AcqRel);
                        return Err(e);
                    }
                }
            }
            model.last_used = Some(Instant::now());
            let h = model.harness.as_mut().expect("just filled");
            match h.render(&bits, None) {
                Ok(f) => Ok(f.into()),
                Err(e @ Error::Unavailable(_)) => {
                    // the process died: drop it so the next frame starts a fresh one
                    model.harness = None;
                    me.running.fetch_sub(1, Ordering::AcqRel);
                    Err(e)
                }
                Err(e) => Err(e),
            }
        })
        .await
        .map_err(|e| Error::Internal(format!("fpga render task: {e}")))?;
        drop(waiting);
        result
    }

    /// Stops every model unused for `max_idle` (a scene nobody watches costs no memory);
    /// returns how many it stopped. The server calls this every few seconds.
    pub fn reap_idle(&self, max_idle: Duration) -> usize {
        let slots: Vec<Slot> = match self.models.lock() {
            Ok(m) => m.values().cloned().collect(),
            Err(_) => return 0,
        };
        let mut stopped = 0;
        for slot in slots {
            // a slot busy rendering is in use: skip it rather than wait
            let Ok(mut m) = slot.try_lock() else { continue };
            if m.harness.is_some() && m.last_used.is_none_or(|t| t.elapsed() >= max_idle) {
                m.harness = None; // Drop kills the process
                self.running.fetch_sub(1, Ordering::AcqRel);
                stopped += 1;
            }
        }
        stopped
    }

    /// Kill the running model of `scene`, if any (tests use this to check the restart).
    pub fn kill_model(&self, scene: &str) -> Result<bool> {
        let scene = FpgaScene::parse(scene)?;
        let slot = self.models.lock().map_err(|_| Self::lock_err())?.get(&scene).cloned();
        if let Some(slot) = slot {
            if let Some(h) = slot.lock().map_err(|_| Self::lock_err())?.harness.as_mut() {
                h.kill();
                return Ok(true);
            }
        }
        Ok(false)
    }
}
