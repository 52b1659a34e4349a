// box of half-size p0
fn scene_sdf(p: vec3<f32>) -> f32 {
  return sd_box(p, vec3<f32>(regs.params.x));
}
