`default_nettype none
`include "march_state.vh"
// colour: the source's depth bands plus iteration shading. For a hit, channel c is the low
// 8 bits of int(depth * 2^shift_c) when enabled; fog, when enabled, subtracts
// min(255, int(depth * 2^shift_fog)); then every channel is scaled by (256 - k) / 256 with
// k = min(256, iter * shade). Misses and capped rays are black. Latency COLOUR_LAT = 2.
module colour (
    input  wire             clk,      // clock
    input  wire             i_valid,  // pixel valid
    input  wire [1:0]       i_status, // final status
    input  wire [15:0]      i_iter,   // steps taken
    input  wire [`FP_W-1:0] i_depth,  // depth along the ray
    input  wire [31:0]      i_shift,  // signed shifts {fog, b, g, r}, one byte each
    input  wire [3:0]       i_en,     // enables {fog, b, g, r}
    input  wire [7:0]       i_shade,  // iteration shading per step, 0 = off
    output reg              o_valid,  // o_rgb valid two cycles later
    output reg  [23:0]      o_rgb     // {r, g, b}
);
  localparam integer W = `FP_W;
  wire [W-1:0] sc[0:3];
  /* verilator lint_off UNUSEDSIGNAL */
  wire signed [15:0] iv[0:3];
  wire [3:0] cv;
  /* verilator lint_on UNUSEDSIGNAL */
  genvar c;
  generate
    for (c = 0; c < 4; c = c + 1) begin : g_c
      fp_mul_pow2 u_s (.i_a(i_depth), .i_n(i_shift[8*c+:8]), .o_y(sc[c]));
      fp_to_int #(.OW(16)) u_i (.clk(clk), .i_valid(i_valid), .i_a(sc[c]), .o_valid(cv[c]), .o_int(iv[c]));
    end
  endgenerate
  reg [1:0] s1_status = 2'd0;
  reg [15:0] s1_iter = 16'd0;
  always @(posedge clk) begin
    s1_status <= i_status;
    s1_iter <= i_iter;
  end
  wire [7:0] fog = (iv[3] < 0) ? 8'd0 : (iv[3] > 16'sd255) ? 8'd255 : iv[3][7:0];
  wire [23:0] prod = {8'd0, s1_iter} * {16'd0, i_shade};
  wire [8:0] k = (prod > 24'd256) ? 9'd256 : prod[8:0];
  function automatic [7:0] channel(input [7:0] band, input en, input fog_en, input [7:0] f, input [8:0] kk);
    reg [7:0] v;
    /* verilator lint_off UNUSEDSIGNAL */
    reg [16:0] s;  // v * (256 - k), the top byte is the result
    /* verilator lint_on UNUSEDSIGNAL */
    begin
      v = en ? band : 8'd0;
      if (fog_en) v = (v > f) ? v - f : 8'd0;
      s = {9'd0, v} * {8'd0, 9'd256 - kk};
      channel = s[15:8];
    end
  endfunction
  initial o_valid = 1'b0;
  initial o_rgb = 24'd0;
  always @(posedge clk) begin
    o_valid <= cv[0];
    if (s1_status != `S_HIT) o_rgb <= 24'd0;
    else o_rgb <= {channel(iv[0][7:0], i_en[0], i_en[3], fog, k),
                   channel(iv[1][7:0], i_en[1], i_en[3], fog, k),
                   channel(iv[2][7:0], i_en[2], i_en[3], fog, k)};
  end
endmodule
