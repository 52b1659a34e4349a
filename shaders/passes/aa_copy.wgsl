// The anti-aliasing pass's stand-in while AA is off (Globals.aa.w = 0): hdr_aa is hdr, copied.
// A pass of its own, not a branch of passes/aa.wgsl, because that module holds the whole
// scene and marcher: a software adapter spent seconds compiling it and, on SwiftShader,
// ~40 ms a frame running it as a copy (docs/render.md, "Where a SwiftShader frame went").

@group(0) @binding(1) var hdr_in: texture_2d<f32>;
@group(0) @binding(3) var hdr_aa_out: texture_storage_2d<rgba16float, write>;

@compute @workgroup_size(8, 8, 1)
fn aa_copy_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < u32(globals.resolution.x) && gid.y < u32(globals.resolution.y)) {
        let p = vec2<i32>(gid.xy);
        textureStore(hdr_aa_out, p, textureLoad(hdr_in, p, 0));
    }
}
