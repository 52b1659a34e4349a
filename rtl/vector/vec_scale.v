`default_nettype none
`include "fp_defs.vh"
// vec_scale: s * v per component. Latency `V_SCALE_LAT.
module vec_scale (
    input  wire               clk,      // clock
    input  wire               i_valid,  // operands valid
    input  wire [3*`FP_W-1:0] i_v,      // vector {x, y, z}
    input  wire [`FP_W-1:0]   i_s,      // scalar
    output wire               o_valid,  // o_v valid `V_SCALE_LAT cycles later
    output wire [3*`FP_W-1:0] o_v       // s * v
);
  localparam integer W = `FP_W;
  wire [2:0] v;
  genvar i;
  generate
    for (i = 0; i < 3; i = i + 1) begin : g_c
      fp_mul u (.clk(clk), .i_valid(i_valid), .i_a(i_v[i*W+:W]), .i_b(i_s), .o_valid(v[i]), .o_prod(o_v[i*W+:W]));
    end
  endgenerate
  assign o_valid = v[0];
  /* verilator lint_off UNUSEDSIGNAL */
  wire unused_lanes = &v[2:1];
  /* verilator lint_on UNUSEDSIGNAL */
endmodule
