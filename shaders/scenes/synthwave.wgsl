// Synthwave: a valley of sine-sum hills scrolling towards the camera with a glowing grid
// whose line width follows the mid level, a striped sun on the horizon (in the sky), and
// bubbles rising from the valley floor on the hit integral.
// The terrain is the height field p.y - h(x, z): its gradient is (-h_x, 1, -h_z), so its
// Lipschitz constant is sqrt(1 + max|grad h|^2). h = A valley (1 + n) with |valley'| <= 0.214,
// 0 <= 1 + n <= 2 and |grad n| <= 0.476, so |grad h| <= 0.904 A; with A at most 1.2 that is
// 1.085 and the bound 1.476: the catalog declares 1.5 and the marcher relaxes its steps.

const P_AMPLITUDE: u32 = 0u;
const P_SPEED: u32 = 1u;
const P_SURGE: u32 = 2u;
const P_LINE: u32 = 3u;
const P_RISE: u32 = 4u;
const P_SUN: u32 = 5u;

const GRID: f32 = 2.0;
const BUBBLE_CELL: f32 = 6.0;
const BUBBLE_R: f32 = 0.6;

fn scroll() -> f32 {
    return song_time() * param(P_SPEED) + param(P_SURGE);
}

fn terrain_height(x: f32, z: f32) -> f32 {
    let valley = smoothstep(3.0, 10.0, abs(x));
    let n = 0.6 * sin(0.25 * x + 1.3) * sin(0.2 * z) + 0.4 * sin(0.55 * x) * sin(0.45 * z + 0.7);
    return param(P_AMPLITUDE) * valley * (0.5 + 0.5 * n) * 2.0 - 0.2;
}

// Bubbles in 6-unit cells along x (3 columns) and z (unbounded), each rising at its own
// phase. Other cells' bubbles are at least (distance to this cell's wall + the gap) away,
// which caps the distance so the bound holds across cells.
fn bubbles(p: vec3<f32>) -> f32 {
    var q = vec3<f32>(p.x, 0.0, p.z);
    let cell = pModLimited3(&q, vec3<f32>(BUBBLE_CELL, 1.0, BUBBLE_CELL), vec3<f32>(-1.0, 0.0, -1e6), vec3<f32>(1.0, 0.0, 1e6));
    let h = hash_cell(cell);
    let y = mod_f((param(P_RISE) + 0.3 * song_time()) * (0.7 + 0.6 * h) + h * 8.0, 8.0) - 1.0;
    let c = vec3<f32>((h - 0.5) * 2.0, y, (fract(h * 7.3) - 0.5) * 2.0);
    let own = sdSphere(vec3<f32>(q.x, p.y, q.z) - c, BUBBLE_R * (0.6 + 0.6 * fract(h * 3.1)));
    let to_wall = 0.5 * BUBBLE_CELL - max(abs(q.x), abs(q.z));
    let gap = 0.5 * BUBBLE_CELL - 1.0 - 1.2 * BUBBLE_R;
    // Every bubble lies in the slab y in [-1 - r_max, 7 + r_max]: the distance to the slab
    // bounds the distance to any bubble, so rays above it (the sky) are not held to the
    // cell bound's short steps (they used to run out of steps there).
    let r_max = 1.2 * BUBBLE_R;
    let slab = max(-1.0 - r_max - p.y, p.y - 7.0 - r_max);
    return max(min(own, max(to_wall, 0.0) + gap), slab);
}

fn scene_sdf(p: vec3<f32>) -> f32 {
    let z = p.z + scroll();
    let ground = p.y - terrain_height(p.x, z);
    return min(ground, bubbles(vec3<f32>(p.x, p.y, z)));
}

fn grid_line(v: f32, width: f32, fp: f32) -> f32 {
    let d = abs(mod_f(v + 0.5 * GRID, GRID) - 0.5 * GRID);
    let w = max(width, fp);
    return (1.0 - smoothstep(0.5 * w, w, d)) * (width / w);
}

fn scene_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let z = p.z + scroll();
    let ground = p.y - terrain_height(p.x, z);
    if (ground < bubbles(vec3<f32>(p.x, p.y, z))) {
        let lw = param(P_LINE);
        let g = max(grid_line(p.x, lw, fp), grid_line(z, lw, fp));
        let glow = mix(vec3<f32>(0.1, 0.8, 1.0), vec3<f32>(1.0, 0.2, 0.8), smoothstep(2.0, 14.0, abs(p.x)));
        return material(vec3<f32>(0.05, 0.02, 0.08), 0.05, glow * g * 3.0, 0.2);
    }
    return material(vec3<f32>(0.9, 0.5, 0.8), 0.55, vec3<f32>(0.08, 0.02, 0.1), 1.0);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    let horizon = clamp(rd.y, 0.0, 1.0);
    var col = mix(vec3<f32>(0.6, 0.1, 0.45), vec3<f32>(0.04, 0.01, 0.12), sqrt(horizon));
    // Sun: a disc squashed vertically ahead of the camera, yellow to pink, with stripes in
    // its lower half that scroll down with time.
    let sd = vec2<f32>(rd.x / max(rd.z, 1e-3), (rd.y - 0.12) / max(rd.z, 1e-3) * 1.15);
    let r = length(sd);
    if (rd.z > 0.0 && r < 0.3) {
        let v = sd.y / 0.3;
        let stripe = step(0.5, fract(v * 6.0 + song_time() * 0.4)) + step(0.0, v);
        let sun = mix(vec3<f32>(1.0, 0.15, 0.55), vec3<f32>(1.0, 0.85, 0.2), 0.5 + 0.5 * v) * param(P_SUN);
        col = mix(col, sun, min(stripe, 1.0) * smoothstep(0.3, 0.29, r));
    }
    col = col + vec3<f32>(1.0, 0.3, 0.6) * 0.3 * exp(-max(r - 0.3, 0.0) * 6.0) * step(0.0, rd.z);
    return col;
}
