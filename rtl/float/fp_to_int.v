`default_nettype none
`include "fp_defs.vh"
// fp_to_int: float to signed OW-bit integer, truncating toward zero and saturating.
// Latency `FP_CVT_LAT (1).
module fp_to_int #(
    parameter integer OW = 16  // integer width, at most 62
) (
    input  wire             clk,      // clock
    input  wire             i_valid,  // i_a valid
    input  wire [`FP_W-1:0] i_a,      // float
    output reg              o_valid,  // o_int valid one cycle later
    output reg  signed [OW-1:0] o_int // trunc(i_a), saturated to the OW-bit range
);
  localparam integer F = `FP_FRAC;
  localparam integer MW = F + OW;  // room for the mantissa shifted left by up to OW-1
  wire [7:0] ea = i_a[`FP_W-2-:8];
  wire sign = i_a[`FP_W-1];
  wire [MW-1:0] mant = {{(OW-1){1'b0}}, 1'b1, i_a[F-1:0]};
  // k = ea - 127 integer bits; |a| = mant * 2^(k - F)
  wire signed [9:0] k = $signed({2'b00, ea}) - 10'sd127;
  // bits above OW are cut: those values saturate via the k test below
  /* verilator lint_off UNUSEDSIGNAL */
  wire [MW-1:0] shifted = (k >= $signed(10'(F))) ? (mant << (k - $signed(10'(F)))) : (mant >> ($signed(10'(F)) - k));
  wire [OW-1:0] mag = shifted[OW-1:0];
  /* verilator lint_on UNUSEDSIGNAL */
  localparam signed [OW-1:0] MAXI = {1'b0, {(OW-1){1'b1}}};
  localparam signed [OW-1:0] MINI = {1'b1, {(OW-1){1'b0}}};
  initial o_valid = 1'b0;
  initial o_int = {OW{1'b0}};
  always @(posedge clk) begin
    o_valid <= i_valid;
    if (ea == 8'd0 || k < 0) o_int <= {OW{1'b0}};
    else if (k >= $signed(10'(OW - 1))) o_int <= sign ? MINI : MAXI;
    else o_int <= sign ? -$signed(mag) : $signed(mag);
  end
endmodule
