// fp_const.vh: elaboration-time float constants, included inside a module body.
// They truncate exactly as the Rust model's fpga::float::Fmt::{from_int, recip_int} do.
function automatic [`FP_W-1:0] fp_const_int(input integer n);  // float(n), 1 <= n < 2^30
  integer k, i;
  reg [63:0] m;
  begin
    k = 0;
    for (i = 0; i < 31; i = i + 1) if ((n >> i) != 0) k = i;
    m = 64'(n);
    m = (k >= `FP_FRAC) ? (m >> (k - `FP_FRAC)) : (m << (`FP_FRAC - k));
    fp_const_int = {1'b0, 8'(127 + k), m[`FP_FRAC-1:0]};
  end
endfunction
function automatic [`FP_W-1:0] fp_const_recip(input integer n);  // float(1/n), truncated
  integer k, i;
  /* verilator lint_off UNUSEDSIGNAL */
  reg [63:0] q;  // quotient, only its top F+2 bits are significant
  /* verilator lint_on UNUSEDSIGNAL */
  begin
    k = 0;
    for (i = 0; i < 31; i = i + 1) if ((n >> i) != 0) k = i;
    q = (64'd1 << (`FP_FRAC + k + 1)) / 64'(n);
    if (q[`FP_FRAC+1]) fp_const_recip = {1'b0, 8'(127 - k), {`FP_FRAC{1'b0}}};  // n = 2^k
    else fp_const_recip = {1'b0, 8'(127 - k - 1), q[`FP_FRAC-1:0]};
  end
endfunction
