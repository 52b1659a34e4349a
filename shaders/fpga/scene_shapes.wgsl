// (box p0 intersected with sphere p1) united with the plane y = -p2
fn scene_sdf(p: vec3<f32>) -> f32 {
  let i = max(sd_box(p, vec3<f32>(regs.params.x)), sd_sphere(p, regs.params.y));
  return min(i, sd_plane(p, regs.params.z));
}
