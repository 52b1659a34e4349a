// Bilinear fetch from a texture without a sampler (uv in 0..1, clamped to the edge), so the
// post passes bind only textures.
fn fetch_bilinear(tex: texture_2d<f32>, uv: vec2<f32>) -> vec3<f32> {
    let dims = vec2<f32>(textureDimensions(tex));
    let p = clamp(uv * dims - vec2<f32>(0.5), vec2<f32>(0.0), dims - vec2<f32>(1.0));
    let i0 = vec2<i32>(floor(p));
    let f = p - floor(p);
    let maxi = vec2<i32>(dims) - vec2<i32>(1);
    let i1 = min(i0 + vec2<i32>(1), maxi);
    let a = textureLoad(tex, i0, 0).rgb;
    let b = textureLoad(tex, vec2<i32>(i1.x, i0.y), 0).rgb;
    let c = textureLoad(tex, vec2<i32>(i0.x, i1.y), 0).rgb;
    let d = textureLoad(tex, i1, 0).rgb;
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}
