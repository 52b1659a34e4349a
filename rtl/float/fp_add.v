`default_nettype none
`include "fp_defs.vh"
// fp_add: a + b (subtract by flipping b's sign bit). Latency `FP_ADD_LAT (2).
// Stage 1 orders the operands by magnitude, aligns the smaller with 3 guard bits and adds
// or subtracts; stage 2 normalises and truncates. Zero in (exponent 0) is exact zero; a
// zero or underflowing result is +0; overflow saturates to the largest magnitude.
module fp_add (
    input  wire             clk,      // clock
    input  wire             i_valid,  // operands valid
    input  wire [`FP_W-1:0] i_a,      // first operand
    input  wire [`FP_W-1:0] i_b,      // second operand
    output reg              o_valid,  // o_sum valid, `FP_ADD_LAT cycles after i_valid
    output reg  [`FP_W-1:0] o_sum     // a + b, truncated
);
  localparam integer F = `FP_FRAC;
  localparam integer G = 3;  // guard bits kept below the fraction while aligning
  localparam integer SW = F + 2 + G;  // carry + hidden + fraction + guard
  localparam [9:0] HIDDEN_POS = 10'(F + G);

  // Each stage loads its registers only when its input is valid (a clock enable): an empty
  // or finished slot leaves them as they were, which nothing downstream reads. The stage's
  // logic is written inside its always block, so the simulator skips it for such a slot.
  `include "lead_one.vh"

  // ---- stage 1: order, align, add
  reg [SW-1:0] s1_sum = {SW{1'b0}};
  reg [7:0] s1_exp = 8'd0;
  reg s1_sign = 1'b0;
  reg s1_valid = 1'b0;
  /* verilator lint_off BLKSEQ */  // the stage's combinational values, local to the block
  always @(posedge clk) begin : stage1
    reg swap, same_sign;
    reg [`FP_W-1:0] big, sml;
    reg [7:0] e_big, e_sml, dexp;
    reg [SW-1:0] m_big, m_sml;
    s1_valid <= i_valid;
    if (i_valid) begin
      swap = i_b[`FP_W-2:0] > i_a[`FP_W-2:0];
      big = swap ? i_b : i_a;
      sml = swap ? i_a : i_b;
      e_big = big[`FP_W-2-:8];
      e_sml = sml[`FP_W-2-:8];
      m_big = (e_big == 8'd0) ? {SW{1'b0}} : {2'b01, big[F-1:0], {G{1'b0}}};
      m_sml = (e_sml == 8'd0) ? {SW{1'b0}} : {2'b01, sml[F-1:0], {G{1'b0}}};
      dexp = e_big - e_sml;
      m_sml = m_sml >> dexp;  // a shift of SW or more gives 0
      same_sign = big[`FP_W-1] == sml[`FP_W-1];
      s1_sum <= same_sign ? m_big + m_sml : m_big - m_sml;
      s1_exp <= e_big;
      s1_sign <= big[`FP_W-1];
    end
  end

  // ---- stage 2: normalise, truncate
  initial o_valid = 1'b0;
  initial o_sum = {`FP_W{1'b0}};
  always @(posedge clk) begin : stage2
    reg [9:0] lead;
    reg signed [10:0] exp_n;
    /* verilator lint_off UNUSEDSIGNAL */
    reg [SW-1:0] norm;  // its carry and guard bits are dropped
    /* verilator lint_on UNUSEDSIGNAL */
    o_valid <= s1_valid;
    if (s1_valid) begin
      lead = 10'(lead_one32({{(32-SW){1'b0}}, s1_sum}));  // SW <= 28 for F <= 23
      exp_n = $signed({3'b000, s1_exp}) + $signed({1'b0, lead}) - $signed({1'b0, HIDDEN_POS});
      // the top bit is the leading one and the guard bits are dropped (truncation)
      norm = s1_sum << (10'(SW - 1) - lead);
      if (s1_sum == {SW{1'b0}} || exp_n <= 0) o_sum <= {`FP_W{1'b0}};
      else if (exp_n > 255) o_sum <= {s1_sign, 8'hff, {F{1'b1}}};
      else o_sum <= {s1_sign, exp_n[7:0], norm[SW-2-:F]};
    end
  end
  /* verilator lint_on BLKSEQ */
endmodule
