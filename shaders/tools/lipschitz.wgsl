// Lipschitz probe (tests only): samples random point pairs in a box around the scene and
// records the largest |f(a) - f(b)| / |a - b| seen (as the bits of a positive f32, which
// order like u32), plus the number of non-finite distances.

struct Probe {
    centre: vec4<f32>,   // xyz box centre, w box half-size
    config: vec4<f32>,   // x pair separation, y seed, z pairs per invocation
}

@group(0) @binding(1) var<storage, read_write> probe_out: array<atomic<u32>, 4>;
@group(0) @binding(2) var<uniform> probe: Probe;

fn rand01(state: ptr<function, u32>) -> f32 {
    *state = hash_u32(*state);
    return f32(*state >> 8u) * (1.0 / 16777216.0);
}

@compute @workgroup_size(64, 1, 1)
fn lipschitz_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    var state = hash_u32(gid.x * 9781u + u32(probe.config.y) * 6271u + 1u);
    var best = 0.0;
    var bad = 0u;
    let n = u32(probe.config.z);
    for (var i = 0u; i < n; i = i + 1u) {
        let a = probe.centre.xyz + (vec3<f32>(rand01(&state), rand01(&state), rand01(&state)) * 2.0 - 1.0) * probe.centre.w;
        let z = rand01(&state) * 2.0 - 1.0;
        let phi = rand01(&state) * TAU;
        let rxy = sqrt(max(1.0 - z * z, 0.0));
        let dir = vec3<f32>(rxy * cos(phi), rxy * sin(phi), z);
        let b = a + dir * probe.config.x;
        let fa = scene_sdf(a);
        let fb = scene_sdf(b);
        if (!(abs(fa) < 1e30) || !(abs(fb) < 1e30)) {
            bad = bad + 1u;
            continue;
        }
        best = max(best, abs(fa - fb) / length(b - a));
    }
    atomicMax(&probe_out[0], bitcast<u32>(best));
    atomicAdd(&probe_out[1], bad);
    atomicAdd(&probe_out[2], n);
}
