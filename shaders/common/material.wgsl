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
