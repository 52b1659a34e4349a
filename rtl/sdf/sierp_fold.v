`default_nettype none
`include "sdf_defs.vh"
// sierp_fold: reflect (a, b) across the plane a + b = 0 when a + b < 0: (a, b) <- (-b, -a).
// Latency `FP_ADD_LAT (the sum decides; both coordinates wait for it).
module sierp_fold (
    input  wire             clk,      // clock
    input  wire             i_valid,  // coordinates valid
    input  wire [`FP_W-1:0] i_a,      // first coordinate
    input  wire [`FP_W-1:0] i_b,      // second coordinate
    output wire             o_valid,  // outputs valid `FP_ADD_LAT cycles later
    output wire [`FP_W-1:0] o_a,      // folded first coordinate
    output wire [`FP_W-1:0] o_b       // folded second coordinate
);
  localparam integer W = `FP_W;
  localparam [W-1:0] ZERO = {W{1'b0}};
  wire [W-1:0] s, a_d, b_d;
  wire neg;
  fp_add u_s (.clk(clk), .i_valid(i_valid), .i_a(i_a), .i_b(i_b), .o_valid(o_valid), .o_sum(s));
  delay #(.WIDTH(2 * W), .N(`FP_ADD_LAT)) u_d (.clk(clk), .d({i_a, i_b}), .q({a_d, b_d}));
  fp_cmp u_c (.i_a(s), .i_b(ZERO), .o_lt(neg), .o_min(), .o_max());
  assign o_a = neg ? {~b_d[W-1], b_d[W-2:0]} : a_d;
  assign o_b = neg ? {~a_d[W-1], a_d[W-2:0]} : b_d;
endmodule
