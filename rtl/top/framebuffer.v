`default_nettype none
// framebuffer: two RGB888 buffers of MAX_W x MAX_H. The GPU writes the back buffer; at a
// frame's end (i_swap) the buffers trade places, so the VGA side never shows a frame being
// drawn (the source drew into the one buffer it displayed).
module framebuffer #(
    parameter integer MAX_W = 640,  // stride and largest width
    parameter integer MAX_H = 480   // largest height
) (
    input  wire        clk,       // clock
    input  wire        i_we,      // write a pixel into the back buffer
    input  wire [9:0]  i_wx,      // its column
    input  wire [9:0]  i_wy,      // its row
    input  wire [23:0] i_wrgb,    // its colour
    input  wire        i_swap,    // make the back buffer the front one
    input  wire [9:0]  i_rx,      // read column (front buffer)
    input  wire [9:0]  i_ry,      // read row
    output reg  [23:0] o_rrgb     // colour at (i_rx, i_ry), one cycle later; 0 outside
);
  localparam integer N = MAX_W * MAX_H;
  localparam integer AW = $clog2(2 * N);
  reg [23:0] mem[0:2*N-1];
  reg front = 1'b0;
  initial o_rrgb = 24'd0;
  localparam [AW-1:0] STRIDE = MAX_W[AW-1:0];
  localparam [AW-1:0] HALF = N[AW-1:0];
  wire [AW-1:0] woff = {{(AW-10){1'b0}}, i_wy} * STRIDE + {{(AW-10){1'b0}}, i_wx};
  wire [AW-1:0] roff = {{(AW-10){1'b0}}, i_ry} * STRIDE + {{(AW-10){1'b0}}, i_rx};
  wire [AW-1:0] waddr = woff + (front ? {AW{1'b0}} : HALF);
  wire [AW-1:0] raddr = roff + (front ? HALF : {AW{1'b0}});
  wire in_frame = i_rx < 10'(MAX_W) && i_ry < 10'(MAX_H);
  always @(posedge clk) begin
    if (i_we) mem[waddr] <= i_wrgb;
    o_rrgb <= in_frame ? mem[raddr] : 24'd0;
    if (i_swap) front <= !front;
  end
endmodule
