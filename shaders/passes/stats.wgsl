// Per-pass SDF evaluation counters: each invocation adds its private counts to workgroup
// atomics, then one invocation per workgroup adds those to the stats buffer (binding 2).
@group(0) @binding(2) var<storage, read_write> stats: array<atomic<u32>, 8>;

var<workgroup> wg_counts: array<atomic<u32>, 8>;

// This invocation's counts, by category (STAT_*: march/map.wgsl).
var<private> g_counts: array<u32, 8>;

fn count_eval(category: u32) {
    g_counts[category] += 1u;
}

// Must be reached by every invocation of the workgroup (it contains a barrier).
fn flush_counts(local_index: u32) {
    for (var i = 0u; i < STAT_COUNT; i = i + 1u) {
        if (g_counts[i] != 0u) {
            atomicAdd(&wg_counts[i], g_counts[i]);
        }
    }
    workgroupBarrier();
    if (local_index == 0u) {
        for (var i = 0u; i < STAT_COUNT; i = i + 1u) {
            let v = atomicLoad(&wg_counts[i]);
            if (v != 0u) {
                atomicAdd(&stats[i], v);
            }
        }
    }
}
