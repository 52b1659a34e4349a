`default_nettype none
`include "fp_defs.vh"
// fp_mul: a * b, truncated. Latency `FP_MUL_LAT (1, one registered multiplier).
// Either operand zero gives +0; underflow flushes to +0; overflow saturates.
module fp_mul (
    input  wire             clk,      // clock
    input  wire             i_valid,  // operands valid
    input  wire [`FP_W-1:0] i_a,      // multiplicand
    input  wire [`FP_W-1:0] i_b,      // multiplier
    output reg              o_valid,  // o_prod valid, `FP_MUL_LAT cycles after i_valid
    output reg  [`FP_W-1:0] o_prod    // a * b
);
  localparam integer F = `FP_FRAC;
  // The register loads only when the operands are valid (a clock enable; nothing reads it
  // for an empty slot), and the multiplier's logic sits inside the enabled branch so the
  // simulator skips it for such a slot.
  initial o_valid = 1'b0;
  initial o_prod = {`FP_W{1'b0}};
  /* verilator lint_off BLKSEQ */  // the stage's combinational values, local to the block
  always @(posedge clk) begin : stage
    reg [7:0] ea, eb;
    reg [2*F+1:0] prod;
    reg top;
    reg signed [10:0] exp_p;
    reg [F-1:0] frac;
    reg sign;
    o_valid <= i_valid;
    if (i_valid) begin
      ea = i_a[`FP_W-2-:8];
      eb = i_b[`FP_W-2-:8];
      prod = {1'b1, i_a[F-1:0]} * {1'b1, i_b[F-1:0]};
      top = prod[2*F+1];
      exp_p = $signed({3'b000, ea}) + $signed({3'b000, eb}) - 11'sd127 + $signed({10'd0, top});
      frac = top ? prod[2*F:F+1] : prod[2*F-1:F];
      sign = i_a[`FP_W-1] ^ i_b[`FP_W-1];
      if (ea == 8'd0 || eb == 8'd0 || exp_p <= 0) o_prod <= {`FP_W{1'b0}};
      else if (exp_p > 255) o_prod <= {sign, 8'hff, {F{1'b1}}};
      else o_prod <= {sign, exp_p[7:0], frac};
    end
  end
  /* verilator lint_on BLKSEQ */
endmodule
