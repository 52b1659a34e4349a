// Twisted tower: a stack of thin square plates on four thin corner posts, twisted about
// its axis (twist radians per unit of height) and bent over. This scene breaks the bound
// on purpose: the twist's Jacobian at radius r has largest singular value
// sqrt(1 + (kr)^2/2 + kr sqrt(1 + (kr)^2/4)) (1.82 at the plates' corners, k = 1, r = 1.27)
// and the bend adds its own factor, so the catalog declares a bound > 1 and the marcher
// divides its steps by it. Without that relaxation rays step through the thin plates.

const P_TWIST: u32 = 0u;
const P_BEND: u32 = 1u;
const P_GLOW: u32 = 2u;

const TOWER_H: f32 = 4.0;
const PLATE_GAP: f32 = 0.32;
const PLATE_HALF: f32 = 0.9;
const PLATE_THICK: f32 = 0.03;

// x distance, y plate index (for colour), z 1 on plates 0 on posts.
fn tower(p0: vec3<f32>) -> vec3<f32> {
    let p = pTwistY(pBendY(p0, param(P_BEND)), param(P_TWIST));
    var q = p;
    let cell = clamp(floor(q.y / PLATE_GAP + 0.5), 0.0, floor(TOWER_H / PLATE_GAP));
    q.y = q.y - cell * PLATE_GAP;
    let plate = sdBox(q, vec3<f32>(PLATE_HALF, PLATE_THICK, PLATE_HALF));
    let c = abs(p.xz) - vec2<f32>(PLATE_HALF - 0.06);
    let post = max(length(c) - 0.05, abs(p.y - 0.5 * TOWER_H) - 0.5 * TOWER_H);
    if (plate < post) {
        return vec3<f32>(plate, cell, 1.0);
    }
    return vec3<f32>(post, cell, 0.0);
}

fn scene_sdf(p: vec3<f32>) -> f32 {
    return min(tower(p).x, p.y + 0.05);
}

fn scene_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let t = tower(p);
    if (t.x < p.y + 0.05) {
        let c = palette(t.y / 12.0, vec3<f32>(0.55), vec3<f32>(0.45), vec3<f32>(1.0), vec3<f32>(0.0, 0.15, 0.3));

        return material(c, 0.1, c * param(P_GLOW) * t.z * 0.8, 0.5);
    }
    return material(vec3<f32>(0.2, 0.2, 0.22), 0.3, vec3<f32>(0.0), 0.2);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    return mix(vec3<f32>(0.25, 0.2, 0.3), vec3<f32>(0.05, 0.05, 0.15), clamp(rd.y, 0.0, 1.0));
}
