`default_nettype none
`include "fp_defs.vh"
// fp_neg: -a, flips the sign bit (-0 is still zero). Combinational, latency 0.
module fp_neg (
    input  wire [`FP_W-1:0] i_a,  // operand
    output wire [`FP_W-1:0] o_neg // -a
);
  assign o_neg = {~i_a[`FP_W-1], i_a[`FP_W-2:0]};
endmodule
