//! The WGSL files, embedded, and the one declared composition order (`shaders/manifest.json`)
//! that builds each pass's module. The page composes the same files from the same manifest.

use raybeat_core::error::{Error, Result};
use raybeat_core::scene::SceneDef;
use serde::Deserialize;
use std::sync::OnceLock;

pub const MANIFEST_JSON: &str = include_str!("../../../shaders/manifest.json");

/// Every WGSL file under `shaders/` (except `fpga/`), by path relative to `shaders/`.
/// A test checks this table against the directory, so a new file cannot be forgotten.
pub const FILES: &[(&str, &str)] = &[
    ("common/material.wgsl", include_str!("../../../shaders/common/material.wgsl")),
    ("common/math.wgsl", include_str!("../../../shaders/common/math.wgsl")),
    ("common/uniforms.wgsl", include_str!("../../../shaders/common/uniforms.wgsl")),
    ("lighting/lighting.wgsl", include_str!("../../../shaders/lighting/lighting.wgsl")),
    ("march/map.wgsl", include_str!("../../../shaders/march/map.wgsl")),
    ("march/marcher.wgsl", include_str!("../../../shaders/march/marcher.wgsl")),
    ("passes/cone.wgsl", include_str!("../../../shaders/passes/cone.wgsl")),
    ("passes/march.wgsl", include_str!("../../../shaders/passes/march.wgsl")),
    ("passes/stats.wgsl", include_str!("../../../shaders/passes/stats.wgsl")),
    ("post/bloom_down.wgsl", include_str!("../../../shaders/post/bloom_down.wgsl")),
    ("post/bloom_up.wgsl", include_str!("../../../shaders/post/bloom_up.wgsl")),
    ("post/sample.wgsl", include_str!("../../../shaders/post/sample.wgsl")),
    ("post/tonemap.wgsl", include_str!("../../../shaders/post/tonemap.wgsl")),
    ("scenes/cube_minus_sphere.wgsl", include_str!("../../../shaders/scenes/cube_minus_sphere.wgsl")),
    ("scenes/lattice.wgsl", include_str!("../../../shaders/scenes/lattice.wgsl")),
    ("scenes/mandelbulb.wgsl", include_str!("../../../shaders/scenes/mandelbulb.wgsl")),
    ("scenes/menger.wgsl", include_str!("../../../shaders/scenes/menger.wgsl")),
    ("scenes/metaballs.wgsl", include_str!("../../../shaders/scenes/metaballs.wgsl")),
    ("scenes/sierpinski.wgsl", include_str!("../../../shaders/scenes/sierpinski.wgsl")),
    ("scenes/spectrum_bars.wgsl", include_str!("../../../shaders/scenes/spectrum_bars.wgsl")),
    ("scenes/synthwave.wgsl", include_str!("../../../shaders/scenes/synthwave.wgsl")),
    ("scenes/twisted_tower.wgsl", include_str!("../../../shaders/scenes/twisted_tower.wgsl")),
    ("sdf/domain.wgsl", include_str!("../../../shaders/sdf/domain.wgsl")),
    ("sdf/operators.wgsl", include_str!("../../../shaders/sdf/operators.wgsl")),
    ("sdf/primitives.wgsl", include_str!("../../../shaders/sdf/primitives.wgsl")),
    ("tools/lipschitz.wgsl", include_str!("../../../shaders/tools/lipschitz.wgsl")),
];

#[derive(Debug, Clone, Deserialize)]
pub struct Manifest {
    pub version: u32,
    pub scene_slot: String,
    pub bloom_levels: u32,
    pub passes: Vec<PassDef>,
    pub tools: Vec<PassDef>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct PassDef {
    pub name: String,
    pub per_scene: bool,
    pub files: Vec<String>,
    pub entry: String,
    pub workgroup: [u32; 3],
    pub bindings: Vec<BindingDef>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct BindingDef {
    pub binding: u32,
    pub name: String,
    /// uniform | storage_read | storage_read_write | texture_float | storage_texture_write
    pub kind: String,
    #[serde(default)]
    pub format: Option<String>,
    pub resource: String,
}

pub fn manifest() -> &'static Manifest {
    static M: OnceLock<Manifest> = OnceLock::new();
    M.get_or_init(|| serde_json::from_str(MANIFEST_JSON).expect("shaders/manifest.json is valid"))
}

impl Manifest {
    /// A pass or tool by name.
    pub fn pass(&self, name: &str) -> Result<&PassDef> {
        self.passes
            .iter()
            .chain(&self.tools)
            .find(|p| p.name == name)
            .ok_or_else(|| Error::Internal(format!("manifest has no pass {name:?}")))
    }
}

/// The embedded text of one shader file.
pub fn file(path: &str) -> Result<&'static str> {
    FILES
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, s)| *s)
        .ok_or_else(|| Error::Internal(format!("shader file {path:?} is not embedded (add it to render::shaders::FILES)")))
}

/// Shader development: with `RAYBEAT_SHADER_DIR=<dir>` set, pass modules are composed from
/// the WGSL files under `<dir>` (read at pipeline build) instead of the embedded copies, so a
/// shader edit needs no rebuild. The manifest stays the embedded one.
fn shader_dir_override() -> Option<std::path::PathBuf> {
    std::env::var_os("RAYBEAT_SHADER_DIR").filter(|v| !v.is_empty()).map(std::path::PathBuf::from)
}

/// The WGSL of `pass` for `scene` (required for per-scene passes): the manifest's files in
/// order, the scene slot replaced by the scene's file, each preceded by a marker comment.
pub fn compose(pass: &PassDef, scene: Option<&SceneDef>) -> Result<String> {
    let slot = &manifest().scene_slot;
    let mut out = String::new();
    for f in &pass.files {
        let path = if f == slot {
            match scene {
                Some(s) => s.file.as_str(),
                None => return Err(Error::Internal(format!("pass {} needs a scene", pass.name))),
            }
        } else {
            f.as_str()
        };
        out.push_str("// ---- shaders/");
        out.push_str(path);
        out.push_str(" ----\n");
        match shader_dir_override() {
            Some(dir) => {
                let full = dir.join(path);
                out.push_str(&std::fs::read_to_string(&full).map_err(|e| Error::user_file(&full, e))?);
            }
            None => out.push_str(file(path)?),
        }
        out.push('\n');
    }
    Ok(out)
}
