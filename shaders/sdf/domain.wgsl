// Domain operators: they transform the point before a primitive is evaluated. Those that
// split space into cells take a pointer, fold the point in place and return the cell id
// (hg_sdf's pMod convention). Each states what it does to the Lipschitz bound.

// Translate: evaluate the shape placed at t. Isometry, keeps Lipschitz 1.
fn pTranslate(p: vec3<f32>, t: vec3<f32>) -> vec3<f32> {
    return p - t;
}

// Rotate the point about the y axis by -a (the shape turns by +a). Isometry, keeps 1.
fn pRotateY(p: vec3<f32>, a: f32) -> vec3<f32> {
    let xz = rot2(p.xz, -a);
    return vec3<f32>(xz.x, p.y, xz.y);
}

fn pRotateX(p: vec3<f32>, a: f32) -> vec3<f32> {
    let yz = rot2(p.yz, -a);
    return vec3<f32>(p.x, yz.x, yz.y);
}

fn pRotateZ(p: vec3<f32>, a: f32) -> vec3<f32> {
    let xy = rot2(p.xy, -a);
    return vec3<f32>(xy.x, xy.y, p.z);
}

// Uniform scale by s > 0: evaluate f(pScale(p, s)) and multiply the distance by s
// (dScale). With the correction the bound stays 1; without it the factor would be 1/s.
fn pScale(p: vec3<f32>, s: f32) -> vec3<f32> {
    return p / s;
}

fn dScale(d: f32, s: f32) -> f32 {
    return d * s;
}

// Infinite repetition with the given period per axis; returns the integer cell id.
// Keeps 1 as long as the shape stays inside its cell (else check neighbours).
fn pMod3(p: ptr<function, vec3<f32>>, period: vec3<f32>) -> vec3<f32> {
    let c = floor((*p + 0.5 * period) / period);
    *p = *p - c * period;
    return c;
}

// Limited repetition: cells lo..hi (inclusive, integer ids) per axis, the outer cells
// extend to infinity. Keeps 1 under the same condition as pMod3.
fn pModLimited3(p: ptr<function, vec3<f32>>, period: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> vec3<f32> {
    let c = clamp(floor((*p + 0.5 * period) / period), lo, hi);
    *p = *p - c * period;
    return c;
}

// Mirror at the plane x = d (per axis: fold |p| - d); returns the side (-1 or 1) per axis.
// Continuous and 1-Lipschitz; the shape must be symmetric for the distance to stay exact.
fn pMirror3(p: ptr<function, vec3<f32>>, d: vec3<f32>) -> vec3<f32> {
    let s = select(vec3<f32>(-1.0), vec3<f32>(1.0), *p >= vec3<f32>(0.0));
    *p = abs(*p) - d;
    return s;
}

// Fold across the plane through the origin with unit normal n (keep the side dot(p,n) >= 0).
// A reflection on one half space: continuous, keeps 1. Returns 1.0 when it reflected.
fn pFold(p: ptr<function, vec3<f32>>, n: vec3<f32>) -> f32 {
    let t = dot(*p, n);
    if (t < 0.0) {
        *p = *p - 2.0 * t * n;
        return 1.0;
    }
    return 0.0;
}

// Twist about the y axis: the xz plane turns by k*y. Breaks the bound: at radius r from
// the axis the Jacobian's largest singular value is sqrt(1 + (kr)^2/2 + kr sqrt(1 + (kr)^2/4))
// (about 1 + kr/2 + ... ; 1.82 for kr = 1.27). Divide steps by the scene's declared bound.
fn pTwistY(p: vec3<f32>, k: f32) -> vec3<f32> {
    let xz = rot2(p.xz, k * p.y);
    return vec3<f32>(xz.x, p.y, xz.y);
}

// Bend: the xy plane turns about the z axis by k*y (the column leans over as it rises).
// Breaks the bound with the same factor as the twist, with r = |p.xy|.
fn pBendY(p: vec3<f32>, k: f32) -> vec3<f32> {
    let xy = rot2(p.xy, k * p.y);
    return vec3<f32>(xy.x, xy.y, p.z);
}
