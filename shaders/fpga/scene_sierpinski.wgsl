// Sierpinski tetrahedron, 6 fold-and-scale levels (rtl/scenes/scene_defs.vh SIERP_LEVELS)
fn scene_sdf(p0: vec3<f32>) -> f32 {
  var p = p0;
  for (var level = 0; level < 6; level++) {
    if (p.x + p.y < 0.0) { p = vec3<f32>(-p.y, -p.x, p.z); }
    if (p.x + p.z < 0.0) { p = vec3<f32>(-p.z, p.y, -p.x); }
    if (p.y + p.z < 0.0) { p = vec3<f32>(p.x, -p.z, -p.y); }
    p = p * 2.0 - vec3<f32>(1.0);
  }
  return (len3(p) - 1.0) * exp2(-6.0);
}
