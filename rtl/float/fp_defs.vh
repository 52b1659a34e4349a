// fp_defs.vh: the float format and every block latency, in one place.
// The format is 1 sign bit, 8 exponent bits (bias 127) and FP_FRAC fraction bits
// (18 by default: the source's 1.8.18). Override FP_FRAC at build time (+define+FP_FRAC=14)
// for the fidelity sweep. Latencies of composite blocks are derived here from their parts,
// never typed by hand at the point of use.
`ifndef FP_DEFS_VH
`define FP_DEFS_VH
`ifndef FP_FRAC
`define FP_FRAC 18
`endif
`define FP_W (9 + `FP_FRAC)
// primitive latencies (cycles from i_valid to o_valid)
`define FP_ADD_LAT 2
`define FP_MUL_LAT 1
`define FP_CVT_LAT 1
`define FP_WRAP_LAT 1
`define FP_CMP_LAT 0
`define FP_RSQRT_LAT (3 * `FP_MUL_LAT + `FP_ADD_LAT)
// vector blocks
`define V_ADD_LAT `FP_ADD_LAT
`define V_SCALE_LAT `FP_MUL_LAT
`define V_DOT_LAT (`FP_MUL_LAT + 2 * `FP_ADD_LAT)
`define V_LEN_LAT (`V_DOT_LAT + `FP_RSQRT_LAT + `FP_MUL_LAT)
`define V_NORM_LAT (`V_DOT_LAT + `FP_RSQRT_LAT + `FP_MUL_LAT)
`define V_MAT_LAT `V_DOT_LAT
`define MAX2(a, b) (((a) > (b)) ? (a) : (b))
`endif
