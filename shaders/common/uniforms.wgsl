// Globals: the one uniform block shared by every pass.
// Mirrored by server/render/src/uniforms.rs (a naga-reflection test checks offsets) and by
// the page's TypeScript packer. A flat list of vec4<f32>: every field is a float, so the
// page packs it as one Float32Array. Field meanings and sources: docs/render.md.
struct Globals {
    resolution: vec4<f32>,     // x width px, y height px, z 1/width, w 1/height
    clock: vec4<f32>,          // x song time s, y beat phase, z bar phase, w beat pulse
    cam_eye: vec4<f32>,        // xyz eye, w tan(fov_y / 2)
    cam_target: vec4<f32>,     // xyz look-at point, w unused (0)
    cam_up: vec4<f32>,         // xyz up hint, w pixel angle = 2 tan(fov_y/2) / height
    levels: vec4<f32>,         // level envelopes bass, mid, high, all
    hits: vec4<f32>,           // hit envelopes bass, mid, high, all
    hit_integrals: vec4<f32>,  // running hit integrals bass, mid, high, all
    march: vec4<f32>,          // x max steps, y hit threshold in pixel footprints, z max distance, w step scale (1/L or 1)
    cone: vec4<f32>,           // x tile size px, y enabled 0/1, z cone max steps, w stop factor
    shading: vec4<f32>,        // x reflection bounces, y shadows 0/1, z AO 0/1, w shadow softness k
    light0: vec4<f32>,         // xyz unit direction towards the light, w intensity
    light0_color: vec4<f32>,   // rgb colour, w kind (0 directional with shadow, 1 headlight at the eye)
    light1: vec4<f32>,         // as light0
    light1_color: vec4<f32>,   // as light0_color
    fog: vec4<f32>,            // rgb fog colour, w density per world unit (0 = off)
    glow: vec4<f32>,           // rgb glow colour times strength, w glow width in pixel footprints
    post: vec4<f32>,           // x exposure, y bloom threshold, z bloom intensity, w tone map (0 ACES, 1 Reinhard)
    grade: vec4<f32>,          // mood palette: x base hue, y accent hue (turns), z saturation, w strength (0 = off)
    grade_post: vec4<f32>,     // x contrast about mid grey (1 = unchanged), yzw 0
    params: array<vec4<f32>, 4>,   // 16 scene parameters, catalog order, packed 4 per vec4
    bands: array<vec4<f32>, 16>,   // 64 spectrum bands, packed 4 per vec4
    relax: vec4<f32>,          // over-relaxation omega (1 = plain steps): x primary and reflection rays, y soft shadows, z cone prepass, w 0
    cost: vec4<f32>,           // x soft-shadow step cap, y AO taps, z AO at reflection hits 0/1, w largest soft-shadow step (world units)
    reflect: vec4<f32>,        // x least reflectivity that traces a bounce, y reflection step cap, z reflection hit threshold / primary one (>= 1), w 0
    aa: vec4<f32>,             // adaptive supersampling: x samples per flagged pixel (1 = off), y contrast that flags a pixel (< 0: every pixel), z relative depth step that flags it, w 1 when AA is on
    aa_range: vec4<f32>,       // extra samples this dispatch of the aa pass traces: x first (1 = from the centre ray), y one past the last (= aa.x: write the mean), zw 0
}

@group(0) @binding(0) var<uniform> globals: Globals;

// Scene parameter i in catalog order (each scene names its indices as P_* constants).
fn param(i: u32) -> f32 {
    return globals.params[i / 4u][i % 4u];
}

// Spectrum band i (0..63), clamped to the last band.
fn band(i: u32) -> f32 {
    let j = min(i, 63u);
    return globals.bands[j / 4u][j % 4u];
}

fn song_time() -> f32 {
    return globals.clock.x;
}
