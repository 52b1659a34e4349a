`default_nettype none
`include "sdf_defs.vh"
// sdf_combine: the boolean operators on two child distances, OP = `SDF_OP_UNION min(a, b),
// `SDF_OP_INTERSECTION max(a, b), `SDF_OP_DIFFERENCE max(a, -b) (a with b cut out). The
// children's latencies are parameters; the faster child is delayed to meet the slower one,
// so both distances belong to the same point. Latency `SDF_OP_LAT(LAT_A, LAT_B). Keeps the
// Lipschitz bound of its children.
module sdf_combine #(
    parameter integer OP = `SDF_OP_UNION,  // which operator (see above)
    parameter integer LAT_A = 0,           // latency of the block producing i_a
    parameter integer LAT_B = 0            // latency of the block producing i_b
) (
    input  wire             clk,      // clock
    input  wire             i_valid,  // valid of the slower child
    input  wire [`FP_W-1:0] i_a,      // distance a, LAT_A cycles after the point
    input  wire [`FP_W-1:0] i_b,      // distance b, LAT_B cycles after the point
    output wire             o_valid,  // o_d valid (same cycle as the slower child)
    output wire [`FP_W-1:0] o_d       // combined distance
);
  localparam integer W = `FP_W;
  localparam integer LAT = `SDF_OP_LAT(LAT_A, LAT_B);
  wire [W-1:0] a_d, b_d, lo, hi;
  delay #(.WIDTH(W), .N(LAT - LAT_A)) u_da (.clk(clk), .d(i_a), .q(a_d));
  delay #(.WIDTH(W), .N(LAT - LAT_B)) u_db (.clk(clk), .d(i_b), .q(b_d));
  // difference negates b (flip the sign bit) and takes the max
  wire [W-1:0] b_op = (OP == `SDF_OP_DIFFERENCE) ? {~b_d[W-1], b_d[W-2:0]} : b_d;
  fp_cmp u (.i_a(a_d), .i_b(b_op), .o_lt(), .o_min(lo), .o_max(hi));
  assign o_d = (OP == `SDF_OP_UNION) ? lo : hi;
  assign o_valid = i_valid;
endmodule
