// Menger sponge of half-size 1, SCENE_LEVELS levels of holes (rtl/scenes/scenes.json "levels";
// server/lab/src/fpga/reference.rs declares SCENE_LEVELS from it ahead of this file)
fn scene_sdf(p: vec3<f32>) -> f32 {
  var d = sd_box(p, vec3<f32>(1.0));
  var s = 1.0;
  for (var level = 0; level < SCENE_LEVELS; level++) {
    let q = wrap_pow2(p * s, 1u);
    let t = (1.0 / 3.0) - cross_dist(q);
    d = max(d, t * (1.0 / s));
    s = s * 3.0;
  }
  return d;
}
