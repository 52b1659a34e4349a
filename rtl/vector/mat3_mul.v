`default_nettype none
`include "fp_defs.vh"
// mat3_mul: M * v for a 3x3 matrix given as rows {r0, r1, r2}, each {x, y, z}.
// Latency `V_MAT_LAT (one dot product per row, all in parallel).
module mat3_mul (
    input  wire               clk,      // clock
    input  wire               i_valid,  // operands valid
    input  wire [9*`FP_W-1:0] i_m,      // rows {r0, r1, r2}
    input  wire [3*`FP_W-1:0] i_v,      // vector {x, y, z}
    output wire               o_valid,  // o_v valid `V_MAT_LAT cycles later
    output wire [3*`FP_W-1:0] o_v       // {r0.v, r1.v, r2.v}
);
  localparam integer W = `FP_W;
  wire [2:0] v;
  genvar i;
  generate
    for (i = 0; i < 3; i = i + 1) begin : g_r
      // row 0 is the top third of i_m and gives the x (top) component
      vec_dot u (.clk(clk), .i_valid(i_valid), .i_a(i_m[(2-i)*3*W+:3*W]), .i_b(i_v), .o_valid(v[i]), .o_dot(o_v[(2-i)*W+:W]));
    end
  endgenerate
  assign o_valid = v[0];
  /* verilator lint_off UNUSEDSIGNAL */
  wire unused_lanes = &v[2:1];
  /* verilator lint_on UNUSEDSIGNAL */
endmodule
