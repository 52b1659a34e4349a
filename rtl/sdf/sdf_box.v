`default_nettype none
`include "sdf_defs.vh"
// sdf_box: exact box distance, q = |p| - b; |max(q, 0)| + min(max(qx, qy, qz), 0).
// Latency `SDF_BOX_LAT. Lipschitz 1.
module sdf_box (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z} (signs unused: the box is symmetric)
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [3*`FP_W-1:0] i_b,      // half-sizes {x, y, z} (constant during a frame)
    output wire               o_valid,  // o_d valid `SDF_BOX_LAT cycles later
    output wire [`FP_W-1:0]   o_d       // signed distance
);
  localparam integer W = `FP_W;
  localparam [W-1:0] ZERO = {W{1'b0}};
  wire [3*W-1:0] absp, negb, q, mq;
  genvar i;
  generate
    for (i = 0; i < 3; i = i + 1) begin : g_c
      assign absp[i*W+:W] = {1'b0, i_p[i*W+W-2:i*W]};
      assign negb[i*W+:W] = {~i_b[i*W+W-1], i_b[i*W+:W-1]};
      fp_cmp u_mx (.i_a(q[i*W+:W]), .i_b(ZERO), .o_lt(), .o_min(), .o_max(mq[i*W+:W]));
    end
  endgenerate
  wire qv, lv;
  vec_add u_q (.clk(clk), .i_valid(i_valid), .i_a(absp), .i_b(negb), .o_valid(qv), .o_sum(q));
  wire [W-1:0] m_yz, m_xyz, inner, inner_d, len;
  fp_cmp u_myz (.i_a(q[W+:W]), .i_b(q[0+:W]), .o_lt(), .o_min(), .o_max(m_yz));
  fp_cmp u_mxyz (.i_a(q[2*W+:W]), .i_b(m_yz), .o_lt(), .o_min(), .o_max(m_xyz));
  fp_cmp u_in (.i_a(m_xyz), .i_b(ZERO), .o_lt(), .o_min(inner), .o_max());
  vec_length u_len (.clk(clk), .i_valid(qv), .i_v(mq), .o_valid(lv), .o_len(len));
  delay #(.WIDTH(W), .N(`V_LEN_LAT)) u_d (.clk(clk), .d(inner), .q(inner_d));
  fp_add u_sum (.clk(clk), .i_valid(lv), .i_a(len), .i_b(inner_d), .o_valid(o_valid), .o_sum(o_d));
endmodule
