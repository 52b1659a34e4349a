`default_nettype none
`include "sdf_defs.vh"
// cross_dist: min(max(|x|,|y|), max(|y|,|z|), max(|z|,|x|)), combinational (latency 0).
// Shared by the infinite cross and the Menger sponge levels.
module cross_dist (
    input  wire [3*`FP_W-1:0] i_p,  // point {x, y, z}
    output wire [`FP_W-1:0]   o_d   // Chebyshev distance to the nearest axis
);
  localparam integer W = `FP_W;
  /* verilator lint_off UNUSEDSIGNAL */
  wire [W-1:0] x = i_p[2*W+:W], y = i_p[W+:W], z = i_p[0+:W];  // signs dropped
  /* verilator lint_on UNUSEDSIGNAL */
  wire [W-1:0] ax = {1'b0, x[W-2:0]}, ay = {1'b0, y[W-2:0]}, az = {1'b0, z[W-2:0]};
  wire [W-1:0] mxy, myz, mzx, m1;
  fp_cmp u0 (.i_a(ax), .i_b(ay), .o_lt(), .o_min(), .o_max(mxy));
  fp_cmp u1 (.i_a(ay), .i_b(az), .o_lt(), .o_min(), .o_max(myz));
  fp_cmp u2 (.i_a(az), .i_b(ax), .o_lt(), .o_min(), .o_max(mzx));
  fp_cmp u3 (.i_a(mxy), .i_b(myz), .o_lt(), .o_min(m1), .o_max());
  fp_cmp u4 (.i_a(m1), .i_b(mzx), .o_lt(), .o_min(o_d), .o_max());
endmodule
