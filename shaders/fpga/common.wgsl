// FPGA reference, part 1 of 3: the register block and the SDF helpers, in f32.
// The same algorithm as rtl/ and server/fpga/src/ (operation order kept), so the fidelity
// benchmark compares number formats, not algorithms. Composition order:
// common.wgsl, scene_<name>.wgsl, march.wgsl (see server/lab/src/fpga/reference.rs).

struct Regs {
  eye: vec4<f32>,
  m0: vec4<f32>,        // look-at rows
  m1: vec4<f32>,
  m2: vec4<f32>,
  params: vec4<f32>,    // scene parameters p0..p3
  zplane: f32,
  eps: f32,
  max_depth: f32,
  rep: u32,             // repetition power: period 2^rep
  cap: u32,             // iteration cap
  width: u32,
  height: u32,
  pad: u32,
}

@group(0) @binding(0) var<uniform> regs: Regs;

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}

// rsqrt(0) is the largest finite value, so 0 * rsqrt(0) = 0 as in the RTL
fn rsqrt(a: f32) -> f32 {
  if (a == 0.0) { return 3.4028235e38; }
  return 1.0 / sqrt(abs(a));
}

fn len3(v: vec3<f32>) -> f32 {
  let sq = dot3(v, v);
  return sq * rsqrt(sq);
}

fn sd_box(p: vec3<f32>, b: vec3<f32>) -> f32 {
  let q = abs(p) - b;
  let inner = min(max(q.x, max(q.y, q.z)), 0.0);
  return len3(max(q, vec3<f32>(0.0))) + inner;
}

fn sd_sphere(p: vec3<f32>, r: f32) -> f32 {
  return len3(p) - r;
}

fn sd_plane(p: vec3<f32>, h: f32) -> f32 {
  return p.y + h;
}

fn cross_dist(p: vec3<f32>) -> f32 {
  let a = abs(p);
  return min(min(max(a.x, a.y), max(a.y, a.z)), max(a.z, a.x));
}

// centred repetition: a - 2^k round(a / 2^k), in [-2^(k-1), 2^(k-1))
fn wrap_pow2(a: vec3<f32>, k: u32) -> vec3<f32> {
  let p = f32(1u << k);
  return a - p * floor(a / p + 0.5);
}
