// Small math helpers shared by every pass.

const PI: f32 = 3.14159265358979;
const TAU: f32 = 6.28318530717959;

// Floor-based modulo (WGSL's % truncates towards zero, which mirrors negative cells).
fn mod_f(x: f32, y: f32) -> f32 {
    return x - y * floor(x / y);
}

fn mod_v3(x: vec3<f32>, y: vec3<f32>) -> vec3<f32> {
    return x - y * floor(x / y);
}

// 2D rotation by angle a (counter-clockwise).
fn rot2(v: vec2<f32>, a: f32) -> vec2<f32> {
    let c = cos(a);
    let s = sin(a);
    return vec2<f32>(c * v.x - s * v.y, s * v.x + c * v.y);
}

// Normalise, or return `fallback` for vectors too short to have a direction (never NaN).
fn safe_normalize(v: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let l2 = dot(v, v);
    if (l2 < 1e-30) {
        return fallback;
    }
    return v * inverseSqrt(l2);
}

// Integer hash (PCG-style) and helpers for per-cell randomness and probes.
fn hash_u32(x: u32) -> u32 {
    var v = x * 747796405u + 2891336453u;
    let w = ((v >> ((v >> 28u) + 4u)) ^ v) * 277803737u;
    return (w >> 22u) ^ w;
}

fn hash_to_unit(x: u32) -> f32 {
    return f32(hash_u32(x) >> 8u) * (1.0 / 16777216.0);
}

// Hash of an integer cell id (given as floats) to [0, 1).
fn hash_cell(c: vec3<f32>) -> f32 {
    let i = vec3<i32>(floor(c));
    let h = hash_u32((u32(i.x) * 73856093u) ^ (u32(i.y) * 19349663u) ^ (u32(i.z) * 83492791u));
    return hash_to_unit(h);
}

// Cosine palette: a + b cos(2 pi (c t + d)).
fn palette(t: f32, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, d: vec3<f32>) -> vec3<f32> {
    return a + b * cos(TAU * (c * t + d));
}

fn luminance(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.2126, 0.7152, 0.0722));
}

fn rgb_to_hsv(c: vec3<f32>) -> vec3<f32> {
    let mx = max(c.r, max(c.g, c.b));
    let mn = min(c.r, min(c.g, c.b));
    let d = mx - mn;
    var h = 0.0;
    if (d > 1e-6) {
        if (mx == c.r) {
            h = fract((c.g - c.b) / (6.0 * d));
        } else if (mx == c.g) {
            h = (c.b - c.r) / (6.0 * d) + 1.0 / 3.0;
        } else {
            h = (c.r - c.g) / (6.0 * d) + 2.0 / 3.0;
        }
    }
    var s = 0.0;
    if (mx > 1e-6) {
        s = d / mx;
    }
    return vec3<f32>(h, s, mx);
}

fn hsv_to_rgb(hsv: vec3<f32>) -> vec3<f32> {
    let k = vec3<f32>(0.0, 2.0 / 3.0, 1.0 / 3.0);
    let p = abs(fract(vec3<f32>(hsv.x) + k) * 6.0 - vec3<f32>(3.0));
    let rgb = clamp(p - vec3<f32>(1.0), vec3<f32>(0.0), vec3<f32>(1.0));
    return hsv.z * mix(vec3<f32>(1.0), rgb, hsv.y);
}
