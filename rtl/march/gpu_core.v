`default_nettype none
`include "scene_defs.vh"
`include "march_state.vh"
// gpu_core: the re-entrant marching pipeline. A ring of
//   head register -> ray generator -> CORES chained march_cores -> tail
// carries one pixel state per slot. At the tail, a pixel still marching re-enters the
// head; a finished one (hit, miss or iteration cap) leaves for colouring and its slot takes
// the next new pixel. One trip is TRIP = 1 + RAYGEN_LAT + CORES * CORE_LAT cycles.
module gpu_core #(
    parameter integer SCENE = 0,  // scene id (scene_defs.vh)
    parameter integer CORES = 4   // chained marching cores
) (
    input  wire               clk,        // clock
    input  wire               i_start,    // start a frame (ignored while busy)
    input  wire [9:0]         i_w,        // frame width, 1..640
    input  wire [9:0]         i_h,        // frame height, 1..480
    input  wire [3*`FP_W-1:0] i_eye,      // eye position
    input  wire [9*`FP_W-1:0] i_m,        // look-at matrix rows
    input  wire [`FP_W-1:0]   i_zplane,   // image plane distance in pixels
    input  wire [`FP_W-1:0]   i_eps,      // hit threshold
    input  wire [`FP_W-1:0]   i_maxd,     // miss depth
    input  wire [15:0]        i_cap,      // iteration cap
    input  wire [4*`FP_W-1:0] i_par,      // scene parameters
    input  wire [3:0]         i_rep,      // repetition power
    input  wire [31:0]        i_shift,    // colour shifts {fog, b, g, r}
    input  wire [3:0]         i_en,       // channel enables {fog, b, g, r}
    input  wire [7:0]         i_shade,    // iteration shading
    output wire               o_px_valid, // a finished pixel this cycle
    output wire [9:0]         o_px_x,     // its column
    output wire [9:0]         o_px_y,     // its row
    output wire [23:0]        o_px_rgb,   // its colour
    output wire [1:0]         o_px_status,// hit / miss / cap
    output wire [15:0]        o_px_iter,  // steps it took
    output wire [`FP_W-1:0]   o_px_depth, // its final depth
    output reg                o_done,     // one-cycle pulse: the frame's last pixel is out
    output reg                o_busy,     // a frame is in flight
    output reg  [31:0]        o_cycles,   // cycles of the last/current frame
    output reg  [31:0]        o_reentries,// re-entries of the last/current frame
    output reg  [31:0]        o_iter_sum, // sum of steps over its pixels
    output reg  [31:0]        o_hits,     // pixels that hit
    output wire [15:0]        o_trip      // cycles of one trip round the ring (a constant)
);
  localparam integer W = `FP_W;
  localparam integer RAYGEN_LAT = `FP_CVT_LAT + `V_NORM_LAT + `V_MAT_LAT;
  localparam integer CORE_LAT = `SCENE_LAT(SCENE) + `FP_MUL_LAT + `FP_ADD_LAT;
  localparam integer COLOUR_LAT = `FP_CVT_LAT + 1;
  localparam integer TRIP = 1 + RAYGEN_LAT + CORES * CORE_LAT;
  assign o_trip = TRIP[15:0];

  // ---- ring
  reg [`ST_W-1:0] head = {`ST_W{1'b0}};
  wire [`ST_W-1:0] head_d, tail;
  wire [3*W-1:0] dir;
  /* verilator lint_off UNUSEDSIGNAL */
  wire dir_v;  // aligned with head_d's own valid bit
  /* verilator lint_on UNUSEDSIGNAL */
  // only a fresh pixel needs a ray: re-entries keep theirs (the generator's clock enable)
  raygen u_rg (.clk(clk), .i_valid(head[`ST_VALID] && head[`ST_FRESH]), .i_x(head[`ST_X]), .i_y(head[`ST_Y]), .i_w(i_w), .i_h(i_h),
               .i_zplane(i_zplane), .i_m(i_m), .o_valid(dir_v), .o_dir(dir));
  delay #(.WIDTH(`ST_W), .N(RAYGEN_LAT)) u_dh (.clk(clk), .d(head), .q(head_d));
  reg [`ST_W-1:0] filled;
  always @(*) begin
    filled = head_d;
    if (head_d[`ST_FRESH]) begin
      filled[`ST_FRESH] = 1'b0;
      filled[`ST_DIR] = dir;
      filled[`ST_POS] = i_eye;
      filled[`ST_DEPTH] = {W{1'b0}};
      filled[`ST_ITER] = 16'd0;
      filled[`ST_STATUS] = `S_ACTIVE;
    end
  end
  wire [`ST_W-1:0] chain[0:CORES];
  assign chain[0] = filled;
  genvar i;
  generate
    for (i = 0; i < CORES; i = i + 1) begin : g_core
      march_core #(.SCENE(SCENE)) u_c (.clk(clk), .i_st(chain[i]), .i_par(i_par), .i_rep(i_rep), .i_eps(i_eps),
                                       .i_maxd(i_maxd), .i_cap(i_cap), .o_st(chain[i+1]));
    end
  endgenerate
  assign tail = chain[CORES];

  // ---- head: re-entry first, else the next new pixel
  wire reenter = tail[`ST_VALID] && tail[`ST_STATUS] == `S_ACTIVE;
  wire leave = tail[`ST_VALID] && tail[`ST_STATUS] != `S_ACTIVE;
  reg [9:0] nx = 10'd0, ny = 10'd0;
  reg [19:0] to_issue = 20'd0, to_finish = 20'd0;
  wire issue = !reenter && o_busy && to_issue != 20'd0;
  reg [`ST_W-1:0] fresh;
  always @(*) begin
    fresh = {`ST_W{1'b0}};
    fresh[`ST_VALID] = 1'b1;
    fresh[`ST_FRESH] = 1'b1;
    fresh[`ST_X] = nx;
    fresh[`ST_Y] = ny;
  end

  // ---- colour and pixel output
  wire cv;
  colour u_col (.clk(clk), .i_valid(leave), .i_status(tail[`ST_STATUS]), .i_iter(tail[`ST_ITER]), .i_depth(tail[`ST_DEPTH]),
                .i_shift(i_shift), .i_en(i_en), .i_shade(i_shade), .o_valid(cv), .o_rgb(o_px_rgb));
  delay #(.WIDTH(20 + 2 + 16 + W), .N(COLOUR_LAT)) u_dpx (.clk(clk),
      .d({tail[`ST_X], tail[`ST_Y], tail[`ST_STATUS], tail[`ST_ITER], tail[`ST_DEPTH]}),
      .q({o_px_x, o_px_y, o_px_status, o_px_iter, o_px_depth}));
  assign o_px_valid = cv;

  initial begin
    o_done = 1'b0; o_busy = 1'b0; o_cycles = 32'd0; o_reentries = 32'd0; o_iter_sum = 32'd0; o_hits = 32'd0;
  end
  always @(posedge clk) begin
    o_done <= 1'b0;
    head <= reenter ? tail : issue ? fresh : {`ST_W{1'b0}};
    if (i_start && !o_busy) begin
      o_busy <= 1'b1;
      nx <= 10'd0;
      ny <= 10'd0;
      to_issue <= {10'd0, i_w} * {10'd0, i_h};
      to_finish <= {10'd0, i_w} * {10'd0, i_h};
      o_cycles <= 32'd0;
      o_reentries <= 32'd0;
      o_iter_sum <= 32'd0;
      o_hits <= 32'd0;
    end else if (o_busy) begin
      o_cycles <= o_cycles + 32'd1;
      if (reenter) o_reentries <= o_reentries + 32'd1;
      if (issue) begin
        to_issue <= to_issue - 20'd1;
        if (nx == i_w - 10'd1) begin
          nx <= 10'd0;
          ny <= ny + 10'd1;
        end else nx <= nx + 10'd1;
      end
      if (cv) begin
        o_iter_sum <= o_iter_sum + {16'd0, o_px_iter};
        if (o_px_status == `S_HIT) o_hits <= o_hits + 32'd1;
        to_finish <= to_finish - 20'd1;
        if (to_finish == 20'd1) begin
          o_busy <= 1'b0;
          o_done <= 1'b1;
        end
      end
    end
  end
endmodule
