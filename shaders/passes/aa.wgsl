// Anti-aliasing, step 2 of 2 (adaptive supersampling): each invocation takes one pixel that
// passes/aa_flag.wgsl listed, traces globals.aa.x - 1 more rays spread over it (a box
// filter) and stores the mean of those and its centre ray in hdr_aa; the other pixels keep
// the centre sample aa_flag copied there. Dispatched indirectly, 64 listed pixels a
// workgroup (aa_flag writes the count), so no invocation runs for an unlisted pixel. One
// dispatch traces samples aa_range.x up to aa_range.y; the headless renderer splits more
// samples over further dispatches (RenderOptions::aa_chunk), the sum carried in aa_sum.
// Runs only with AA on (aa.w = 1); with AA off passes/aa_copy.wgsl, a small module, copies
// hdr instead. Alpha stays the centre ray's hit distance, so what reads it (bloom, tests)
// sees the same hits with AA on or off. With a negative contrast threshold every pixel is
// listed: the converged reference.

@group(0) @binding(1) var hdr_in: texture_2d<f32>;
@group(0) @binding(3) var hdr_aa_out: texture_storage_2d<rgba16float, write>;
@group(0) @binding(4) var<storage, read> aa_cone_in: array<f32>;
// Running sum of a listed pixel's samples (rgb; a unused) between the dispatches that share
// its samples (globals.aa_range), y * width + x.
@group(0) @binding(5) var<storage, read_write> aa_sum: array<vec4<f32>>;

struct AaList {
    count: u32,
    pixels: array<u32>,
}
@group(0) @binding(6) var<storage, read> aa_list_in: AaList;

// Sample k of a pixel, in pixel units from its corner: sample 0 is the centre (the march
// pass's ray), the rest follow the R2 sequence (Roberts 2018), well spread for any count.
fn aa_offset(k: u32) -> vec2<f32> {
    return fract(vec2<f32>(0.5) + f32(k) * vec2<f32>(0.7548776662, 0.5698402910));
}

@compute @workgroup_size(64, 1, 1)
fn aa_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let w = u32(globals.resolution.x);
    if (gid.x < aa_list_in.count) {
        let index = aa_list_in.pixels[gid.x];
        let px = vec2<u32>(index % w, index / w);
        let p = vec2<i32>(px);
        let c = textureLoad(hdr_in, p, 0);
        var t_start = 0.0;
        if (globals.cone.y > 0.5) {
            // The tile's cone covers its pixels' whole area (corners included).
            let tile = max(u32(globals.cone.x), 1u);
            let tiles_x = (w + tile - 1u) / tile;
            t_start = aa_cone_in[(px.y / tile) * tiles_x + px.x / tile];
        }
        g_count_rays = false;
        // This dispatch traces samples [first, end) of the pixel. Why not all at once:
        // lavapipe ends every loop of an invocation once 65535 loop iterations have run
        // in it (all loops together, per group of 8 lanes), which cut a 16-sample
        // reference pixel short, differently with different neighbours in its lane
        // group. The renderer splits the samples (RenderOptions::aa_chunk).
        let samples = u32(globals.aa.x);
        let first = max(u32(globals.aa_range.x), 1u);
        let end = min(u32(globals.aa_range.y), samples);
        var sum = c.rgb;
        if (first > 1u) {
            sum = aa_sum[index].rgb;
        }
        for (var k = first; k < end; k = k + 1u) {
            let ray = camera_ray(vec2<f32>(px) + aa_offset(k));
            sum = sum + clamp(render_ray(ray, t_start).rgb, vec3<f32>(0.0), vec3<f32>(60000.0));
        }
        if (end < samples) {
            aa_sum[index] = vec4<f32>(sum, 0.0);
        } else {
            textureStore(hdr_aa_out, p, vec4<f32>(sum / f32(samples), c.a));
        }
    }
    flush_counts(li);
}
