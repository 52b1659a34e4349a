//! `FpgaService`: the server's handle on the Verilator models, one per scene, built on first
//! use (cached on disk), restarted when they crash.

use super::float::FP27;
use super::model::{build, check_verilator, Harness, ModelSpec, SimFrame};
use super::registers::Registers;
use super::sdf::FpgaScene;
use raybeat_core::{Error, Result};
use serde::Serialize;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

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

type Slot = Arc<Mutex<Option<Harness>>>;

pub struct FpgaService {
    cache_dir: PathBuf,
    cores: u32,
    quick_build: bool,
    models: Mutex<HashMap<FpgaScene, Slot>>,
}

impl FpgaService {
    pub fn new(cache_dir: impl Into<PathBuf>) -> FpgaService {
        FpgaService::with_model(cache_dir, super::model::DEFAULT_CORES, false)
    }

    /// As [`FpgaService::new`] with a chosen core count and build mode (tests build quickly).
    pub fn with_model(cache_dir: impl Into<PathBuf>, cores: u32, quick_build: bool) -> FpgaService {
        FpgaService { cache_dir: cache_dir.into(), cores, quick_build, models: Mutex::new(HashMap::new()) }
    }

    /// Render one frame of `scene` with `regs` on its Verilator model. Errors: bad scene or
    /// registers (BadInput), Verilator missing (Unavailable), a model that crashed
    /// (Unavailable; the next call starts a fresh one).
    pub async fn render(&self, scene: &str, regs: &Registers) -> Result<FpgaFrame> {
        let scene = FpgaScene::parse(scene)?;
        regs.validate()?;
        let slot = {
            let mut m = self.models.lock().map_err(|_| Error::Internal("fpga service lock poisoned".into()))?;
            m.entry(scene).or_default().clone()
        };
        let spec = ModelSpec { scene, cores: self.cores, frac: 18, quick_build: self.quick_build };
        let cache = self.cache_dir.clone();
        let bits = regs.bits(FP27);
        tokio::task::spawn_blocking(move || -> Result<FpgaFrame> {
            let mut guard = slot.lock().map_err(|_| Error::Internal("fpga model lock poisoned".into()))?;
            if guard.is_none() {
                check_verilator()?;
                let exe = build(spec, &cache)?;
                *guard = Some(Harness::spawn(&exe)?);
            }
            let h = guard.as_mut().expect("just filled");
            match h.render(&bits, None) {
                Ok(f) => Ok(f.into()),
                Err(e @ Error::Unavailable(_)) => {
                    // the process died: drop it so the next frame starts a fresh one
                    *guard = None;
                    Err(e)
                }
                Err(e) => Err(e),
            }
        })
        .await
        .map_err(|e| Error::Internal(format!("fpga render task: {e}")))?
    }

    /// Kill the running model of `scene`, if any (tests use this to check the restart).
    pub fn kill_model(&self, scene: &str) -> Result<bool> {
        let scene = FpgaScene::parse(scene)?;
        let slot = self.models.lock().map_err(|_| Error::Internal("lock".into()))?.get(&scene).cloned();
        if let Some(slot) = slot {
            if let Some(h) = slot.lock().map_err(|_| Error::Internal("lock".into()))?.as_mut() {
                h.kill();
                return Ok(true);
            }
        }
        Ok(false)
    }
}
