`default_nettype none
`include "sdf_defs.vh"
// sdf_sierpinski: Sierpinski tetrahedron by LEVELS fold-and-scale levels (folds across
// x+y, x+z, y+z, then p <- 2p - 1), distance (|p| - 1) * 2^-LEVELS: spheres at the leaves.
// Folds are reflections and the scale is divided out, so the bound stays 1-Lipschitz.
// Latency `SDF_SIERP_LAT(LEVELS); the levels run one after another.
module sdf_sierpinski #(
    parameter integer LEVELS = 6  // fold-and-scale levels
) (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z}
    output wire               o_valid,  // o_d valid `SDF_SIERP_LAT(LEVELS) cycles later
    output wire [`FP_W-1:0]   o_d       // signed distance bound
);
  localparam integer W = `FP_W;
  `include "fp_const.vh"
  localparam [W-1:0] ONE = fp_const_int(1);
  localparam [W-1:0] NEG_ONE = {1'b1, ONE[W-2:0]};
  wire [3*W-1:0] p[0:LEVELS];
  wire pv[0:LEVELS];
  assign p[0] = i_p;
  assign pv[0] = i_valid;
  genvar i;
  generate
    for (i = 0; i < LEVELS; i = i + 1) begin : g_l
      wire [W-1:0] x1, y1, x2, z2, y3, z3, y1d, z1d, x2d;
      wire v1, v2, v3;
      wire [W-1:0] x0 = p[i][2*W+:W], y0 = p[i][W+:W], z0 = p[i][0+:W];
      sierp_fold u_xy (.clk(clk), .i_valid(pv[i]), .i_a(x0), .i_b(y0), .o_valid(v1), .o_a(x1), .o_b(y1));
      delay #(.WIDTH(W), .N(`FP_ADD_LAT)) u_dz (.clk(clk), .d(z0), .q(z1d));
      sierp_fold u_xz (.clk(clk), .i_valid(v1), .i_a(x1), .i_b(z1d), .o_valid(v2), .o_a(x2), .o_b(z2));
      delay #(.WIDTH(W), .N(`FP_ADD_LAT)) u_dy (.clk(clk), .d(y1), .q(y1d));
      sierp_fold u_yz (.clk(clk), .i_valid(v2), .i_a(y1d), .i_b(z2), .o_valid(v3), .o_a(y3), .o_b(z3));
      delay #(.WIDTH(W), .N(`FP_ADD_LAT)) u_dx (.clk(clk), .d(x2), .q(x2d));
      wire [W-1:0] x4, y4, z4;
      fp_mul_pow2 u_sx (.i_a(x2d), .i_n(8'sd1), .o_y(x4));
      fp_mul_pow2 u_sy (.i_a(y3), .i_n(8'sd1), .o_y(y4));
      fp_mul_pow2 u_sz (.i_a(z3), .i_n(8'sd1), .o_y(z4));
      vec_add u_off (.clk(clk), .i_valid(v3), .i_a({x4, y4, z4}), .i_b({NEG_ONE, NEG_ONE, NEG_ONE}), .o_valid(pv[i+1]), .o_sum(p[i+1]));
    end
  endgenerate
  localparam integer NL = -LEVELS;
  localparam signed [7:0] NEG_LEVELS = NL[7:0];
  wire [W-1:0] len, r;
  wire lv;
  vec_length u_len (.clk(clk), .i_valid(pv[LEVELS]), .i_v(p[LEVELS]), .o_valid(lv), .o_len(len));
  fp_add u_r (.clk(clk), .i_valid(lv), .i_a(len), .i_b(NEG_ONE), .o_valid(o_valid), .o_sum(r));
  fp_mul_pow2 u_sc (.i_a(r), .i_n(NEG_LEVELS), .o_y(o_d));
endmodule
