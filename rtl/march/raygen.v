`default_nettype none
`include "march_state.vh"
// raygen: the ray through pixel (x, y): dir = M * normalize(x - w/2, h/2 - y, -zplane),
// M the look-at matrix (rows). Latency RAYGEN_LAT = int-to-float + normalise + matrix.
module raygen (
    input  wire               clk,      // clock
    input  wire               i_valid,  // pixel valid
    input  wire [9:0]         i_x,      // pixel column
    input  wire [9:0]         i_y,      // pixel row (0 at the top)
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [9:0]         i_w,      // frame width (only w/2 is used)
    input  wire [9:0]         i_h,      // frame height (only h/2 is used)
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [`FP_W-1:0]   i_zplane, // distance of the image plane in pixels (h/2 / tan(fov/2))
    input  wire [9*`FP_W-1:0] i_m,      // look-at matrix rows {right, up, back}
    output wire               o_valid,  // o_dir valid RAYGEN_LAT cycles later
    output wire [3*`FP_W-1:0] o_dir     // unit ray direction in world space
);
  localparam integer W = `FP_W;
  wire signed [15:0] cx = $signed({6'd0, i_x}) - $signed({7'd0, i_w[9:1]});
  wire signed [15:0] cy = $signed({7'd0, i_h[9:1]}) - $signed({6'd0, i_y});
  wire [W-1:0] fx, fy;
  wire vx, vn;
  /* verilator lint_off UNUSEDSIGNAL */
  wire vy;
  /* verilator lint_on UNUSEDSIGNAL */
  fp_from_int #(.IW(16)) u_fx (.clk(clk), .i_valid(i_valid), .i_int(cx), .o_valid(vx), .o_y(fx));
  fp_from_int #(.IW(16)) u_fy (.clk(clk), .i_valid(i_valid), .i_int(cy), .o_valid(vy), .o_y(fy));
  wire [3*W-1:0] n;
  vec_normalize u_n (.clk(clk), .i_valid(vx), .i_v({fx, fy, {~i_zplane[W-1], i_zplane[W-2:0]}}), .o_valid(vn), .o_n(n));
  mat3_mul u_m (.clk(clk), .i_valid(vn), .i_m(i_m), .i_v(n), .o_valid(o_valid), .o_v(o_dir));
endmodule
