//! `FpgaService`: the server's handle on the Verilator models: up to K boards (processes)
//! per scene, built on first use (cached on disk, one build at a time, cancelled when nobody
//! waits), restarted when they crash, stopped when idle, capped in number over all scenes.
//! The frame-interleaved views that keep the boards busy are in `view.rs`.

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
    /// Wall time of the simulation alone (registers in, pixels out), without the build or
    /// the wait for a board.
    pub sim_ms: f64,
}

impl From<SimFrame> for FpgaFrame {
    fn from(f: SimFrame) -> FpgaFrame {
        let mean_iterations = f.mean_iterations();
        FpgaFrame { width: f.width, height: f.height, rgb: f.rgb, cycles: f.cycles, reentries: f.reentries, mean_iterations, sim_ms: 0.0 }
    }
}

/// One board: a model process of one scene and when it last rendered.
#[derive(Default)]
struct Model {
    harness: Option<Harness>,
    last_used: Option<Instant>,
}

type Slot = Arc<Mutex<Model>>;

/// Counts the callers waiting on a scene's boards; each caller's guard says whether it still waits.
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

/// The server's Verilator models: boards (processes) per scene in use, built on first use
/// (one build at a time; a build nobody waits for any more is killed), restarted when one
/// crashes, stopped after [`FpgaService::reap_idle`] finds it unused, and at most
/// `max_processes` at once over all scenes (a client beyond that gets [`Error::Busy`]).
pub struct FpgaService {
    cache_dir: PathBuf,
    cores: u32,
    quick_build: bool,
    max_processes: usize,
    /// Boards a view of one scene uses (frame-interleaved, `view.rs`).
    pub(crate) boards: usize,
    models: Mutex<HashMap<(FpgaScene, usize), Slot>>,
    waiters: Mutex<HashMap<FpgaScene, Arc<AtomicUsize>>>,
    /// Held while a model builds: compilers take a core and hundreds of MB each.
    build_lock: Mutex<()>,
    running: AtomicUsize,
    pub(crate) views: Mutex<HashMap<super::view::ViewKey, std::sync::Weak<super::view::ViewShared>>>,
}

/// How long a page that switched scenes waits before its old scene's board is surely
/// reapable (tests; the rule itself is [`UNWATCHED_IDLE`] for boards no view watches).
pub const SWITCH_IDLE: Duration = Duration::from_secs(3);
/// Niceness of the boards' processes (the library's analysis workers run at the same).
pub const BOARD_NICE: i32 = 10;
/// At the cap, a board of a scene that no view watches makes room once unused this long.
pub const UNWATCHED_IDLE: Duration = Duration::from_millis(500);

/// Model processes a server runs at once by default, and the boards of one view: one per
/// core beyond the first (the server and its streams keep a core).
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
            boards: default_max_processes(),
            models: Mutex::new(HashMap::new()),
            waiters: Mutex::new(HashMap::new()),
            build_lock: Mutex::new(()),
            running: AtomicUsize::new(0),
            views: Mutex::new(HashMap::new()),
        }
    }

    /// Caps the model processes this service runs at once.
    pub fn with_max_processes(mut self, n: usize) -> FpgaService {
        self.max_processes = n.max(1);
        self
    }

    /// Sets the boards of one view (at least 1; the process cap still holds over all views).
    pub fn with_boards(mut self, k: usize) -> FpgaService {
        self.boards = k.max(1);
        self
    }

    /// The process cap.
    pub fn max_processes(&self) -> usize {
        self.max_processes
    }

    /// Boards per view.
    pub fn boards(&self) -> usize {
        self.boards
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
        self.render_on(FpgaScene::parse(scene)?, 0, regs).await
    }

    /// As [`FpgaService::render`], on board `board` of the scene (each board is its own
    /// process; a view keeps several busy with successive frames).
    pub async fn render_on(self: &Arc<Self>, scene: FpgaScene, board: usize, regs: &Registers) -> Result<FpgaFrame> {
        regs.validate()?;
        let slot = self.models.lock().map_err(|_| Self::lock_err())?.entry((scene, board)).or_default().clone();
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
                // run it is waste). At the cap, a board of a scene no view watches (the page
                // switched away) makes room once unused for a moment. A watched board never
                // does, however long it has been idle (a paused song renders nothing).
                let reserve = || me.running.fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| (n < cap).then_some(n + 1)).is_ok();
                let make_room = || me.reap(|s, idle| idle >= UNWATCHED_IDLE && !me.watched(s)) > 0;
                if !reserve() && (!make_room() || !reserve()) {
                    return Err(Error::Busy(format!("all {cap} FPGA model processes are in use (other scenes are being watched); try again in a few seconds")));
                }
                let started = (|| {
                    let exe = {
                        let _one_build = me.build_lock.lock().map_err(|_| Self::lock_err())?;
                        check_verilator()?;
                        build_unless(spec, &me.cache_dir, &|| count.load(Ordering::Relaxed) == 0)?
                    };
                    Harness::spawn_niced(&exe, BOARD_NICE)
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
            let t0 = Instant::now();
            match h.render(&bits, None) {
                Ok(f) => Ok(FpgaFrame { sim_ms: t0.elapsed().as_secs_f64() * 1e3, ..f.into() }),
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
        self.reap(|_, idle| idle >= max_idle)
    }

    /// Stops the running boards for which `stop(scene, time since it last rendered)` holds.
    fn reap(&self, stop: impl Fn(FpgaScene, Duration) -> bool) -> usize {
        let slots: Vec<(FpgaScene, Slot)> = match self.models.lock() {
            Ok(m) => m.iter().map(|((s, _), v)| (*s, v.clone())).collect(),
            Err(_) => return 0,
        };
        let mut stopped = 0;
        for (scene, slot) in slots {
            // a slot busy rendering is in use: skip it rather than wait
            let Ok(mut m) = slot.try_lock() else { continue };
            if m.harness.is_some() && stop(scene, m.last_used.map_or(Duration::MAX, |t| t.elapsed())) {
                m.harness = None; // Drop kills the process
                self.running.fetch_sub(1, Ordering::AcqRel);
                stopped += 1;
            }
        }
        stopped
    }

    /// Kill the running boards of `scene`, if any (tests use this to check the restart).
    pub fn kill_model(&self, scene: &str) -> Result<bool> {
        let scene = FpgaScene::parse(scene)?;
        let slots: Vec<Slot> = self.models.lock().map_err(|_| Self::lock_err())?.iter().filter(|((s, _), _)| *s == scene).map(|(_, v)| v.clone()).collect();
        let mut killed = false;
        for slot in slots {
            if let Some(h) = slot.lock().map_err(|_| Self::lock_err())?.harness.as_mut() {
                h.kill();
                killed = true;
            }
        }
        Ok(killed)
    }
}
