// FPGA reference, part 3 of 3: one thread per pixel, the RTL's march without its ring.
// Output per pixel: status (1 hit, 2 miss, 3 cap), steps, depth.

struct Out {
  status: u32,
  iter: u32,
  depth: f32,
  pad: u32,
}

@group(0) @binding(1) var<storage, read_write> out: array<Out>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
  if (gid.x >= regs.width || gid.y >= regs.height) { return; }
  let cx = f32(i32(gid.x) - i32(regs.width >> 1u));
  let cy = f32(i32(regs.height >> 1u) - i32(gid.y));
  let v = vec3<f32>(cx, cy, -regs.zplane);
  let n = v * rsqrt(dot3(v, v));
  let dir = vec3<f32>(dot3(regs.m0.xyz, n), dot3(regs.m1.xyz, n), dot3(regs.m2.xyz, n));
  var pos = regs.eye.xyz;
  var depth = 0.0;
  var iter = 0u;
  var status = 0u;
  loop {
    let d = scene_sdf(pos);
    if (d < regs.eps) { status = 1u; break; }
    pos = pos + dir * d;
    depth = depth + d;
    iter = iter + 1u;
    if (!(depth < regs.max_depth)) { status = 2u; break; }
    if (iter >= regs.cap) { status = 3u; break; }
  }
  out[gid.y * regs.width + gid.x] = Out(status, iter, depth, 0u);
}
