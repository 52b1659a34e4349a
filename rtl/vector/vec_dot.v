`default_nettype none
`include "fp_defs.vh"
// vec_dot: a . b = (ax*bx + ay*by) + az*bz. Latency `V_DOT_LAT = mul + 2 add; the z product
// waits `FP_ADD_LAT cycles so it meets the partial sum of the same vector.
module vec_dot (
    input  wire               clk,      // clock
    input  wire               i_valid,  // operands valid
    input  wire [3*`FP_W-1:0] i_a,      // vector a {x, y, z}
    input  wire [3*`FP_W-1:0] i_b,      // vector b {x, y, z}
    output wire               o_valid,  // o_dot valid `V_DOT_LAT cycles later
    output wire [`FP_W-1:0]   o_dot     // a . b
);
  localparam integer W = `FP_W;
  wire [3*W-1:0] prod;
  wire pv;
  vec_mul3 u_m (.clk(clk), .i_valid(i_valid), .i_a(i_a), .i_b(i_b), .o_valid(pv), .o_p(prod));
  wire [W-1:0] xy, z_d;
  wire xyv;
  fp_add u_xy (.clk(clk), .i_valid(pv), .i_a(prod[2*W+:W]), .i_b(prod[W+:W]), .o_valid(xyv), .o_sum(xy));
  delay #(.WIDTH(W), .N(`FP_ADD_LAT)) u_dz (.clk(clk), .d(prod[0+:W]), .q(z_d));
  fp_add u_xyz (.clk(clk), .i_valid(xyv), .i_a(xy), .i_b(z_d), .o_valid(o_valid), .o_sum(o_dot));
endmodule
