`default_nettype none
`include "sdf_defs.vh"
// sdf_plane: p.y + h, the ground plane y = -h. Latency `SDF_PLANE_LAT. Lipschitz 1.
module sdf_plane (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z} (only y is used)
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [`FP_W-1:0]   i_h,      // height below the origin
    output wire               o_valid,  // o_d valid `SDF_PLANE_LAT cycles later
    output wire [`FP_W-1:0]   o_d       // signed distance
);
  localparam integer W = `FP_W;
  fp_add u (.clk(clk), .i_valid(i_valid), .i_a(i_p[W+:W]), .i_b(i_h), .o_valid(o_valid), .o_sum(o_d));
endmodule
