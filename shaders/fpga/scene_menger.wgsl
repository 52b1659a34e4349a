// Menger sponge of half-size 1, 4 levels of holes (rtl/scenes/scene_defs.vh MENGER_LEVELS)
fn scene_sdf(p: vec3<f32>) -> f32 {
  var d = sd_box(p, vec3<f32>(1.0));
  var s = 1.0;
  for (var level = 0; level < 4; level++) {
    let q = wrap_pow2(p * s, 1u);
    let t = (1.0 / 3.0) - cross_dist(q);
    d = max(d, t * (1.0 / s));
    s = s * 3.0;
  }
  return d;
}
