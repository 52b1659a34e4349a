// Anti-aliasing pass: adaptive supersampling. The march pass traced one ray through each
// pixel centre; here a pixel whose tone-mapped luminance or primary hit distance differs
// from one of its 4 neighbours by more than the thresholds (an edge, a silhouette, fine
// detail) traces globals.aa.x - 1 more rays spread over the pixel and stores the mean
// (a box filter), over one or more dispatches (globals.aa_range). Other pixels are copied. With AA off (aa.x = 1, aa.w = 0) this pass does not
// run at all: passes/aa_copy.wgsl, a small module, copies instead. With a
// negative contrast threshold every pixel is supersampled: the converged reference.
// Alpha stays the centre ray's hit distance, so what reads it (bloom, tests) sees the
// same hits with AA on or off.

@group(0) @binding(1) var hdr_in: texture_2d<f32>;
@group(0) @binding(3) var hdr_aa_out: texture_storage_2d<rgba16float, write>;
@group(0) @binding(4) var<storage, read> aa_cone_in: array<f32>;
// Running sum of a flagged pixel's samples (rgb; a unused) between the dispatches that share
// its samples (globals.aa_range), y * width + x.
@group(0) @binding(5) var<storage, read_write> aa_sum: array<vec4<f32>>;

// Sample k of a pixel, in pixel units from its corner: sample 0 is the centre (the march
// pass's ray), the rest follow the R2 sequence (Roberts 2018), well spread for any count.
fn aa_offset(k: u32) -> vec2<f32> {
    return fract(vec2<f32>(0.5) + f32(k) * vec2<f32>(0.7548776662, 0.5698402910));
}

fn aa_luma(c: vec4<f32>) -> f32 {
    let l = dot(c.rgb, vec3<f32>(0.2126, 0.7152, 0.0722));
    return l / (1.0 + l);
}

// Whether a neighbour's sample differs enough from the centre's to call the pixel an edge.
fn aa_differs(c: vec4<f32>, n: vec4<f32>) -> bool {
    if (abs(aa_luma(c) - aa_luma(n)) > globals.aa.y) {
        return true;
    }
    if ((c.a < 0.0) != (n.a < 0.0)) {
        return true;   // hit against miss: a silhouette
    }
    return c.a > 0.0 && abs(c.a - n.a) > globals.aa.z * min(c.a, n.a);
}

@compute @workgroup_size(8, 8, 1)
fn aa_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let w = u32(globals.resolution.x);
    let h = u32(globals.resolution.y);
    if (gid.x < w && gid.y < h) {
        let p = vec2<i32>(gid.xy);
        var c = textureLoad(hdr_in, p, 0);
        let samples = u32(globals.aa.x);
        if (samples > 1u) {
            var edge = globals.aa.y < 0.0;
            let hi = vec2<i32>(i32(w) - 1, i32(h) - 1);
            var nbrs = array<vec2<i32>, 4>(vec2<i32>(-1, 0), vec2<i32>(1, 0), vec2<i32>(0, -1), vec2<i32>(0, 1));
            for (var k = 0u; k < 4u && !edge; k = k + 1u) {
                let q = clamp(p + nbrs[k], vec2<i32>(0), hi);
                edge = aa_differs(c, textureLoad(hdr_in, q, 0));
            }
            if (edge) {
                var t_start = 0.0;
                if (globals.cone.y > 0.5) {
                    // The tile's cone covers its pixels' whole area (corners included).
                    let tile = max(u32(globals.cone.x), 1u);
                    let tiles_x = (w + tile - 1u) / tile;
                    t_start = aa_cone_in[(gid.y / tile) * tiles_x + gid.x / tile];
                }
                g_count_rays = false;
                // This dispatch traces samples [first, end) of the pixel. Why not all at once:
                // lavapipe ends every loop of an invocation once 65535 loop iterations have run
                // in it (all loops together, per group of 8 lanes), which cut a 16-sample
                // reference pixel short, differently with different neighbours in its lane
                // group. The renderer splits the samples (RenderOptions::aa_chunk).
                let first = max(u32(globals.aa_range.x), 1u);
                let end = min(u32(globals.aa_range.y), samples);
                let slot = gid.y * w + gid.x;
                var sum = c.rgb;
                if (first > 1u) {
                    sum = aa_sum[slot].rgb;
                }
                for (var k = first; k < end; k = k + 1u) {
                    let ray = camera_ray(vec2<f32>(gid.xy) + aa_offset(k));
                    sum = sum + clamp(render_ray(ray, t_start).rgb, vec3<f32>(0.0), vec3<f32>(60000.0));
                }
                if (end < samples) {
                    aa_sum[slot] = vec4<f32>(sum, 0.0);
                }
                c = vec4<f32>(sum / f32(samples), c.a);
            }
        }
        textureStore(hdr_aa_out, p, c);
    }
    flush_counts(li);
}
