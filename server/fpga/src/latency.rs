//! Pipeline latencies of the RTL (`rtl/float/fp_defs.vh`, `rtl/sdf/sdf_defs.vh`,
//! `rtl/scenes/scene_defs.vh`, generated from `rtl/scenes/scenes.json`, whose `rtl_latency`
//! column [`scene`] models), needed to model the ring's cycle count. The harness reports
//! the RTL's own trip length (`o_trip`) and `tests/integration/fpga/model.rs` checks the two agree.

use super::sdf::FpgaScene;

pub const ADD: u32 = 2;
pub const MUL: u32 = 1;
pub const CVT: u32 = 1;
pub const WRAP: u32 = 1;
pub const RSQRT: u32 = 3 * MUL + ADD;
pub const DOT: u32 = MUL + 2 * ADD;
pub const LEN: u32 = DOT + RSQRT + MUL;
pub const NORM: u32 = DOT + RSQRT + MUL;
pub const MAT: u32 = DOT;
pub const SPHERE: u32 = LEN + ADD;
pub const BOX: u32 = ADD + LEN + ADD;
pub const PLANE: u32 = ADD;
pub const CROSS: u32 = ADD;
pub const MENGER: u32 = max(BOX, 2 * MUL + WRAP + ADD);
pub const SIERP_LEVEL: u32 = 4 * ADD;
pub const RAYGEN: u32 = CVT + NORM + MAT;

const fn max(a: u32, b: u32) -> u32 {
    if a > b {
        a
    } else {
        b
    }
}

/// Latency of a scene's SDF.
pub fn scene(s: FpgaScene) -> u32 {
    match s {
        FpgaScene::Box => BOX,
        FpgaScene::Crosses => WRAP + CROSS,
        FpgaScene::BoxMinusSphere => max(BOX, SPHERE),
        FpgaScene::Shapes => max(max(BOX, SPHERE), PLANE),
        FpgaScene::Menger => MENGER,
        FpgaScene::Sierpinski => s.levels().expect("scenes.json gives sierpinski its levels") * SIERP_LEVEL + LEN + ADD,
    }
}

/// One marching core: SDF, then the step (multiply and add).
pub fn core(s: FpgaScene) -> u32 {
    scene(s) + MUL + ADD
}

/// Cycles of one trip round the ring: head register, ray generator, the cores.
pub fn trip(s: FpgaScene, cores: u32) -> u32 {
    1 + RAYGEN + cores * core(s)
}
