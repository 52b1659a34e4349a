// Six spheres on Lissajous paths melted together by the polynomial smooth union (radius k,
// k = 0 is the hard union), pulsing on the beat, above a floor. The smooth union's partial
// derivatives are w and 1-w, so the field keeps Lipschitz 1.

const P_BLEND: u32 = 0u;
const P_PULSE: u32 = 1u;
const P_SPEED: u32 = 2u;
const P_SIZE: u32 = 3u;

const BALLS: u32 = 6u;
const FLOOR_Y: f32 = -1.5;

// x distance, y colour coordinate (blend of ball indices).
fn blobs(p: vec3<f32>) -> vec2<f32> {
    let t = song_time() * param(P_SPEED);
    var d = 1e10;
    var hue = 0.0;
    for (var i = 0u; i < BALLS; i = i + 1u) {
        let fi = f32(i);
        let c = vec3<f32>(sin(t * (0.7 + 0.13 * fi) + fi * 1.7), 0.6 * sin(t * (0.9 + 0.07 * fi) + fi * 2.3), cos(t * (0.5 + 0.11 * fi) + fi)) * 1.1;
        let r = param(P_SIZE) * (0.7 + 0.05 * fi) * (1.0 + 0.3 * param(P_PULSE));
        let s = sdSphere(p - c, r);
        let dw = opSmoothUnionW(d, s, param(P_BLEND));
        hue = mix(hue, fi / f32(BALLS), dw.y);
        d = dw.x;
    }
    return vec2<f32>(d, hue);
}

fn scene_sdf(p: vec3<f32>) -> f32 {
    return min(blobs(p).x, p.y - FLOOR_Y);
}

fn scene_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let b = blobs(p);
    if (b.x < p.y - FLOOR_Y) {
        let c = palette(b.y + 0.15 * n.y, vec3<f32>(0.5), vec3<f32>(0.5), vec3<f32>(1.0), vec3<f32>(0.8, 0.9, 0.3));
        return material(c, 0.3, c * 0.6 * param(P_PULSE), 0.9);
    }
    return material(vec3<f32>(0.12, 0.1, 0.14), 0.45, vec3<f32>(0.0), 0.3);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    return mix(vec3<f32>(0.08, 0.04, 0.1), vec3<f32>(0.02, 0.02, 0.06), clamp(rd.y, 0.0, 1.0));
}
