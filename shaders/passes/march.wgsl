// Main pass: one ray per pixel, starting at its tile's cone distance when cone marching is
// on. Writes HDR radiance (rgb) and the primary hit distance (a, -1 = miss) to rgba16float.

@group(0) @binding(1) var<storage, read> cone_in: array<f32>;
@group(0) @binding(3) var hdr_out: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn march_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let w = u32(globals.resolution.x);
    let h = u32(globals.resolution.y);
    if (gid.x < w && gid.y < h) {
        var t_start = 0.0;
        if (globals.cone.y > 0.5) {
            let tile = max(u32(globals.cone.x), 1u);
            let tiles_x = (w + tile - 1u) / tile;
            t_start = cone_in[(gid.y / tile) * tiles_x + gid.x / tile];
        }
        let ray = camera_ray(vec2<f32>(gid.xy) + vec2<f32>(0.5));
        let c = render_ray(ray, t_start);
        // Clamp to the finite range of f16 so bloom never sees an infinity.
        let rgb = clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(60000.0));
        textureStore(hdr_out, vec2<i32>(gid.xy), vec4<f32>(rgb, c.w));
    }
    flush_counts(li);
}
