// Final pass: HDR + bloom, exposure, tone map (ACES fit or Reinhard), sRGB encoding, the
// mood's contrast (about mid grey, in display space where mid grey is 0.5), written to an
// rgba8unorm storage texture (the page blits it).

@group(0) @binding(1) var hdr: texture_2d<f32>;
@group(0) @binding(2) var bloom: texture_2d<f32>;
@group(0) @binding(3) var ldr_out: texture_storage_2d<rgba8unorm, write>;

// Narkowicz's fit of the ACES filmic curve.
fn tonemap_aces(x: vec3<f32>) -> vec3<f32> {
    let a = 2.51;
    let b = 0.03;
    let c = 2.43;
    let d = 0.59;
    let e = 0.14;
    return clamp((x * (a * x + b)) / (x * (c * x + d) + e), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn tonemap_reinhard(x: vec3<f32>) -> vec3<f32> {
    return x / (vec3<f32>(1.0) + x);
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(max(c, vec3<f32>(0.0031308)), vec3<f32>(1.0 / 2.4)) - vec3<f32>(0.055);
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@compute @workgroup_size(8, 8, 1)
fn tonemap_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let dims = textureDimensions(ldr_out);
    if (gid.x >= dims.x || gid.y >= dims.y) {
        return;
    }
    let uv = (vec2<f32>(gid.xy) + vec2<f32>(0.5)) / vec2<f32>(dims);
    var c = textureLoad(hdr, vec2<i32>(gid.xy), 0).rgb;
    c = c + fetch_bilinear(bloom, uv) * globals.post.z;
    c = max(c * globals.post.x, vec3<f32>(0.0));
    var m: vec3<f32>;
    if (globals.post.w > 0.5) {
        m = tonemap_reinhard(c);
    } else {
        m = tonemap_aces(c);
    }
    m = clamp(m, vec3<f32>(0.0), vec3<f32>(1.0));
    var out = linear_to_srgb(m);
    if (globals.grade_post.x != 1.0) {
        out = clamp((out - vec3<f32>(0.5)) * globals.grade_post.x + vec3<f32>(0.5), vec3<f32>(0.0), vec3<f32>(1.0));
    }
    textureStore(ldr_out, vec2<i32>(gid.xy), vec4<f32>(out, 1.0));
}
