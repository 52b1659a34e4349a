`default_nettype none
`include "sdf_defs.vh"
// sdf_sphere: |p| - r, sphere of radius r at the origin. Latency `SDF_SPHERE_LAT.
// Keeps the Lipschitz bound of 1 (exact distance).
module sdf_sphere (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z}
    input  wire [`FP_W-1:0]   i_r,      // radius (held constant during a frame)
    output wire               o_valid,  // o_d valid `SDF_SPHERE_LAT cycles later
    output wire [`FP_W-1:0]   o_d       // signed distance
);
  localparam integer W = `FP_W;
  wire [W-1:0] len;
  wire lv;
  vec_length u_len (.clk(clk), .i_valid(i_valid), .i_v(i_p), .o_valid(lv), .o_len(len));
  fp_add u_sub (.clk(clk), .i_valid(lv), .i_a(len), .i_b({~i_r[W-1], i_r[W-2:0]}), .o_valid(o_valid), .o_sum(o_d));
endmodule
