// SDF primitives (hg_sdf naming: sd* takes the point first and returns a distance bound).
// "Lipschitz 1" means |f(a) - f(b)| <= |a - b|: the marcher may step by the full value.
// All are safe at size 0 (no division by a size), so radius 0 gives a point/segment, not NaN.

// Sphere of radius r. Exact, Lipschitz 1.
fn sdSphere(p: vec3<f32>, r: f32) -> f32 {
    return length(p) - r;
}

// Box of half-extents b. Exact, Lipschitz 1.
fn sdBox(p: vec3<f32>, b: vec3<f32>) -> f32 {
    let q = abs(p) - b;
    return length(max(q, vec3<f32>(0.0))) + min(max(q.x, max(q.y, q.z)), 0.0);
}

// 2D box of half-extents b (used for infinite rods). Exact, Lipschitz 1.
fn sdBox2(p: vec2<f32>, b: vec2<f32>) -> f32 {
    let q = abs(p) - b;
    return length(max(q, vec2<f32>(0.0))) + min(max(q.x, q.y), 0.0);
}

// Box of half-extents b with edges rounded by r (outer size b + r). Exact, Lipschitz 1.
fn sdRoundBox(p: vec3<f32>, b: vec3<f32>, r: f32) -> f32 {
    return sdBox(p, b) - r;
}

// Plane through the point h*n with unit normal n. Exact, Lipschitz 1 (for unit n).
fn sdPlane(p: vec3<f32>, n: vec3<f32>, h: f32) -> f32 {
    return dot(p, n) - h;
}

// Torus in the xz plane: t.x major radius, t.y minor radius. Exact, Lipschitz 1.
fn sdTorus(p: vec3<f32>, t: vec2<f32>) -> f32 {
    let q = vec2<f32>(length(p.xz) - t.x, p.y);
    return length(q) - t.y;
}

// Capsule from a to b with radius r. Exact, Lipschitz 1; a == b degrades to a sphere.
fn sdCapsule(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, r: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-20), 0.0, 1.0);
    return length(pa - ba * h) - r;
}

// Vertical capped cylinder: half-height h, radius r. Exact, Lipschitz 1.
fn sdCylinder(p: vec3<f32>, h: f32, r: f32) -> f32 {
    let d = abs(vec2<f32>(length(p.xz), p.y)) - vec2<f32>(r, h);
    return min(max(d.x, d.y), 0.0) + length(max(d, vec2<f32>(0.0)));
}

// Edges of a box of half-extents b, edge thickness e. Exact, Lipschitz 1.
fn sdBoxFrame(p0: vec3<f32>, b: vec3<f32>, e: f32) -> f32 {
    let p = abs(p0) - b;
    let q = abs(p + vec3<f32>(e)) - vec3<f32>(e);
    let z = vec3<f32>(0.0);
    let a = length(max(vec3<f32>(p.x, q.y, q.z), z)) + min(max(p.x, max(q.y, q.z)), 0.0);
    let c = length(max(vec3<f32>(q.x, p.y, q.z), z)) + min(max(q.x, max(p.y, q.z)), 0.0);
    let d = length(max(vec3<f32>(q.x, q.y, p.z), z)) + min(max(q.x, max(q.y, p.z)), 0.0);
    return min(a, min(c, d));
}

// Regular octahedron with vertices at distance s on the axes. A bound (exact on the faces,
// underestimates near vertices), Lipschitz 1.
fn sdOctahedron(p: vec3<f32>, s: f32) -> f32 {
    let q = abs(p);
    return (q.x + q.y + q.z - s) * 0.57735027;
}
