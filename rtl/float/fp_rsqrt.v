`default_nettype none
`include "fp_defs.vh"
// fp_rsqrt: 1/sqrt(|a|) by the magic-constant guess and one Newton step,
// y1 = y0 * (1.5 - (a/2) * y0 * y0). Latency `FP_RSQRT_LAT = 3 mul + 1 add.
// Every operand of each stage is delayed from the same input, so one pixel's values always
// meet (the source's inverse square root mixed a 4-deep and a 5-deep path).
// a = 0 gives a large finite value (the guess is finite), never Inf.
module fp_rsqrt (
    input  wire             clk,      // clock
    input  wire             i_valid,  // operand valid
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [`FP_W-1:0] i_a,      // operand (its sign is ignored)
    /* verilator lint_on UNUSEDSIGNAL */
    output wire             o_valid,  // o_y valid `FP_RSQRT_LAT cycles later
    output wire [`FP_W-1:0] o_y       // 1/sqrt(|a|)
);
  localparam integer F = `FP_FRAC;
  // 0x5f3759df is the f32 constant; dropping 23-F fraction bits keeps it exact in spirit.
  localparam [30:0] MAGIC32 = 31'h5f3759df >> (23 - F);
  localparam [`FP_W-2:0] MAGIC = MAGIC32[`FP_W-2:0];
  localparam [`FP_W-1:0] THREE_HALVES = {1'b0, 8'd127, 1'b1, {(F-1){1'b0}}};
  wire [`FP_W-1:0] y0 = {1'b0, MAGIC - (i_a[`FP_W-2:0] >> 1)};
  wire [`FP_W-1:0] half_a;
  fp_mul_pow2 u_half (.i_a({1'b0, i_a[`FP_W-2:0]}), .i_n(-8'sd1), .o_y(half_a));

  wire v_sq, v_t, v_u;
  wire [`FP_W-1:0] y0_sq, t, u, half_a_d, y0_d;
  fp_mul u_sq (.clk(clk), .i_valid(i_valid), .i_a(y0), .i_b(y0), .o_valid(v_sq), .o_prod(y0_sq));
  delay #(.WIDTH(`FP_W), .N(`FP_MUL_LAT)) u_dh (.clk(clk), .d(half_a), .q(half_a_d));
  fp_mul u_t (.clk(clk), .i_valid(v_sq), .i_a(half_a_d), .i_b(y0_sq), .o_valid(v_t), .o_prod(t));
  fp_add u_u (.clk(clk), .i_valid(v_t), .i_a(THREE_HALVES), .i_b({~t[`FP_W-1], t[`FP_W-2:0]}), .o_valid(v_u), .o_sum(u));
  delay #(.WIDTH(`FP_W), .N(2 * `FP_MUL_LAT + `FP_ADD_LAT)) u_dy (.clk(clk), .d(y0), .q(y0_d));
  fp_mul u_y1 (.clk(clk), .i_valid(v_u), .i_a(y0_d), .i_b(u), .o_valid(o_valid), .o_prod(o_y));
endmodule
