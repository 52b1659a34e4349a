`default_nettype none
// vga_timing: 640x480 at 60 Hz, 800x525 total, for a 25.175 MHz pixel clock (i_ce marks
// pixel-clock cycles when the system clock is faster). Sync pulses are active low.
module vga_timing (
    input  wire       clk,      // clock
    input  wire       i_ce,     // pixel clock enable
    output reg  [9:0] o_x,      // current column, 0..799
    output reg  [9:0] o_y,      // current row, 0..524
    output wire       o_de,     // inside the visible 640x480
    output wire       o_hsync,  // horizontal sync (low during 656..751)
    output wire       o_vsync,  // vertical sync (low during rows 490..491)
    output wire       o_vblank  // one cycle at the start of the vertical blank (row 480)
);
  localparam [9:0] H_VIS = 10'd640, H_FP = 10'd16, H_SYNC = 10'd96, H_TOT = 10'd800;
  localparam [9:0] V_VIS = 10'd480, V_FP = 10'd10, V_SYNC = 10'd2, V_TOT = 10'd525;
  initial begin o_x = 10'd0; o_y = 10'd0; end
  always @(posedge clk) if (i_ce) begin
    if (o_x == H_TOT - 10'd1) begin
      o_x <= 10'd0;
      o_y <= (o_y == V_TOT - 10'd1) ? 10'd0 : o_y + 10'd1;
    end else o_x <= o_x + 10'd1;
  end
  assign o_de = o_x < H_VIS && o_y < V_VIS;
  assign o_hsync = !(o_x >= H_VIS + H_FP && o_x < H_VIS + H_FP + H_SYNC);
  assign o_vsync = !(o_y >= V_VIS + V_FP && o_y < V_VIS + V_FP + V_SYNC);
  assign o_vblank = i_ce && o_x == 10'd0 && o_y == V_VIS;
endmodule
