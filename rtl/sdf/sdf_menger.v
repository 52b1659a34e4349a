`default_nettype none
`include "sdf_defs.vh"
// sdf_menger: Menger sponge of half-size 1, LEVELS levels of holes evaluated in parallel:
// max(box(p, 1), hole_0, ..., hole_{LEVELS-1}). Latency `SDF_MENGER_LAT. Lipschitz 1 (a max
// of 1-Lipschitz bounds). The source left this module unfinished.
module sdf_menger #(
    parameter integer LEVELS = 4  // levels of holes
) (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z}
    output wire               o_valid,  // o_d valid `SDF_MENGER_LAT cycles later
    output wire [`FP_W-1:0]   o_d       // signed distance bound
);
  localparam integer W = `FP_W;
  localparam integer LAT = `SDF_MENGER_LAT;
  `include "fp_const.vh"
  localparam [W-1:0] ONE = fp_const_int(1);
  wire [W-1:0] box_d, box_dd;
  wire bv;
  sdf_box u_box (.clk(clk), .i_valid(i_valid), .i_p(i_p), .i_b({ONE, ONE, ONE}), .o_valid(bv), .o_d(box_d));
  delay #(.WIDTH(W), .N(LAT - `SDF_BOX_LAT)) u_db (.clk(clk), .d(box_d), .q(box_dd));
  delay #(.WIDTH(1), .N(LAT - `SDF_BOX_LAT)) u_dv (.clk(clk), .d(bv), .q(o_valid));
  wire [W-1:0] acc[0:LEVELS];
  assign acc[0] = box_dd;
  genvar i;
  generate
    for (i = 0; i < LEVELS; i = i + 1) begin : g_l
      wire [W-1:0] h, h_d;
      /* verilator lint_off UNUSEDSIGNAL */
      wire hv;  // same timing as the box's valid
      /* verilator lint_on UNUSEDSIGNAL */
      menger_level #(.LEVEL(i)) u_l (.clk(clk), .i_valid(i_valid), .i_p(i_p), .o_valid(hv), .o_d(h));
      delay #(.WIDTH(W), .N(LAT - `SDF_MENGER_LEVEL_LAT)) u_dh (.clk(clk), .d(h), .q(h_d));
      fp_cmp u_mx (.i_a(acc[i]), .i_b(h_d), .o_lt(), .o_min(), .o_max(acc[i+1]));
    end
  endgenerate
  assign o_d = acc[LEVELS];
endmodule
