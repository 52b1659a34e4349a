`default_nettype none
`include "scene_defs.vh"
// scene_sdf: the distance field of scene SCENE (a build-time parameter, so a build holds
// only that scene's hardware). Scene parameters p0..p3 and the repetition power come from
// the registers. Latency `SCENE_LAT(SCENE). The scenes, their ids and levels are those of
// the table scenes/scenes.json (scene_defs.vh is generated from it).
module scene_sdf #(
    parameter integer SCENE = 0  // scene id: `SCENE_<NAME> of scene_defs.vh
) (
    input  wire               clk,      // clock
    input  wire               i_valid,  // point valid
    input  wire [3*`FP_W-1:0] i_p,      // point {x, y, z}
    /* verilator lint_off UNUSEDSIGNAL */
    input  wire [4*`FP_W-1:0] i_par,    // scene parameters {p0, p1, p2, p3} (scenes use some)
    input  wire [3:0]         i_rep,    // repetition power (crosses only)
    /* verilator lint_on UNUSEDSIGNAL */
    output wire               o_valid,  // o_d valid `SCENE_LAT(SCENE) cycles later
    output wire [`FP_W-1:0]   o_d       // distance
);
  localparam integer W = `FP_W;
  /* verilator lint_off UNUSEDSIGNAL */  // each scene uses some of them
  wire [W-1:0] p0 = i_par[3*W+:W], p1 = i_par[2*W+:W], p2 = i_par[W+:W];
  /* verilator lint_on UNUSEDSIGNAL */
  generate
    if (SCENE == `SCENE_BOX) begin : g_box
      sdf_box u (.clk(clk), .i_valid(i_valid), .i_p(i_p), .i_b({p0, p0, p0}), .o_valid(o_valid), .o_d(o_d));
    end else if (SCENE == `SCENE_CROSSES) begin : g_crosses
      wire [3*W-1:0] q;
      wire qv;
      sdf_repeat u_r (.clk(clk), .i_valid(i_valid), .i_p(i_p), .i_k(i_rep), .o_valid(qv), .o_q(q));
      sdf_cross u_c (.clk(clk), .i_valid(qv), .i_p(q), .i_r(p0), .o_valid(o_valid), .o_d(o_d));
    end else if (SCENE == `SCENE_BOX_MINUS_SPHERE) begin : g_bms
      wire [W-1:0] db, ds;
      wire vb, vs;
      sdf_box u_b (.clk(clk), .i_valid(i_valid), .i_p(i_p), .i_b({p0, p0, p0}), .o_valid(vb), .o_d(db));
      sdf_sphere u_s (.clk(clk), .i_valid(i_valid), .i_p(i_p), .i_r(p1), .o_valid(vs), .o_d(ds));
      sdf_combine #(.OP(`SDF_OP_DIFFERENCE), .LAT_A(`SDF_BOX_LAT), .LAT_B(`SDF_SPHERE_LAT)) u_op (
          .clk(clk), .i_valid((`SDF_BOX_LAT >= `SDF_SPHERE_LAT) ? vb : vs), .i_a(db), .i_b(ds), .o_valid(o_valid), .o_d(o_d));
    end else if (SCENE == `SCENE_SHAPES) begin : g_shapes
      localparam integer LAT_I = `SDF_OP_LAT(`SDF_BOX_LAT, `SDF_SPHERE_LAT);
      wire [W-1:0] db, ds, di, dp;
      wire vb, vs, vi, vp;
      sdf_box u_b (.clk(clk), .i_valid(i_valid), .i_p(i_p), .i_b({p0, p0, p0}), .o_valid(vb), .o_d(db));
      sdf_sphere u_s (.clk(clk), .i_valid(i_valid), .i_p(i_p), .i_r(p1), .o_valid(vs), .o_d(ds));
      sdf_combine #(.OP(`SDF_OP_INTERSECTION), .LAT_A(`SDF_BOX_LAT), .LAT_B(`SDF_SPHERE_LAT)) u_i (
          .clk(clk), .i_valid((`SDF_BOX_LAT >= `SDF_SPHERE_LAT) ? vb : vs), .i_a(db), .i_b(ds), .o_valid(vi), .o_d(di));
      sdf_plane u_p (.clk(clk), .i_valid(i_valid), .i_p(i_p), .i_h(p2), .o_valid(vp), .o_d(dp));
      sdf_combine #(.OP(`SDF_OP_UNION), .LAT_A(LAT_I), .LAT_B(`SDF_PLANE_LAT)) u_u (
          .clk(clk), .i_valid((LAT_I >= `SDF_PLANE_LAT) ? vi : vp), .i_a(di), .i_b(dp), .o_valid(o_valid), .o_d(o_d));
    end else if (SCENE == `SCENE_MENGER) begin : g_menger
      sdf_menger #(.LEVELS(`SCENE_MENGER_LEVELS)) u (.clk(clk), .i_valid(i_valid), .i_p(i_p), .o_valid(o_valid), .o_d(o_d));
    end else begin : g_sierpinski
      sdf_sierpinski #(.LEVELS(`SCENE_SIERPINSKI_LEVELS)) u (.clk(clk), .i_valid(i_valid), .i_p(i_p), .o_valid(o_valid), .o_d(o_d));
    end
  endgenerate
endmodule
