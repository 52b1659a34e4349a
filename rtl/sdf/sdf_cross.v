`default_nettype none
`include "sdf_defs.vh"
// sdf_cross: infinite cross of three square bars of half-width r along the axes,
// min(max(|x|,|y|), max(|y|,|z|), max(|z|,|x|)) - r (a Chebyshev bound, Lipschitz 1).
// Latency `SDF_CROSS_LAT.
module sdf_cross (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z}
    input  wire [`FP_W-1:0]   i_r,      // half-width of the bars
    output wire               o_valid,  // o_d valid `SDF_CROSS_LAT cycles later
    output wire [`FP_W-1:0]   o_d       // signed distance bound
);
  localparam integer W = `FP_W;
  wire [W-1:0] cd;
  cross_dist u_cd (.i_p(i_p), .o_d(cd));
  fp_add u (.clk(clk), .i_valid(i_valid), .i_a(cd), .i_b({~i_r[W-1], i_r[W-2:0]}), .o_valid(o_valid), .o_sum(o_d));
endmodule
