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
  `include "lead_one.vh"
  // The register loads only when the operand is valid (a clock enable; nothing reads it for
  // an empty slot), and the logic sits inside the enabled branch so the simulator skips it.
  initial o_valid = 1'b0;
  initial o_y = {`FP_W{1'b0}};
  /* verilator lint_off BLKSEQ */  // the stage's combinational values, local to the block
  always @(posedge clk) begin : stage
    reg [7:0] ea, exp_w;
    reg [XW-1:0] mant, fixed_mag, fixed, low_mask, wrapped, wmag;
    reg signed [9:0] sh;
    reg [5:0] top, lead;
    /* verilator lint_off UNUSEDSIGNAL */
    reg [63:0] fixed64;  // index space for any top < 64
    reg [XW-1:0] norm;   // leading one on top; low bits dropped (truncation)
    /* verilator lint_on UNUSEDSIGNAL */
    reg neg;
    o_valid <= i_valid;
    if (i_valid) begin
      ea = i_a[`FP_W-2-:8];
      mant = {{(XW-F-1){1'b0}}, 1'b1, i_a[F-1:0]};
      // |a| * 2^FB = mant * 2^(ea - 127 - F + FB)
      sh = $signed({2'b00, ea}) - 10'sd127 + 10'sd4;
      fixed_mag = (ea == 8'd0) ? {XW{1'b0}}
                : (sh >= 0) ? ((sh >= $signed(10'(XW))) ? {XW{1'b0}} : (mant << sh))
                : ((-sh > $signed(10'(F + 1))) ? {XW{1'b0}} : (mant >> (-sh)));
      fixed = i_a[`FP_W-1] ? -fixed_mag : fixed_mag;
      // keep the low k+FB bits, sign-extended from bit k+FB-1
      top = 6'(FB) + {2'b00, i_k} - 6'd1;
      low_mask = ({XW{1'b1}} >> (6'(XW - 1) - top));
      fixed64 = {{(64-XW){1'b0}}, fixed};
      neg = fixed64[top];
      wrapped = neg ? (fixed | ~low_mask) : (fixed & low_mask);
      wmag = neg ? -wrapped : wrapped;
      lead = lead_one64({{(64-XW){1'b0}}, wmag});
      norm = wmag << (6'(XW - 1) - lead);
      exp_w = 8'd127 + {2'b00, lead} - 8'(FB);
      o_y <= (wmag == {XW{1'b0}}) ? {`FP_W{1'b0}} : {neg, exp_w, norm[XW-2-:F]};
    end
  end
  /* verilator lint_on BLKSEQ */
endmodule
