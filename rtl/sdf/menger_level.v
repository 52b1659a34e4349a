`default_nettype none
`include "sdf_defs.vh"
// menger_level: the holes of Menger level LEVEL. With s = 3^LEVEL and q = p*s wrapped into
// [-1, 1), the cross |q| < 1/3 (in two coordinates) is cut out: returns (1/3 - cross(q)) / s,
// positive inside the holes. Latency `SDF_MENGER_LEVEL_LAT.
module menger_level #(
    parameter integer LEVEL = 0  // 0 = the largest holes
) (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z}
    output wire               o_valid,  // o_d valid `SDF_MENGER_LEVEL_LAT cycles later
    output wire [`FP_W-1:0]   o_d       // hole distance of this level
);
  localparam integer W = `FP_W;
  `include "fp_const.vh"
  localparam integer S = 3 ** LEVEL;
  localparam [W-1:0] SCALE = fp_const_int(S);
  localparam [W-1:0] INV_SCALE = fp_const_recip(S);
  localparam [W-1:0] THIRD = fp_const_recip(3);
  wire [3*W-1:0] sp, q;
  wire [W-1:0] cd, t;
  wire sv, qv, tv;
  vec_scale u_s (.clk(clk), .i_valid(i_valid), .i_v(i_p), .i_s(SCALE), .o_valid(sv), .o_v(sp));
  sdf_repeat u_r (.clk(clk), .i_valid(sv), .i_p(sp), .i_k(4'd1), .o_valid(qv), .o_q(q));
  cross_dist u_cd (.i_p(q), .o_d(cd));
  fp_add u_t (.clk(clk), .i_valid(qv), .i_a(THIRD), .i_b({~cd[W-1], cd[W-2:0]}), .o_valid(tv), .o_sum(t));
  fp_mul u_d (.clk(clk), .i_valid(tv), .i_a(t), .i_b(INV_SCALE), .o_valid(o_valid), .o_prod(o_d));
endmodule
