`default_nettype none
`include "fp_defs.vh"
// vec_length: |v| = (v.v) * rsqrt(v.v). Latency `V_LEN_LAT = dot + rsqrt + mul; the squared
// length is delayed by exactly the rsqrt latency so both factors belong to one vector.
module vec_length (
    input  wire               clk,      // clock
    input  wire               i_valid,  // operand valid
    input  wire [3*`FP_W-1:0] i_v,      // vector {x, y, z}
    output wire               o_valid,  // o_len valid `V_LEN_LAT cycles later
    output wire [`FP_W-1:0]   o_len     // |v| (0 for the zero vector)
);
  localparam integer W = `FP_W;
  wire [W-1:0] sq, sq_d, inv;
  wire sqv, invv;
  vec_dot u_dot (.clk(clk), .i_valid(i_valid), .i_a(i_v), .i_b(i_v), .o_valid(sqv), .o_dot(sq));
  fp_rsqrt u_rs (.clk(clk), .i_valid(sqv), .i_a(sq), .o_valid(invv), .o_y(inv));
  delay #(.WIDTH(W), .N(`FP_RSQRT_LAT)) u_d (.clk(clk), .d(sq), .q(sq_d));
  fp_mul u_len (.clk(clk), .i_valid(invv), .i_a(sq_d), .i_b(inv), .o_valid(o_valid), .o_prod(o_len));
endmodule
