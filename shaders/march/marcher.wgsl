// Sphere tracing with a hit threshold that grows with the pixel footprint, a far plane, a
// step cap, and step relaxation (steps scaled by 1/L for scenes whose field has Lipschitz
// constant L > 1, see the catalog's "lipschitz").

struct Hit {
    t: f32,          // distance along the ray of the hit (or where marching stopped)
    hit: bool,
    min_ratio: f32,  // smallest d / footprint(t) seen (near misses -> glow)
}

fn march_ray(ro: vec3<f32>, rd: vec3<f32>, t_start: f32, max_steps: u32, max_dist: f32) -> Hit {
    let eps_px = globals.march.y;
    let step_scale = globals.march.w;
    var h: Hit;
    h.t = t_start;
    h.hit = false;
    h.min_ratio = 1e9;
    var t = t_start;
    var i = 0u;
    loop {
        if (i >= max_steps || t > max_dist) {
            break;
        }
        let d = map(ro + rd * t);
        let fp = footprint(t);
        h.min_ratio = min(h.min_ratio, d / fp);
        if (d < eps_px * fp) {
            h.hit = true;
            h.t = t;
            return h;
        }
        t = t + d * step_scale;
        i = i + 1u;
    }
    h.t = min(t, max_dist);
    if (i >= max_steps && t <= max_dist) {
        // Out of steps (grazing rays): count it; call it a hit only when it is close.
        g_counts[STAT_EXHAUSTED] += 1u;
        let d = map(ro + rd * t);
        h.hit = d < 4.0 * eps_px * footprint(t);
    }
    return h;
}

// Normal by a central stencil with 4 evaluations at the vertices of a regular tetrahedron
// around p (offsets (+,-,-), (-,-,+), (-,+,-), (+,+,+)). The offsets sum to zero, so like the
// 6-tap central difference the first-order error cancels (error O(h^2)) for 2/3 of the
// evaluations. h follows the pixel footprint so fractal normals do not alias.
fn calc_normal(p: vec3<f32>, h: f32) -> vec3<f32> {
    let k = vec2<f32>(1.0, -1.0);
    let n = k.xyy * map(p + k.xyy * h)
          + k.yyx * map(p + k.yyx * h)
          + k.yxy * map(p + k.yxy * h)
          + k.xxx * map(p + k.xxx * h);
    return safe_normalize(n, vec3<f32>(0.0, 1.0, 0.0));
}
