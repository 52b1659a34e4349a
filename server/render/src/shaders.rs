//! The WGSL files, embedded, and the one declared composition order (`shaders/manifest.json`)
//! that builds each pass's module. The page composes the same files from the same manifest.

use raybeat_core::error::{Error, Result};
use raybeat_core::scene::SceneDef;
use serde::Deserialize;
use std::collections::BTreeMap;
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
    ("passes/aa.wgsl", include_str!("../../../shaders/passes/aa.wgsl")),
    ("passes/aa_copy.wgsl", include_str!("../../../shaders/passes/aa_copy.wgsl")),
    ("passes/aa_flag.wgsl", include_str!("../../../shaders/passes/aa_flag.wgsl")),
    ("passes/cone.wgsl", include_str!("../../../shaders/passes/cone.wgsl")),
    ("passes/march.wgsl", include_str!("../../../shaders/passes/march.wgsl")),
    ("passes/stats.wgsl", include_str!("../../../shaders/passes/stats.wgsl")),
    ("passes/stats_off.wgsl", include_str!("../../../shaders/passes/stats_off.wgsl")),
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
    pub stats_off: StatsOff,
    pub bloom_levels: u32,
    pub resources: BTreeMap<String, ResourceDef>,
    pub passes: Vec<PassDef>,
    pub tools: Vec<PassDef>,
}

/// The manifest's `stats_off`: the file that replaces the counters' file in a renderer that
/// never reads the stats buffer (the page; [`compose_without_stats`]).
#[derive(Debug, Clone, Deserialize)]
pub struct StatsOff {
    pub file: String,
    #[serde(rename = "with")]
    pub with_file: String,
}

/// One entry of the manifest's `resources` (the sizes, usages and notes beyond these are
/// documentation for both renderers).
#[derive(Debug, Clone, Deserialize)]
pub struct ResourceDef {
    /// buffer | texture | texture_chain
    #[serde(rename = "type")]
    pub kind: String,
    /// texture_chain only: how many levels.
    #[serde(default)]
    pub levels: Option<LevelCount>,
    /// A buffer laid out over a 2D grid: `"tiles"`, the cone tile grid.
    #[serde(default)]
    pub grid: Option<String>,
}

/// A chain's level count: the manifest value `of` (only `bloom_levels`) less `minus`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelCount {
    pub of: String,
    pub minus: u32,
}

#[derive(Debug, Clone, Deserialize)]
pub struct PassDef {
    pub name: String,
    pub per_scene: bool,
    pub files: Vec<String>,
    pub entry: String,
    pub workgroup: [u32; 3],
    /// Runs only when this Globals component is 1 (absent: always).
    #[serde(default)]
    pub when: Option<When>,
    /// Runs once per level of a chain (absent: once, with no repeat index).
    #[serde(default)]
    pub repeat: Option<Repeat>,
    pub dispatch: Dispatch,
    pub bindings: Vec<BindingDef>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct When {
    /// A Globals field name (`uniforms::FIELDS`).
    pub globals: String,
    pub component: usize,
    /// The value the component must have for the pass to run (1 when absent).
    #[serde(default = "When::one")]
    pub equals: f32,
}

impl When {
    fn one() -> f32 {
        1.0
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Order {
    Ascending,
    Descending,
}

/// `i` runs over the levels of the chain `over` from `from` to its last, in `order`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Repeat {
    pub over: String,
    pub from: u32,
    pub order: Order,
}

/// How many invocations a pass runs (then ceil-divided by its workgroup size).
#[derive(Debug, Clone, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dispatch {
    /// One per texel of a texture (level), or per grid cell of a buffer with a `grid`.
    SizeOf(ResourceRef),
    /// The caller states the count (tools): `(n, 1, 1)`.
    Given(String),
    /// Workgroup counts read by the GPU from this buffer (x, y, z u32), which an earlier pass
    /// of the frame writes: the aa pass runs only over the pixels aa_flag listed.
    Indirect(ResourceRef),
}

/// A level of a texture chain, relative to the pass's repeat index `i` or absolute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(untagged)]
pub enum Level {
    At(u32),
    Rel(RelLevel),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum RelLevel {
    #[serde(rename = "i")]
    I,
    #[serde(rename = "i-1")]
    IMinus1,
    #[serde(rename = "i+1")]
    IPlus1,
    #[serde(rename = "last")]
    Last,
}

impl Level {
    /// The level index in a chain of `count` levels at repeat index `i`, or None past its ends.
    pub fn resolve(self, i: Option<u32>, count: u32) -> Option<u32> {
        let at = match self {
            Level::At(n) => Some(n),
            Level::Rel(RelLevel::I) => i,
            Level::Rel(RelLevel::IMinus1) => i.and_then(|i| i.checked_sub(1)),
            Level::Rel(RelLevel::IPlus1) => i.map(|i| i + 1),
            Level::Rel(RelLevel::Last) => count.checked_sub(1),
        }?;
        (at < count).then_some(at)
    }
}

/// What a binding binds: a resource by name, one level of it for a chain, and the resource
/// to use instead when that level is past the chain's end.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResourceRef {
    pub name: String,
    #[serde(default)]
    pub level: Option<Level>,
    #[serde(default, rename = "else")]
    pub fallback: Option<Box<ResourceRef>>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct BindingDef {
    pub binding: u32,
    pub name: String,
    /// uniform | storage_read | storage_read_write | texture_float | storage_texture_write
    pub kind: String,
    #[serde(default)]
    pub format: Option<String>,
    pub resource: ResourceRef,
}

impl BindingDef {
    /// True for the kinds bound to a buffer (the others take a texture view).
    pub fn is_buffer(&self) -> bool {
        matches!(self.kind.as_str(), "uniform" | "storage_read" | "storage_read_write")
    }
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

    /// A resource by name.
    pub fn resource(&self, name: &str) -> Result<&ResourceDef> {
        self.resources.get(name).ok_or_else(|| Error::Internal(format!("manifest has no resource {name:?}")))
    }

    /// How many levels the texture chain `name` has (1 for any other resource).
    pub fn levels(&self, name: &str) -> Result<u32> {
        match &self.resource(name)?.levels {
            None => Ok(1),
            Some(c) if c.of == "bloom_levels" => self
                .bloom_levels
                .checked_sub(c.minus)
                .ok_or_else(|| Error::Internal(format!("resource {name}: bloom_levels < {}", c.minus))),
            Some(c) => Err(Error::Internal(format!("resource {name}: levels of {:?} (only bloom_levels)", c.of))),
        }
    }

    /// What `r` names at repeat index `i`: the resource and, for a texture chain, the level
    /// (a level past the chain's end takes `r.else`). Both renderers bind by this rule.
    pub fn resolve<'a>(&'a self, r: &'a ResourceRef, i: Option<u32>) -> Result<(&'a str, Option<u32>)> {
        let def = self.resource(&r.name)?;
        match (def.kind == "texture_chain", r.level) {
            (false, None) => Ok((&r.name, None)),
            (true, Some(level)) => match level.resolve(i, self.levels(&r.name)?) {
                Some(k) => Ok((&r.name, Some(k))),
                None => match &r.fallback {
                    Some(f) => self.resolve(f, i),
                    None => Err(Error::Internal(format!("{}: level {level:?} at i = {i:?} is past the chain's end", r.name))),
                },
            },
            (false, Some(_)) => Err(Error::Internal(format!("resource {:?} is not a texture chain: it has no levels", r.name))),
            (true, None) => Err(Error::Internal(format!("resource {:?} is a texture chain: name a level", r.name))),
        }
    }

    /// The repeat indices of `pass` in dispatch order: `[None]` for a pass that runs once.
    pub fn iterations(&self, pass: &PassDef) -> Result<Vec<Option<u32>>> {
        let Some(r) = &pass.repeat else { return Ok(vec![None]) };
        let mut v: Vec<Option<u32>> = (r.from..self.levels(&r.over)?).map(Some).collect();
        if r.order == Order::Descending {
            v.reverse();
        }
        Ok(v)
    }
}

impl PassDef {
    /// Workgroups to dispatch for `invocations` (x, y): ceil-divided by the declared size.
    pub fn workgroups(&self, invocations: (u32, u32)) -> [u32; 3] {
        let [x, y, _] = self.workgroup;
        [invocations.0.div_ceil(x.max(1)), invocations.1.div_ceil(y.max(1)), 1]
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
    compose_files(pass, scene, true)
}

/// The WGSL of `pass` as the page composes it: the counters' file replaced by the manifest's
/// `stats_off` file (the same functions, counting nothing). The tests validate it too.
pub fn compose_without_stats(pass: &PassDef, scene: Option<&SceneDef>) -> Result<String> {
    compose_files(pass, scene, false)
}

fn compose_files(pass: &PassDef, scene: Option<&SceneDef>, stats: bool) -> Result<String> {
    let m = manifest();
    let slot = &m.scene_slot;
    let mut out = String::new();
    for f in &pass.files {
        let f = if !stats && *f == m.stats_off.file { &m.stats_off.with_file } else { f };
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
