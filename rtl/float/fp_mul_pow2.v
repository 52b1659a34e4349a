`default_nettype none
`include "fp_defs.vh"
// fp_mul_pow2: a * 2^n by exponent arithmetic. Combinational, latency 0.
// Zero stays +0, underflow flushes to +0, overflow saturates.
module fp_mul_pow2 (
    input  wire [`FP_W-1:0] i_a,  // operand
    input  wire signed [7:0] i_n, // power of two, -128..127
    output wire [`FP_W-1:0] o_y   // a * 2^n
);
  localparam integer F = `FP_FRAC;
  wire [7:0] ea = i_a[`FP_W-2-:8];
  wire signed [9:0] e = $signed({2'b00, ea}) + $signed({{2{i_n[7]}}, i_n});
  assign o_y = (ea == 8'd0 || e <= 0) ? {`FP_W{1'b0}}
             : (e > 255) ? {i_a[`FP_W-1], 8'hff, {F{1'b1}}}
             : {i_a[`FP_W-1], e[7:0], i_a[F-1:0]};
endmodule
