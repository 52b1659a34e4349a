// Sphere tracing with a hit threshold that grows with the pixel footprint, a far plane, a
// step cap, and step relaxation (steps scaled by 1/L for scenes whose field has Lipschitz
// constant L > 1, see the catalog's "lipschitz").

// Extra evaluations after a hit to converge onto the surface.
const REFINE_STEPS: u32 = 4u;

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
    var t_prev = t_start;
    var d_prev = 1e9;
    var i = 0u;
    loop {
        if (i >= max_steps || t > max_dist) {
            break;
        }
        let fp = footprint(t);
        g_detail = fp;
        let d = map(ro + rd * t);
        h.min_ratio = min(h.min_ratio, d / fp);
        if (d < eps_px * fp) {
            // Refine towards d = 0 by secant steps on d(t) through the last two samples
            // (exact for a plane at any angle): where the threshold let the ray stop
            // anywhere within a footprint, this lands it on the surface, so the hit point
            // (and its shading) does not depend on where marching started.
            var ta = t_prev;
            var da = d_prev;
            var tb = t;
            var db = d;
            for (var k = 0u; k < REFINE_STEPS; k = k + 1u) {
                let denom = db - da;
                var tn = tb + db;
                if (abs(denom) > 1e-9 && da > db) {
                    tn = tb - db * (tb - ta) / denom;
                }
                tn = clamp(tn, tb - eps_px * fp, tb + 2.0 * abs(db) + eps_px * fp);
                ta = tb;
                da = db;
                tb = tn;
                db = map(ro + rd * tb);
            }
            h.hit = true;
            h.t = max(tb, t_start);
            return h;
        }
        t_prev = t;
        d_prev = d;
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
    g_detail = 2.0 * h;
    let n = k.xyy * map(p + k.xyy * h)
          + k.yyx * map(p + k.yyx * h)
          + k.yxy * map(p + k.yxy * h)
          + k.xxx * map(p + k.xxx * h);
    return safe_normalize(n, vec3<f32>(0.0, 1.0, 0.0));
}
