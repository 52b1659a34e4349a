// Spectrum bars: the 64 bands as an 8 x 8 city of bars on a reflective floor, bar height
// 0.1 + gain * band. Neighbouring bars differ in height, so the own cell is not enough:
// the field takes the own cell and the three neighbours towards the point, and caps the
// result by a lower bound of the distance to the cells it did not look at. With that cap
// the field keeps Lipschitz 1.

const P_GAIN: u32 = 0u;
const P_GLOW: u32 = 1u;
const P_SWAY: u32 = 2u;

const BAR_CELL: f32 = 1.0;
const BAR_HALF: f32 = 0.36;

fn bar_height(cell: vec2<f32>) -> f32 {
    let c = clamp(cell + vec2<f32>(4.0), vec2<f32>(0.0), vec2<f32>(7.0));
    let i = u32(c.y) * 8u + u32(c.x);
    return 0.1 + param(P_GAIN) * band(i);
}

fn bar_at(p: vec3<f32>, cell: vec2<f32>) -> f32 {
    let centre = (cell + vec2<f32>(0.5)) * BAR_CELL;
    let h = bar_height(cell);
    return sdBox(vec3<f32>(p.x - centre.x, p.y - 0.5 * h, p.z - centre.y), vec3<f32>(BAR_HALF, 0.5 * h, BAR_HALF));
}

// x: distance to the bars, y: band index of the nearest bar.
fn bars(p: vec3<f32>) -> vec2<f32> {
    let fc = clamp(floor(p.xz / BAR_CELL), vec2<f32>(-4.0), vec2<f32>(3.0));
    let local = p.xz - (fc + vec2<f32>(0.5)) * BAR_CELL;
    let step_dir = select(vec2<f32>(-1.0), vec2<f32>(1.0), local >= vec2<f32>(0.0));
    var best = 1e10;
    var best_cell = fc;
    for (var k = 0u; k < 4u; k = k + 1u) {
        let o = vec2<f32>(f32(k & 1u), f32(k >> 1u)) * step_dir;
        let c = clamp(fc + o, vec2<f32>(-4.0), vec2<f32>(3.0));
        let d = bar_at(p, c);
        if (d < best) {
            best = d;
            best_cell = c;
        }
    }
    // Cells not evaluated: along an axis, the cell on the far side starts |local| + cell -
    // half-width away, two cells on (only inside the grid) 2 cell - half-width - |local|.
    let lo = abs(local);
    var cap = lo + vec2<f32>(BAR_CELL - BAR_HALF);
    let inside = abs(p.xz) < vec2<f32>(4.0 * BAR_CELL);
    cap = select(cap, min(cap, vec2<f32>(2.0 * BAR_CELL - BAR_HALF) - lo), inside);
    best = min(best, min(cap.x, cap.y));
    let c8 = best_cell + vec2<f32>(4.0);
    return vec2<f32>(best, c8.y * 8.0 + c8.x);
}

fn scene_sdf(p0: vec3<f32>) -> f32 {
    let p = pRotateY(p0, param(P_SWAY));
    return min(bars(p).x, p.y);
}

fn scene_material(p0: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    let p = pRotateY(p0, param(P_SWAY));
    let b = bars(p);
    if (b.x < p.y) {
        let c = palette(b.y / 64.0, vec3<f32>(0.5), vec3<f32>(0.5), vec3<f32>(1.0), vec3<f32>(0.0, 0.33, 0.67));
        let i = u32(b.y);
        let top = smoothstep(0.6, 1.0, n.y);
        return material(c, 0.15, c * (0.2 + top) * band(i) * param(P_GLOW), 0.6);
    }
    return material(vec3<f32>(0.06, 0.06, 0.08), 0.5, vec3<f32>(0.0), 0.5);
}

fn scene_sky(rd: vec3<f32>) -> vec3<f32> {
    return mix(vec3<f32>(0.06, 0.05, 0.1), vec3<f32>(0.01, 0.01, 0.03), clamp(rd.y, 0.0, 1.0));
}
