// march_state.vh: layout of the state word that travels with each pixel through the ray
// generator and the marching cores (one bus, so one delay line keeps it together).
//   {valid, fresh, status[1:0], iter[15:0], x[9:0], y[9:0], dir{x,y,z}, pos{x,y,z}, depth}
`ifndef MARCH_STATE_VH
`define MARCH_STATE_VH
`include "fp_defs.vh"
`define ST_W (40 + 7 * `FP_W)
`define ST_DEPTH 0 +: `FP_W
`define ST_POS `FP_W +: 3 * `FP_W
`define ST_DIR 4 * `FP_W +: 3 * `FP_W
`define ST_Y 7 * `FP_W +: 10
`define ST_X 7 * `FP_W + 10 +: 10
`define ST_ITER 7 * `FP_W + 20 +: 16
`define ST_STATUS 7 * `FP_W + 36 +: 2
`define ST_FRESH 7 * `FP_W + 38
`define ST_VALID 7 * `FP_W + 39
// status values
`define S_ACTIVE 2'd0
`define S_HIT 2'd1
`define S_MISS 2'd2
`define S_CAP 2'd3
`endif
