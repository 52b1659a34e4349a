// Lighting: soft shadows, ambient occlusion, Blinn-Phong for two lights, emission, distance
// fog, glow from near misses, and reflections up to N bounces blended by reflectivity.

// Pipeline constants: a renderer that knows a feature is off for every frame a pipeline will
// draw (the page's coarse quality levels) compiles it without that code. Same image as the
// Globals switch turning it off; on SwiftShader the march module compiled in 1.4-2.0 s with
// all three off against 2.5-2.7 s (the page's first frame waits for it). Headless keeps the
// defaults, and the Globals switches (shading.x/y/z) decide per frame as before.
override SHADOWS_ON: bool = true;
override AO_ON: bool = true;
override REFLECTIONS_ON: bool = true;

// Soft shadow towards a directional light: penumbra from the smallest d/t ratio along the
// shadow ray (k = softness, larger = harder), with the triangulated estimate that avoids
// banding. Steps are scaled like the primary march, clamped to [0.01, cost.w] (the upper
// clamp keeps penumbra samples close enough together), at most cost.x of them, and
// over-relaxed by relax.y with the primary march's check: a step longer than the plain one
// stands only where the free balls of its two ends overlap, else it is undone at omega 1.
fn soft_shadow(ro: vec3<f32>, rd: vec3<f32>, tmin: f32, tmax: f32, k: f32) -> f32 {
    let scale = globals.march.w;
    let max_step = max(globals.cost.w, 0.01);
    let steps = u32(globals.cost.x);
    let omega_max = max(globals.relax.y, 1.0);
    var omega = omega_max;
    var res = 1.0;
    var t = tmin;
    var prev_d = 1e10;
    var t_prev = tmin;
    var step_prev = 0.0;
    var relaxed = false;
    for (var i = 0u; i < steps; i = i + 1u) {
        let d = map(ro + rd * t);
        if (relaxed && step_prev > (prev_d + d) * scale) {
            // The over-relaxed step left a gap the two free balls do not cover: undo it.
            omega = 1.0;
            relaxed = false;
            step_prev = clamp(prev_d * scale, 0.01, max_step);
            t = t_prev + step_prev;
            continue;
        }
        if (d < 1e-4) {
            return 0.0;
        }
        let y = d * d / (2.0 * prev_d);
        let e = sqrt(max(d * d - y * y, 0.0));
        res = min(res, k * e / max(t - y, 1e-4));
        let plain = clamp(d * scale, 0.01, max_step);
        let step = clamp(omega * d * scale, 0.01, max_step);
        relaxed = step > plain;
        omega = min(omega + OMEGA_RECOVERY, omega_max);
        prev_d = d;
        t_prev = t;
        step_prev = step;
        t = t + step;
        if (t > tmax) {
            break;
        }
    }
    return clamp(res, 0.0, 1.0);
}

// Ambient occlusion from cost.y samples along the normal (0 fully occluded, 1 open). The
// original estimate has 5 taps at h = 0.1, 0.18, .., 0.42 with weights 0.7^(i-1); fewer taps
// spread over the same distances, with weights scaled by 5/taps, estimate the same integral
// (5 taps give exactly the original).
fn ambient_occlusion(p: vec3<f32>, n: vec3<f32>) -> f32 {
    let taps = max(u32(globals.cost.y), 1u);
    let spread = 5.0 / f32(taps);
    var occ = 0.0;
    for (var i = 1u; i <= taps; i = i + 1u) {
        let x = f32(i) * spread;
        let h = 0.02 + 0.08 * x;
        let d = map(p + n * h);
        occ = occ + (h - d) * pow(0.7, x - 1.0) * spread;
    }
    return clamp(1.0 - 2.5 * occ, 0.0, 1.0);
}

fn light_term(p: vec3<f32>, n: vec3<f32>, v: vec3<f32>, m: Material, light: vec4<f32>, color: vec4<f32>, shadows: bool) -> vec3<f32> {
    if (light.w <= 0.0) {
        return vec3<f32>(0.0);
    }
    var l = light.xyz;
    var atten = 1.0;
    let headlight = color.w > 0.5;
    if (headlight) {
        let to_eye = globals.cam_eye.xyz - p;
        let dist = length(to_eye);
        l = safe_normalize(to_eye, n);
        atten = 1.0 / (1.0 + 0.02 * dist * dist);
    }
    let ndl = max(dot(n, l), 0.0);
    if (ndl <= 0.0) {
        return vec3<f32>(0.0);
    }
    var sh = 1.0;
    if (SHADOWS_ON && shadows && !headlight && globals.shading.y > 0.5) {
        g_category = STAT_SHADOW;
        sh = soft_shadow(p + n * 0.01, l, 0.02, 20.0, globals.shading.w);
    }
    let hv = safe_normalize(l + v, n);
    let spec = m.specular * pow(max(dot(n, hv), 0.0), 32.0);
    return color.rgb * light.w * atten * sh * (m.albedo * ndl + vec3<f32>(spec) * ndl);
}

// Direct lighting of one surface point (no reflections).
fn shade_point(p: vec3<f32>, n: vec3<f32>, rd: vec3<f32>, m: Material, shadows: bool, with_ao: bool) -> vec3<f32> {
    var ao = 1.0;
    if (AO_ON && with_ao && globals.shading.z > 0.5) {
        let saved = g_category;
        g_category = STAT_AO;
        ao = ambient_occlusion(p, n);
        g_category = saved;
    }
    let saved = g_category;
    let v = -rd;
    let sky_amb = 0.5 + 0.5 * n.y;
    var col = m.albedo * (0.06 + 0.1 * sky_amb) * ao;
    col = col + light_term(p, n, v, m, globals.light0, globals.light0_color, shadows) * mix(0.5, 1.0, ao);
    col = col + light_term(p, n, v, m, globals.light1, globals.light1_color, shadows) * mix(0.5, 1.0, ao);
    g_category = saved;
    return col + m.emission;
}

// The scene's material with the mood's palette applied to its colours.
fn graded_material(p: vec3<f32>, n: vec3<f32>, fp: f32) -> Material {
    var m = scene_material(p, n, fp);
    m.albedo = grade_color(m.albedo);
    m.emission = grade_color(m.emission);
    return m;
}

fn apply_fog(col: vec3<f32>, t: f32) -> vec3<f32> {
    if (globals.fog.w <= 0.0) {
        return col;
    }
    let f = 1.0 - exp(-globals.fog.w * t);
    return mix(col, globals.fog.rgb, f);
}

// Background seen by a ray that escaped: the scene's sky, graded and pulled half way to the
// mood's fog colour (a bright grey sky would otherwise wash every mood out to a pastel),
// fogged as if at the far plane.
fn background(rd: vec3<f32>) -> vec3<f32> {
    let sky = mix(grade_color(scene_sky(rd)), globals.fog.rgb, 0.5 * globals.grade.w);
    return apply_fog(sky, globals.march.z);
}

// Radiance along a primary ray (rgb) and the primary hit distance (w, -1 for a miss).
fn render_ray(ray: Ray, t_start: f32) -> vec4<f32> {
    let max_steps = u32(globals.march.x);
    let max_dist = globals.march.z;
    g_category = STAT_PRIMARY;
    let h = march_ray(ray.origin, ray.dir, t_start, max_steps, max_dist, 0.0, globals.march.y);
    if (!h.hit) {
        // Glow from near misses: strongest where the ray passed within a few pixels, zero
        // beyond glow.w footprints (compact support, so the cone prepass can cover it).
        let x = clamp(1.0 - max(h.min_ratio, 0.0) / max(globals.glow.w, 1e-3), 0.0, 1.0);
        let g = x * x;
        return vec4<f32>(background(ray.dir) + globals.glow.rgb * g, -1.0);
    }
    if (g_count_rays) {
        count_eval(STAT_HITS);
    }
    var p = ray.origin + ray.dir * h.t;
    let fp = footprint(h.t);
    g_category = STAT_NORMAL;
    var n = calc_normal(p, 0.5 * fp);
    // The marcher stops on the threshold surface, h.d from the surface: step onto it.
    p = p - n * h.d;
    var m = graded_material(p, n, fp);
    var col = apply_fog(shade_point(p, n, ray.dir, m, true, true), h.t);

    // Reflections: each bounce is blended in by the reflectivity of the surface it left.
    var weight = m.reflectivity;
    var rd = ray.dir;
    var travelled = h.t;
    let bounces = select(0u, u32(globals.shading.x), REFLECTIONS_ON);
    var acc = col;
    var throughput = 1.0;
    // A bounce is traced only off a surface that reflects more than globals.reflect.x, with
    // a cap of reflect.y steps and a hit threshold reflect.z times the primary one (its
    // colour is blended in at the reflectivity, so its error shows that much less).
    let refl_steps = max(u32(globals.reflect.y), 1u);
    let refl_eps = globals.march.y * max(globals.reflect.z, 1.0);
    // The aa pass's extra samples (g_count_rays false) also skip surfaces reflecting at most
    // reflect.w: a sample is 1/N of its pixel and the bounce its reflectivity of that, while
    // the bounce's march costs about as much as the primary ray's (menger: 26 of 59
    // evaluations per pixel at reflectivity 0.08).
    var least = max(globals.reflect.x, 0.01);
    if (!g_count_rays) {
        least = max(least, globals.reflect.w);
    }
    for (var b = 0u; b < bounces; b = b + 1u) {
        if (weight <= least) {
            break;
        }
        g_category = STAT_REFLECTION;
        rd = reflect(rd, n);
        // Start clear of the reflection's own threshold (twice it), so it cannot hit where it starts.
        let start = p + n * (2.0 * refl_eps * fp + 1e-3);
        let rh = march_ray(start, rd, 0.0, refl_steps, max_dist, travelled, refl_eps);
        var rc: vec3<f32>;
        if (rh.hit) {
            p = start + rd * rh.t;
            travelled = travelled + rh.t;
            let rfp = footprint(travelled);
            n = calc_normal(p, 0.5 * rfp);
            p = p - n * rh.d;
            let rm = graded_material(p, n, rfp);
            rc = apply_fog(shade_point(p, n, rd, rm, false, globals.cost.z > 0.5), travelled);
            acc = mix(acc, rc, throughput * weight);
            throughput = throughput * weight;
            weight = rm.reflectivity;
        } else {
            rc = background(rd);
            acc = mix(acc, rc, throughput * weight);
            break;
        }
    }
    return vec4<f32>(acc, h.t);
}
