// What a scene returns at a hit point. Scenes fill it in scene_material(); lighting reads it.
struct Material {
    albedo: vec3<f32>,       // diffuse colour, linear
    reflectivity: f32,       // 0..1 blend weight of the reflected ray
    emission: vec3<f32>,     // emitted radiance, linear HDR (added after lighting)
    specular: f32,           // Blinn-Phong specular weight 0..1
}

fn material(albedo: vec3<f32>, reflectivity: f32, emission: vec3<f32>, specular: f32) -> Material {
    var m: Material;
    m.albedo = albedo;
    m.reflectivity = clamp(reflectivity, 0.0, 1.0);
    m.emission = max(emission, vec3<f32>(0.0));
    m.specular = clamp(specular, 0.0, 1.0);
    return m;
}

// Level of detail for scenes: the world size of one pixel footprint where the field is
// being evaluated (0 = full detail; the marcher sets it). Fractal scenes may drop levels
// finer than this; dropping carved detail only makes their distance smaller, so a coarser
// field stays a conservative bound.
var<private> g_detail: f32 = 0.0;

// The mood's palette (Globals.grade, from frame.visual.palette): a colour keeps its
// brightness and moves onto the gradient from the base hue to the accent hue. Where on the
// gradient follows the scene's own hue (its red end at the base, its cyan end at the
// accent), so the scene's colour pattern stays as a pattern in the palette's two hues.
// Greys take some of the base hue too (a floor of 0.35 saturation before the multiplier):
// a grey scene would otherwise ignore the mood. Strength 0 returns the colour untouched.
fn grade_color(c: vec3<f32>) -> vec3<f32> {
    let strength = globals.grade.w;
    if (strength <= 0.0) {
        return c;
    }
    let hsv = rgb_to_hsv(max(c, vec3<f32>(0.0)));
    let along = 0.5 - 0.5 * cos(TAU * hsv.x);
    let span = fract(globals.grade.y - globals.grade.x + 0.5) - 0.5;
    let hue = fract(globals.grade.x + span * along);
    let sat = clamp((0.35 + 0.65 * hsv.y) * globals.grade.z, 0.0, 1.0);
    return mix(c, hsv_to_rgb(vec3<f32>(hue, sat, hsv.z)), strength);
}
