`default_nettype none
`include "fp_defs.vh"
// fp_wrap_pow2: repetition modulo 2^k, centred: a - 2^k * round(a / 2^k), in [-2^(k-1), 2^(k-1)).
// Done exactly in fixed point with FRAC+4 fractional bits: the low k+FB bits of a, read as
// a two's-complement number, are the wrapped value. Latency `FP_WRAP_LAT (1). k in 0..15.
module fp_wrap_pow2 (
    input  wire             clk,      // clock
    input  wire             i_valid,  // operand valid
    input  wire [`FP_W-1:0] i_a,      // operand
    input  wire [3:0]       i_k,      // period 2^k
    output reg              o_valid,  // o_y valid one cycle later
    output reg  [`FP_W-1:0] o_y       // wrapped value
);
  localparam integer F = `FP_FRAC;
  localparam integer FB = F + 4;     // fractional bits of the fixed-point form
  localparam integer XW = 16 + FB;   // k <= 15 integer bits plus sign
  wire [7:0] ea = i_a[`FP_W-2-:8];
  wire [XW-1:0] mant = {{(XW-F-1){1'b0}}, 1'b1, i_a[F-1:0]};
  // |a| * 2^FB = mant * 2^(ea - 127 - F + FB)
  wire signed [9:0] sh = $signed({2'b00, ea}) - 10'sd127 + 10'sd4;
  wire [XW-1:0] fixed_mag = (ea == 8'd0) ? {XW{1'b0}}
                          : (sh >= 0) ? ((sh >= $signed(10'(XW))) ? {XW{1'b0}} : (mant << sh))
                          : ((-sh > $signed(10'(F + 1))) ? {XW{1'b0}} : (mant >> (-sh)));
  wire [XW-1:0] fixed = i_a[`FP_W-1] ? -fixed_mag : fixed_mag;
  // keep the low k+FB bits, sign-extended from bit k+FB-1
  wire [5:0] top = 6'(FB) + {2'b00, i_k} - 6'd1;
  wire [XW-1:0] low_mask = ({XW{1'b1}} >> (6'(XW - 1) - top));
  /* verilator lint_off UNUSEDSIGNAL */
  wire [63:0] fixed64 = {{(64-XW){1'b0}}, fixed};  // index space for any top < 64
  /* verilator lint_on UNUSEDSIGNAL */
  wire neg = fixed64[top];
  wire [XW-1:0] wrapped = neg ? (fixed | ~low_mask) : (fixed & low_mask);
  wire [XW-1:0] wmag = neg ? -wrapped : wrapped;
  `include "lead_one.vh"
  wire [5:0] lead = lead_one64({{(64-XW){1'b0}}, wmag});
  // leading one on top and low bits dropped (truncation)
  /* verilator lint_off UNUSEDSIGNAL */
  wire [XW-1:0] norm = wmag << (6'(XW - 1) - lead);
  wire [F-1:0] frac = norm[XW-2-:F];
  /* verilator lint_on UNUSEDSIGNAL */
  wire [7:0] exp_w = 8'd127 + {2'b00, lead} - 8'(FB);
  initial o_valid = 1'b0;
  initial o_y = {`FP_W{1'b0}};
  always @(posedge clk) begin
    o_valid <= i_valid;
    o_y <= (wmag == {XW{1'b0}}) ? {`FP_W{1'b0}} : {neg, exp_w, frac};
  end
endmodule
