// Generated from server/render/src/uniforms.rs (FIELDS) by `BLESS=1 cargo test -p raybeat-render globals_typescript`; do not edit.
// The WGSL Globals block (shaders/common/uniforms.wgsl) as the page packs it, one Float32Array:
// packed[G.cam_up + 3] is cam_up.w.

/** Size of the Globals block in bytes. */
export const GLOBALS_SIZE = 720;

/** Floats in the Globals block. */
export const GLOBALS_FLOATS = 180;

/** First float index of each field (its byte offset / 4). */
export const G = {
  /** x width px, y height px, z 1/width, w 1/height. Source: render size. Bytes 0..16. */
  resolution: 0,
  /** x song time s, y beat phase 0..1, z bar phase 0..1, w beat pulse. Source: frame.time, frame.beat. Bytes 16..32. */
  clock: 4,
  /** xyz eye, w tan(fov_y/2). Source: frame.camera (rig). Bytes 32..48. */
  cam_eye: 8,
  /** xyz look-at point, w 0. Source: frame.camera (rig). Bytes 48..64. */
  cam_target: 12,
  /** xyz up hint, w pixel angle 2 tan(fov_y/2)/height. Source: frame.camera, render size. Bytes 64..80. */
  cam_up: 16,
  /** bass, mid, high, all level envelopes. Source: frame.levels. Bytes 80..96. */
  levels: 20,
  /** bass, mid, high, all hit envelopes. Source: frame.hits. Bytes 96..112. */
  hits: 24,
  /** bass, mid, high, all hit integrals (hit-seconds). Source: frame.hit_integrals. Bytes 112..128. */
  hit_integrals: 28,
  /** x max steps, y hit threshold (pixel footprints), z max distance, w step scale (1/lipschitz, or 1 without relaxation). Source: catalog look, scene lipschitz, RenderOptions. Bytes 128..144. */
  march: 32,
  /** x tile size px, y cone prepass on 0/1, z cone max steps, w stop factor. Source: RenderOptions. Bytes 144..160. */
  cone: 36,
  /** x reflection bounces, y shadows 0/1, z AO 0/1, w shadow softness k. Source: catalog look, RenderOptions. Bytes 160..176. */
  shading: 40,
  /** xyz unit direction towards the light, w intensity (0 = off). Source: catalog look.lights[0]. Bytes 176..192. */
  light0: 44,
  /** rgb colour, w kind (0 directional with shadows, 1 headlight at the eye). Source: catalog look.lights[0]. Bytes 192..208. */
  light0_color: 48,
  /** as light0. Source: catalog look.lights[1]. Bytes 208..224. */
  light1: 52,
  /** as light0_color. Source: catalog look.lights[1]. Bytes 224..240. */
  light1_color: 56,
  /** rgb fog colour (look.fog mixed towards palette.fog_color by palette.strength), w density per unit (look.fog_density * visual.fog). Source: catalog look, frame.visual. Bytes 240..256. */
  fog: 60,
  /** rgb glow colour (look.glow mixed towards palette.glow_color by palette.strength) * strength, w width in pixel footprints. Source: catalog look, frame.visual.palette. Bytes 256..272. */
  glow: 64,
  /** x exposure (look * visual), y bloom threshold, z bloom intensity (look * visual.bloom / 0.5, 0 without bloom), w tone map 0 ACES 1 Reinhard. Source: catalog look, frame.visual, RenderOptions. Bytes 272..288. */
  post: 68,
  /** mood palette: x base hue (turns), y accent hue (turns), z saturation multiplier, w strength 0..1 (0 = the scene's own colours). Source: frame.visual.palette. Bytes 288..304. */
  grade: 72,
  /** x contrast about mid grey (1 = unchanged), yzw 0. Source: frame.visual.palette. Bytes 304..320. */
  grade_post: 76,
  /** 16 scene parameters in catalog order, 4 per vec4 (param i = params[i/4][i%4]); unused = 0. Source: frame.params (rig). Bytes 320..384. */
  params: 80,
  /** 64 spectrum bands, 4 per vec4. Source: frame.bands. Bytes 384..640. */
  bands: 96,
  /** over-relaxation omega, 1 = plain sphere tracing: x primary and reflection rays, y soft shadows, z cone prepass, w 0. Source: RenderOptions. Bytes 640..656. */
  relax: 160,
  /** x soft-shadow step cap, y AO taps (spread over the same 0.1..0.42 range), z AO at reflection hits 0/1, w largest soft-shadow step (world units). Source: RenderOptions. Bytes 656..672. */
  cost: 164,
  /** x least reflectivity of a surface that traces a bounce (0.01 at the least), y reflection step cap, z reflection hit threshold as a multiple of the primary one (>= 1), w least reflectivity of a surface whose bounce the aa pass's extra samples trace (0: the same as x). Source: catalog look, RenderOptions. Bytes 672..688. */
  reflect: 168,
  /** adaptive supersampling: x samples of a flagged pixel (1 = off), y contrast of tone-mapped luminance to a neighbour that flags it (< 0: every pixel), z relative step of hit distance that flags it, w 1 when AA is on (x > 1: the aa pass runs; 0: the small aa_copy pass does). Source: RenderOptions. Bytes 688..704. */
  aa: 172,
  /** the extra samples one dispatch of the aa pass traces: x the first (1: it starts from the centre ray; more: from the running sum in aa_sum), y one past the last (= aa.x: it writes the mean to hdr_aa), zw 0. Source: Renderer::render (RenderOptions::aa_chunk). Bytes 704..720. */
  aa_range: 176,
} as const;

/** Length of each field in floats. */
export const G_FLOATS = {
  resolution: 4,
  clock: 4,
  cam_eye: 4,
  cam_target: 4,
  cam_up: 4,
  levels: 4,
  hits: 4,
  hit_integrals: 4,
  march: 4,
  cone: 4,
  shading: 4,
  light0: 4,
  light0_color: 4,
  light1: 4,
  light1_color: 4,
  fog: 4,
  glow: 4,
  post: 4,
  grade: 4,
  grade_post: 4,
  params: 16,
  bands: 64,
  relax: 4,
  cost: 4,
  reflect: 4,
  aa: 4,
  aa_range: 4,
} as const;

/** A Globals field name. */
export type GlobalsField = keyof typeof G;
