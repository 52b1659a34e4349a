`default_nettype none
`include "scene_defs.vh"
// raybeat_top: one scene's GPU system: registers, the marching pipeline, a double-buffered
// frame buffer and 640x480@60 VGA scan-out. SCENE and CORES are build-time parameters; the
// pixel write port and the statistics are brought out for the simulation harness.
module raybeat_top #(
    parameter integer SCENE = 0,  // scene id (scenes/scene_defs.vh)
    parameter integer CORES = 4   // chained marching cores
) (
    input  wire        clk,          // system clock (= VGA pixel clock in simulation)
    input  wire        i_we,         // register write strobe
    input  wire [5:0]  i_addr,       // register address
    input  wire [31:0] i_data,       // register data
    output wire        o_px_valid,   // a finished pixel
    output wire [9:0]  o_px_x,       // its column
    output wire [9:0]  o_px_y,       // its row
    output wire [23:0] o_px_rgb,     // its colour
    output wire [1:0]  o_px_status,  // hit / miss / cap
    output wire [15:0] o_px_iter,    // its steps
    output wire [31:0] o_px_depth,   // its depth (float bits, zero-extended)
    output wire        o_frame_done, // pulse: frame complete (buffers swap)
    output wire        o_busy,       // a frame is being drawn
    output wire [31:0] o_cycles,     // cycles of the last frame
    output wire [31:0] o_reentries,  // re-entries of the last frame
    output wire [31:0] o_iter_sum,   // steps summed over the last frame
    output wire [31:0] o_hits,       // hit pixels of the last frame
    output wire [15:0] o_trip,       // ring length in cycles
    output wire        o_hsync,      // VGA horizontal sync
    output wire        o_vsync,      // VGA vertical sync
    output wire        o_de,         // VGA display enable
    output wire [23:0] o_vga_rgb     // VGA colour
);
  localparam integer W = `FP_W;
  wire start;
  wire [9:0] w, h;
  wire [3*W-1:0] eye;
  wire [9*W-1:0] m;
  wire [W-1:0] zplane, eps, maxd;
  wire [31:0] shift;
  wire [3:0] en, rep;
  wire [15:0] cap;
  wire [7:0] shade;
  wire [4*W-1:0] par;
  regs u_regs (.clk(clk), .i_we(i_we), .i_addr(i_addr), .i_data(i_data), .o_start(start), .o_w(w), .o_h(h),
               .o_eye(eye), .o_m(m), .o_zplane(zplane), .o_eps(eps), .o_maxd(maxd), .o_shift(shift), .o_en(en),
               .o_rep(rep), .o_cap(cap), .o_shade(shade), .o_par(par));
  wire [W-1:0] depth;
  gpu_core #(.SCENE(SCENE), .CORES(CORES)) u_gpu (
      .clk(clk), .i_start(start), .i_w(w), .i_h(h), .i_eye(eye), .i_m(m), .i_zplane(zplane), .i_eps(eps),
      .i_maxd(maxd), .i_cap(cap), .i_par(par), .i_rep(rep), .i_shift(shift), .i_en(en), .i_shade(shade),
      .o_px_valid(o_px_valid), .o_px_x(o_px_x), .o_px_y(o_px_y), .o_px_rgb(o_px_rgb), .o_px_status(o_px_status),
      .o_px_iter(o_px_iter), .o_px_depth(depth), .o_done(o_frame_done), .o_busy(o_busy), .o_cycles(o_cycles),
      .o_reentries(o_reentries), .o_iter_sum(o_iter_sum), .o_hits(o_hits), .o_trip(o_trip));
  assign o_px_depth = {{(32-W){1'b0}}, depth};
  wire [9:0] vx, vy;
  wire de, hs, vs;
  /* verilator lint_off UNUSEDSIGNAL */
  wire vblank;  // frames swap on frame_done; a tear-free variant would wait for vblank
  /* verilator lint_on UNUSEDSIGNAL */
  vga_timing u_vga (.clk(clk), .i_ce(1'b1), .o_x(vx), .o_y(vy), .o_de(de), .o_hsync(hs), .o_vsync(vs), .o_vblank(vblank));
  framebuffer u_fb (.clk(clk), .i_we(o_px_valid), .i_wx(o_px_x), .i_wy(o_px_y), .i_wrgb(o_px_rgb), .i_swap(o_frame_done),
                    .i_rx(vx), .i_ry(vy), .o_rrgb(o_vga_rgb));
  // sync and enable delayed one cycle to meet the frame buffer's registered read
  reg de_d = 1'b0, hs_d = 1'b1, vs_d = 1'b1;
  always @(posedge clk) begin
    de_d <= de;
    hs_d <= hs;
    vs_d <= vs;
  end
  assign o_de = de_d;
  assign o_hsync = hs_d;
  assign o_vsync = vs_d;
endmodule
