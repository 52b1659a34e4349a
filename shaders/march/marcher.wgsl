// Sphere tracing with a hit threshold that grows with the pixel footprint, a far plane, a
// step cap, and step relaxation (steps scaled by 1/L for scenes whose field has Lipschitz
// constant L > 1, see the catalog's "lipschitz").
//
// A ray hits where it first comes within the threshold eps * footprint(t) of a surface. The
// marcher traces that threshold surface, g(t) = d(t) - eps * footprint(t), rather than d = 0:
// every step is bounded by g, so no step jumps over a place where the ray enters the
// threshold (plain sphere tracing only checks the threshold at its samples, and which
// samples a ray takes depends on where it started). Once g is below HIT_TOL_PX footprints,
// regula falsi on g finds the crossing itself. The hit is thus the first crossing up to a
// tolerance far below the threshold, whichever conservative start the ray had (measured:
// docs/render.md, "Why cone on and off differed").
//
// Steps are over-relaxed (Keinert et al.'s check: an over-relaxed step stands only if the
// free balls of its two ends overlap, so the segment stays verified).

// Marching stops when g falls below this many pixel footprints (then refinement starts).
const HIT_TOL_PX: f32 = 0.1;
// Evaluations after that to converge onto the crossing of g (Illinois; converged to f32
// precision on most hits, so the hit no longer depends on the bracket it started from).
const REFINE_STEPS: u32 = 6u;
// Refinement ends early once |g| is below this many footprints at a point inside a bracket.
const CONVERGED_PX: f32 = 1e-5;
// Over-relaxed steps (omega * g, omega = globals.relax.x, 1 = plain steps), checked: if the
// free balls of two samples do not overlap the step is undone and omega drops to 1, then
// recovers by OMEGA_RECOVERY per step (a ray that once passed close to an edge still
// over-relaxes later, e.g. skimming a far floor). Shadow rays and the cone use the same rule
// with their own omega (relax.y, relax.z).
const OMEGA_RECOVERY: f32 = 0.05;
// A ray may take this many times max steps in all, counting samples far from surfaces.
const FAR_STEPS_FACTOR: u32 = 2u;

struct Hit {
    t: f32,          // distance along the ray of the hit (or where marching stopped)
    hit: bool,
    d: f32,          // the field at the hit (about eps footprints: the lighting projects
                     // the hit point onto the surface along the normal)
    min_ratio: f32,  // smallest d / footprint(t) seen (near misses -> glow)
}

// The threshold-surface field along a ray.
fn threshold_gap(d: f32, t: f32, eps_px: f32) -> f32 {
    return d - eps_px * footprint(t);
}

// `path0` is the length of the path before `ro` (0 for a primary ray; for a reflection the
// distance the primary ray travelled), so the threshold follows the pixel's footprint.
// `eps_px` is the hit threshold in pixel footprints (globals.march.y for primary rays;
// reflections may use a coarser one, globals.reflect.z times that).
fn march_ray(ro: vec3<f32>, rd: vec3<f32>, t_start: f32, max_steps: u32, max_dist: f32, path0: f32, eps_px: f32) -> Hit {
    // g has Lipschitz constant L + eps * pixel angle along the ray, so a step of
    // g / (L + eps * pixel angle) never crosses g = 0.
    let step_scale = globals.march.w / (1.0 + eps_px * globals.cam_up.w * globals.march.w);
    var h: Hit;
    h.t = t_start;
    h.hit = false;
    h.d = 0.0;
    h.min_ratio = 1e9;
    var t = t_start;
    var t_prev = t_start;
    var g_prev = 1e9;
    var step_prev = 0.0;
    let omega_max = max(globals.relax.x, 1.0);
    var omega = omega_max;
    // The step cap counts only samples near a surface, where the threshold marcher's steps
    // shrink: g below the glow reach (at least 1 footprint), i.e. d within the cone's reach
    // (hit + glow footprints). Along every ray, the segment the cone prepass skips keeps d
    // at least that far from any surface, so the near count, and with it where a ray that
    // runs out of steps stops, is the same with the prepass on or off (counting all samples
    // let a cone-on ray skimming a far floor go further). Far samples are capped too, at
    // FAR_STEPS_FACTOR times as many in all, so no ray marches for ever.
    var near_px = 1.0;
    if (dot(globals.glow.rgb, vec3<f32>(1.0)) > 0.0) {
        near_px = max(globals.glow.w, 1.0);
    }
    let all_steps = FAR_STEPS_FACTOR * max_steps;
    var i = 0u;      // all evaluations
    var near = 0u;   // evaluations near a surface (what max_steps caps)
    loop {
        if (near >= max_steps || i >= all_steps || t > max_dist) {
            break;
        }
        let fp = footprint(path0 + t);
        g_detail = fp;
        let d = map(ro + rd * t);
        i = i + 1u;
        h.min_ratio = min(h.min_ratio, d / fp);
        let g = d - eps_px * fp;
        if (g < near_px * fp) {
            near = near + 1u;
        }
        if (omega > 1.0 && step_prev > (g_prev + max(g, 0.0)) * step_scale) {
            // The over-relaxed step left a gap not covered by the two free balls: undo it.
            omega = 1.0;
            step_prev = g_prev * step_scale;
            t = t_prev + step_prev;
            continue;
        }
        if (g < 0.0 && !(t_prev < t)) {
            // Started inside the threshold (a camera at a surface): a hit where it stands.
            h.hit = true;
            h.t = t;
            h.d = max(d, 0.0);
            return h;
        }
        if (g < HIT_TOL_PX * fp && g_prev > g) {
            // Close to the threshold and approaching it. A hit needs a sample with g < 0
            // (the ray entered the threshold); a secant probe aimed just past the crossing
            // finds one for a surface, while a ray that grazes an edge without entering
            // gets g >= 0 and marches on. [lo, ...) is known free of crossings.
            var lo = t;
            var g_lo = g;
            var tp = t_prev;
            var gp = g_prev;
            var hi = -1.0;
            var g_hi = 0.0;
            if (g < 0.0) {
                // Only where the field breaks its declared bound: bracket with the sample before.
                hi = t;
                g_hi = g;
                lo = t_prev;
                g_lo = g_prev;
            }
            var side = 0;
            var probes = 0u;
            loop {
                if (probes >= REFINE_STEPS || near >= max_steps || i >= all_steps) {
                    break;
                }
                let safe = lo + max(g_lo, 0.0) * step_scale;
                var tn: f32;
                if (hi >= 0.0) {
                    tn = clamp(lo + g_lo * (hi - lo) / (g_lo - g_hi), lo, hi);
                } else {
                    if (!(gp > g_lo)) {
                        break;   // moving away: a graze, no crossing here
                    }
                    // Secant root of g - target (target = -HIT_TOL_PX/2 footprints).
                    let aim = -0.5 * HIT_TOL_PX * footprint(path0 + lo);
                    tn = lo + (g_lo - aim) * (lo - tp) / (gp - g_lo);
                    // No further than where the probe's own free ball can still join the
                    // known-free segment (plus a little to reach past a crossing), so a
                    // probe on a ray that skims a surface is not wasted.
                    tn = clamp(tn, safe, lo + 1.9 * g_lo * step_scale + 2.0 * HIT_TOL_PX * footprint(path0 + lo));
                }
                g_detail = footprint(path0 + tn);
                let dn = map(ro + rd * tn);
                i = i + 1u;
                near = near + 1u;
                probes = probes + 1u;
                let gn = threshold_gap(dn, path0 + tn, eps_px);
                h.min_ratio = min(h.min_ratio, dn / footprint(path0 + tn));
                if (abs(gn) < CONVERGED_PX * footprint(path0 + tn) && hi >= 0.0) {
                    // Converged onto the crossing (a bracket exists): stop here.
                    h.hit = true;
                    h.t = tn;
                    h.d = max(dn, 0.0);
                    return h;
                }
                if (gn < 0.0) {
                    hi = tn;
                    g_hi = gn;
                    if (side == -1) {
                        g_lo = 0.5 * g_lo;
                    }
                    side = -1;
                } else if (hi >= 0.0 || tn - gn * step_scale <= safe) {
                    // Before a bracket exists: the probe's free ball joins the free segment,
                    // so [lo, tn] is free. Inside a bracket [lo, hi] (g(lo) > 0 > g(hi), lo
                    // within 0.1 footprints of the threshold and hi a probe at most about
                    // 0.4 footprints further, unless the field broke its declared bound and
                    // the bracket is the last step) g(tn) > 0 moves lo to tn without that
                    // proof: at oblique incidence the balls rarely overlap, and stopping
                    // there left the hit at a regula falsi estimate that depended on the
                    // bracket, i.e. on where the ray started. Skipped could only be an entry
                    // and exit of the threshold both inside the bracket, a sub-footprint
                    // sliver; the hit still moves by less than the bracket.
                    tp = lo;
                    gp = g_lo;
                    lo = tn;
                    g_lo = gn;
                    if (side == 1) {
                        g_hi = 0.5 * g_hi;
                    }
                    side = 1;
                } else {
                    break;   // probe beyond the known-free segment: nothing learnt
                }
            }
            if (hi >= 0.0) {
                h.hit = true;
                h.t = clamp(lo + g_lo * (hi - lo) / (g_lo - g_hi), lo, hi);
                // On the threshold surface d = eps * footprint: the lighting moves the hit
                // point that far along the normal onto the surface.
                h.d = eps_px * footprint(path0 + h.t);
                return h;
            }
            t_prev = lo;
            g_prev = g_lo;
            step_prev = max(g_lo, 0.0) * step_scale;
            t = lo + step_prev;
            if (t - lo < 1e-3 * HIT_TOL_PX * footprint(path0 + lo)) {
                t = lo + 1e-3 * HIT_TOL_PX * footprint(path0 + lo);
            }
            continue;
        }
        t_prev = t;
        g_prev = g;
        step_prev = omega * g * step_scale;
        omega = min(omega + OMEGA_RECOVERY, omega_max);
        t = t + step_prev;
    }
    h.t = min(t, max_dist);
    if (t > max_dist && path0 == 0.0 && dot(globals.glow.rgb, vec3<f32>(1.0)) > 0.0) {
        // Left through the far plane. A ray that descends towards a floor has d / footprint
        // falling all the way to the far plane, so its sampled minimum (the glow) would be
        // that of its last sample, whose place depends on where the ray started. Sample the
        // far end itself, where the last free ball (field Lipschitz constant L = 1 / step
        // scale) leaves glow possible there.
        let fp_end = footprint(max_dist);
        let d_last = g_prev + eps_px * footprint(path0 + t_prev);
        if (d_last - (max_dist - t_prev) / globals.march.w < globals.glow.w * fp_end) {
            g_detail = fp_end;
            h.min_ratio = min(h.min_ratio, map(ro + rd * max_dist) / fp_end);
        }
    }
    if ((near >= max_steps || i >= all_steps) && t <= max_dist) {
        // Out of steps (grazing rays): count primary rays; call it a hit only when close.
        if (path0 == 0.0 && g_count_rays) {
            count_eval(STAT_EXHAUSTED);
        }
        let d = map(ro + rd * t);
        h.hit = d < 4.0 * eps_px * footprint(path0 + t);
        h.d = max(d, 0.0);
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
