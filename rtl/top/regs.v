`default_nettype none
`include "fp_defs.vh"
// regs: the register file the host writes (the source's PIO over the lightweight bridge).
// Writes land in shadow registers; a write of 1 to CTRL copies them all into the active
// set the GPU reads and starts a frame, so a frame never sees half-written registers.
// Map (word addresses, 32-bit data; floats in the low `FP_W bits):
//   0x00 CTRL (bit 0: start)   0x01 WIDTH   0x02 HEIGHT   0x03-0x05 EYE x, y, z
//   0x06-0x0E LOOK-AT rows m00 m01 m02 m10 .. m22   0x0F ZPLANE   0x10 EPS   0x11 MAX_DEPTH
//   0x12 SHIFTS {fog, b, g, r} signed bytes   0x13 ENABLES {fog, b, g, r}   0x14 REP (0..15)
//   0x15 ITER_CAP   0x16 SHADE   0x18-0x1B PARAM 0..3
module regs (
    input  wire               clk,      // clock
    input  wire               i_we,     // write strobe
    input  wire [5:0]         i_addr,   // word address
    input  wire [31:0]        i_data,   // data
    output reg                o_start,  // one-cycle start pulse (after the copy)
    output reg  [9:0]         o_w,      // active frame width
    output reg  [9:0]         o_h,      // active frame height
    output reg  [3*`FP_W-1:0] o_eye,    // active eye
    output reg  [9*`FP_W-1:0] o_m,      // active look-at rows
    output reg  [`FP_W-1:0]   o_zplane, // active image plane distance
    output reg  [`FP_W-1:0]   o_eps,    // active hit threshold
    output reg  [`FP_W-1:0]   o_maxd,   // active miss depth
    output reg  [31:0]        o_shift,  // active colour shifts
    output reg  [3:0]         o_en,     // active enables
    output reg  [3:0]         o_rep,    // active repetition power
    output reg  [15:0]        o_cap,    // active iteration cap
    output reg  [7:0]         o_shade,  // active shading
    output reg  [4*`FP_W-1:0] o_par     // active scene parameters
);
  localparam integer W = `FP_W;
  /* verilator lint_off UNUSEDSIGNAL */
  reg [31:0] shadow[0:31];  // float registers use only their low W bits
  /* verilator lint_on UNUSEDSIGNAL */
  integer i;
  initial begin
    for (i = 0; i < 32; i = i + 1) shadow[i] = 32'd0;
    o_start = 1'b0; o_w = 10'd0; o_h = 10'd0; o_eye = 0; o_m = 0; o_zplane = 0; o_eps = 0; o_maxd = 0;
    o_shift = 0; o_en = 0; o_rep = 0; o_cap = 0; o_shade = 0; o_par = 0;
  end
  always @(posedge clk) begin
    o_start <= 1'b0;
    if (i_we && i_addr != 6'd0 && i_addr < 6'd32) shadow[i_addr[4:0]] <= i_data;
    if (i_we && i_addr == 6'd0 && i_data[0]) begin
      o_start <= 1'b1;
      o_w <= shadow[1][9:0];
      o_h <= shadow[2][9:0];
      o_eye <= {shadow[3][W-1:0], shadow[4][W-1:0], shadow[5][W-1:0]};
      o_m <= {shadow[6][W-1:0], shadow[7][W-1:0], shadow[8][W-1:0], shadow[9][W-1:0], shadow[10][W-1:0],
              shadow[11][W-1:0], shadow[12][W-1:0], shadow[13][W-1:0], shadow[14][W-1:0]};
      o_zplane <= shadow[15][W-1:0];
      o_eps <= shadow[16][W-1:0];
      o_maxd <= shadow[17][W-1:0];
      o_shift <= shadow[18];
      o_en <= shadow[19][3:0];
      o_rep <= shadow[20][3:0];
      o_cap <= shadow[21][15:0];
      o_shade <= shadow[22][7:0];
      o_par <= {shadow[24][W-1:0], shadow[25][W-1:0], shadow[26][W-1:0], shadow[27][W-1:0]};
    end
  end
endmodule
