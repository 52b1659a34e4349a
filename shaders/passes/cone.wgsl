// Cone prepass: one cone per tile of K x K pixels (K = globals.cone.x). The cone's axis is
// the ray through the tile centre; its half-angle covers the tile's corners. A ray of the
// tile at distance t along itself lies within t*s of the axis point at the same t (s = the
// tangent-plane radius of the tile, an upper bound of the angle), so the empty ball of radius
// d around the axis point covers every ray of the tile over [t - a, t + a] when
// a + (t + a) s <= d: stepping by a = (d - t s) / (1 + s) backs off by the cone radius at each
// step and keeps [0, t] empty for every pixel of the tile. The radius is widened by the
// hit threshold and the glow reach (see below). Marching stops when d falls below
// stop_factor * radius; the stored start distance is conservative. An escaped cone stores
// the far plane (every ray of the tile escapes too), never 0.

@group(0) @binding(1) var<storage, read_write> cone_out: array<f32>;

@compute @workgroup_size(8, 8, 1)
fn cone_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) li: u32) {
    let tile = max(u32(globals.cone.x), 1u);
    let w = u32(globals.resolution.x);
    let h = u32(globals.resolution.y);
    let tiles_x = (w + tile - 1u) / tile;
    let tiles_y = (h + tile - 1u) / tile;
    if (gid.x < tiles_x && gid.y < tiles_y) {
        g_category = STAT_CONE;
        let x0 = f32(gid.x * tile);
        let y0 = f32(gid.y * tile);
        let x1 = f32(min((gid.x + 1u) * tile, w));
        let y1 = f32(min((gid.y + 1u) * tile, h));
        let centre = vec2<f32>(0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let half_extent = 0.5 * max(x1 - x0, y1 - y0);
        // The cone also covers every ray's hit threshold and glow reach (both in pixel
        // footprints, which grow linearly with t like the cone): inside the cone no ray can
        // hit or pick up glow, so starting there changes nothing but the step count.
        var reach = globals.march.y;
        if (dot(globals.glow.rgb, vec3<f32>(1.0)) > 0.0) {
            reach = reach + globals.glow.w;
        }
        let s = globals.cam_up.w * (half_extent * 1.41421356 + reach);
        let ray = camera_ray(centre);
        let max_dist = globals.march.z;
        let step_scale = globals.march.w;
        let stop = globals.cone.w;
        // Over-relaxed by relax.z with the same check as the rays: the ball at t empties
        // [t - a, t + a] for the whole tile, so a step of omega * a stands only where that
        // reaches back to the end of the previous ball, t_prev + a_prev; otherwise the plain
        // step is taken from t_prev. The last step before the far plane is never relaxed.
        let omega_max = max(globals.relax.z, 1.0);
        var omega = omega_max;
        var t = 0.0;
        var t_prev = 0.0;
        var a_prev = 0.0;
        var relaxed = false;
        for (var i = 0u; i < u32(globals.cone.z); i = i + 1u) {
            let r = t * s;
            g_detail = footprint(t);
            let d = map(ray.origin + ray.dir * t) * step_scale;
            let a = (d - r) / (1.0 + s);
            if (relaxed && t - a > t_prev + a_prev) {
                omega = 1.0;
                relaxed = false;
                t = t_prev + a_prev;
                continue;
            }
            relaxed = false;   // [0, t + a] is verified
            if (d < stop * r + 1e-4) {
                break;
            }
            var step = omega * a;
            if (t + step > max_dist) {
                step = a;
            }
            relaxed = step > a;
            omega = min(omega + OMEGA_RECOVERY, omega_max);
            t_prev = t;
            a_prev = a;
            t = t + step;
            if (t > max_dist) {
                t = max_dist;
                break;
            }
        }
        if (relaxed) {
            // Out of steps right after an unverified step: fall back to the verified end.
            t = t_prev + a_prev;
        }
        cone_out[gid.y * tiles_x + gid.x] = max(t, 0.0);
    }
    flush_counts(li);
}
