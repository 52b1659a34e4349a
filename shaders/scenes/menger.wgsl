// Menger tunnels: an unbounded Menger sponge (7 levels) flown through along its level-0
// tunnel (the z axis). Level m is turned about z by m*twist and shifted along z by
// m*shift; both are driven by the audio. Rotations, shifts and the mirrored cell pattern
// are isometries or continuous folds and each level's cross distance is divided by its
// scale, so the field keeps Lipschitz 1. Levels finer than the pixel footprint (g_detail,
// set by the marcher) are skipped: fewer holes only lower the distance, so it stays a bound.

const P_TWIST: u32 = 0u;
const P_SHIFT: u32 = 1u;
const P_GLOW: u32 = 2u;
const P_HUE: u32 = 3u;

const MENGER_WORLD: f32 = 3.0;   // one level-0 cell spans 2 * MENGER_WORLD units
const MENGER_LEVELS: u32 = 7u;

// x: distance, y: level that carved the nearest hole (for colour).
fn menger_field(p0: vec3<f32>) -> vec2<f32> {
    let q0 = p0 / MENGER_WORLD;
    var d = -1e10;
    var level = 0.0;
    var s = 1.0;
    for (var m = 0u; m < MENGER_LEVELS; m = m + 1u) {
        // Level m carves holes of size MENGER_WORLD / 3^m; skip those below a pixel.
        if (m > 1u && MENGER_WORLD / s < 1.5 * g_detail) {
            break;
        }
        let fm = f32(m);
        let qr = pRotateZ(q0, fm * param(P_TWIST)) + vec3<f32>(0.0, 0.0, fm * param(P_SHIFT));
        let a = mod_v3(qr * s, vec3<f32>(2.0)) - vec3<f32>(1.0);
        s = s * 3.0;
        let r = abs(vec3<f32>(1.0) - 3.0 * abs(a));
        let da = max(r.x, r.y);
        let db = max(r.y, r.z);
        let dc = max(r.z, r.x);
        let c = (min(da, min(db, dc)) - 1.0) / s;
        if (c > d) {
            d = c;
            level = fm;
        }
    }
    return vec2<f32>(d * MENGER_WORLD, level);
}

fn scene_sdf(p: vec3<f32>) -> f32 {
    return menger_field(p).x;
}

fn scene_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let f = menger_field(p);
    let t = f.y / f32(MENGER_LEVELS) + param(P_HUE);
    let base = palette(t, vec3<f32>(0.55), vec3<f32>(0.45), vec3<f32>(1.0), vec3<f32>(0.0, 0.33, 0.67));
    // Deep levels (fine holes) glow with the hits.
    let glow = param(P_GLOW) * smoothstep(3.0, 6.0, f.y);
    return material(base, 0.08, base * glow * 2.0, 0.3);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.02, 0.03, 0.06);
}
