// A rounded cube minus a sphere (the FPGA source's scene), on a floor. The sphere's radius
// follows the level and the cut is smooth with radius k (k = 0 is the hard difference).
// Min/max/smooth-min of Lipschitz-1 fields: keeps Lipschitz 1.

const P_RADIUS: u32 = 0u;
const P_SMOOTH: u32 = 1u;
const P_SPIN: u32 = 2u;
const P_FLASH: u32 = 3u;

const FLOOR_Y: f32 = -1.2;

fn cms_object(p0: vec3<f32>) -> vec2<f32> {
    let p = pRotateX(pRotateY(p0, param(P_SPIN)), 0.35 * param(P_SPIN));
    let cube = sdRoundBox(p, vec3<f32>(0.85), 0.05);
    let ball = sdSphere(p, param(P_RADIUS));
    return vec2<f32>(opSmoothDifference(cube, ball, param(P_SMOOTH)), ball);
}

fn scene_sdf(p: vec3<f32>) -> f32 {
    return min(cms_object(p).x, p.y - FLOOR_Y);
}

fn scene_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let o = cms_object(p);
    if (o.x < p.y - FLOOR_Y) {
        // Inside the cut (near the sphere surface) the material glows with the hits.
        let inner = 1.0 - smoothstep(0.0, 0.08, abs(o.y));
        let c = mix(vec3<f32>(0.9, 0.45, 0.15), vec3<f32>(0.1, 0.7, 0.9), inner);
        return material(c, 0.1, vec3<f32>(0.1, 0.7, 0.9) * inner * param(P_FLASH) * 3.0, 0.6);
    }
    // Checker filtered over the pixel footprint (a smooth ramp at each edge), so it does not
    // alias into noise in the distance.
    let w = max(fp, 1e-3);
    let ramp = clamp((abs(fract(p.xz) - vec2<f32>(0.5)) - vec2<f32>(0.25)) / w + vec2<f32>(0.5), vec2<f32>(0.0), vec2<f32>(1.0));
    let check = mix(ramp.x, 1.0 - ramp.x, ramp.y) * mix(1.0, 0.5, smoothstep(0.05, 0.3, fp));
    return material(vec3<f32>(0.25 + 0.2 * check), 0.25, vec3<f32>(0.0), 0.2);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    return mix(vec3<f32>(0.3, 0.32, 0.38), vec3<f32>(0.05, 0.1, 0.25), clamp(rd.y, 0.0, 1.0));
}
