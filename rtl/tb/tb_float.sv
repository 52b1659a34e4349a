`default_nettype none
`include "fp_defs.vh"
// tb_float: streams Rust-written vectors (tests/vectors/float_f<FRAC>/<op>.hex, one per
// line: a, b, r0, r1, r2 as 32-bit hex words) through every float block, one new vector
// per cycle, and checks each result bit for bit. Pipelined results are matched in the
// order their o_valid rises, and each must rise exactly its declared latency after input.
module tb_float;
  localparam integer W = `FP_W;
  localparam integer N = `TB_N;  // vectors per op, passed by the Makefile
  reg clk = 1'b0;
  reg [159:0] v_add[0:N-1], v_mul[0:N-1], v_cmp[0:N-1], v_pow2[0:N-1], v_fint[0:N-1];
  reg [159:0] v_tint[0:N-1], v_rsqrt[0:N-1], v_wrap[0:N-1], v_absneg[0:N-1];
  initial begin
    $readmemh({`TB_DIR, "/add.hex"}, v_add);
    $readmemh({`TB_DIR, "/mul.hex"}, v_mul);
    $readmemh({`TB_DIR, "/cmp.hex"}, v_cmp);
    $readmemh({`TB_DIR, "/pow2.hex"}, v_pow2);
    $readmemh({`TB_DIR, "/from_int.hex"}, v_fint);
    $readmemh({`TB_DIR, "/to_int.hex"}, v_tint);
    $readmemh({`TB_DIR, "/rsqrt.hex"}, v_rsqrt);
    $readmemh({`TB_DIR, "/wrap.hex"}, v_wrap);
    $readmemh({`TB_DIR, "/absneg.hex"}, v_absneg);
  end
  function automatic [31:0] fld(input [159:0] v, input integer i);  // field i: 0 = a .. 4 = r2
    fld = v[159-32*i-:32];
  endfunction

  integer cyc = 0;
  wire in_valid = cyc < N;
  wire [31:0] idx = (cyc < N) ? cyc : 0;
  integer errors = 0;

  // ---- pipelined blocks
  wire add_v, sub_v, mul_v, fint_v, tint_v, rsq_v, wrap_v;
  wire [W-1:0] add_y, sub_y, mul_y, fint_y, rsq_y, wrap_y;
  wire signed [15:0] tint_y;
  wire [159:0] va = v_add[idx], vm = v_mul[idx], vfi = v_fint[idx], vti = v_tint[idx];
  wire [159:0] vr = v_rsqrt[idx], vw = v_wrap[idx];
  wire [159:0] vc = v_cmp[idx], vp = v_pow2[idx], van = v_absneg[idx];
  wire [31:0] va_0 = va[159-:32];
  wire [31:0] va_1 = va[127-:32];
  wire [31:0] van_0 = van[159-:32];
  wire [31:0] vc_0 = vc[159-:32];
  wire [31:0] vc_1 = vc[127-:32];
  wire [31:0] vfi_0 = vfi[159-:32];
  wire [31:0] vm_0 = vm[159-:32];
  wire [31:0] vm_1 = vm[127-:32];
  wire [31:0] vp_0 = vp[159-:32];
  wire [31:0] vp_1 = vp[127-:32];
  wire [31:0] vr_0 = vr[159-:32];
  wire [31:0] vti_0 = vti[159-:32];
  wire [31:0] vw_0 = vw[159-:32];
  wire [31:0] vw_1 = vw[127-:32];
  fp_add u_add (.clk(clk), .i_valid(in_valid), .i_a(va_0[W-1:0]), .i_b(va_1[W-1:0]), .o_valid(add_v), .o_sum(add_y));
  fp_add u_sub (.clk(clk), .i_valid(in_valid), .i_a(va_0[W-1:0]), .i_b({~va_1[W-1], va_1[W-2:0]}), .o_valid(sub_v), .o_sum(sub_y));
  fp_mul u_mul (.clk(clk), .i_valid(in_valid), .i_a(vm_0[W-1:0]), .i_b(vm_1[W-1:0]), .o_valid(mul_v), .o_prod(mul_y));
  fp_from_int #(.IW(16)) u_fint (.clk(clk), .i_valid(in_valid), .i_int(vfi_0[15:0]), .o_valid(fint_v), .o_y(fint_y));
  fp_to_int #(.OW(16)) u_tint (.clk(clk), .i_valid(in_valid), .i_a(vti_0[W-1:0]), .o_valid(tint_v), .o_int(tint_y));
  fp_rsqrt u_rsq (.clk(clk), .i_valid(in_valid), .i_a(vr_0[W-1:0]), .o_valid(rsq_v), .o_y(rsq_y));
  fp_wrap_pow2 u_wrap (.clk(clk), .i_valid(in_valid), .i_a(vw_0[W-1:0]), .i_k(vw_1[3:0]), .o_valid(wrap_v), .o_y(wrap_y));

  // ---- combinational blocks, checked in the cycle they are fed
  wire cmp_lt;
  wire [W-1:0] cmp_min, cmp_max, pow2_y, abs_y, neg_y;
  fp_cmp u_cmp (.i_a(vc_0[W-1:0]), .i_b(vc_1[W-1:0]), .o_lt(cmp_lt), .o_min(cmp_min), .o_max(cmp_max));
  fp_mul_pow2 u_pow2 (.i_a(vp_0[W-1:0]), .i_n(vp_1[7:0]), .o_y(pow2_y));
  fp_abs u_abs (.i_a(van_0[W-1:0]), .o_abs(abs_y));
  fp_neg u_neg (.i_a(van_0[W-1:0]), .o_neg(neg_y));

  integer n_add = 0, n_sub = 0, n_mul = 0, n_fint = 0, n_tint = 0, n_rsq = 0, n_wrap = 0;
  task automatic check(input [255:0] name, input integer i, input [31:0] got, input [31:0] want, input integer lat);
    if (got != want || (cyc - i) != lat) begin
      if (errors < 20) $display("MISMATCH %0s vector %0d: got %08x want %08x (after %0d cycles, latency %0d)", name, i, got, want, cyc - i, lat);
      errors = errors + 1;
    end
  endtask
  always #1 clk = ~clk;
  always @(posedge clk) begin
    if (in_valid) begin
      check("cmp.min", cyc, {{(32-W){1'b0}}, cmp_min}, fld(vc, 2), 0);
      check("cmp.max", cyc, {{(32-W){1'b0}}, cmp_max}, fld(vc, 3), 0);
      check("cmp.lt", cyc, {31'd0, cmp_lt}, fld(vc, 4), 0);
      check("pow2", cyc, {{(32-W){1'b0}}, pow2_y}, fld(vp, 2), 0);
      check("abs", cyc, {{(32-W){1'b0}}, abs_y}, fld(van, 2), 0);
      check("neg", cyc, {{(32-W){1'b0}}, neg_y}, fld(van, 3), 0);
    end
    if (add_v) begin check("add", n_add, {{(32-W){1'b0}}, add_y}, fld(v_add[n_add], 2), `FP_ADD_LAT); n_add = n_add + 1; end
    if (sub_v) begin check("sub", n_sub, {{(32-W){1'b0}}, sub_y}, fld(v_add[n_sub], 3), `FP_ADD_LAT); n_sub = n_sub + 1; end
    if (mul_v) begin check("mul", n_mul, {{(32-W){1'b0}}, mul_y}, fld(v_mul[n_mul], 2), `FP_MUL_LAT); n_mul = n_mul + 1; end
    if (fint_v) begin check("from_int", n_fint, {{(32-W){1'b0}}, fint_y}, fld(v_fint[n_fint], 2), `FP_CVT_LAT); n_fint = n_fint + 1; end
    if (tint_v) begin check("to_int", n_tint, {{16{tint_y[15]}}, tint_y}, fld(v_tint[n_tint], 2), `FP_CVT_LAT); n_tint = n_tint + 1; end
    if (rsq_v) begin check("rsqrt", n_rsq, {{(32-W){1'b0}}, rsq_y}, fld(v_rsqrt[n_rsq], 2), `FP_RSQRT_LAT); n_rsq = n_rsq + 1; end
    if (wrap_v) begin check("wrap", n_wrap, {{(32-W){1'b0}}, wrap_y}, fld(v_wrap[n_wrap], 2), `FP_WRAP_LAT); n_wrap = n_wrap + 1; end
    cyc <= cyc + 1;
    if (cyc == N + 16) begin
      if (n_add != N || n_sub != N || n_mul != N || n_fint != N || n_tint != N || n_rsq != N || n_wrap != N) begin
        $display("FAIL: result counts add %0d sub %0d mul %0d from_int %0d to_int %0d rsqrt %0d wrap %0d of %0d", n_add, n_sub, n_mul, n_fint, n_tint, n_rsq, n_wrap, N);
        errors = errors + 1;
      end
      if (errors != 0) begin $display("FAIL tb_float FRAC=%0d: %0d mismatches", `FP_FRAC, errors); $fatal(1, "float vectors"); end
      else $display("PASS tb_float FRAC=%0d: %0d vectors x 13 results each bit-exact", `FP_FRAC, N);
      $finish;
    end
  end
endmodule
