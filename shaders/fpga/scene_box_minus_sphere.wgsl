// box of half-size p0 minus a sphere of radius p1
fn scene_sdf(p: vec3<f32>) -> f32 {
  return max(sd_box(p, vec3<f32>(regs.params.x)), -sd_sphere(p, regs.params.y));
}
