// sdf_defs.vh: latency of every SDF block, derived from the float and vector latencies.
// Combining blocks (union, intersection, difference) take their children's latencies as
// parameters and delay the faster child; the scene latencies in scenes/scene_defs.vh are
// built from these.
`ifndef SDF_DEFS_VH
`define SDF_DEFS_VH
`include "fp_defs.vh"
`define SDF_SPHERE_LAT (`V_LEN_LAT + `FP_ADD_LAT)
`define SDF_BOX_LAT (`FP_ADD_LAT + `V_LEN_LAT + `FP_ADD_LAT)
`define SDF_PLANE_LAT `FP_ADD_LAT
`define SDF_CROSS_LAT `FP_ADD_LAT
`define SDF_REPEAT_LAT `FP_WRAP_LAT
`define SDF_OP_LAT(a, b) `MAX2(a, b)
// sdf_combine operators
`define SDF_OP_UNION 0
`define SDF_OP_INTERSECTION 1
`define SDF_OP_DIFFERENCE 2
// one Menger level: scale, wrap, cross distance, divide by the scale
`define SDF_MENGER_LEVEL_LAT (`FP_MUL_LAT + `FP_WRAP_LAT + `FP_ADD_LAT + `FP_MUL_LAT)
`define SDF_MENGER_LAT `MAX2(`SDF_BOX_LAT, `SDF_MENGER_LEVEL_LAT)
// one Sierpinski level: three folds and a scale-and-offset, each one add deep
`define SDF_SIERP_LEVEL_LAT (4 * `FP_ADD_LAT)
`define SDF_SIERP_LAT(levels) ((levels) * `SDF_SIERP_LEVEL_LAT + `V_LEN_LAT + `FP_ADD_LAT)
`endif
