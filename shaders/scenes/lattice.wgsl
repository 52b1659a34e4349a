// Infinite lattice: every 4-unit cell holds a sphere at its centre and three square rods
// along x, y and z through it (joining the neighbours into a 3D cross lattice). One pMod3
// repetition; the content stays inside its cell, so the field keeps Lipschitz 1.

const P_SPHERE: u32 = 0u;
const P_ROD: u32 = 1u;
const P_PULSE: u32 = 2u;
const P_HUE: u32 = 3u;

const LATTICE_PERIOD: f32 = 4.0;

fn lattice_parts(p0: vec3<f32>) -> vec3<f32> {
    var p = p0;
    let cell = pMod3(&p, vec3<f32>(LATTICE_PERIOD));
    let w = param(P_ROD);
    let rods = min(sdBox2(p.yz, vec2<f32>(w)), min(sdBox2(p.xz, vec2<f32>(w)), sdBox2(p.xy, vec2<f32>(w))));
    let sphere = sdSphere(p, param(P_SPHERE) * (1.0 + 0.35 * param(P_PULSE)));
    return vec3<f32>(rods, sphere, hash_cell(cell));
}

fn scene_sdf(p: vec3<f32>) -> f32 {
    let parts = lattice_parts(p);
    return min(parts.x, parts.y);
}

fn scene_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let parts = lattice_parts(p);
    if (parts.y < parts.x) {
        let c = palette(parts.z * 0.6 + param(P_HUE), vec3<f32>(0.6), vec3<f32>(0.4), vec3<f32>(1.0), vec3<f32>(0.0, 0.1, 0.2));
        return material(c, 0.35, c * param(P_PULSE) * 1.5, 0.8);
    }
    return material(vec3<f32>(0.35, 0.36, 0.4), 0.15, vec3<f32>(0.0), 0.4);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    return mix(vec3<f32>(0.02, 0.02, 0.05), vec3<f32>(0.1, 0.05, 0.15), 0.5 + 0.5 * rd.y);
}
