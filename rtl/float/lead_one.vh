// lead_one.vh: position of the highest set bit of a 64- or 32-bit word (0 for 0), by binary search
// in six (five) steps, included inside module bodies. A loop over every bit gives the same result
// but simulates several times slower in Verilator and builds a longer priority chain.
function automatic [5:0] lead_one64(input [63:0] v);
  reg [63:0] t;
  reg [5:0] p;
  begin
    t = v;
    p = 6'd0;
    if (t[63:32] != 32'd0) begin p = p + 6'd32; t = t >> 32; end
    if (t[31:16] != 16'd0) begin p = p + 6'd16; t = t >> 16; end
    if (t[15:8] != 8'd0) begin p = p + 6'd8; t = t >> 8; end
    if (t[7:4] != 4'd0) begin p = p + 6'd4; t = t >> 4; end
    if (t[3:2] != 2'd0) begin p = p + 6'd2; t = t >> 2; end
    if (t[1]) p = p + 6'd1;
    lead_one64 = p;
  end
endfunction
// lead_one32: the same for a 32-bit word, in five steps (the adder's sum is at most 28 bits).
function automatic [4:0] lead_one32(input [31:0] v);
  reg [31:0] t;
  reg [4:0] p;
  begin
    t = v;
    p = 5'd0;
    if (t[31:16] != 16'd0) begin p = p + 5'd16; t = t >> 16; end
    if (t[15:8] != 8'd0) begin p = p + 5'd8; t = t >> 8; end
    if (t[7:4] != 4'd0) begin p = p + 5'd4; t = t >> 4; end
    if (t[3:2] != 2'd0) begin p = p + 5'd2; t = t >> 2; end
    if (t[1]) p = p + 5'd1;
    lead_one32 = p;
  end
endfunction
