// Sierpinski tetrahedron, SCENE_LEVELS fold-and-scale levels (rtl/scenes/scenes.json "levels";
// server/lab/src/fpga/reference.rs declares SCENE_LEVELS from it ahead of this file)
fn scene_sdf(p0: vec3<f32>) -> f32 {
  var p = p0;
  for (var level = 0; level < SCENE_LEVELS; level++) {
    if (p.x + p.y < 0.0) { p = vec3<f32>(-p.y, -p.x, p.z); }
    if (p.x + p.z < 0.0) { p = vec3<f32>(-p.z, p.y, -p.x); }
    if (p.y + p.z < 0.0) { p = vec3<f32>(p.x, -p.z, -p.y); }
    p = p * 2.0 - vec3<f32>(1.0);
  }
  return (len3(p) - 1.0) * exp2(-f32(SCENE_LEVELS));
}
