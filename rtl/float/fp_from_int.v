`default_nettype none
`include "fp_defs.vh"
// fp_from_int: signed IW-bit integer to float, truncating. Latency `FP_CVT_LAT (1).
module fp_from_int #(
    parameter integer IW = 16  // integer width, at most 64
) (
    input  wire             clk,      // clock
    input  wire             i_valid,  // i_int valid
    input  wire signed [IW-1:0] i_int, // integer
    output reg              o_valid,  // o_y valid one cycle later
    output reg  [`FP_W-1:0] o_y       // float(i_int)
);
  localparam integer F = `FP_FRAC;
  localparam integer XW = (IW > F + 1) ? IW : F + 1;  // room to left-align the fraction
  wire sign = i_int[IW-1];
  wire [IW-1:0] mag = sign ? -i_int : i_int;  // -min wraps to min: read as unsigned it is |min|
  `include "lead_one.vh"
  wire [7:0] lead = 8'(lead_one64({{(64-IW){1'b0}}, mag}));
  wire [XW-1:0] wide = {{(XW-IW){1'b0}}, mag};
  // top bit: the leading one, implied in the format
  /* verilator lint_off UNUSEDSIGNAL */
  wire [XW-1:0] norm = wide << (8'(XW - 1) - lead);  // leading one to the top bit
  /* verilator lint_on UNUSEDSIGNAL */
  wire [F-1:0] frac = norm[XW-2-:F];
  wire [7:0] exp_i = 8'd127 + lead;
  initial o_valid = 1'b0;
  initial o_y = {`FP_W{1'b0}};
  always @(posedge clk) begin
    o_valid <= i_valid;
    o_y <= (mag == {IW{1'b0}}) ? {`FP_W{1'b0}} : {sign, exp_i, frac};
  end
endmodule
