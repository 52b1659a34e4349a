`default_nettype none
`include "fp_defs.vh"
// fp_abs: |a|, clears the sign bit. Combinational, latency `FP_CMP_LAT (0).
module fp_abs (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [`FP_W-1:0] i_a,  // operand (its sign is dropped)
    /* verilator lint_on UNUSEDSIGNAL */
    output wire [`FP_W-1:0] o_abs // |a|
);
  assign o_abs = {1'b0, i_a[`FP_W-2:0]};
endmodule
