//! The versioned JSON model file. The shipped one (`model.json` beside this file) is
//! compiled into the binary; `raybeat mood train` writes new ones.
//!
//! The class order is written into the file and checked on load: the source's two halves
//! disagreed on the order of the moods, so its board showed the wrong mood.

use super::mlp::{Mlp, TrainConfig, CLASSES};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const MODEL_FORMAT: &str = "raybeat-mood-mlp";
/// 2: inputs are the calibrated energy and valence of `affect.rs` (version 1 read the
/// uncalibrated sums, so its weights mean nothing on the new axes).
pub const MODEL_VERSION: u32 = 2;

/// The shipped model, trained by `raybeat mood train data/mood/features.csv`.
pub const SHIPPED_MODEL_JSON: &str = include_str!("model.json");

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    pub format: String,
    pub version: u32,
    /// Input order, always ["energy", "valence"].
    pub inputs: Vec<String>,
    /// Output order, always ["happy", "sad", "angry"].
    pub classes: Vec<String>,
    pub train: TrainInfo,
    pub weights: Mlp,
}

/// How the weights were made, so a model file can be reproduced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainInfo {
    pub config: TrainConfig,
    /// Rows used for training.
    pub rows: usize,
    /// The CSV it was trained on, as given on the command line.
    pub data: String,
}

impl ModelFile {
    pub fn new(weights: Mlp, config: TrainConfig, rows: usize, data: &str) -> Self {
        ModelFile {
            format: MODEL_FORMAT.into(),
            version: MODEL_VERSION,
            inputs: vec!["energy".into(), "valence".into()],
            classes: CLASSES.iter().map(|c| c.name().to_string()).collect(),
            train: TrainInfo { config, rows, data: data.into() },
            weights,
        }
    }

    /// Parse and check a model file's text; `what` names it in errors.
    pub fn parse(text: &str, what: &str) -> Result<ModelFile> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| Error::bad_input(what, format!("not JSON: {e}")))?;
        let format = v.get("format").and_then(|f| f.as_str()).unwrap_or("");
        if format != MODEL_FORMAT {
            return Err(Error::bad_input(what, format!("not a raybeat mood model (format {format:?}, expected {MODEL_FORMAT:?})")));
        }
        match v.get("version").and_then(|f| f.as_u64()) {
            Some(n) if n == MODEL_VERSION as u64 => {}
            Some(n) => return Err(Error::bad_input(what, format!("model version {n} is not supported (this build reads version {MODEL_VERSION})"))),
            None => return Err(Error::bad_input(what, "model file has no version")),
        }
        let m: ModelFile = serde_json::from_value(v).map_err(|e| Error::bad_input(what, format!("bad model file: {e}")))?;
        let classes: Vec<&str> = CLASSES.iter().map(|c| c.name()).collect();
        if m.classes != classes {
            return Err(Error::bad_input(what, format!("class order {:?} differs from {:?}", m.classes, classes)));
        }
        if m.inputs != ["energy", "valence"] {
            return Err(Error::bad_input(what, format!("inputs {:?} differ from [energy, valence]", m.inputs)));
        }
        if !m.weights.all_finite() {
            return Err(Error::bad_input(what, "model weights contain NaN or infinity"));
        }
        Ok(m)
    }

    pub fn load(path: &Path) -> Result<ModelFile> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::user_file(path, e))?;
        ModelFile::parse(&text, &path.display().to_string())
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::Internal(e.to_string()))?;
        std::fs::write(path, text + "\n").map_err(|e| Error::user_file(path, e))
    }

    /// The model compiled into this binary.
    pub fn shipped() -> ModelFile {
        // A test checks that the shipped file parses; a failure here is a build defect.
        ModelFile::parse(SHIPPED_MODEL_JSON, "shipped model.json").expect("shipped mood model is valid")
    }
}
