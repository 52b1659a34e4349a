//! The Verilator model: build the harness of one scene (cached), spawn it, write registers
//! on its stdin and read frames and statistics from its stdout (protocol in
//! `rtl/sim/harness.cpp`).

use super::registers::{addr, RegBits};
use super::sdf::FpgaScene;
use raybeat_core::{Error, Result};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::os::unix::process::CommandExt;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::SystemTime;

/// Which model to build: scene, chained cores, fraction width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ModelSpec {
    pub scene: FpgaScene,
    pub cores: u32,
    pub frac: u32,
    /// C++ without optimisation: builds several times faster, simulates slower (tests).
    pub quick_build: bool,
}

impl ModelSpec {
    pub fn new(scene: FpgaScene) -> ModelSpec {
        ModelSpec { scene, cores: DEFAULT_CORES, frac: 18, quick_build: false }
    }
    fn dir_name(&self) -> String {
        format!("sim_{}_c{}_f{}{}", self.scene.name(), self.cores, self.frac, if self.quick_build { "_O0" } else { "" })
    }
}

/// Cores per ring of the served model (see docs/fpga.md for the sweep).
pub const DEFAULT_CORES: u32 = 8;

/// The `rtl/` folder: `RAYBEAT_RTL_DIR`, else the one in this source tree.
pub fn rtl_dir() -> PathBuf {
    std::env::var_os("RAYBEAT_RTL_DIR").map(PathBuf::from).unwrap_or_else(|| raybeat_core::source_tree().join("rtl"))
}

/// Default cache for built models: `RAYBEAT_FPGA_CACHE`, else `target/fpga-sim`.
pub fn default_cache_dir() -> PathBuf {
    std::env::var_os("RAYBEAT_FPGA_CACHE").map(PathBuf::from).unwrap_or_else(|| raybeat_core::source_tree().join("target").join("fpga-sim"))
}

/// The Verilator executable: `RAYBEAT_VERILATOR`, else `verilator` on the PATH.
fn verilator_exe() -> String {
    std::env::var("RAYBEAT_VERILATOR").unwrap_or_else(|_| "verilator".into())
}

/// Err(Unavailable) with an install hint when `verilator` cannot run.
pub fn check_verilator() -> Result<()> {
    match Command::new(verilator_exe()).arg("--version").stdout(Stdio::null()).stderr(Stdio::null()).status() {
        Ok(s) if s.success() => Ok(()),
        _ => Err(Error::Unavailable("verilator is not installed (Debian package `verilator`, 5.006 is known to work)".into())),
    }
}

fn newest_source(dir: &Path) -> SystemTime {
    let mut newest = SystemTime::UNIX_EPOCH;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if let Ok(t) = e.metadata().and_then(|m| m.modified()) {
                newest = newest.max(t);
            }
        }
    }
    newest
}

/// Build (or reuse) the harness for `spec` under `cache_dir`; returns its path.
/// A cached build is reused while it is newer than every file under `rtl/`.
pub fn build(spec: ModelSpec, cache_dir: &Path) -> Result<PathBuf> {
    build_unless(spec, cache_dir, &|| false)
}

/// As [`build`], polling `cancelled` while the build runs: when it turns true the build
/// (make and every compiler it started) is killed and Err(Unavailable) returned.
pub fn build_unless(spec: ModelSpec, cache_dir: &Path, cancelled: &dyn Fn() -> bool) -> Result<PathBuf> {
    let rtl = rtl_dir();
    if !rtl.join("Makefile").is_file() {
        return Err(Error::Unavailable(format!("RTL sources not found at {} (set RAYBEAT_RTL_DIR)", rtl.display())));
    }
    // make runs inside rtl/: a relative cache (the server's default data folder is
    // `raybeat-data`) must be made absolute here, or the model lands under rtl/.
    let cache_dir = std::path::absolute(cache_dir).map_err(|e| Error::io(cache_dir, e))?;
    let out = cache_dir.join(spec.dir_name());
    let exe = out.join("harness");
    // Tests run in parallel threads and several processes (cargo test, make -C rtl test) share
    // the cache: while one links `harness`, another must not find the half-written file and
    // exec it (EACCES / ETXTBSY). One exclusive file lock per model directory serialises the
    // check-and-build; the holder is released when `_lock` drops.
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let lock_path = out.join(".build.lock");
    let _lock = std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(&lock_path).map_err(|e| Error::io(&lock_path, e))?;
    _lock.lock().map_err(|e| Error::io(&lock_path, e))?;
    if let (Ok(m), true) = (std::fs::metadata(&exe).and_then(|m| m.modified()), exe.is_file()) {
        if m > newest_source(&rtl) {
            return Ok(exe);
        }
    }
    check_verilator()?;
    let mut cmd = Command::new("make");
    cmd
        .arg("-s")
        .arg("-C")
        .arg(&rtl)
        .arg("sim")
        .arg(format!("SCENE={}", spec.scene.name()))
        .arg(format!("CORES={}", spec.cores))
        .arg(format!("FRAC={}", spec.frac))
        .arg(format!("OBJ={}", out.display()))
        .arg(format!("VERILATOR={}", verilator_exe()))
        .args(spec.quick_build.then_some("COPT=-O0"))
        // its own process group, so a cancelled build takes the compilers with it
        .process_group(0)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().map_err(|e| Error::Unavailable(format!("cannot run make: {e}")))?;
    let pgid = child.id() as i32;
    running_builds().lock().map(|mut v| v.push(pgid)).ok();
    let forget = || {
        running_builds().lock().map(|mut v| v.retain(|p| *p != pgid)).ok();
    };
    // Read the output on threads so a chatty build never blocks on a full pipe.
    let drain = |r: Option<Box<dyn Read + Send>>| std::thread::spawn(move || {
        let mut s = String::new();
        if let Some(mut r) = r {
            let _ = r.read_to_string(&mut s);
        }
        s
    });
    let out_t = drain(child.stdout.take().map(|r| Box::new(r) as Box<dyn Read + Send>));
    let err_t = drain(child.stderr.take().map(|r| Box::new(r) as Box<dyn Read + Send>));
    let status = loop {
        if let Some(st) = child.try_wait().map_err(|e| Error::Unavailable(format!("make: {e}")))? {
            forget();
            break st;
        }
        if cancelled() {
            kill_group(pgid);
            let _ = child.wait();
            forget();
            let _ = std::fs::remove_file(&exe); // a half-linked harness must not be reused
            return Err(Error::Unavailable("the model build was cancelled: nobody is waiting for it".into()));
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    let msg = out_t.join().unwrap_or_default() + &err_t.join().unwrap_or_default();
    if !status.success() || !exe.is_file() {
        return Err(Error::Internal(format!("building the Verilator model failed: {}", msg.trim())));
    }
    Ok(exe)
}

/// Process groups of the builds running now (each make in its own group, so that killing
/// the group takes its compilers too).
fn running_builds() -> &'static std::sync::Mutex<Vec<i32>> {
    static BUILDS: std::sync::OnceLock<std::sync::Mutex<Vec<i32>>> = std::sync::OnceLock::new();
    BUILDS.get_or_init(Default::default)
}

fn kill_group(pgid: i32) {
    if let Some(pid) = rustix::process::Pid::from_raw(pgid) {
        let _ = rustix::process::kill_process_group(pid, rustix::process::Signal::KILL);
    }
}

/// Kills every model build still running (a server that stops must not leave compilers
/// behind: they are in their own process groups, out of reach of the terminal's Ctrl-C).
pub fn kill_running_builds() {
    if let Ok(v) = running_builds().lock() {
        v.iter().copied().for_each(kill_group);
    }
}

/// A frame from the simulator.
#[derive(Debug, Clone, PartialEq)]
pub struct SimFrame {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
    pub cycles: u64,
    pub reentries: u64,
    pub iter_sum: u64,
    pub hits: u64,
    pub trip: u32,
}

impl SimFrame {
    pub fn mean_iterations(&self) -> f32 {
        self.iter_sum as f32 / (self.width * self.height).max(1) as f32
    }
}

/// A running harness process.
pub struct Harness {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
}

impl Harness {
    pub fn spawn(exe: &Path) -> Result<Harness> {
        let mut child = Command::new(exe)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| Error::Unavailable(format!("cannot start {}: {e}", exe.display())))?;
        let stdin = child.stdin.take().ok_or_else(|| Error::Internal("harness stdin".into()))?;
        let stdout = BufReader::new(child.stdout.take().ok_or_else(|| Error::Internal("harness stdout".into()))?);
        Ok(Harness { child, stdin, stdout })
    }

    /// As [`Harness::spawn`], the process at niceness `nice`: the server's boards give way
    /// to its own streams (the page's 60 fps frames) on a machine with few cores. Failing to
    /// renice only costs the priority, so it is ignored.
    pub fn spawn_niced(exe: &Path, nice: i32) -> Result<Harness> {
        let h = Harness::spawn(exe)?;
        if let Some(pid) = rustix::process::Pid::from_raw(h.child.id() as i32) {
            let _ = rustix::process::setpriority_process(Some(pid), nice);
        }
        Ok(h)
    }

    fn crashed(&mut self, what: &str) -> Error {
        let status = self.child.try_wait().ok().flatten();
        Error::Unavailable(format!("the Verilator model stopped ({what}{})", status.map(|s| format!(", {s}")).unwrap_or_default()))
    }

    /// Load the registers and render one frame; with `records`, the harness also writes its
    /// per-pixel record file there.
    pub fn render(&mut self, regs: &RegBits, records: Option<&Path>) -> Result<SimFrame> {
        let mut cmd = String::new();
        for (a, v) in regs.writes() {
            cmd.push_str(&format!("w {a:x} {v:x}\n"));
        }
        debug_assert!(regs.writes().iter().all(|(a, _)| *a != addr::CTRL));
        match records {
            Some(p) => cmd.push_str(&format!("go {}\n", p.display())),
            None => cmd.push_str("go\n"),
        }
        if self.stdin.write_all(cmd.as_bytes()).and_then(|_| self.stdin.flush()).is_err() {
            return Err(self.crashed("stdin closed"));
        }
        let mut line = String::new();
        match self.stdout.read_line(&mut line) {
            Ok(0) | Err(_) => return Err(self.crashed("no answer")),
            Ok(_) => {}
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.first() == Some(&"error") {
            return Err(Error::Internal(format!("Verilator model: {}", line.trim_start_matches("error").trim())));
        }
        let nums: Vec<u64> = f.iter().skip(1).filter_map(|s| s.parse().ok()).collect();
        if f.first() != Some(&"frame") || nums.len() != 7 {
            return Err(Error::Internal(format!("unexpected harness output: {}", line.trim())));
        }
        let (w, h) = (nums[0] as u32, nums[1] as u32);
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        if self.stdout.read_exact(&mut rgb).is_err() {
            return Err(self.crashed("frame cut short"));
        }
        Ok(SimFrame { width: w, height: h, rgb, cycles: nums[2], reentries: nums[3], iter_sum: nums[4], hits: nums[5], trip: nums[6] as u32 })
    }

    /// Kill the process (a hung or crashed model is replaced by a fresh one).
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// CPU seconds (user + system) the process has used so far, from /proc (Linux); lets a
    /// benchmark on a busy machine report the simulator's own cost beside wall time.
    pub fn cpu_seconds(&self) -> Option<f64> {
        let stat = std::fs::read_to_string(format!("/proc/{}/stat", self.child.id())).ok()?;
        // fields after the ")" that ends the command name: state is field 3, utime 14, stime 15
        let rest = stat.rsplit_once(')')?.1;
        let f: Vec<&str> = rest.split_whitespace().collect();
        let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
        Some(ticks / 100.0)
    }

    /// Process id, for tests that crash the model on purpose.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }
}

impl Drop for Harness {
    fn drop(&mut self) {
        let _ = self.stdin.write_all(b"quit\n");
        self.kill();
    }
}
