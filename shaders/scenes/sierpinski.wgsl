// Sierpinski tetrahedron by 10 fold-and-scale levels (the FPGA source's reference shader),
// with a turn between levels driven by the audio, standing on a floor. The three folds are
// reflections of half spaces, the turn an isometry, and the distance is divided by
// scale^10, so the field keeps Lipschitz 1.

const P_SCALE: u32 = 0u;
const P_TURN: u32 = 1u;
const P_HUE: u32 = 2u;

const SIERPINSKI_LEVELS: u32 = 10u;
const FLOOR_Y: f32 = -1.4;

// x distance, y orbit trap (smallest |z| across levels, in units of the level).
fn sierpinski(p: vec3<f32>) -> vec2<f32> {
    var z = p;
    let scale = param(P_SCALE);
    var trap = 1e10;
    var k = 1.0;
    for (var i = 0u; i < SIERPINSKI_LEVELS; i = i + 1u) {
        pFold(&z, vec3<f32>(0.70710678, 0.70710678, 0.0));
        pFold(&z, vec3<f32>(0.70710678, 0.0, 0.70710678));
        pFold(&z, vec3<f32>(0.0, 0.70710678, 0.70710678));
        z = pRotateY(z, param(P_TURN));
        z = z * scale - vec3<f32>(scale - 1.0);
        k = k * scale;
        trap = min(trap, length(z) / k);
    }
    return vec2<f32>((length(z) - 1.5) / k, trap);
}

fn scene_sdf(p: vec3<f32>) -> f32 {
    return min(sierpinski(p).x, p.y - FLOOR_Y);
}

fn scene_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let s = sierpinski(p);
    if (s.x < p.y - FLOOR_Y) {
        let c = palette(s.y * 3.0 + param(P_HUE), vec3<f32>(0.55), vec3<f32>(0.45), vec3<f32>(1.0), vec3<f32>(0.1, 0.2, 0.3));
        return material(c, 0.05, vec3<f32>(0.0), 0.4);
    }
    return material(vec3<f32>(0.3, 0.28, 0.26), 0.2, vec3<f32>(0.0), 0.2);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    return mix(vec3<f32>(0.5, 0.45, 0.4), vec3<f32>(0.15, 0.25, 0.45), clamp(rd.y * 1.5, 0.0, 1.0));
}
