`default_nettype none
`include "sdf_defs.vh"
// sdf_repeat: domain repetition, every coordinate wrapped into a cell of size 2^k centred
// on the origin (the source did mod 2^k inline). Latency `SDF_REPEAT_LAT. Keeps the
// Lipschitz bound of the child as long as the child fits inside one cell.
module sdf_repeat (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z}
    input  wire [3:0]         i_k,      // repetition power: period 2^k
    output wire               o_valid,  // o_q valid `SDF_REPEAT_LAT cycles later
    output wire [3*`FP_W-1:0] o_q       // point inside the cell
);
  localparam integer W = `FP_W;
  wire [2:0] v;
  genvar i;
  generate
    for (i = 0; i < 3; i = i + 1) begin : g_c
      fp_wrap_pow2 u (.clk(clk), .i_valid(i_valid), .i_a(i_p[i*W+:W]), .i_k(i_k), .o_valid(v[i]), .o_y(o_q[i*W+:W]));
    end
  endgenerate
  assign o_valid = v[0];
  /* verilator lint_off UNUSEDSIGNAL */
  wire unused_lanes = &v[2:1];
  /* verilator lint_on UNUSEDSIGNAL */
endmodule
