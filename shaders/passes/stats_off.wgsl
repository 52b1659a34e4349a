// The counters of passes/stats.wgsl, switched off: the same functions, doing nothing. The
// page composes its passes with this file in place of stats.wgsl (manifest `stats_off`),
// since nothing on the page reads the counts. On a software adapter the counting is not
// free: SwiftShader runs a shader that holds a workgroup barrier as coroutines, and the
// counts' barrier and atomics cost the page's 115x65 frame about 45 of its 130 ms
// (scripts/screenshots/page_rate.mjs, metaballs at the lowest level).
// The stats binding stays declared, so the module's bindings are the manifest's.
@group(0) @binding(2) var<storage, read_write> stats: array<atomic<u32>, 8>;

fn count_eval(category: u32) {}

fn flush_counts(local_index: u32) {}
