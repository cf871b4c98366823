// Intersection unit: Moller-Trumbore in the model's operation order
// (cpp/model/intersect.hpp), three stages (preprocess, core, normalize + hit test), with the
// frustum-vs-box culling test sharing the core's dot-product modules.
//
// Fold = 1: 2 cross + 4 dot modules (24 core multipliers), one request per cycle.
// Fold = 2: 1 cross + 2 dot modules (12 core multipliers); operands chosen by the odd/even
//           phase of each request (phase A: P = D x E2, det = P.E1, u' = P.T; phase B:
//           Q = T x E1, t' = Q.E2, v' = Q.D); one request every two cycles.
// Cull = 1: a request with in_cull_i set is a frustum (4 planes n.p + d >= 0 inside) against
//           an axis-aligned box. The dot modules compute n_k . p_k (p_k the box corner
//           furthest along n_k, chosen by the sign bits of n_k), one extra adder per dot
//           module adds d_k, one comparator per dot module tests s_k < 0. Fold 1 does the 4
//           planes at once on the 4 dot modules; Fold 2 does planes 0,1 in phase A and 2,3
//           in phase B on its 2 dot modules.
//
// Flow control: the datapath never stalls. A request is accepted when in_valid_i and
// in_ready_o; its result leaves the pipeline exactly Latency cycles later and enters an
// output FIFO of OutDepth entries. A credit counter (requests accepted and not yet popped)
// keeps in_ready_o low while the FIFO could overflow, so no result is ever lost or
// duplicated under any out_ready_i pattern. Results return in acceptance order.
// in_ready_o depends only on state (not on in_valid_i). With out_ready_i held high the unit
// accepts one request every Fold cycles; out_valid_o rises Latency + 1 cycles after accept.
module iu #(
  parameter int unsigned Fold      = trisect_pkg::IuFold,
  parameter int unsigned Cull      = 32'(trisect_pkg::IuCull),  // 0 or 1 (int: settable by -G)
  parameter int unsigned TagBits   = trisect_pkg::IuTagBits,
  parameter int unsigned AddStages = trisect_pkg::IuAddStages,
  parameter int unsigned MulStages = trisect_pkg::IuMulStages,
  parameter int unsigned RecStages = trisect_pkg::IuRecStages,
  parameter int unsigned CmpStages = trisect_pkg::IuCmpStages,
  // 0 = the smallest depth that sustains full throughput (see DefaultDepth below)
  parameter int unsigned OutDepth  = 0
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  // request
  input  logic                    in_valid_i,
  output logic                    in_ready_o,
  input  logic [TagBits-1:0]      in_tag_i,
  input  logic                    in_cull_i,     // 1: culling request (ignored if !Cull)
  input  logic [2:0][31:0]        ray_o_i,
  input  logic [2:0][31:0]        ray_d_i,
  input  logic [31:0]             ray_tmin_i,
  input  logic [31:0]             ray_tmax_i,
  input  logic [2:0][31:0]        tri_v0_i,
  input  logic [2:0][31:0]        tri_v1_i,
  input  logic [2:0][31:0]        tri_v2_i,
  input  logic [31:0]             tri_id_i,
  input  logic [3:0][3:0][31:0]   cull_plane_i,  // plane k: [k][2:0] = n, [k][3] = d
  input  logic [2:0][31:0]        cull_lo_i,
  input  logic [2:0][31:0]        cull_hi_i,
  // result
  output logic                    out_valid_o,
  input  logic                    out_ready_i,
  output logic [TagBits-1:0]      out_tag_o,
  output logic                    out_cull_o,    // echo of the request's mode
  output logic                    out_hit_o,     // triangle: hit (0 for culling requests)
  output logic [31:0]             out_t_o,       // triangle: t, u, v, id (0 for culling)
  output logic [31:0]             out_u_o,
  output logic [31:0]             out_v_o,
  output logic [31:0]             out_id_o,
  output logic                    out_outside_o  // culling: box outside a plane (0 for triangles)
);

  import trisect_pkg::*;

  // Timeline, in cycles after acceptance (cycle 0).
  localparam int unsigned TCross = AddStages;                       // E1, E2, T ready
  localparam int unsigned TDot   = TCross + MulStages + AddStages;  // P (and Q) ready
  localparam int unsigned TNorm  = TDot + MulStages + 2 * AddStages;  // det .. v' ready
  // Fold 2 needs t' and v' (one cycle after det) before the scaling multipliers start.
  localparam int unsigned RecWait = (Fold == 2 && RecStages == 0) ? 1 : RecStages;
  localparam int unsigned TScale = TNorm + RecWait;                 // t' inv, u' inv, v' inv
  localparam int unsigned TCmp   = TScale + MulStages + AddStages;  // t, u, v, u+v ready
  localparam int unsigned TCullCmp = TNorm + AddStages;             // s_k ready (phase A)
  localparam int unsigned TCullOr  = TCullCmp + CmpStages + Fold - 1;  // outside bit ready
  localparam int unsigned Latency = TCmp + CmpStages;               // result into the FIFO
  localparam int unsigned DefaultDepth = (Latency + 1 + Fold - 1) / Fold + 1;
  localparam int unsigned Depth = (OutDepth != 0) ? OutDepth : DefaultDepth;
  localparam int unsigned CntBits = $clog2(Depth + 1);

  localparam logic [31:0] Zero = 32'h0000_0000;
  localparam logic [31:0] One  = 32'h3f80_0000;

  typedef logic [2:0][31:0] vec3_t;

  // ---- acceptance, credits, phase --------------------------------------------------------
  logic accept, pop, phase_q;
  logic [CntBits-1:0] credit_q;   // accepted and not yet popped

  assign pop        = out_valid_o && out_ready_i;
  assign in_ready_o = (credit_q < CntBits'(Depth)) && !phase_q;
  assign accept     = in_valid_i && in_ready_o;

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      credit_q <= '0;
      phase_q  <= 1'b0;
    end else begin
      credit_q <= credit_q + CntBits'(accept) - CntBits'(pop);
      // Fold 2: the cycle after an acceptance is that request's phase B.
      phase_q  <= (Fold == 2) && accept;
    end
  end

  // Request valid and mode, one entry per cycle of the timeline: req_valid[k] is the
  // acceptance of k cycles ago.
  logic [Latency:0]   req_valid, req_cull;
  logic [Latency-1:0] req_valid_q, req_cull_q;
  assign req_valid = {req_valid_q, accept};
  assign req_cull  = {req_cull_q, (Cull != 0) && in_cull_i};
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      req_valid_q <= '0;
      req_cull_q  <= '0;
    end else begin
      req_valid_q <= req_valid[Latency-1:0];
      req_cull_q  <= req_cull[Latency-1:0];
    end
  end

  // Side data that only waits: bounds to the comparators, id/tag/mode to the result.
  logic [31:0] tmin_c, tmax_c, id_r;
  logic [TagBits-1:0] tag_r;
  logic unused_side_valid;
  logic side_v0, side_v1;
  trisect_pipe #(.Width(64), .Depth(TCmp)) u_bounds_dly (
    .clk_i, .rst_ni, .valid_i(accept), .data_i({ray_tmin_i, ray_tmax_i}),
    .valid_o(side_v0), .data_o({tmin_c, tmax_c})
  );
  trisect_pipe #(.Width(32 + TagBits), .Depth(Latency)) u_id_dly (
    .clk_i, .rst_ni, .valid_i(accept), .data_i({tri_id_i, in_tag_i}),
    .valid_o(side_v1), .data_o({id_r, tag_r})
  );
  assign unused_side_valid = side_v0 ^ side_v1;

  // ---- preprocess: E1 = V1 - V0, E2 = V2 - V0, T = O - V0 (9 subtractors) ---------------
  vec3_t e1, e2, tv, d_x;
  logic [8:0] pre_valid;
  for (genvar i = 0; i < 3; i++) begin : gen_pre
    logic [2:0] unused_tag;
    fp_add #(.Stages(AddStages)) u_e1 (
      .clk_i, .rst_ni, .valid_i(accept), .sub_i(1'b1), .a_i(tri_v1_i[i]), .b_i(tri_v0_i[i]),
      .tag_i(1'b0), .valid_o(pre_valid[3*i]), .y_o(e1[i]), .tag_o(unused_tag[0])
    );
    fp_add #(.Stages(AddStages)) u_e2 (
      .clk_i, .rst_ni, .valid_i(accept), .sub_i(1'b1), .a_i(tri_v2_i[i]), .b_i(tri_v0_i[i]),
      .tag_i(1'b0), .valid_o(pre_valid[3*i+1]), .y_o(e2[i]), .tag_o(unused_tag[1])
    );
    fp_add #(.Stages(AddStages)) u_t (
      .clk_i, .rst_ni, .valid_i(accept), .sub_i(1'b1), .a_i(ray_o_i[i]), .b_i(tri_v0_i[i]),
      .tag_i(1'b0), .valid_o(pre_valid[3*i+2]), .y_o(tv[i]), .tag_o(unused_tag[2])
    );
  end
  logic d_x_valid;
  trisect_pipe #(.Width(96), .Depth(TCross)) u_d_dly (
    .clk_i, .rst_ni, .valid_i(accept), .data_i(ray_d_i), .valid_o(d_x_valid), .data_o(d_x)
  );

  // ---- culling operands wait for the dot modules ----------------------------------------
  typedef struct packed {
    logic [3:0][3:0][31:0] plane;
    vec3_t                 lo;
    vec3_t                 hi;
  } cull_op_t;

  // Box corner furthest along n: the sign bit of each n component picks lo or hi.
  function automatic vec3_t far_corner(input vec3_t n, input vec3_t lo, input vec3_t hi);
    vec3_t p;
    for (int i = 0; i < 3; i++) begin
      p[i] = n[i][31] ? lo[i] : hi[i];
    end
    return p;
  endfunction

  // dot module operands and results (Fold 1: 4 modules, Fold 2: 2)
  localparam int unsigned NumDot = 4 / Fold;
  localparam int unsigned NumCross = 2 / Fold;
  vec3_t [NumDot-1:0] dot_a, dot_b;
  logic  [NumDot-1:0][31:0] dot_y;
  logic  [NumDot-1:0] dot_valid;
  logic  dot_in_valid;
  vec3_t [NumCross-1:0] cross_a, cross_b, cross_c;
  logic  [NumCross-1:0] cross_valid;
  logic  cross_in_valid;

  // normalize-stage inputs, aligned to TNorm (det) and TScale (t', u', v')
  logic [31:0] det_n, tp_s, up_s, vp_s;

  // culling results
  logic outside_r;

  if (Fold == 1) begin : gen_fold1
    // cross modules at TCross: P = D x E2, Q = T x E1
    vec3_t e1_d, e2_d, tv_d, d_d;
    logic [3:0] unused_dly_valid;
    assign cross_in_valid = req_valid[TCross];
    assign cross_a = {tv, d_x};
    assign cross_b = {e1, e2};
    trisect_pipe #(.Width(96), .Depth(MulStages + AddStages)) u_e1_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e1), .valid_o(unused_dly_valid[0]), .data_o(e1_d));
    trisect_pipe #(.Width(96), .Depth(MulStages + AddStages)) u_e2_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e2), .valid_o(unused_dly_valid[1]), .data_o(e2_d));
    trisect_pipe #(.Width(96), .Depth(MulStages + AddStages)) u_tv_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(tv), .valid_o(unused_dly_valid[2]), .data_o(tv_d));
    trisect_pipe #(.Width(96), .Depth(MulStages + AddStages)) u_d_dly2 (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(d_x), .valid_o(unused_dly_valid[3]), .data_o(d_d));

    // dot modules at TDot: det = P.E1, t' = Q.E2, u' = P.T, v' = Q.D
    vec3_t [3:0] tri_a, tri_b;
    assign tri_a = {cross_c[1], cross_c[0], cross_c[1], cross_c[0]};
    assign tri_b = {d_d, tv_d, e2_d, e1_d};
    assign dot_in_valid = req_valid[TDot];

    if (Cull != 0) begin : gen_cull
      cull_op_t cop_d;
      logic cop_valid, unused_cop_valid;
      trisect_pipe #(.Width($bits(cull_op_t)), .Depth(TDot)) u_cop_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i({cull_plane_i, cull_lo_i, cull_hi_i}),
        .valid_o(cop_valid), .data_o(cop_d));
      assign unused_cop_valid = cop_valid;
      for (genvar k = 0; k < 4; k++) begin : gen_op
        assign dot_a[k] = req_cull[TDot] ? vec3_t'(cop_d.plane[k][2:0]) : tri_a[k];
        assign dot_b[k] = req_cull[TDot] ? far_corner(cop_d.plane[k][2:0], cop_d.lo, cop_d.hi)
                                         : tri_b[k];
      end
      // s_k = n_k . p_k + d_k; outside when any s_k < 0
      logic [3:0][31:0] dk_d;
      logic dk_valid, unused_dk_valid;
      trisect_pipe #(.Width(128), .Depth(MulStages + 2 * AddStages)) u_dk_dly (
        .clk_i, .rst_ni, .valid_i(1'b0),
        .data_i({cop_d.plane[3][3], cop_d.plane[2][3], cop_d.plane[1][3], cop_d.plane[0][3]}),
        .valid_o(dk_valid), .data_o(dk_d));
      assign unused_dk_valid = dk_valid;
      logic [3:0] neg;
      for (genvar k = 0; k < 4; k++) begin : gen_plane
        logic [31:0] s;
        logic s_valid, unused_s_valid, unused_tag, unused_cmp;
        logic [31:0] unused_mm0, unused_mm1;
        fp_add #(.Stages(AddStages)) u_add_d (
          .clk_i, .rst_ni, .valid_i(req_valid[TNorm]), .sub_i(1'b0), .a_i(dot_y[k]), .b_i(dk_d[k]),
          .tag_i(1'b0), .valid_o(s_valid), .y_o(s), .tag_o(unused_tag));
        logic [3:0] unused_c;
        fp_cmp #(.Stages(CmpStages)) u_lt0 (
          .clk_i, .rst_ni, .valid_i(s_valid), .a_i(s), .b_i(Zero), .tag_i(1'b0),
          .valid_o(unused_c[0]), .lt_o(neg[k]), .le_o(unused_c[1]), .eq_o(unused_c[2]),
          .min_o(unused_mm0), .max_o(unused_mm1), .tag_o(unused_c[3]));
        assign unused_s_valid = s_valid;
        assign unused_cmp = ^{unused_mm0, unused_mm1};
      end
      logic out_valid_unused;
      trisect_pipe #(.Width(1), .Depth(Latency - TCullOr)) u_out_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i(|neg), .valid_o(out_valid_unused),
        .data_o(outside_r));
    end else begin : gen_no_cull
      logic unused_cull_ops;
      assign unused_cull_ops = ^{cull_plane_i, cull_lo_i, cull_hi_i};
      assign dot_a = tri_a;
      assign dot_b = tri_b;
      assign outside_r = 1'b0;
    end

    // normalize inputs: det at TNorm; t', u', v' wait RecStages for the reciprocal
    assign det_n = dot_y[0];
    logic scale_valid_unused;
    trisect_pipe #(.Width(96), .Depth(RecWait)) u_tuv_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i({dot_y[1], dot_y[2], dot_y[3]}),
      .valid_o(scale_valid_unused), .data_o({tp_s, up_s, vp_s}));

  end else begin : gen_fold2
    // phase B of the request at a stage = the request one cycle older is there
    logic cross_phase_b, dot_phase_b;
    assign cross_phase_b = req_valid[TCross+1];
    assign dot_phase_b   = req_valid[TDot+1];
    assign cross_in_valid = req_valid[TCross] || cross_phase_b;
    assign dot_in_valid   = req_valid[TDot] || dot_phase_b;

    // cross module: phase A (D, E2) at TCross, phase B (T, E1) at TCross + 1
    vec3_t e1_1, tv_1, e1_d, tv_d, e2_d, d_d;
    logic [5:0] unused_dly_valid;
    trisect_pipe #(.Width(96), .Depth(1)) u_e1_1 (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e1), .valid_o(unused_dly_valid[0]), .data_o(e1_1));
    trisect_pipe #(.Width(96), .Depth(1)) u_tv_1 (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(tv), .valid_o(unused_dly_valid[1]), .data_o(tv_1));
    assign cross_a[0] = cross_phase_b ? tv_1 : d_x;
    assign cross_b[0] = cross_phase_b ? e1_1 : e2;

    // dot modules: phase A det = P.E1, u' = P.T at TDot; phase B t' = Q.E2, v' = Q.D
    trisect_pipe #(.Width(96), .Depth(MulStages + AddStages - 1)) u_e1_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e1_1), .valid_o(unused_dly_valid[2]), .data_o(e1_d));
    trisect_pipe #(.Width(96), .Depth(MulStages + AddStages - 1)) u_tv_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(tv_1), .valid_o(unused_dly_valid[3]), .data_o(tv_d));
    trisect_pipe #(.Width(96), .Depth(MulStages + AddStages + 1)) u_e2_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e2), .valid_o(unused_dly_valid[4]), .data_o(e2_d));
    trisect_pipe #(.Width(96), .Depth(MulStages + AddStages + 1)) u_d_dly2 (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(d_x), .valid_o(unused_dly_valid[5]), .data_o(d_d));
    vec3_t [1:0] tri_a, tri_b;
    assign tri_a = {cross_c[0], cross_c[0]};
    assign tri_b = dot_phase_b ? {d_d, e2_d} : {tv_d, e1_d};

    if (Cull != 0) begin : gen_cull
      // planes 0, 1 in phase A, planes 2, 3 (one cycle later) in phase B
      cull_op_t cop_d;
      logic [1:0][3:0][31:0] hi_planes_d;
      vec3_t lo_b, hi_b;
      logic [1:0] unused_cop_valid;
      trisect_pipe #(.Width($bits(cull_op_t)), .Depth(TDot)) u_cop_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i({cull_plane_i, cull_lo_i, cull_hi_i}),
        .valid_o(unused_cop_valid[0]), .data_o(cop_d));
      trisect_pipe #(.Width(2 * 128 + 192), .Depth(1)) u_cop_b (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i({cop_d.plane[3:2], cop_d.lo, cop_d.hi}),
        .valid_o(unused_cop_valid[1]), .data_o({hi_planes_d, lo_b, hi_b}));
      logic cull_a, cull_b, cull_now;
      assign cull_a   = req_cull[TDot];
      assign cull_b   = req_cull[TDot+1];
      assign cull_now = dot_phase_b ? cull_b : cull_a;
      for (genvar k = 0; k < 2; k++) begin : gen_op
        vec3_t n_k;
        assign n_k      = dot_phase_b ? vec3_t'(hi_planes_d[k][2:0]) : vec3_t'(cop_d.plane[k][2:0]);
        assign dot_a[k] = cull_now ? n_k : tri_a[k];
        assign dot_b[k] = !cull_now ? tri_b[k]
                        : dot_phase_b ? far_corner(n_k, lo_b, hi_b)
                                      : far_corner(n_k, cop_d.lo, cop_d.hi);
      end
      // d_k waits for its dot product: d0, d1 to TNorm, d2, d3 to TNorm + 1
      logic [1:0][31:0] d01_d, d23_d;
      logic [1:0] unused_dk_valid;
      trisect_pipe #(.Width(64), .Depth(MulStages + 2 * AddStages)) u_d01_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i({cop_d.plane[1][3], cop_d.plane[0][3]}),
        .valid_o(unused_dk_valid[0]), .data_o(d01_d));
      trisect_pipe #(.Width(64), .Depth(MulStages + 2 * AddStages)) u_d23_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i({hi_planes_d[1][3], hi_planes_d[0][3]}),
        .valid_o(unused_dk_valid[1]), .data_o(d23_d));
      logic norm_phase_b;
      assign norm_phase_b = req_valid[TNorm+1];
      logic [1:0] neg;
      for (genvar k = 0; k < 2; k++) begin : gen_plane
        logic [31:0] s;
        logic s_valid, unused_s_valid, unused_tag, unused_cmp;
        logic [31:0] unused_mm0, unused_mm1;
        logic [3:0] unused_c;
        fp_add #(.Stages(AddStages)) u_add_d (
          .clk_i, .rst_ni, .valid_i(req_valid[TNorm] || norm_phase_b), .sub_i(1'b0),
          .a_i(dot_y[k]), .b_i(norm_phase_b ? d23_d[k] : d01_d[k]),
          .tag_i(1'b0), .valid_o(s_valid), .y_o(s), .tag_o(unused_tag));
        fp_cmp #(.Stages(CmpStages)) u_lt0 (
          .clk_i, .rst_ni, .valid_i(s_valid), .a_i(s), .b_i(Zero), .tag_i(1'b0),
          .valid_o(unused_c[0]), .lt_o(neg[k]), .le_o(unused_c[1]), .eq_o(unused_c[2]),
          .min_o(unused_mm0), .max_o(unused_mm1), .tag_o(unused_c[3]));
        assign unused_s_valid = s_valid;
        assign unused_cmp = ^{unused_mm0, unused_mm1};
      end
      // outside = (planes 0,1 of phase A) | (planes 2,3 of phase B)
      logic neg_a_q;
      always_ff @(posedge clk_i) begin
        neg_a_q <= |neg;
      end
      logic out_valid_unused;
      trisect_pipe #(.Width(1), .Depth(Latency - TCullOr)) u_out_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i(neg_a_q || (|neg)),
        .valid_o(out_valid_unused), .data_o(outside_r));
    end else begin : gen_no_cull
      logic unused_cull_ops;
      assign unused_cull_ops = ^{cull_plane_i, cull_lo_i, cull_hi_i};
      assign dot_a = tri_a;
      assign dot_b = tri_b;
      assign outside_r = 1'b0;
    end

    // normalize inputs: det, u' at TNorm; t', v' at TNorm + 1; all scaled at TScale
    logic [31:0] det_hold_unused;
    logic [2:0] unused_n_valid;
    assign det_n = dot_y[0];
    assign det_hold_unused = '0;
    trisect_pipe #(.Width(32), .Depth(RecWait)) u_up_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(dot_y[1]),
      .valid_o(unused_n_valid[0]), .data_o(up_s));
    trisect_pipe #(.Width(64), .Depth(RecWait - 1)) u_tv_dly2 (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i({dot_y[0], dot_y[1]}),
      .valid_o(unused_n_valid[1]), .data_o({tp_s, vp_s}));
    assign unused_n_valid[2] = ^det_hold_unused;
  end

  // ---- core modules ------------------------------------------------------------------------
  for (genvar c = 0; c < NumCross; c++) begin : gen_cross
    logic unused_tag;
    cross3 u_cross (
      .clk_i, .rst_ni, .valid_i(cross_in_valid), .a_i(cross_a[c]), .b_i(cross_b[c]),
      .tag_i(1'b0), .valid_o(cross_valid[c]), .c_o(cross_c[c]), .tag_o(unused_tag));
  end
  for (genvar k = 0; k < NumDot; k++) begin : gen_dot
    logic unused_tag;
    dot3 u_dot (
      .clk_i, .rst_ni, .valid_i(dot_in_valid), .a_i(dot_a[k]), .b_i(dot_b[k]),
      .tag_i(1'b0), .valid_o(dot_valid[k]), .y_o(dot_y[k]), .tag_o(unused_tag));
  end

  // ---- normalize: inv = REC(det); t, u, v = (t', u', v') * inv; uv = u + v ------------------
  logic [31:0] inv, inv_s, t_m, u_m, v_m, uv, t_c, u_c, v_c, t_r, u_r, v_r;
  logic [3:0] norm_valid;
  logic [5:0] unused_norm;
  fp_rec u_rec (
    .clk_i, .rst_ni, .valid_i(req_valid[TNorm]), .a_i(det_n), .tag_i(1'b0),
    .valid_o(norm_valid[0]), .y_o(inv), .tag_o(unused_norm[0]));
  trisect_pipe #(.Width(32), .Depth(RecWait - RecStages)) u_inv_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i(inv), .valid_o(unused_norm[4]), .data_o(inv_s));
  fp_mul u_mul_t (
    .clk_i, .rst_ni, .valid_i(req_valid[TScale]), .a_i(tp_s), .b_i(inv_s), .tag_i(1'b0),
    .valid_o(norm_valid[1]), .y_o(t_m), .tag_o(unused_norm[1]));
  fp_mul u_mul_u (
    .clk_i, .rst_ni, .valid_i(req_valid[TScale]), .a_i(up_s), .b_i(inv_s), .tag_i(1'b0),
    .valid_o(norm_valid[2]), .y_o(u_m), .tag_o(unused_norm[2]));
  fp_mul u_mul_v (
    .clk_i, .rst_ni, .valid_i(req_valid[TScale]), .a_i(vp_s), .b_i(inv_s), .tag_i(1'b0),
    .valid_o(norm_valid[3]), .y_o(v_m), .tag_o(unused_norm[3]));
  logic uv_valid, uv_tag_unused, tuv_dly_valid;
  fp_add u_add_uv (
    .clk_i, .rst_ni, .valid_i(norm_valid[2]), .sub_i(1'b0), .a_i(u_m), .b_i(v_m), .tag_i(1'b0),
    .valid_o(uv_valid), .y_o(uv), .tag_o(uv_tag_unused));
  trisect_pipe #(.Width(96), .Depth(AddStages)) u_tuv_c_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i({t_m, u_m, v_m}), .valid_o(tuv_dly_valid),
    .data_o({t_c, u_c, v_c}));
  assign unused_norm[5] = uv_tag_unused ^ tuv_dly_valid;

  // det finite and non-zero, decided at TNorm, waits for the comparators
  logic det_ok_n, det_ok_r, det_ok_valid;
  assign det_ok_n = (det_n[30:23] != 8'h00) && (det_n[30:23] != 8'hff);
  trisect_pipe #(.Width(1), .Depth(Latency - TNorm)) u_det_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i(det_ok_n), .valid_o(det_ok_valid), .data_o(det_ok_r));

  // hit test: 0 <= u, 0 <= v, u + v <= 1, tmin <= t, t < tmax (false on NaN)
  logic [4:0] cmp_ok;
  logic [4:0][31:0] cmp_a, cmp_b;
  logic [4:0] cmp_use_lt;
  assign cmp_a = {t_c, tmin_c, uv, Zero, Zero};
  assign cmp_b = {tmax_c, t_c, One, v_c, u_c};
  assign cmp_use_lt = 5'b10000;
  for (genvar k = 0; k < 5; k++) begin : gen_hit_cmp
    logic lt, le, unused_eq, unused_v, unused_t;
    logic [31:0] unused_mn, unused_mx;
    logic unused_cmp;
    fp_cmp #(.Stages(CmpStages)) u_cmp (
      .clk_i, .rst_ni, .valid_i(uv_valid), .a_i(cmp_a[k]), .b_i(cmp_b[k]), .tag_i(1'b0),
      .valid_o(unused_v), .lt_o(lt), .le_o(le), .eq_o(unused_eq), .min_o(unused_mn),
      .max_o(unused_mx), .tag_o(unused_t));
    assign cmp_ok[k] = cmp_use_lt[k] ? lt : le;
    assign unused_cmp = ^{unused_mn, unused_mx, unused_eq, unused_v, unused_t};
  end
  logic tuv_r_valid;
  trisect_pipe #(.Width(96), .Depth(CmpStages)) u_tuv_r_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i({t_c, u_c, v_c}), .valid_o(tuv_r_valid),
    .data_o({t_r, u_r, v_r}));

  // ---- result FIFO ---------------------------------------------------------------------------
  typedef struct packed {
    logic [TagBits-1:0] tag;
    logic               cull;
    logic               hit;
    logic [31:0]        t, u, v, id;
    logic               outside;
  } result_t;

  result_t res_d, res_q;
  logic res_cull;
  assign res_cull = req_cull[Latency];
  always_comb begin
    res_d         = '0;
    res_d.tag     = tag_r;
    res_d.cull    = res_cull;
    if (res_cull) begin
      res_d.outside = outside_r;
    end else begin
      res_d.hit = det_ok_r && (&cmp_ok);
      res_d.t   = t_r;
      res_d.u   = u_r;
      res_d.v   = v_r;
      res_d.id  = id_r;
    end
  end

  logic [$clog2(Depth + 1)-1:0] fifo_count;
  trisect_fifo #(.Width($bits(result_t)), .Depth(Depth)) u_out_fifo (
    .clk_i, .rst_ni, .push_i(req_valid[Latency]), .data_i(res_d), .pop_i(out_ready_i),
    .valid_o(out_valid_o), .data_o(res_q), .count_o(fifo_count));

  assign out_tag_o     = res_q.tag;
  assign out_cull_o    = res_q.cull;
  assign out_hit_o     = res_q.hit;
  assign out_t_o       = res_q.t;
  assign out_u_o       = res_q.u;
  assign out_v_o       = res_q.v;
  assign out_id_o      = res_q.id;
  assign out_outside_o = res_q.outside;

  logic unused_misc;
  assign unused_misc = ^{pre_valid, d_x_valid, cross_valid, dot_valid, norm_valid[3:0],
                         det_ok_valid, tuv_r_valid, fifo_count, req_cull[Latency-1:0]};

`ifndef SYNTHESIS
  // Elaboration checks and run-time invariants (Verilator --assert).
  initial begin
    assert (Fold == 1 || Fold == 2) else $fatal(1, "iu: Fold must be 1 or 2");
    assert (Fold == 1 || MulStages + AddStages >= 1)
      else $fatal(1, "iu: Fold 2 needs at least one register in the cross module");
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      // constant when Depth + 1 is a power of two: the check is then trivially true
      /* verilator lint_off CMPCONST */
      assert (credit_q <= CntBits'(Depth)) else $error("iu: credit counter overflow");
      /* verilator lint_on CMPCONST */
      assert (CntBits'(fifo_count) <= credit_q) else $error("iu: FIFO holds unaccounted results");
      if (Fold == 2) begin
        assert (!(accept && req_valid[1])) else $error("iu: two requests in consecutive cycles");
      end
      assert (dot_valid[0] == (req_valid[TNorm] || (Fold == 2 && req_valid[TNorm+1])))
        else $error("iu: dot module out of step with the request timeline");
    end
  end
`endif

endmodule
