`default_nettype none
`include "scene_defs.vh"
`include "march_state.vh"
// march_core: one ray-marching step for the pixel in the state word. d = sdf(pos); a hit
// when d < eps; otherwise pos += d * dir, depth += d, iter += 1, then a miss when
// depth >= max_depth or a cap when iter >= iter_cap. Finished (or empty) slots pass through
// untouched. Latency CORE_LAT = scene latency + mul + add; the whole state word travels in
// one delay line beside the SDF, so every result meets its own pixel.
module march_core #(
    parameter integer SCENE = 0  // scene id
) (
    input  wire               clk,      // clock
    input  wire [`ST_W-1:0]   i_st,     // pixel state in
    input  wire [4*`FP_W-1:0] i_par,    // scene parameters
    input  wire [3:0]         i_rep,    // repetition power
    input  wire [`FP_W-1:0]   i_eps,    // hit threshold
    input  wire [`FP_W-1:0]   i_maxd,   // miss depth
    input  wire [15:0]        i_cap,    // iteration cap
    output wire [`ST_W-1:0]   o_st      // pixel state out, CORE_LAT cycles later
);
  localparam integer W = `FP_W;
  localparam integer SDF_LAT = `SCENE_LAT(SCENE);
  localparam integer STEP_LAT = `FP_MUL_LAT + `FP_ADD_LAT;
  wire [W-1:0] d;
  /* verilator lint_off UNUSEDSIGNAL */
  wire dv, sv, pv, zv;  // the state word's own valid bit is the one used
  /* verilator lint_on UNUSEDSIGNAL */
  // only a pixel still marching enables the SDF and step units (their clock enables)
  wire marching = i_st[`ST_VALID] && i_st[`ST_STATUS] == `S_ACTIVE;
  scene_sdf #(.SCENE(SCENE)) u_sdf (.clk(clk), .i_valid(marching), .i_p(i_st[`ST_POS]), .i_par(i_par), .i_rep(i_rep), .o_valid(dv), .o_d(d));
  wire [`ST_W-1:0] st1, st2;
  delay #(.WIDTH(`ST_W), .N(SDF_LAT)) u_d1 (.clk(clk), .d(i_st), .q(st1));
  wire hit1;
  fp_cmp u_hit (.i_a(d), .i_b(i_eps), .o_lt(hit1), .o_min(), .o_max());
  // step: pos + d * dir, and depth + d (delayed to the same cycle)
  wire [3*W-1:0] step, pos_d, pos_n;
  wire [W-1:0] depth_a, depth_n;
  vec_scale u_step (.clk(clk), .i_valid(dv), .i_v(st1[`ST_DIR]), .i_s(d), .o_valid(sv), .o_v(step));
  delay #(.WIDTH(3 * W), .N(`FP_MUL_LAT)) u_dp (.clk(clk), .d(st1[`ST_POS]), .q(pos_d));
  vec_add u_pos (.clk(clk), .i_valid(sv), .i_a(pos_d), .i_b(step), .o_valid(pv), .o_sum(pos_n));
  fp_add u_depth (.clk(clk), .i_valid(dv), .i_a(st1[`ST_DEPTH]), .i_b(d), .o_valid(zv), .o_sum(depth_a));
  delay #(.WIDTH(W), .N(STEP_LAT - `FP_ADD_LAT)) u_dz (.clk(clk), .d(depth_a), .q(depth_n));
  wire hit2;
  delay #(.WIDTH(`ST_W + 1), .N(STEP_LAT)) u_d2 (.clk(clk), .d({hit1, st1}), .q({hit2, st2}));

  wire active = st2[`ST_VALID] && st2[`ST_STATUS] == `S_ACTIVE;
  wire [15:0] iter_n = st2[`ST_ITER] + 16'd1;
  wire near;  // depth < max_depth
  fp_cmp u_far (.i_a(depth_n), .i_b(i_maxd), .o_lt(near), .o_min(), .o_max());
  wire [1:0] status_n = !near ? `S_MISS : (iter_n >= i_cap) ? `S_CAP : `S_ACTIVE;
  reg [`ST_W-1:0] out;
  always @(*) begin
    out = st2;
    if (active) begin
      if (hit2) out[`ST_STATUS] = `S_HIT;
      else begin
        out[`ST_STATUS] = status_n;
        out[`ST_ITER] = iter_n;
        out[`ST_POS] = pos_n;
        out[`ST_DEPTH] = depth_n;
      end
    end
  end
  assign o_st = out;
endmodule
