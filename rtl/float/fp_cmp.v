`default_nettype none
`include "fp_defs.vh"
// fp_cmp: combinational comparison, latency `FP_CMP_LAT (0). Any exponent-0 value is zero
// (so +0 == -0). Outputs a < b, the minimum and the maximum.
module fp_cmp (
    input  wire [`FP_W-1:0] i_a,   // first operand
    input  wire [`FP_W-1:0] i_b,   // second operand
    output wire             o_lt,  // a < b
    output wire [`FP_W-1:0] o_min, // min(a, b) (b when equal)
    output wire [`FP_W-1:0] o_max  // max(a, b) (a when equal)
);
  // Map each value to a signed integer key ordered like the reals.
  function automatic signed [`FP_W-1:0] key(input [`FP_W-1:0] x);
    begin
      if (x[`FP_W-2-:8] == 8'd0) key = {`FP_W{1'b0}};
      else if (x[`FP_W-1]) key = -$signed({1'b0, x[`FP_W-2:0]});
      else key = $signed({1'b0, x[`FP_W-2:0]});
    end
  endfunction
  assign o_lt = key(i_a) < key(i_b);
  assign o_min = o_lt ? i_a : i_b;
  assign o_max = o_lt ? i_b : i_a;
endmodule
