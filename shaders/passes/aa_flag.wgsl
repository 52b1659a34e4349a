// Anti-aliasing, step 1 of 2 (adaptive supersampling): find the pixels worth more rays and
// list them. The march pass traced one ray through each pixel centre; a pixel whose
// tone-mapped luminance or primary hit distance differs from one of its 4 neighbours by more
// than the thresholds (an edge, a silhouette, fine detail) is appended to `aa_list`, and
// every pixel's centre sample is copied to hdr_aa, where passes/aa.wgsl then writes the
// listed pixels' means. With a negative contrast threshold every pixel is listed: the
// converged reference.
//
// Why a list, and this small module apart from the big one that traces: the aa pass is
// dispatched indirectly, over the listed pixels only (`aa_args`, written here). Run over
// every pixel, the big module cost 40-58 ms a 640x360 frame on lavapipe before it traced
// anything (docs/render.md, "Where the aa level's time goes").

@group(0) @binding(1) var hdr_in: texture_2d<f32>;
@group(0) @binding(3) var hdr_aa_out: texture_storage_2d<rgba16float, write>;

// count: pixels listed (the renderer zeroes it before each frame); pixels: y * width + x,
// in the order the atomics hand out (no fixed order).
struct AaListOut {
    count: atomic<u32>,
    pixels: array<u32>,
}
@group(0) @binding(5) var<storage, read_write> aa_list_out: AaListOut;
// The aa pass's indirect dispatch: x workgroups of 64 listed pixels (the renderer writes
// (0, 1, 1) before each frame), y, z 1.
@group(0) @binding(6) var<storage, read_write> aa_args_out: array<atomic<u32>, 3>;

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
fn aa_flag_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = u32(globals.resolution.x);
    let h = u32(globals.resolution.y);
    if (gid.x < w && gid.y < h) {
        let p = vec2<i32>(gid.xy);
        let c = textureLoad(hdr_in, p, 0);
        textureStore(hdr_aa_out, p, c);
        // (This pass runs only with AA on: aa.x > 1.)
        var edge = globals.aa.y < 0.0;
        let hi = vec2<i32>(i32(w) - 1, i32(h) - 1);
        var nbrs = array<vec2<i32>, 4>(vec2<i32>(-1, 0), vec2<i32>(1, 0), vec2<i32>(0, -1), vec2<i32>(0, 1));
        for (var k = 0u; k < 4u && !edge; k = k + 1u) {
            let q = clamp(p + nbrs[k], vec2<i32>(0), hi);
            edge = aa_differs(c, textureLoad(hdr_in, q, 0));
        }
        if (edge) {
            let slot = atomicAdd(&aa_list_out.count, 1u);
            aa_list_out.pixels[slot] = gid.y * w + gid.x;
            atomicMax(&aa_args_out[0], slot / 64u + 1u);
        }
    }
}
