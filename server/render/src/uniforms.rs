//! The Rust side of the WGSL `Globals` block (`shaders/common/uniforms.wgsl`).
//!
//! A flat list of `vec4<f32>` (every value is an f32, flags are 0/1, counts are whole
//! numbers) so the page packs the same bytes from a ParamFrame with one Float32Array. The
//! offsets come from `repr(C)`; `tests/integration/render/shaders.rs` reflects the WGSL struct with
//! naga and checks names, offsets and sizes against [`FIELDS`] (never hand-counted).

use super::options::RenderOptions;
use raybeat_core::error::{Error, Result};
use raybeat_core::frame::{ParamFrame, NUM_BANDS};
use raybeat_core::scene::{LightKind, SceneDef, Tonemap, MAX_PARAMS};
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use std::mem::{offset_of, size_of};

#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Globals {
    pub resolution: [f32; 4],
    pub clock: [f32; 4],
    pub cam_eye: [f32; 4],
    pub cam_target: [f32; 4],
    pub cam_up: [f32; 4],
    pub levels: [f32; 4],
    pub hits: [f32; 4],
    pub hit_integrals: [f32; 4],
    pub march: [f32; 4],
    pub cone: [f32; 4],
    pub shading: [f32; 4],
    pub light0: [f32; 4],
    pub light0_color: [f32; 4],
    pub light1: [f32; 4],
    pub light1_color: [f32; 4],
    pub fog: [f32; 4],
    pub glow: [f32; 4],
    pub post: [f32; 4],
    pub grade: [f32; 4],
    pub grade_post: [f32; 4],
    pub params: [[f32; 4]; 4],
    pub bands: [[f32; 4]; 16],
    pub relax: [f32; 4],
    pub cost: [f32; 4],
    pub reflect: [f32; 4],
    pub aa: [f32; 4],
    pub aa_range: [f32; 4],
}

/// One documented field: name as in WGSL, byte offset and size, meaning per component,
/// and where the value comes from.
#[derive(Debug, Clone, Copy)]
pub struct FieldDoc {
    pub name: &'static str,
    pub offset: usize,
    pub size: usize,
    pub meaning: &'static str,
    pub source: &'static str,
}

macro_rules! field {
    ($name:ident, $meaning:expr, $source:expr) => {
        field!($name, 1, $meaning, $source)
    };
    ($name:ident, $vec4s:expr, $meaning:expr, $source:expr) => {
        FieldDoc { name: stringify!($name), offset: offset_of!(Globals, $name), size: 16 * $vec4s, meaning: $meaning, source: $source }
    };
}

pub const GLOBALS_SIZE: usize = size_of::<Globals>();

pub const FIELDS: &[FieldDoc] = &[
    field!(resolution, "x width px, y height px, z 1/width, w 1/height", "render size"),
    field!(clock, "x song time s, y beat phase 0..1, z bar phase 0..1, w beat pulse", "frame.time, frame.beat"),
    field!(cam_eye, "xyz eye, w tan(fov_y/2)", "frame.camera (rig)"),
    field!(cam_target, "xyz look-at point, w 0", "frame.camera (rig)"),
    field!(cam_up, "xyz up hint, w pixel angle 2 tan(fov_y/2)/height", "frame.camera, render size"),
    field!(levels, "bass, mid, high, all level envelopes", "frame.levels"),
    field!(hits, "bass, mid, high, all hit envelopes", "frame.hits"),
    field!(hit_integrals, "bass, mid, high, all hit integrals (hit-seconds)", "frame.hit_integrals"),
    field!(march, "x max steps, y hit threshold (pixel footprints), z max distance, w step scale (1/lipschitz, or 1 without relaxation)", "catalog look, scene lipschitz, RenderOptions"),
    field!(cone, "x tile size px, y cone prepass on 0/1, z cone max steps, w stop factor", "RenderOptions"),
    field!(shading, "x reflection bounces, y shadows 0/1, z AO 0/1, w shadow softness k", "catalog look, RenderOptions"),
    field!(light0, "xyz unit direction towards the light, w intensity (0 = off)", "catalog look.lights[0]"),
    field!(light0_color, "rgb colour, w kind (0 directional with shadows, 1 headlight at the eye)", "catalog look.lights[0]"),
    field!(light1, "as light0", "catalog look.lights[1]"),
    field!(light1_color, "as light0_color", "catalog look.lights[1]"),
    field!(fog, "rgb fog colour (look.fog mixed towards palette.fog_color by palette.strength), w density per unit (look.fog_density * visual.fog)", "catalog look, frame.visual"),
    field!(glow, "rgb glow colour (look.glow mixed towards palette.glow_color by palette.strength) * strength, w width in pixel footprints", "catalog look, frame.visual.palette"),
    field!(post, "x exposure (look * visual), y bloom threshold, z bloom intensity (look * visual.bloom / 0.5, 0 without bloom), w tone map 0 ACES 1 Reinhard", "catalog look, frame.visual, RenderOptions"),
    field!(grade, "mood palette: x base hue (turns), y accent hue (turns), z saturation multiplier, w strength 0..1 (0 = the scene's own colours)", "frame.visual.palette"),
    field!(grade_post, "x contrast about mid grey (1 = unchanged), yzw 0", "frame.visual.palette"),
    field!(params, 4, "16 scene parameters in catalog order, 4 per vec4 (param i = params[i/4][i%4]); unused = 0", "frame.params (rig)"),
    field!(bands, 16, "64 spectrum bands, 4 per vec4", "frame.bands"),
    field!(relax, "over-relaxation omega, 1 = plain sphere tracing: x primary and reflection rays, y soft shadows, z cone prepass, w 0", "RenderOptions"),
    field!(cost, "x soft-shadow step cap, y AO taps (spread over the same 0.1..0.42 range), z AO at reflection hits 0/1, w largest soft-shadow step (world units)", "RenderOptions"),
    field!(reflect, "x least reflectivity of a surface that traces a bounce (0.01 at the least), y reflection step cap, z reflection hit threshold as a multiple of the primary one (>= 1), w least reflectivity of a surface whose bounce the aa pass's extra samples trace (0: the same as x)", "catalog look, RenderOptions"),
    field!(aa, "adaptive supersampling: x samples of a flagged pixel (1 = off), y contrast of tone-mapped luminance to a neighbour that flags it (< 0: every pixel), z relative step of hit distance that flags it, w 1 when AA is on (x > 1: the aa pass runs; 0: the small aa_copy pass does)", "RenderOptions"),
    field!(aa_range, "the extra samples one dispatch of the aa pass traces: x the first (1: it starts from the centre ray; more: from the running sum in aa_sum), y one past the last (= aa.x: it writes the mean to hdr_aa), zw 0", "Renderer::render (RenderOptions::aa_chunk)"),
];

fn finite_or(v: f32, fallback: f32) -> f32 {
    if v.is_finite() {
        v
    } else {
        fallback
    }
}

fn v4(a: [f32; 3], w: f32) -> [f32; 4] {
    [a[0], a[1], a[2], w]
}

fn flag(b: bool) -> f32 {
    if b {
        1.0
    } else {
        0.0
    }
}

impl Globals {
    /// Pack a resolved frame (see `rig::Rig::resolve`) for `scene` at `width` x `height`.
    /// Non-finite frame values are replaced (by 0, or the scene's default) so no NaN
    /// reaches the GPU. Parameters missing from `frame.params` take their catalog default.
    pub fn new(frame: &ParamFrame, scene: &SceneDef, width: u32, height: u32, opts: &RenderOptions) -> Globals {
        let mut g = Globals::zeroed();
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        g.resolution = [w, h, 1.0 / w, 1.0 / h];
        let b = &frame.beat;
        g.clock = [finite_or(frame.time as f32, 0.0), finite_or(b.phase, 0.0), finite_or(b.bar_phase, 0.0), finite_or(b.pulse, 0.0)];

        let cam = &frame.camera;
        let cam_ok = cam.eye.iter().chain(&cam.target).chain(&cam.up).all(|v| v.is_finite()) && cam.fov_y.is_finite();
        let def = &scene.camera;
        let (eye, target, up, fov) = if cam_ok && cam.fov_y > 0.0 && cam.eye != cam.target {
            (cam.eye, cam.target, cam.up, cam.fov_y.clamp(0.01, 3.0))
        } else {
            (def.eye, def.target, def.up, def.fov_y_deg.to_radians())
        };
        let tan_half = (0.5 * fov).tan();
        g.cam_eye = v4(eye, tan_half);
        g.cam_target = v4(target, 0.0);
        g.cam_up = v4(up, 2.0 * tan_half / h);
        let clean = |a: [f32; 4]| a.map(|v| finite_or(v, 0.0));
        g.levels = clean(frame.levels.as_array());
        g.hits = clean(frame.hits.as_array());
        g.hit_integrals = clean(frame.hit_integrals.as_array());

        let look = &scene.look;
        let max_steps = opts.max_steps.unwrap_or(look.max_steps).max(1);
        let step_scale = match opts.step_scale {
            Some(s) => s,
            None if opts.relaxation => 1.0 / scene.lipschitz.max(1.0),
            None => 1.0,
        };
        g.march = [max_steps as f32, opts.hit_px.unwrap_or(look.hit_px), opts.max_dist.unwrap_or(look.max_dist), step_scale];
        g.cone = [opts.cone_tile.max(1) as f32, flag(opts.cone), opts.cone_steps as f32, opts.cone_stop];
        g.shading = [opts.reflections.unwrap_or(look.reflections) as f32, flag(opts.shadows), flag(opts.ao), look.shadow_k];

        let lights = [(&mut g.light0, &mut g.light0_color), (&mut g.light1, &mut g.light1_color)];
        for (i, (l, c)) in lights.into_iter().enumerate() {
            if let Some(ld) = look.lights.get(i) {
                let dir = Vec3::from(ld.dir).try_normalize().unwrap_or(Vec3::Y);
                *l = v4(dir.to_array(), ld.intensity);
                *c = v4(ld.color, if ld.kind == LightKind::Headlight { 1.0 } else { 0.0 });
            }
        }
        let vis = &frame.visual;
        let pal = if vis.palette.all_finite() { vis.palette } else { Default::default() };
        let strength = pal.strength.clamp(0.0, 1.0);
        let toward = |own: [f32; 3], mood: [f32; 3]| [0, 1, 2].map(|i| own[i] + (mood[i].max(0.0) - own[i]) * strength);
        g.fog = v4(toward(look.fog, pal.fog_color), look.fog_density * finite_or(vis.fog, 1.0).max(0.0));
        let gs = look.glow_strength;
        let glow = toward(look.glow, pal.glow_color);
        g.glow = [glow[0] * gs, glow[1] * gs, glow[2] * gs, look.glow_px];
        let bloom = if opts.bloom { look.bloom_intensity * finite_or(vis.bloom, 0.5).max(0.0) / 0.5 } else { 0.0 };
        let tonemap = match look.tonemap {
            Tonemap::Aces => 0.0,
            Tonemap::Reinhard => 1.0,
        };
        g.post = [look.exposure * finite_or(vis.exposure, 1.0).max(0.0), look.bloom_threshold, bloom, tonemap];
        g.grade = [pal.base_hue.rem_euclid(1.0), pal.accent_hue.rem_euclid(1.0), pal.saturation.clamp(0.0, 4.0), strength];
        g.grade_post = [pal.contrast.clamp(0.25, 4.0), 0.0, 0.0, 0.0];

        g.relax = [opts.omega.max(1.0), opts.shadow_omega.max(1.0), opts.cone_omega.max(1.0), 0.0];
        g.cost = [opts.shadow_steps.max(1) as f32, opts.ao_taps.max(1) as f32, flag(opts.reflection_ao), opts.shadow_max_step];
        g.reflect = [opts.reflection_min, opts.reflection_steps.unwrap_or(max_steps / 2).max(1) as f32, opts.reflection_hit_scale.max(1.0), opts.aa_reflection_min.max(0.0)];
        g.aa = [opts.aa.max(1) as f32, opts.aa_contrast, opts.aa_depth, if opts.aa > 1 { 1.0 } else { 0.0 }];
        // All extra samples in one dispatch; Renderer::render splits them (RenderOptions::aa_chunk).
        g.aa_range = [1.0, opts.aa.max(1) as f32, 0.0, 0.0];

        for (i, p) in scene.params.iter().take(MAX_PARAMS).enumerate() {
            let v = frame.params.get(&p.name).copied().filter(|v| v.is_finite()).unwrap_or(p.default);
            g.params[i / 4][i % 4] = v.clamp(p.min, p.max);
        }
        for (i, v) in frame.bands.iter().take(NUM_BANDS).enumerate() {
            g.bands[i / 4][i % 4] = finite_or(*v, 0.0);
        }
        g
    }

    pub fn as_bytes(&self) -> &[u8] {
        bytemuck::bytes_of(self)
    }

    /// Component `component` of the field `name` (the manifest's `when` conditions read these).
    pub fn component(&self, name: &str, component: usize) -> Result<f32> {
        let f = field(name).ok_or_else(|| Error::Internal(format!("Globals has no field {name:?}")))?;
        if component >= f.size / 4 {
            return Err(Error::Internal(format!("Globals.{name} has {} components, not {}", f.size / 4, component + 1)));
        }
        let floats: &[f32] = bytemuck::cast_slice(self.as_bytes());
        Ok(floats[f.offset / 4 + component])
    }
}

/// The documented field `name`, if Globals has one.
pub fn field(name: &str) -> Option<&'static FieldDoc> {
    FIELDS.iter().find(|f| f.name == name)
}

/// The field table as Markdown (docs/render.md embeds it; `raybeat scenes --globals` prints it).
pub fn fields_markdown() -> String {
    let mut s = String::from("| offset | size | field | meaning | source |\n|---:|---:|---|---|---|\n");
    for f in FIELDS {
        s.push_str(&format!("| {} | {} | `{}` | {} | {} |\n", f.offset, f.size, f.name, f.meaning, f.source));
    }
    s.push_str(&format!("\nTotal size: {GLOBALS_SIZE} bytes ({} floats).\n", GLOBALS_SIZE / 4));
    s
}

/// Where [`globals_typescript`] is committed, and the command that rewrites it.
pub const GLOBALS_TS_PATH: &str = "web/src/generated/globals.ts";
pub const GLOBALS_TS_REGENERATE: &str = "cargo test -p raybeat-render globals_typescript";

/// The Globals layout for the page (`web/src/generated/globals.ts`): each field's first float
/// index in the packed `Float32Array` and its length in floats, from [`FIELDS`].
pub fn globals_typescript() -> String {
    let doc = |f: &FieldDoc| format!("  /** {}. Source: {}. Bytes {}..{}. */\n", f.meaning.replace("*/", "* /"), f.source, f.offset, f.offset + f.size);
    let mut s = format!(
        "// Generated from server/render/src/uniforms.rs (FIELDS) by `BLESS=1 {GLOBALS_TS_REGENERATE}`; do not edit.\n\
         // The WGSL Globals block (shaders/common/uniforms.wgsl) as the page packs it, one Float32Array:\n\
         // packed[G.cam_up + 3] is cam_up.w.\n\n\
         /** Size of the Globals block in bytes. */\nexport const GLOBALS_SIZE = {GLOBALS_SIZE};\n\n\
         /** Floats in the Globals block. */\nexport const GLOBALS_FLOATS = {};\n\n\
         /** First float index of each field (its byte offset / 4). */\nexport const G = {{\n",
        GLOBALS_SIZE / 4
    );
    for f in FIELDS {
        s.push_str(&doc(f));
        s.push_str(&format!("  {}: {},\n", f.name, f.offset / 4));
    }
    s.push_str("} as const;\n\n/** Length of each field in floats. */\nexport const G_FLOATS = {\n");
    for f in FIELDS {
        s.push_str(&format!("  {}: {},\n", f.name, f.size / 4));
    }
    s.push_str("} as const;\n\n/** A Globals field name. */\nexport type GlobalsField = keyof typeof G;\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use raybeat_core::rig::Rig;
    use raybeat_core::scene::catalog;
    use std::collections::BTreeMap;

    #[test]
    fn fields_cover_the_struct_without_gaps() {
        let mut end = 0;
        for f in FIELDS {
            assert_eq!(f.offset, end, "{} starts at {}", f.name, f.offset);
            end = f.offset + f.size;
        }
        assert_eq!(end, GLOBALS_SIZE);
    }

    /// web/src/generated/globals.ts is what FIELDS generates (the page's Globals offsets are
    /// never hand-counted).
    #[test]
    fn globals_typescript_matches_the_committed_file() {
        raybeat_core::generated::check_or_bless(GLOBALS_TS_PATH, &globals_typescript(), GLOBALS_TS_REGENERATE);
    }

    #[test]
    fn params_are_packed_in_catalog_order_and_nan_never_reaches_the_gpu() {
        let def = catalog().get("synthwave").unwrap();
        let mut f = ParamFrame::silent(1.0);
        Rig::for_scene(def).resolve(&mut f, &BTreeMap::new());
        f.params.insert("line".into(), f32::NAN);
        f.levels.bass = f32::INFINITY;
        f.camera.eye[0] = f32::NAN;
        let g = Globals::new(&f, def, 64, 32, &RenderOptions::default());
        let floats: &[f32] = bytemuck::cast_slice(g.as_bytes());
        assert!(floats.iter().all(|v| v.is_finite()));
        let i = def.param_index("amplitude").unwrap();
        assert_eq!(g.params[i / 4][i % 4], f.params["amplitude"]);
        let j = def.param_index("line").unwrap();
        assert_eq!(g.params[j / 4][j % 4], def.params[j].default);
        assert_eq!(g.cam_eye[0], def.camera.eye[0], "bad camera falls back to the scene default");
    }
}
