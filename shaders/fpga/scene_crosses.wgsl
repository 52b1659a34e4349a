// infinite crosses of half-width p0 repeated every 2^rep
fn scene_sdf(p: vec3<f32>) -> f32 {
  return cross_dist(wrap_pow2(p, regs.rep)) - regs.params.x;
}
