`default_nettype none
`include "fp_defs.vh"
// vec_mul3: component-wise product a * b. Latency `FP_MUL_LAT.
module vec_mul3 (
    input  wire               clk,      // clock
    input  wire               i_valid,  // operands valid
    input  wire [3*`FP_W-1:0] i_a,      // vector a {x, y, z}
    input  wire [3*`FP_W-1:0] i_b,      // vector b {x, y, z}
    output wire               o_valid,  // o_p valid `FP_MUL_LAT cycles later
    output wire [3*`FP_W-1:0] o_p       // {ax*bx, ay*by, az*bz}
);
  localparam integer W = `FP_W;
  wire [2:0] v;
  genvar i;
  generate
    for (i = 0; i < 3; i = i + 1) begin : g_c
      fp_mul u (.clk(clk), .i_valid(i_valid), .i_a(i_a[i*W+:W]), .i_b(i_b[i*W+:W]), .o_valid(v[i]), .o_prod(o_p[i*W+:W]));
    end
  endgenerate
  assign o_valid = v[0];
  /* verilator lint_off UNUSEDSIGNAL */
  wire unused_lanes = &v[2:1];
  /* verilator lint_on UNUSEDSIGNAL */
endmodule
