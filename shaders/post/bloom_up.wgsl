// Bloom upsample chain: each level = bilinear upsample of the coarser level + this level's
// downsampled image. The chain ends at half resolution; tonemap adds it to the HDR image.

@group(0) @binding(1) var src: texture_2d<f32>;        // coarser level (upsampled)
@group(0) @binding(2) var dst: texture_storage_2d<rgba16float, write>;
@group(0) @binding(3) var detail: texture_2d<f32>;     // same-size level of the down chain

@compute @workgroup_size(8, 8, 1)
fn bloom_up(@builtin(global_invocation_id) gid: vec3<u32>) {
    let out_dims = textureDimensions(dst);
    if (gid.x >= out_dims.x || gid.y >= out_dims.y) {
        return;
    }
    let uv = (vec2<f32>(gid.xy) + vec2<f32>(0.5)) / vec2<f32>(out_dims);
    let c = fetch_bilinear(src, uv) + textureLoad(detail, vec2<i32>(gid.xy), 0).rgb;
    textureStore(dst, vec2<i32>(gid.xy), vec4<f32>(c, 1.0));
}
