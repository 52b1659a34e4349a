//! The scene catalog: `shaders/scenes/catalog.json`, read by Rust (here) and by the page.
//!
//! Each scene names its WGSL file, whether it is open (rays travel far: tunnels, terrain,
//! infinite lattices) or closed (one object), the Lipschitz bound its field keeps (the
//! marcher divides steps by it), its camera defaults, the region the Lipschitz probe
//! samples, its look (fog, glow, lights, march limits, post) and its parameters in the
//! order the shader reads them (`param(i)`), each with a range, a unit and a default
//! driver (which frame signal moves it).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// The catalog JSON, embedded so the binary needs no files at run time.
pub const CATALOG_JSON: &str = include_str!("../../../../shaders/scenes/catalog.json");

/// Most parameters a scene may declare (the Globals block holds 16).
pub const MAX_PARAMS: usize = 16;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Catalog {
    pub version: u32,
    pub scenes: Vec<SceneDef>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneDef {
    pub name: String,
    /// WGSL file relative to `shaders/`.
    pub file: String,
    pub description: String,
    /// True for scenes where rays travel far (the cone-marching targets).
    pub open: bool,
    /// Declared Lipschitz bound of the scene's field (1 = exact-step safe).
    pub lipschitz: f32,
    pub camera: CameraDef,
    pub probe: ProbeRegion,
    pub look: Look,
    pub params: Vec<ParamDef>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CameraMotion {
    /// Eye and target stay put (the scene itself moves).
    Fixed,
    /// The eye circles the target about the up axis: angle = rate * time + integral_gain * hit_integrals.all.
    Orbit,
    /// Eye and target travel along fly_dir: distance = rate * time + integral_gain * hit_integrals.all.
    Fly,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraDef {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    pub fov_y_deg: f32,
    pub motion: CameraMotion,
    /// rad/s (orbit) or units/s (fly).
    pub rate: f32,
    /// Extra angle or distance per hit-second of `hit_integrals.all` (loud passages move faster).
    pub integral_gain: f32,
    /// Shake amplitude (world units) at full bass hit, scaled by the mood's flight speed.
    pub shake: f32,
    #[serde(default)]
    pub fly_dir: Option<[f32; 3]>,
}

/// Axis-aligned cube the Lipschitz probe samples point pairs in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProbeRegion {
    pub centre: [f32; 3],
    pub half_size: f32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    /// Directional light with soft shadows; `dir` points towards the light.
    Directional,
    /// Point light at the eye, no shadows (tunnels would be black without it).
    Headlight,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LightDef {
    pub dir: [f32; 3],
    pub color: [f32; 3],
    pub intensity: f32,
    pub kind: LightKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Tonemap {
    Aces,
    Reinhard,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Look {
    pub fog: [f32; 3],
    /// Fog density per world unit (times the mood's fog multiplier).
    pub fog_density: f32,
    pub glow: [f32; 3],
    pub glow_strength: f32,
    /// Glow width in pixel footprints.
    pub glow_px: f32,
    pub lights: Vec<LightDef>,
    pub max_steps: u32,
    pub max_dist: f32,
    /// Hit threshold in pixel footprints.
    pub hit_px: f32,
    pub exposure: f32,
    pub bloom_threshold: f32,
    /// Bloom intensity (times the mood's bloom / 0.5).
    pub bloom_intensity: f32,
    pub tonemap: Tonemap,
    pub shadow_k: f32,
    pub reflections: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamDef {
    pub name: String,
    pub min: f32,
    pub max: f32,
    pub default: f32,
    pub unit: String,
    pub description: String,
    pub driver: Driver,
}

/// The default mapping of a frame signal onto a parameter: value = offset + gain * signal,
/// smoothed with time constant `smoothing_s`, clamped to the parameter's range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Driver {
    pub source: String,
    pub gain: f32,
    pub offset: f32,
    pub smoothing_s: f32,
}

impl Catalog {
    pub fn get(&self, name: &str) -> Option<&SceneDef> {
        self.scenes.iter().find(|s| s.name == name)
    }

    /// The scene called `name`, or a bad-input error listing the known names.
    pub fn require(&self, name: &str) -> Result<&SceneDef> {
        self.get(name).ok_or_else(|| {
            let names: Vec<&str> = self.scenes.iter().map(|s| s.name.as_str()).collect();
            Error::bad_input("scene", format!("unknown scene {name:?} (known: {})", names.join(", ")))
        })
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.scenes.iter().map(|s| s.name.as_str())
    }

    /// Structural checks: names unique, at most 16 params, defaults inside ranges, drivers
    /// parse, bounds >= 1. The first problem is returned, naming the scene and field.
    pub fn validate(&self) -> Result<()> {
        let mut seen = std::collections::BTreeSet::new();
        for s in &self.scenes {
            let what = |field: &str| format!("catalog scene {}: {field}", s.name);
            if !seen.insert(s.name.as_str()) {
                return Err(Error::bad_input(what("name"), "duplicate scene name"));
            }
            if s.params.len() > MAX_PARAMS {
                return Err(Error::bad_input(what("params"), format!("{} params, at most {MAX_PARAMS}", s.params.len())));
            }
            if !(s.lipschitz >= 1.0 && s.lipschitz.is_finite()) {
                return Err(Error::bad_input(what("lipschitz"), "must be a finite bound >= 1"));
            }
            if !(s.camera.fov_y_deg > 1.0 && s.camera.fov_y_deg < 170.0) {
                return Err(Error::bad_input(what("camera.fov_y_deg"), "must be in (1, 170) degrees"));
            }
            if s.look.lights.len() > 2 {
                return Err(Error::bad_input(what("look.lights"), "at most two lights"));
            }
            let mut pnames = std::collections::BTreeSet::new();
            for p in &s.params {
                if !pnames.insert(p.name.as_str()) {
                    return Err(Error::bad_input(what(&format!("params.{}", p.name)), "duplicate parameter"));
                }
                if !(p.min <= p.default && p.default <= p.max) {
                    return Err(Error::bad_input(what(&format!("params.{}", p.name)), "default outside [min, max]"));
                }
                crate::signal::Source::parse(&p.driver.source)
                    .map_err(|e| Error::bad_input(what(&format!("params.{}.driver.source", p.name)), e.to_string()))?;
            }
        }
        Ok(())
    }
}

impl SceneDef {
    /// Index of a parameter in catalog order (the shader's `param(i)`).
    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
}

impl Catalog {
    /// The scene a fresh install starts with: the first in the catalog.
    pub fn default_scene(&self) -> &str {
        self.scenes.first().map(|s| s.name.as_str()).unwrap_or("")
    }
}

/// The catalog exactly as the shipped JSON declares it (served by `GET /api/scenes`, read by
/// the page), parsed once.
pub fn catalog_json() -> &'static serde_json::Value {
    static JSON: OnceLock<serde_json::Value> = OnceLock::new();
    JSON.get_or_init(|| serde_json::from_str(CATALOG_JSON).expect("shaders/scenes/catalog.json is valid"))
}

/// The catalog, parsed once. Panics only if the embedded JSON is malformed, which the
/// `catalog_parses_and_validates` test rules out.
pub fn catalog() -> &'static Catalog {
    static CATALOG: OnceLock<Catalog> = OnceLock::new();
    CATALOG.get_or_init(|| serde_json::from_str(CATALOG_JSON).expect("shaders/scenes/catalog.json is valid"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalog_parses_and_validates() {
        let c: Catalog = serde_json::from_str(CATALOG_JSON).unwrap();
        c.validate().unwrap();
        assert!(c.scenes.len() >= 9);
    }

    #[test]
    fn catalog_has_every_scene_the_issue_asks_for() {
        for name in ["menger", "sierpinski", "mandelbulb", "lattice", "cube_minus_sphere", "synthwave", "spectrum_bars", "metaballs", "twisted_tower"] {
            assert!(catalog().get(name).is_some(), "{name} missing");
        }
        let open: Vec<&str> = catalog().scenes.iter().filter(|s| s.open).map(|s| s.name.as_str()).collect();
        assert_eq!(open, ["menger", "lattice", "synthwave"]);
    }

    #[test]
    fn only_the_twisted_tower_and_estimated_fields_declare_a_bound_above_one() {
        // The tower breaks the bound on purpose; synthwave's height field and the Mandelbulb's
        // distance estimate are not exact. Everything else is built from bound-keeping parts.
        for s in &catalog().scenes {
            let expected_above_one = matches!(s.name.as_str(), "twisted_tower" | "synthwave" | "mandelbulb");
            assert_eq!(s.lipschitz > 1.0, expected_above_one, "{}", s.name);
        }
    }

    #[test]
    fn unknown_scene_is_a_bad_input_naming_the_choices() {
        let e = catalog().require("nope").unwrap_err();
        assert!(e.is_bad_input());
        assert!(e.to_string().contains("menger"));
    }
}
