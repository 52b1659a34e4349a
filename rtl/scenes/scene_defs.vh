// scene_defs.vh: scene ids and each scene's SDF latency, derived from its blocks.
`ifndef SCENE_DEFS_VH
`define SCENE_DEFS_VH
`include "sdf_defs.vh"
`define SCENE_BOX 0
`define SCENE_CROSSES 1
`define SCENE_BOX_MINUS_SPHERE 2
`define SCENE_SHAPES 3
`define SCENE_MENGER 4
`define SCENE_SIERPINSKI 5
`define MENGER_LEVELS 4
`define SIERP_LEVELS 6
`define SCENE_LAT(s) ( \
    ((s) == `SCENE_BOX) ? `SDF_BOX_LAT : \
    ((s) == `SCENE_CROSSES) ? (`SDF_REPEAT_LAT + `SDF_CROSS_LAT) : \
    ((s) == `SCENE_BOX_MINUS_SPHERE) ? `SDF_OP_LAT(`SDF_BOX_LAT, `SDF_SPHERE_LAT) : \
    ((s) == `SCENE_SHAPES) ? `SDF_OP_LAT(`SDF_OP_LAT(`SDF_BOX_LAT, `SDF_SPHERE_LAT), `SDF_PLANE_LAT) : \
    ((s) == `SCENE_MENGER) ? `SDF_MENGER_LAT : \
    `SDF_SIERP_LAT(`SIERP_LEVELS))
`endif
