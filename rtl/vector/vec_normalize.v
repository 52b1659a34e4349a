`default_nettype none
`include "fp_defs.vh"
// vec_normalize: v * rsqrt(v.v). Latency `V_NORM_LAT = dot + rsqrt + mul. The vector is
// delayed by dot + rsqrt, the same depth as 1/|v| (the source delayed it 4 cycles against 9).
module vec_normalize (
    input  wire               clk,      // clock
    input  wire               i_valid,  // operand valid
    input  wire [3*`FP_W-1:0] i_v,      // vector {x, y, z}, not zero
    output wire               o_valid,  // o_n valid `V_NORM_LAT cycles later
    output wire [3*`FP_W-1:0] o_n       // v / |v|
);
  localparam integer W = `FP_W;
  wire [W-1:0] sq, inv;
  wire [3*W-1:0] v_d;
  wire sqv, invv;
  vec_dot u_dot (.clk(clk), .i_valid(i_valid), .i_a(i_v), .i_b(i_v), .o_valid(sqv), .o_dot(sq));
  fp_rsqrt u_rs (.clk(clk), .i_valid(sqv), .i_a(sq), .o_valid(invv), .o_y(inv));
  delay #(.WIDTH(3 * W), .N(`V_DOT_LAT + `FP_RSQRT_LAT)) u_d (.clk(clk), .d(i_v), .q(v_d));
  vec_scale u_s (.clk(clk), .i_valid(invv), .i_v(v_d), .i_s(inv), .o_valid(o_valid), .o_v(o_n));
endmodule
