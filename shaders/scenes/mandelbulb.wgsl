// Mandelbulb (power 8 by default) with an orbit-trap colour, turning slowly, floating in
// the dark with glow. The distance is the usual estimate 0.5 log(r) r / dr, which is not a
// true bound: near the set it overestimates by a few tens of percent. The catalog declares
// the bound the Lipschitz probe supports and the marcher relaxes its steps by it. Outside a
// bounding sphere of radius 1.3 the exact sphere distance is used.

const P_POWER: u32 = 0u;
const P_SPIN: u32 = 1u;
const P_TRAP: u32 = 2u;
const P_GLOW: u32 = 3u;

const BULB_ITER: u32 = 6u;
const BAILOUT: f32 = 16.0;

// x distance estimate, y orbit trap (smallest |z|^2 along the orbit).
fn bulb(p0: vec3<f32>) -> vec2<f32> {
    let p = pRotateY(p0, param(P_SPIN));
    let outer = length(p) - 1.3;
    if (outer > 0.2) {
        return vec2<f32>(outer, 1.0);
    }
    // Whole powers only: with a fractional power, phi * power jumps across atan2's branch
    // cut and the field tears along a seam.
    let power = round(param(P_POWER));
    var z = p;
    var dr = 1.0;
    var r = length(z);
    var trap = 1e10;
    for (var i = 0u; i < BULB_ITER; i = i + 1u) {
        r = length(z);
        // A large bail-out keeps the estimate nearly continuous where the escape iteration
        // changes (with 2 it jumps there).
        if (r > BAILOUT) {
            break;
        }
        trap = min(trap, dot(z, z));
        let theta = acos(clamp(z.z / max(r, 1e-12), -1.0, 1.0)) * power;
        let phi = atan2(z.y, z.x) * power;
        dr = pow(max(r, 1e-12), power - 1.0) * power * dr + 1.0;
        let zr = pow(r, power);
        z = zr * vec3<f32>(sin(theta) * cos(phi), sin(phi) * sin(theta), cos(theta)) + p;
    }
    r = max(length(z), 1e-12);
    let de = 0.5 * log(r) * r / dr;
    // Capped at 0.2 so the value meets the bounding-sphere branch continuously at outer = 0.2.
    return vec2<f32>(min(max(de, outer), 0.2), trap);
}

fn scene_sdf(p: vec3<f32>) -> f32 {
    return bulb(p).x;
}

fn scene_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let b = bulb(p);
    let t = clamp(b.y, 0.0, 1.0);
    let c = palette(t * 0.8 + param(P_TRAP), vec3<f32>(0.5), vec3<f32>(0.5), vec3<f32>(1.0, 1.0, 0.5), vec3<f32>(0.8, 0.9, 0.3));
    return material(c, 0.1, c * pow(1.0 - t, 4.0) * param(P_GLOW), 0.5);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.01, 0.01, 0.02) + vec3<f32>(0.05, 0.02, 0.08) * (0.5 + 0.5 * rd.y);
}
