//! The SDF blocks of `rtl/sdf/` and the scenes of `rtl/scenes/scene_sdf.v`, operation for
//! operation in the same order (the float arithmetic is not associative, so the order is
//! part of the specification).

use super::arith::Arith;
use raybeat_core::{Error, Result};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

pub type V3<T> = [T; 3];

/// The scene table `rtl/scenes/scenes.json`: the one source of the FPGA scenes' names, ids,
/// levels and WebGPU scenes (the RTL's `scene_defs.vh` is generated from it, `rtl/Makefile`
/// reads it, `GET /api/fpga/scenes` serves it). Its `fields` object says what each field means.
pub const SCENES_JSON: &str = include_str!("../../../rtl/scenes/scenes.json");

/// One row of [`SCENES_JSON`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SceneEntry {
    /// `make -C rtl SCENE=<name>`, [`FpgaScene::name`].
    pub name: String,
    /// The RTL's SCENE parameter.
    pub id: u32,
    /// Other names [`FpgaScene::parse`] accepts.
    #[serde(default)]
    pub aliases: Vec<String>,
    /// The WebGPU catalog scene this one corresponds to: the page's FPGA view shows this
    /// scene while the page draws that one.
    pub webgpu_scene: Option<String>,
    /// True when `webgpu_scene` has this geometry where it stands, so its rig's camera
    /// frames this scene too.
    pub same_geometry: bool,
    /// Levels built into the hardware (Menger holes, Sierpinski folds).
    pub levels: Option<u32>,
    /// The SDF latency as a Verilog expression (`SCENE_LAT`; [`crate::latency`] models it).
    pub rtl_latency: String,
    pub description: String,
}

/// [`SCENES_JSON`] parsed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SceneTable {
    /// The scene the page's FPGA view shows beside a WebGPU scene that no row names.
    pub default_scene: String,
    pub scenes: Vec<SceneEntry>,
}

struct Loaded {
    table: SceneTable,
    json: serde_json::Value,
    /// `table.scenes` index of each [`FpgaScene`] (by `id`), in variant order.
    row: [usize; FpgaScene::ALL.len()],
}

fn loaded() -> &'static Loaded {
    static T: OnceLock<Loaded> = OnceLock::new();
    T.get_or_init(|| {
        let table: SceneTable = serde_json::from_str(SCENES_JSON).expect("rtl/scenes/scenes.json is a valid scene table");
        let json = serde_json::from_str(SCENES_JSON).expect("rtl/scenes/scenes.json is JSON");
        let row = FpgaScene::ALL.map(|s| {
            table.scenes.iter().position(|e| e.id == s.id()).unwrap_or_else(|| panic!("rtl/scenes/scenes.json has no scene with id {} ({s:?})", s.id()))
        });
        Loaded { table, json, row }
    })
}

/// The scene table, parsed.
pub fn scene_table() -> &'static SceneTable {
    &loaded().table
}

/// The scene table exactly as the JSON file declares it (served by `GET /api/fpga/scenes`).
pub fn scene_table_json() -> &'static serde_json::Value {
    &loaded().json
}

/// One FPGA scene: a build-time choice of SDF hardware. The variants are declared in id
/// order: a variant's discriminant is the `id` of its row in `rtl/scenes/scenes.json`, where
/// its name, levels and WebGPU scene come from (a test pins the two one to one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FpgaScene {
    /// Box of half-size p0 at the origin.
    Box,
    /// Infinite crosses of half-width p0 repeated every 2^rep.
    Crosses,
    /// Box of half-size p0 minus a sphere of radius p1.
    BoxMinusSphere,
    /// Box p0 intersected with sphere p1, united with the plane y = -p2.
    Shapes,
    /// Menger sponge of half-size 1.
    Menger,
    /// Sierpinski tetrahedron.
    Sierpinski,
}

impl FpgaScene {
    pub const ALL: [FpgaScene; 6] =
        [FpgaScene::Box, FpgaScene::Crosses, FpgaScene::BoxMinusSphere, FpgaScene::Shapes, FpgaScene::Menger, FpgaScene::Sierpinski];

    /// The RTL's SCENE parameter (the variant's position, which is its row's `id`).
    pub const fn id(self) -> u32 {
        self as u32
    }

    /// This scene's row of the scene table.
    pub fn entry(self) -> &'static SceneEntry {
        let t = loaded();
        &t.table.scenes[t.row[self as usize]]
    }

    /// The name used by `make -C rtl SCENE=...` and the API (the table's `name`).
    pub fn name(self) -> &'static str {
        &self.entry().name
    }

    /// Parse a scene name: a row's `name`, one of its `aliases` or its `webgpu_scene`
    /// (case and `-`/`_` ignored).
    pub fn parse(name: &str) -> Result<FpgaScene> {
        let n = name.trim().to_ascii_lowercase().replace('-', "_");
        let matches = |e: &SceneEntry| e.name == n || e.aliases.iter().any(|a| *a == n) || e.webgpu_scene.as_deref() == Some(n.as_str());
        match FpgaScene::ALL.into_iter().find(|s| matches(s.entry())) {
            Some(s) => Ok(s),
            None => {
                let names: Vec<&str> = FpgaScene::ALL.iter().map(|s| s.name()).collect();
                Err(Error::bad_input("scene", format!("unknown FPGA scene '{name}' (one of: {})", names.join(", "))))
            }
        }
    }

    /// The WebGPU catalog scene this one corresponds to (the table's `webgpu_scene`): the
    /// page's FPGA view shows this scene while the page draws that one.
    pub fn webgpu_scene(self) -> Option<&'static str> {
        self.entry().webgpu_scene.as_deref()
    }

    /// The [`FpgaScene::webgpu_scene`] whose rig's camera frames this scene too: that scene
    /// where it has the same geometry where it stands (the table's `same_geometry`). Box and
    /// shapes have no WebGPU scene; the Menger sponge has one but not its geometry: the
    /// page's Menger is an infinite, repeated sponge that its camera flies through, the
    /// FPGA's one sponge at the origin.
    pub fn webgpu_rig_scene(self) -> Option<&'static str> {
        let e = self.entry();
        e.webgpu_scene.as_deref().filter(|_| e.same_geometry)
    }

    /// Levels built into this scene's hardware (the table's `levels`): Menger holes,
    /// Sierpinski fold-and-scale steps; `None` for scenes without levels.
    pub fn levels(self) -> Option<u32> {
        self.entry().levels
    }

    /// Default scene parameters p0..p3 and repetition power (the source's numbers).
    pub fn defaults(self) -> ([f32; 4], u8) {
        match self {
            FpgaScene::Box => ([1.0, 0.0, 0.0, 0.0], 0),
            FpgaScene::Crosses => ([0.5, 0.0, 0.0, 0.0], 3),
            FpgaScene::BoxMinusSphere => ([1.0, 1.3, 0.0, 0.0], 0),
            FpgaScene::Shapes => ([1.0, 1.3, 1.5, 0.0], 0),
            FpgaScene::Menger | FpgaScene::Sierpinski => ([0.0; 4], 0),
        }
    }

    /// The distance at `p`, as `scene_sdf` computes it.
    pub fn sdf<A: Arith>(self, a: A, p: V3<A::T>, par: &[A::T; 4], rep: u32) -> A::T {
        match self {
            FpgaScene::Box => sd_box(a, p, [par[0]; 3]),
            FpgaScene::Crosses => sd_cross(a, repeat(a, p, rep), par[0]),
            FpgaScene::BoxMinusSphere => op_difference(a, sd_box(a, p, [par[0]; 3]), sd_sphere(a, p, par[1])),
            FpgaScene::Shapes => op_union(a, op_intersection(a, sd_box(a, p, [par[0]; 3]), sd_sphere(a, p, par[1])), sd_plane(a, p, par[2])),
            FpgaScene::Menger => sd_menger(a, p, self.levels().expect("scenes.json gives menger its levels")),
            FpgaScene::Sierpinski => sd_sierpinski(a, p, self.levels().expect("scenes.json gives sierpinski its levels")),
        }
    }
}

/// `vec_dot`: (ax*bx + ay*by) + az*bz.
pub fn dot<A: Arith>(a: A, u: V3<A::T>, v: V3<A::T>) -> A::T {
    let xy = a.add(a.mul(u[0], v[0]), a.mul(u[1], v[1]));
    a.add(xy, a.mul(u[2], v[2]))
}

/// `vec_length`: (v.v) * rsqrt(v.v).
pub fn length<A: Arith>(a: A, v: V3<A::T>) -> A::T {
    let sq = dot(a, v, v);
    a.mul(sq, a.rsqrt(sq))
}

/// `vec_normalize`: v * rsqrt(v.v).
pub fn normalize<A: Arith>(a: A, v: V3<A::T>) -> V3<A::T> {
    let inv = a.rsqrt(dot(a, v, v));
    [a.mul(v[0], inv), a.mul(v[1], inv), a.mul(v[2], inv)]
}

/// `mat3_mul` with rows.
pub fn mat3_mul<A: Arith>(a: A, m: &[V3<A::T>; 3], v: V3<A::T>) -> V3<A::T> {
    [dot(a, m[0], v), dot(a, m[1], v), dot(a, m[2], v)]
}

/// `sdf_sphere`.
pub fn sd_sphere<A: Arith>(a: A, p: V3<A::T>, r: A::T) -> A::T {
    a.add(length(a, p), a.neg(r))
}

/// `sdf_box`.
pub fn sd_box<A: Arith>(a: A, p: V3<A::T>, b: V3<A::T>) -> A::T {
    let q = [0, 1, 2].map(|i| a.add(a.abs(p[i]), a.neg(b[i])));
    let mq = q.map(|c| a.max(c, a.zero()));
    let m_yz = a.max(q[1], q[2]);
    let m_xyz = a.max(q[0], m_yz);
    let inner = a.min(m_xyz, a.zero());
    a.add(length(a, mq), inner)
}

/// `sdf_plane`: y + h.
pub fn sd_plane<A: Arith>(a: A, p: V3<A::T>, h: A::T) -> A::T {
    a.add(p[1], h)
}

/// `cross_dist`.
pub fn cross_dist<A: Arith>(a: A, p: V3<A::T>) -> A::T {
    let [ax, ay, az] = p.map(|c| a.abs(c));
    let mxy = a.max(ax, ay);
    let myz = a.max(ay, az);
    let mzx = a.max(az, ax);
    a.min(a.min(mxy, myz), mzx)
}

/// `sdf_cross`.
pub fn sd_cross<A: Arith>(a: A, p: V3<A::T>, r: A::T) -> A::T {
    a.add(cross_dist(a, p), a.neg(r))
}

/// `sdf_repeat`.
pub fn repeat<A: Arith>(a: A, p: V3<A::T>, k: u32) -> V3<A::T> {
    p.map(|c| a.wrap_pow2(c, k))
}

pub fn op_union<A: Arith>(a: A, x: A::T, y: A::T) -> A::T {
    a.min(x, y)
}
pub fn op_intersection<A: Arith>(a: A, x: A::T, y: A::T) -> A::T {
    a.max(x, y)
}
pub fn op_difference<A: Arith>(a: A, x: A::T, y: A::T) -> A::T {
    a.max(x, a.neg(y))
}

/// `sdf_menger`: max(box(p, 1), hole_0 .. hole_{levels-1}).
pub fn sd_menger<A: Arith>(a: A, p: V3<A::T>, levels: u32) -> A::T {
    let one = a.from_int(1);
    let mut d = sd_box(a, p, [one; 3]);
    let third = a.recip_int(3);
    for level in 0..levels {
        let s = 3u64.pow(level);
        let scale = a.from_int(s as i64);
        let q = p.map(|c| a.wrap_pow2(a.mul(c, scale), 1));
        let t = a.add(third, a.neg(cross_dist(a, q)));
        d = a.max(d, a.mul(t, a.recip_int(s)));
    }
    d
}

fn fold<A: Arith>(a: A, x: A::T, y: A::T) -> (A::T, A::T) {
    let s = a.add(x, y);
    if a.lt(s, a.zero()) {
        (a.neg(y), a.neg(x))
    } else {
        (x, y)
    }
}

/// `sdf_sierpinski`.
pub fn sd_sierpinski<A: Arith>(a: A, p: V3<A::T>, levels: u32) -> A::T {
    let neg_one = a.neg(a.from_int(1));
    let [mut x, mut y, mut z] = p;
    for _ in 0..levels {
        (x, y) = fold(a, x, y);
        (x, z) = fold(a, x, z);
        (y, z) = fold(a, y, z);
        x = a.add(a.mul_pow2(x, 1), neg_one);
        y = a.add(a.mul_pow2(y, 1), neg_one);
        z = a.add(a.mul_pow2(z, 1), neg_one);
    }
    let r = a.add(length(a, [x, y, z]), neg_one);
    a.mul_pow2(r, -(levels as i32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith::{Fp, F32};
    use crate::float::FP27;

    #[test]
    fn f32_distances_match_closed_forms() {
        let a = F32;
        assert!((sd_sphere(a, [3.0, 4.0, 0.0], 1.0) - 4.0).abs() < 1e-6);
        assert!((sd_box(a, [2.0, 0.0, 0.0], [1.0; 3]) - 1.0).abs() < 1e-6);
        assert!((sd_box(a, [0.5, 0.0, 0.0], [1.0; 3]) + 0.5).abs() < 1e-6);
        assert!((sd_cross(a, repeat(a, [8.0, 8.3, 3.0], 3), 0.5) + 0.2).abs() < 1e-5);
        // the Menger sponge's centre is a hole: positive distance at the origin
        assert!(sd_menger(a, [0.0; 3], 3) > 0.0);
        // (0.95, 0.95, 0.95) stays in the corner cube at every level: solid. (0.9, 0.9, 0.9) is
        // the centre of a level-3 sub-cube (local coordinate 0.1 at that level): carved out.
        assert!(sd_menger(a, [0.95, 0.95, 0.95], 3) < 0.0);
        assert!(sd_menger(a, [0.9, 0.9, 0.9], 3) > 0.0);
    }

    #[test]
    fn fp27_distances_track_f32_within_format_error() {
        let fp = Fp(FP27);
        let pts = [[1.5f64, -2.0, 0.3], [-0.2, 0.95, 0.1], [4.0, 9.0, -13.0], [0.7, 0.7, 0.7]];
        for s in FpgaScene::ALL {
            let (par, rep) = s.defaults();
            for p in pts {
                let want = s.sdf(F32, p.map(|c| c as f32), &par, u32::from(rep));
                let pb = p.map(|c| fp.from_f64(c));
                let parb = par.map(|c| fp.from_f64(f64::from(c)));
                let got = fp.to_f64(s.sdf(fp, pb, &parb, u32::from(rep)));
                assert!((got - f64::from(want)).abs() < 2e-3 * (1.0 + f64::from(want.abs())), "{} at {p:?}: {got} vs {want}", s.name());
            }
        }
    }

    #[test]
    fn unknown_scene_is_bad_input() {
        assert!(FpgaScene::parse("teapot").unwrap_err().is_bad_input());
        assert_eq!(FpgaScene::parse("Cube-Minus-Sphere").unwrap(), FpgaScene::BoxMinusSphere);
    }

    /// `BoxMinusSphere` -> `box_minus_sphere`: the variant's own name, independent of the table.
    fn snake(s: FpgaScene) -> String {
        let mut out = String::new();
        for (i, c) in format!("{s:?}").chars().enumerate() {
            if c.is_ascii_uppercase() && i > 0 {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
        }
        out
    }

    #[test]
    fn fpga_scene_variants_and_scenes_json_agree_one_to_one() {
        let t = scene_table();
        assert_eq!(t.scenes.len(), FpgaScene::ALL.len(), "one row per FpgaScene variant");
        let mut ids: Vec<u32> = t.scenes.iter().map(|e| e.id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), t.scenes.len(), "ids are unique");
        for (i, s) in FpgaScene::ALL.into_iter().enumerate() {
            let e = s.entry();
            // ids: ALL is in variant order and a variant's id is its discriminant
            assert_eq!(s.id() as usize, i, "{s:?}: ALL lists the variants in declaration order");
            assert_eq!(e.id, s.id(), "{s:?}");
            // names: the row's name is the variant's name, and it parses back
            assert_eq!(e.name, snake(s), "{s:?}: scenes.json names it '{}'", e.name);
            assert_eq!(FpgaScene::parse(&e.name).unwrap(), s);
            for a in e.aliases.iter().chain(&e.webgpu_scene) {
                assert_eq!(FpgaScene::parse(a).unwrap(), s, "{s:?}: '{a}' names another scene first");
            }
            // levels: exactly the scenes whose SDF code above takes a level count
            let has_levels = matches!(s, FpgaScene::Menger | FpgaScene::Sierpinski);
            assert_eq!(e.levels.is_some(), has_levels, "{s:?}: levels {:?}", e.levels);
            assert!(e.levels.is_none_or(|l| (1..=12).contains(&l)), "{s:?}: levels {:?}", e.levels);
            // webgpu scene: a scene of the WebGPU catalog; same geometry needs one
            if let Some(w) = &e.webgpu_scene {
                assert!(raybeat_core::scene::catalog().get(w).is_some(), "{s:?}: webgpu_scene '{w}' is not in shaders/scenes/catalog.json");
            }
            assert!(!e.same_geometry || e.webgpu_scene.is_some(), "{s:?}: same_geometry without a webgpu_scene");
            assert_eq!(s.webgpu_rig_scene(), e.webgpu_scene.as_deref().filter(|_| e.same_geometry));
        }
        // no two scenes claim one WebGPU scene (the page shows one FPGA scene beside it)
        let mut w: Vec<&str> = t.scenes.iter().filter_map(|e| e.webgpu_scene.as_deref()).collect();
        let n = w.len();
        w.sort_unstable();
        w.dedup();
        assert_eq!(w.len(), n, "a WebGPU scene is claimed twice");
        FpgaScene::parse(&t.default_scene).unwrap();
    }

    #[test]
    fn the_committed_scene_defs_vh_holds_the_ids_and_levels_of_scenes_json() {
        // rtl/scenes/gen_scene_defs.py --check (make lint/test) compares the whole file; this
        // catches a table edited without regenerating when only cargo test runs.
        let vh = include_str!("../../../rtl/scenes/scene_defs.vh");
        let defines: Vec<(&str, &str)> = vh.lines().filter_map(|l| l.strip_prefix("`define ")).filter_map(|l| l.split_once(' ')).collect();
        let get = |k: &str| defines.iter().find(|(n, _)| *n == k).map(|(_, v)| v.trim());
        for s in FpgaScene::ALL {
            let up = s.name().to_ascii_uppercase();
            assert_eq!(get(&format!("SCENE_{up}")), Some(s.id().to_string().as_str()), "{s:?} id");
            assert_eq!(get(&format!("SCENE_{up}_LEVELS")).map(|v| v.parse::<u32>().unwrap()), s.levels(), "{s:?} levels");
        }
    }
}
