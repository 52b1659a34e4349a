`default_nettype none
// delay: q(t) = d(t - N). N = 0 is a wire, N <= 2 a shift register, longer delays a
// circular buffer (one write and one read per cycle, whatever N is: cheap in Verilator and
// a RAM on an FPGA). Every pipeline alignment in the design goes through this module.
module delay #(
    parameter integer WIDTH = 1,  // bits per word
    parameter integer N = 1       // delay in cycles
) (
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire             clk,  // clock (unused when N = 0)
    /* verilator lint_on UNUSEDSIGNAL */
    input  wire [WIDTH-1:0] d,    // input word
    output wire [WIDTH-1:0] q     // d delayed by N cycles
);
  generate
    if (N == 0) begin : g_wire
      assign q = d;
    end else if (N <= 2) begin : g_shift
      reg [WIDTH-1:0] r[0:N-1];
      integer i;
      initial for (i = 0; i < N; i = i + 1) r[i] = {WIDTH{1'b0}};
      always @(posedge clk) begin
        r[0] <= d;
        for (i = 1; i < N; i = i + 1) r[i] <= r[i-1];
      end
      assign q = r[N-1];
    end else begin : g_ring
      // N-1 words in the ring plus the output register give exactly N cycles.
      localparam integer M = N - 1;
      localparam integer AW = (M <= 2) ? 1 : $clog2(M);
      localparam integer LASTI = M - 1;
      localparam [AW-1:0] LAST = LASTI[AW-1:0];
      reg [WIDTH-1:0] mem[0:M-1];
      reg [WIDTH-1:0] out = {WIDTH{1'b0}};
      reg [AW-1:0] ptr = {AW{1'b0}};
      integer j;
      // zeroed so that valid bits travelling through start out clear
      initial for (j = 0; j < M; j = j + 1) mem[j] = {WIDTH{1'b0}};
      always @(posedge clk) begin
        out <= mem[ptr];
        mem[ptr] <= d;
        ptr <= (ptr == LAST) ? {AW{1'b0}} : ptr + 1'b1;
      end
      assign q = out;
    end
  endgenerate
endmodule
