// Bloom downsample chain. bloom_prefilter reads the full-resolution HDR image and keeps the
// light above the threshold (soft knee); bloom_down halves again. Both filter 4x4 source
// texels with the separable tent weights (1 3 3 1)/8 to avoid aliasing flicker.

@group(0) @binding(1) var src: texture_2d<f32>;
@group(0) @binding(2) var dst: texture_storage_2d<rgba16float, write>;

fn tent_4x4(centre: vec2<i32>) -> vec3<f32> {
    let dims = vec2<i32>(textureDimensions(src));
    var acc = vec3<f32>(0.0);
    let w = array<f32, 4>(1.0, 3.0, 3.0, 1.0);
    for (var j = 0; j < 4; j = j + 1) {
        for (var i = 0; i < 4; i = i + 1) {
            let q = clamp(centre + vec2<i32>(i - 2, j - 2), vec2<i32>(0), dims - vec2<i32>(1));
            acc = acc + textureLoad(src, q, 0).rgb * (w[i] * w[j]);
        }
    }
    return acc / 64.0;
}

fn bright_part(c: vec3<f32>) -> vec3<f32> {
    let thr = globals.post.y;
    let knee = 0.5 * thr + 1e-4;
    let l = max(c.r, max(c.g, c.b));
    var soft = clamp(l - thr + knee, 0.0, 2.0 * knee);
    soft = soft * soft / (4.0 * knee);
    let contrib = max(soft, l - thr) / max(l, 1e-4);
    return min(c * contrib, vec3<f32>(256.0));
}

@compute @workgroup_size(8, 8, 1)
fn bloom_prefilter(@builtin(global_invocation_id) gid: vec3<u32>) {
    let out_dims = textureDimensions(dst);
    if (gid.x >= out_dims.x || gid.y >= out_dims.y) {
        return;
    }
    let c = tent_4x4(vec2<i32>(gid.xy) * 2 + vec2<i32>(1));
    textureStore(dst, vec2<i32>(gid.xy), vec4<f32>(bright_part(c), 1.0));
}

@compute @workgroup_size(8, 8, 1)
fn bloom_down(@builtin(global_invocation_id) gid: vec3<u32>) {
    let out_dims = textureDimensions(dst);
    if (gid.x >= out_dims.x || gid.y >= out_dims.y) {
        return;
    }
    let c = tent_4x4(vec2<i32>(gid.xy) * 2 + vec2<i32>(1));
    textureStore(dst, vec2<i32>(gid.xy), vec4<f32>(c, 1.0));
}
