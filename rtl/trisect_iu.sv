// Intersection unit: Moller-Trumbore in the model's operation order
// (cpp/model/intersect.hpp), three stages (preprocess, core, normalize + hit test), with the
// frustum-vs-box culling test sharing the core's cross-module multipliers.
//
// Fold = 1: 2 cross + 4 dot modules (24 core multipliers), one request per cycle.
// Fold = 2: 1 cross + 2 dot modules (12 core multipliers); operands chosen by the odd/even
//           phase of each request (phase A: P = D x E2, det = P.E1, u' = P.T; phase B:
//           Q = T x E1, t' = Q.E2, v' = Q.D); one request every two cycles.
// Cull = 1: a request with in_cull_i set is a frustum (4 planes, n.p + d >= 0 inside)
//           against an axis-aligned box, on the core's own modules: p_k is the box corner
//           furthest along n_k (chosen by the sign bits of n_k); a cross module in direct
//           mode forms n0 p0 + n1 p1 of two planes on lanes 0, 1 (one operand negated) and
//           the raw n2 p2 on lane 2's multipliers; the dot modules, idle in the culling
//           request's slot, finish ((n0 p0 + n1 p1) + n2 p2) + d with multiplier operands 1.0;
//           one comparator per dot module tests s_k < 0. No extra multiplier or adder. Fold 1
//           does planes 0-3 at once; Fold 2 planes 0, 1 in phase A and 2, 3 in phase B. The
//           operands reach the cross module on the triangle's own lanes ("carriers" below).
//
// Flow control: the datapath never stalls. A request is accepted when in_valid_i and
// in_ready_o; its result leaves the pipeline exactly Latency cycles later and enters an
// output FIFO of OutDepth entries. A credit counter (requests accepted and not yet popped)
// keeps in_ready_o low while the FIFO could overflow, so no result is ever lost or
// duplicated under any out_ready_i pattern. Results return in acceptance order.
// in_ready_o depends only on state (not on in_valid_i). With out_ready_i held high the unit
// accepts one request every Fold cycles; out_valid_o rises Latency + 1 cycles after accept.
module trisect_iu #(
  parameter int unsigned Fold      = trisect_pkg::IuFold,
  parameter int unsigned Cull      = 32'(trisect_pkg::IuCull),  // 0 or 1 (int: settable by -G)
  parameter int unsigned TagBits   = trisect_pkg::IuTagBits,
  parameter int unsigned AddStages = trisect_pkg::IuAddStages,
  parameter int unsigned MulStages = trisect_pkg::IuMulStages,
  parameter int unsigned RecStages = trisect_pkg::IuRecStages,
  parameter int unsigned CmpStages = trisect_pkg::IuCmpStages,
  // 0 = the smallest depth that sustains full throughput (see DefaultDepth below)
  parameter int unsigned OutDepth  = 0,
  localparam int unsigned IdBits   = 32  // a triangle index, passed through
) (
  input  logic                           clk_i,
  input  logic                           rst_ni,
  // request
  input  logic                           in_valid_i,
  output logic                           in_ready_o,
  input  logic [TagBits-1:0]             in_tag_i,
  input  logic                           in_cull_i,     // 1: culling request (ignored if !Cull)
  input  trisect_fp_pkg::fp_t [2:0]      ray_o_i,
  input  trisect_fp_pkg::fp_t [2:0]      ray_d_i,
  input  trisect_fp_pkg::fp_t            ray_tmin_i,
  input  trisect_fp_pkg::fp_t            ray_tmax_i,
  input  trisect_fp_pkg::fp_t [2:0]      tri_v0_i,
  input  trisect_fp_pkg::fp_t [2:0]      tri_v1_i,
  input  trisect_fp_pkg::fp_t [2:0]      tri_v2_i,
  input  logic [IdBits-1:0]              tri_id_i,
  input  trisect_fp_pkg::fp_t [3:0][3:0] cull_plane_i,  // plane k: [k][2:0] = n, [k][3] = d
  input  trisect_fp_pkg::fp_t [2:0]      cull_lo_i,
  input  trisect_fp_pkg::fp_t [2:0]      cull_hi_i,
  // result
  output logic                           out_valid_o,
  input  logic                           out_ready_i,
  output logic [TagBits-1:0]             out_tag_o,
  output logic                           out_cull_o,    // echo of the request's mode
  output logic                           out_hit_o,     // triangle: hit (0 for culling requests)
  output trisect_fp_pkg::fp_t            out_t_o,       // triangle: t, u, v, id (0 for culling)
  output trisect_fp_pkg::fp_t            out_u_o,
  output trisect_fp_pkg::fp_t            out_v_o,
  output logic [IdBits-1:0]              out_id_o,
  output logic                           out_outside_o  // culling: box outside a plane (0 for triangles)
);

  import trisect_pkg::*;     // iu_pipeline_latency
  import trisect_fp_pkg::*;  // fp_t, classify, negate, is_normal

  // Result into the FIFO, from the one definition of the IU latency (tools/gen_config.py);
  // the timeline below places each step of the datapath and ends there (checked at
  // elaboration).
  localparam int unsigned Latency =
      iu_pipeline_latency(Fold, AddStages, MulStages, RecStages, CmpStages);

  // Timeline, in cycles after acceptance (cycle 0).
  localparam int unsigned TCross = AddStages;                       // E1, E2, T ready
  localparam int unsigned TDot   = TCross + MulStages + AddStages;  // P (and Q) ready
  localparam int unsigned TNorm  = TDot + MulStages + 2 * AddStages;  // det .. v' ready
  // Fold 2 needs t' and v' (one cycle after det) before the scaling multipliers start.
  localparam int unsigned RecWait = (Fold == 2 && RecStages == 0) ? 1 : RecStages;
  localparam int unsigned TScale = TNorm + RecWait;                 // t' inv, u' inv, v' inv
  localparam int unsigned TCmp   = TScale + MulStages + AddStages;  // t, u, v, u+v ready
  localparam int unsigned TResult = TCmp + CmpStages;              // hit test done: Latency
  localparam int unsigned DefaultDepth = (Latency + 1 + Fold - 1) / Fold + 1;
  localparam int unsigned Depth = (OutDepth != 0) ? OutDepth : DefaultDepth;
  localparam int unsigned CntBits = $clog2(Depth + 1);

  localparam fp_t Zero = zero(1'b0);
  localparam fp_t One  = '{sign: 1'b0, exp: exp_t'((1 << (ExpBits - 1)) - 1), man: '0};  // 1.0

  typedef fp_t [2:0] vec3_t;
  localparam int unsigned FpBits = $bits(fp_t);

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
  assign req_cull  = {req_cull_q, accept && (Cull != 0) && in_cull_i};
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      req_valid_q <= '0;
      req_cull_q  <= '0;
    end else begin
      req_valid_q <= req_valid[Latency-1:0];
      req_cull_q  <= req_cull[Latency-1:0];
    end
  end

  // ---- culling operands (cycle 0) -----------------------------------------------------------
  // Box corner furthest along n: the sign bit of each n component picks lo or hi.
  function automatic vec3_t far_corner(input vec3_t n, input vec3_t lo, input vec3_t hi);
    vec3_t p;
    for (int i = 0; i < 3; i++) begin
      p[i] = n[i].sign ? lo[i] : hi[i];
    end
    return p;
  endfunction

  // Planes a = 2j, b = 2j + 1 form pair j, computed on one cross module in direct mode:
  // lane 0 = n_a0 p_a0 - (-n_a1) p_a1 = n_a0 p_a0 + n_a1 p_a1 (exactly: the sign flip of a
  // product operand flips the product's sign, and sub adds the negation), lane 1 the same
  // for plane b, and the raw products n_a2 p_a2, n_b2 p_b2 of lane 2's multipliers.
  typedef struct packed {
    fp_t [5:0] x;   // {n_b2, n_a2, -n_b1, n_b0, -n_a1, n_a0}
    fp_t [5:0] y;   // {p_b2, p_a2,  p_b1, p_b0,  p_a1, p_a0}
    fp_t [1:0] d;   // {d_b, d_a}
  } pair_t;

  pair_t [1:0] pair_in;
  for (genvar j = 0; j < 2; j++) begin : gen_pair
    vec3_t na, nb, pa, pb;
    assign na = cull_plane_i[2*j][2:0];
    assign nb = cull_plane_i[2*j+1][2:0];
    assign pa = far_corner(na, cull_lo_i, cull_hi_i);
    assign pb = far_corner(nb, cull_lo_i, cull_hi_i);
    assign pair_in[j].x = {nb[2], na[2], negate(nb[1]), nb[0], negate(na[1]), na[0]};
    assign pair_in[j].y = {pb[2], pa[2], pb[1], pb[0], pa[1], pa[0]};
    assign pair_in[j].d = {cull_plane_i[2*j+1][3], cull_plane_i[2*j][3]};
  end

  // ---- carriers: the preprocess subtractors and the D and bounds delay lines ----------------
  // A culling request has no triangle, so its operands travel to the cross module on the
  // triangle's own lanes: the 12 words of a pair pass through the subtractors as x - (+0)
  // (which only flushes subnormals and canonicalizes NaNs: the same products), the D line and
  // (Fold 2) a line of their own for the 3 words of Fold 1's T lane; d_a, d_b ride the bounds
  // line, which is tapped where they are added. Fold 2 sends pair 1
  // one cycle later (the phase-B cycle, when no request can be accepted) from a hold register;
  // Fold 1 sends pair 1 on a dedicated line to its second cross module.
  fp_t [2:0] car_v1, car_v2, car_o, car_v0, car_d;
  fp_t [1:0] car_bounds;
  pair_t car_pair;
  logic  car_cull;

  if (Cull != 0 && Fold == 2) begin : gen_hold
    pair_t pair1_q;
    always_ff @(posedge clk_i) begin
      pair1_q <= pair_in[1];
    end
    // Selected from the request's mode bit and a register, not from the acceptance: the
    // carriers may carry an unaccepted request's operands, which nothing ever reads.
    assign car_cull = in_cull_i || req_cull[1];
    assign car_pair = req_cull[1] ? pair1_q : pair_in[0];
  end else if (Cull != 0) begin : gen_no_hold
    assign car_cull = in_cull_i;
    assign car_pair = pair_in[0];
  end else begin : gen_no_cull_car
    logic unused_cull_ops;
    assign unused_cull_ops = ^{pair_in, in_cull_i};
    assign car_cull = 1'b0;
    assign car_pair = '0;
  end

  always_comb begin
    car_v1     = tri_v1_i;
    car_v2     = tri_v2_i;
    car_o      = ray_o_i;
    car_v0     = tri_v0_i;
    car_d      = ray_d_i;
    car_bounds = {ray_tmin_i, ray_tmax_i};
    if (car_cull) begin
      car_v1     = car_pair.x[2:0];
      car_v2     = car_pair.x[5:3];
      car_o      = car_pair.y[2:0];
      car_v0     = '0;
      car_d      = car_pair.y[5:3];
      car_bounds = car_pair.d;
    end
  end

  // Side data that only waits: bounds to the comparators (tapped at TDot for d_a, d_b),
  // id and tag to the result.
  fp_t tmin_c, tmax_c;
  fp_t [1:0] bounds_tap;
  logic [2:0] unused_side_valid;
  trisect_pipe #(.Width(2 * FpBits), .Depth(TDot)) u_bounds_dly0 (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i(car_bounds),
    .valid_o(unused_side_valid[0]), .data_o(bounds_tap)
  );
  if (Fold == 2) begin : gen_bounds_fold2
    // Past TDot only a triangle's tmin, tmax remain, one pair every two cycles: they share one
    // 32-bit line, tmin first and tmax (held one cycle) behind it, and tmin waits one cycle
    // at the end so that both meet t at TCmp.
    fp_t tmax_1, tb_in, tb_out;
    logic        unused_tb_valid;
    trisect_pipe #(.Width(FpBits), .Depth(1)) u_tmax_hold (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(bounds_tap[0]),
      .valid_o(unused_side_valid[1]), .data_o(tmax_1));
    assign tb_in = req_valid[TDot+1] ? tmax_1 : bounds_tap[1];
    trisect_pipe #(.Width(FpBits), .Depth(TCmp - TDot - 1)) u_bounds_dly1 (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(tb_in), .valid_o(unused_tb_valid),
      .data_o(tb_out));
    trisect_pipe #(.Width(FpBits), .Depth(1)) u_tmin_hold (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(tb_out), .valid_o(unused_side_valid[2]),
      .data_o(tmin_c));
    assign tmax_c = tb_out;
  end else begin : gen_bounds_fold1
    trisect_pipe #(.Width(2 * FpBits), .Depth(TCmp - TDot)) u_bounds_dly1 (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(bounds_tap),
      .valid_o(unused_side_valid[1]), .data_o({tmin_c, tmax_c})
    );
    assign unused_side_valid[2] = 1'b0;  // tag and id wait in the result FIFO entry
  end

  // ---- preprocess: E1 = V1 - V0, E2 = V2 - V0, T = O - V0 ---------------------------------
  // Fold 1: 9 subtractors. Fold 2: 6, folded like the core: lane A forms E2 in phase A (the
  // acceptance cycle) and T from held copies of O and V0 in phase B, when the phase-B cross
  // product first needs it; lane B forms E1 in phase A. A culling request uses both lanes for
  // its 6 x words in both phases; the 3 y words that take Fold 1's T lane ride a delay line.
  vec3_t e1, e2, tv, d_x, car_y_lo;
  logic [8:0] pre_valid;
  logic       pre_in_valid;
  assign pre_in_valid = accept || car_cull;
  if (Fold == 2) begin : gen_pre_fold2
    vec3_t o_q, v0_q, lane_a_x, lane_a_y, lane_a;
    logic  t_phase;  // phase B of a triangle request: lane A computes T
    always_ff @(posedge clk_i) begin
      o_q  <= ray_o_i;
      v0_q <= tri_v0_i;
    end
    assign t_phase  = req_valid[1] && !req_cull[1];
    assign lane_a_x = t_phase ? o_q : car_v2;
    assign lane_a_y = t_phase ? v0_q : car_v0;
    for (genvar i = 0; i < 3; i++) begin : gen_pre
      logic [1:0] unused_tag;
      trisect_fp_add #(.Stages(AddStages)) u_e2t (
        .clk_i, .rst_ni, .valid_i(pre_in_valid || t_phase), .sub_i(1'b1), .a_i(lane_a_x[i]),
        .b_i(lane_a_y[i]), .tag_i(1'b0), .valid_o(pre_valid[3*i]), .y_o(lane_a[i]),
        .tag_o(unused_tag[0])
      );
      trisect_fp_add #(.Stages(AddStages)) u_e1 (
        .clk_i, .rst_ni, .valid_i(pre_in_valid), .sub_i(1'b1), .a_i(car_v1[i]), .b_i(car_v0[i]),
        .tag_i(1'b0), .valid_o(pre_valid[3*i+1]), .y_o(e1[i]), .tag_o(unused_tag[1])
      );
      assign pre_valid[3*i+2] = 1'b0;
    end
    assign e2 = lane_a;  // at TCross
    assign tv = lane_a;  // at TCross + 1
    logic cy_valid_unused;
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(TCross)) u_cy_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(car_o), .valid_o(cy_valid_unused),
      .data_o(car_y_lo));
  end else begin : gen_pre_fold1
    for (genvar i = 0; i < 3; i++) begin : gen_pre
      logic [2:0] unused_tag;
      trisect_fp_add #(.Stages(AddStages)) u_e1 (
        .clk_i, .rst_ni, .valid_i(pre_in_valid), .sub_i(1'b1), .a_i(car_v1[i]), .b_i(car_v0[i]),
        .tag_i(1'b0), .valid_o(pre_valid[3*i]), .y_o(e1[i]), .tag_o(unused_tag[0])
      );
      trisect_fp_add #(.Stages(AddStages)) u_e2 (
        .clk_i, .rst_ni, .valid_i(pre_in_valid), .sub_i(1'b1), .a_i(car_v2[i]), .b_i(car_v0[i]),
        .tag_i(1'b0), .valid_o(pre_valid[3*i+1]), .y_o(e2[i]), .tag_o(unused_tag[1])
      );
      trisect_fp_add #(.Stages(AddStages)) u_t (
        .clk_i, .rst_ni, .valid_i(pre_in_valid), .sub_i(1'b1), .a_i(car_o[i]), .b_i(car_v0[i]),
        .tag_i(1'b0), .valid_o(pre_valid[3*i+2]), .y_o(tv[i]), .tag_o(unused_tag[2])
      );
    end
    assign car_y_lo = tv;
  end
  logic d_x_valid;
  trisect_pipe #(.Width($bits(vec3_t)), .Depth(TCross)) u_d_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i(car_d), .valid_o(d_x_valid), .data_o(d_x)
  );
  // The pair as it reaches the cross module (TCross, and TCross + 1 for Fold 2's pair 1).
  fp_t [5:0] car_x, car_y;
  assign car_x = {e2, e1};
  assign car_y = {d_x, car_y_lo};

  // core module operands and results (Fold 1: 2 cross + 4 dot modules, Fold 2: 1 + 2)
  localparam int unsigned NumDot = 4 / Fold;
  localparam int unsigned NumCross = 2 / Fold;
  vec3_t [NumDot-1:0] dot_a, dot_b;
  fp_t [NumDot-1:0] dot_y;
  logic  [NumDot-1:0] dot_valid;
  logic  dot_in_valid;
  vec3_t [NumCross-1:0] cross_a, cross_b, cross_c;
  fp_t [NumCross-1:0][5:0] cross_x, cross_y, cross_prod;
  logic  [NumCross-1:0] cross_direct;
  logic  [NumCross-1:0] cross_valid;
  logic  cross_in_valid;
  fp_t [NumCross-1:0][1:0] cull_d;   // d_a, d_b aligned to TDot per cross module
  vec3_t [NumDot-1:0] cull_a;                // culling operands of each dot module at TDot
  logic  cull_at_dot;                        // the dot modules serve a culling request

  // normalize-stage signals: det at TNorm, t', u', v' and inv at TScale, products, u + v
  fp_t det_n, tp_s, up_s, vp_s, inv_s, t_m, u_m, v_m, uv, t_c, u_c, v_c;
  logic        scale_valid, unused_rec_dly;
  logic [3:0]  unused_scale;

  if (Fold == 1) begin : gen_fold1
    // cross modules at TCross: P = D x E2, Q = T x E1 (or culling pairs 0 and 1)
    vec3_t e1_d, e2_d, tv_d, d_d;
    logic [3:0] unused_dly_valid;
    assign cross_in_valid = req_valid[TCross];
    assign cross_a = {tv, d_x};
    assign cross_b = {e1, e2};
    assign cross_x[0] = car_x;
    assign cross_y[0] = car_y;
    assign cross_direct = {2{req_cull[TCross]}};
    if (Cull != 0) begin : gen_pair1
      logic [1:0] unused_p1_valid;
      trisect_pipe #(.Width($bits(pair_in[1].x) + $bits(pair_in[1].y)), .Depth(TCross)) u_pair1_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i({pair_in[1].x, pair_in[1].y}),
        .valid_o(unused_p1_valid[0]), .data_o({cross_x[1], cross_y[1]}));
      trisect_pipe #(.Width(2 * FpBits), .Depth(TDot)) u_d23_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i(pair_in[1].d),
        .valid_o(unused_p1_valid[1]), .data_o(cull_d[1]));
    end else begin : gen_no_pair1
      assign cross_x[1] = '0;
      assign cross_y[1] = '0;
      assign cull_d[1]  = '0;
    end
    assign cull_d[0] = bounds_tap;
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(MulStages + AddStages)) u_e1_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e1), .valid_o(unused_dly_valid[0]), .data_o(e1_d));
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(MulStages + AddStages)) u_e2_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e2), .valid_o(unused_dly_valid[1]), .data_o(e2_d));
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(MulStages + AddStages)) u_tv_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(tv), .valid_o(unused_dly_valid[2]), .data_o(tv_d));
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(MulStages + AddStages)) u_d_dly2 (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(d_x), .valid_o(unused_dly_valid[3]), .data_o(d_d));

    // dot modules at TDot: det = P.E1, t' = Q.E2, u' = P.T, v' = Q.D
    vec3_t [3:0] tri_a, tri_b;
    assign tri_a = {cross_c[1], cross_c[0], cross_c[1], cross_c[0]};
    assign tri_b = {d_d, tv_d, e2_d, e1_d};
    assign cull_at_dot = req_cull[TDot];
    assign dot_a = cull_at_dot ? cull_a : tri_a;
    assign dot_b = cull_at_dot ? {4{One, One, One}} : tri_b;
    assign dot_in_valid = req_valid[TDot];

    // normalize inputs: det at TNorm; t', u', v' wait RecStages for the reciprocal
    assign det_n = dot_y[0];
    logic scale_valid_unused;
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(RecWait)) u_tuv_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i({dot_y[1], dot_y[2], dot_y[3]}),
      .valid_o(scale_valid_unused), .data_o({tp_s, up_s, vp_s}));

    // 3 scaling multipliers at TScale: t, u, v = (t', u', v') * inv
    logic [2:0] unused_sc;
    trisect_fp_mul #(.Stages(MulStages)) u_mul_t (
      .clk_i, .rst_ni, .valid_i(req_valid[TScale]), .a_i(tp_s), .b_i(inv_s), .tag_i(1'b0),
      .valid_o(unused_sc[0]), .y_o(t_m), .tag_o(unused_sc[1]));
    trisect_fp_mul #(.Stages(MulStages)) u_mul_u (
      .clk_i, .rst_ni, .valid_i(req_valid[TScale]), .a_i(up_s), .b_i(inv_s), .tag_i(1'b0),
      .valid_o(scale_valid), .y_o(u_m), .tag_o(unused_sc[2]));
    trisect_fp_mul #(.Stages(MulStages)) u_mul_v (
      .clk_i, .rst_ni, .valid_i(req_valid[TScale]), .a_i(vp_s), .b_i(inv_s), .tag_i(1'b0),
      .valid_o(unused_scale[0]), .y_o(v_m), .tag_o(unused_scale[1]));
    assign unused_scale[2] = ^unused_sc;
    logic tc_valid_unused;
    trisect_pipe #(.Width(FpBits), .Depth(AddStages)) u_t_c_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(t_m), .valid_o(tc_valid_unused), .data_o(t_c));
    assign unused_scale[3] = tc_valid_unused;

  end else begin : gen_fold2
    // phase B of the request at a stage = the request one cycle older is there
    logic cross_phase_b, dot_phase_b;
    assign cross_phase_b = req_valid[TCross+1];
    assign dot_phase_b   = req_valid[TDot+1];
    assign cross_in_valid = req_valid[TCross] || cross_phase_b;
    assign dot_in_valid   = req_valid[TDot] || dot_phase_b;

    // cross module: phase A (D, E2) at TCross, phase B (T, E1) at TCross + 1; culling:
    // pair 0 in phase A, pair 1 in phase B, both straight from the carriers
    // The dot modules' b operands travel on two delay lines, each carrying its phase-A vector
    // and, one cycle behind it, its phase-B vector, so that no register idles in the other
    // phase: line 0 E1 (from TCross) then E2 (held one cycle), to TDot and TDot + 1; line 1
    // T (from TCross + 1, lane A) then D (held two cycles). Line 0's first register is also
    // the E1 the phase-B cross product needs at TCross + 1.
    vec3_t e1_1, tv_1, e2_1, d_2, b0_in, b1_in, b0_d, b1_d;
    logic [3:0] unused_dly_valid;
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(1)) u_e2_hold (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e2), .valid_o(unused_dly_valid[0]), .data_o(e2_1));
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(2)) u_d_hold (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(d_x), .valid_o(unused_dly_valid[1]), .data_o(d_2));
    assign b0_in = req_valid[TCross+1] ? e2_1 : e1;
    assign b1_in = req_valid[TCross+2] ? d_2 : tv;
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(1)) u_b0_head (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(b0_in), .valid_o(unused_dly_valid[2]),
      .data_o(e1_1));
    assign tv_1 = tv;  // lane A forms T one cycle after E2 (gen_pre_fold2)
    assign cull_d[0] = bounds_tap;
    // Operand selects of the cross and dot modules, registered one cycle ahead and one-hot
    // (phase A triangle / phase B triangle / culling; all low when idle) so that one AND-OR
    // level, not a chain of muxes behind select logic, sits in front of the multipliers.
    logic sel_cross_a_q, sel_cross_b_q, sel_cross_d_q, sel_dot_a_q, sel_dot_b_q, sel_dot_d_q;
    always_ff @(posedge clk_i) begin
      if (!rst_ni) begin
        sel_cross_a_q <= 1'b0;
        sel_cross_b_q <= 1'b0;
        sel_cross_d_q <= 1'b0;
        sel_dot_a_q   <= 1'b0;
        sel_dot_b_q   <= 1'b0;
        sel_dot_d_q   <= 1'b0;
      end else begin
        sel_cross_a_q <= req_valid[TCross-1] && !req_cull[TCross-1];
        sel_cross_b_q <= req_valid[TCross] && !req_cull[TCross];
        sel_cross_d_q <= req_cull[TCross-1] || req_cull[TCross];
        sel_dot_a_q   <= req_valid[TDot-1] && !req_cull[TDot-1];
        sel_dot_b_q   <= req_valid[TDot] && !req_cull[TDot];
        sel_dot_d_q   <= req_cull[TDot-1] || req_cull[TDot];
      end
    end
    if (Cull != 0) begin : gen_cross_onehot
      // the cross product's operand permutation applied here, trisect_cross3 always in direct mode
      function automatic fp_t [5:0] perm_x(input vec3_t a);
        return {a[1], a[0], a[0], a[2], a[2], a[1]};
      endfunction
      function automatic fp_t [5:0] perm_y(input vec3_t b);
        return {b[0], b[1], b[2], b[0], b[1], b[2]};
      endfunction
      assign cross_x[0] = ({(6 * FpBits){sel_cross_a_q}} & perm_x(d_x)) | ({(6 * FpBits){sel_cross_b_q}} & perm_x(tv_1))
                        | ({(6 * FpBits){sel_cross_d_q}} & car_x);
      assign cross_y[0] = ({(6 * FpBits){sel_cross_a_q}} & perm_y(e2)) | ({(6 * FpBits){sel_cross_b_q}} & perm_y(e1_1))
                        | ({(6 * FpBits){sel_cross_d_q}} & car_y);
      assign cross_direct[0] = 1'b1;
      assign cross_a[0] = '0;
      assign cross_b[0] = '0;
    end else begin : gen_cross_phase
      assign cross_a[0] = cross_phase_b ? tv_1 : d_x;
      assign cross_b[0] = cross_phase_b ? e1_1 : e2;
      assign cross_x[0] = '0;
      assign cross_y[0] = '0;
      assign cross_direct[0] = 1'b0;
      logic unused_sel;
      assign unused_sel = ^{car_x, car_y, sel_cross_a_q, sel_cross_b_q, sel_cross_d_q};
    end

    // dot modules: phase A det = P.E1, u' = P.T at TDot; phase B t' = Q.E2, v' = Q.D
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(MulStages + AddStages - 1)) u_b0_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(e1_1), .valid_o(unused_dly_valid[3]), .data_o(b0_d));
    logic b1_valid_unused;
    trisect_pipe #(.Width($bits(vec3_t)), .Depth(MulStages + AddStages - 1)) u_b1_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(b1_in), .valid_o(b1_valid_unused), .data_o(b1_d));
    assign cull_at_dot = sel_dot_d_q;
    assign dot_a = cull_at_dot ? cull_a : {cross_c[0], cross_c[0]};
    assign dot_b[0] = ({$bits(vec3_t){sel_dot_a_q || sel_dot_b_q}} & b0_d) | ({$bits(vec3_t){sel_dot_d_q}} & {One, One, One});
    assign dot_b[1] = ({$bits(vec3_t){sel_dot_a_q || sel_dot_b_q}} & b1_d) | ({$bits(vec3_t){sel_dot_d_q}} & {One, One, One});
    logic unused_phase;
    assign unused_phase = dot_phase_b ^ cross_phase_b ^ b1_valid_unused;

    // normalize inputs: det, u' at TNorm; t', v' at TNorm + 1. Two scaling multipliers:
    // phase A (TScale) u = u' inv and v = v' inv, phase B (TScale + 1) t = t' inv on the
    // first multiplier again, so t is one cycle behind u, v.
    logic [3:0] unused_n_valid;
    fp_t inv_s1;
    logic scale_phase_b;
    assign det_n = dot_y[0];
    assign scale_phase_b = req_valid[TScale+1];
    trisect_pipe #(.Width(FpBits), .Depth(RecWait)) u_up_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(dot_y[1]),
      .valid_o(unused_n_valid[0]), .data_o(up_s));
    trisect_pipe #(.Width(FpBits), .Depth(RecWait - 1)) u_vp_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(dot_y[1]),
      .valid_o(unused_n_valid[1]), .data_o(vp_s));
    trisect_pipe #(.Width(FpBits), .Depth(RecWait)) u_tp_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(dot_y[0]),
      .valid_o(unused_n_valid[2]), .data_o(tp_s));
    trisect_pipe #(.Width(FpBits), .Depth(1)) u_inv1_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(inv_s),
      .valid_o(unused_n_valid[3]), .data_o(inv_s1));
    logic [2:0] unused_sc;
    trisect_fp_mul #(.Stages(MulStages)) u_mul_ut (
      .clk_i, .rst_ni, .valid_i(req_valid[TScale] || scale_phase_b),
      .a_i(scale_phase_b ? tp_s : up_s), .b_i(scale_phase_b ? inv_s1 : inv_s), .tag_i(1'b0),
      .valid_o(unused_sc[0]), .y_o(u_m), .tag_o(unused_sc[1]));
    trisect_fp_mul #(.Stages(MulStages)) u_mul_v (
      .clk_i, .rst_ni, .valid_i(req_valid[TScale]), .a_i(vp_s), .b_i(inv_s), .tag_i(1'b0),
      .valid_o(scale_valid), .y_o(v_m), .tag_o(unused_sc[2]));
    // the phase-B product is t: one cycle later, it waits AddStages - 1 for u + v
    assign t_m = u_m;
    logic tc_valid_unused;
    trisect_pipe #(.Width(FpBits), .Depth(AddStages - 1)) u_t_c_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(t_m), .valid_o(tc_valid_unused), .data_o(t_c));
    assign unused_scale = {tc_valid_unused, ^unused_sc, ^unused_n_valid, 1'b0};
  end

  // ---- core modules ------------------------------------------------------------------------
  for (genvar c = 0; c < NumCross; c++) begin : gen_cross
    logic unused_tag;
    trisect_cross3 #(.MulStages(MulStages), .AddStages(AddStages), .Direct(Cull)) u_cross (
      .clk_i, .rst_ni, .valid_i(cross_in_valid), .a_i(cross_a[c]), .b_i(cross_b[c]),
      .tag_i(1'b0), .direct_i(cross_direct[c]), .x_i(cross_x[c]), .y_i(cross_y[c]),
      .valid_o(cross_valid[c]), .c_o(cross_c[c]), .prod_o(cross_prod[c]), .tag_o(unused_tag));
  end
  for (genvar k = 0; k < NumDot; k++) begin : gen_dot
    logic unused_tag;
    trisect_dot3 #(.MulStages(MulStages), .AddStages(AddStages)) u_dot (
      .clk_i, .rst_ni, .valid_i(dot_in_valid), .a_i(dot_a[k]), .b_i(dot_b[k]),
      .tag_i(1'b0), .valid_o(dot_valid[k]), .y_o(dot_y[k]), .tag_o(unused_tag));
  end

  // ---- culling: s = ((n0 p0 + n1 p1) + n2 p2) + d, outside when any s < 0 ----------------------
  // The cross lanes give n0 p0 + n1 p1 (at TDot) and the raw n2 p2; the dot modules, idle in a
  // culling request's slot, finish the sum with all multiplier operands b = 1.0:
  // (L * 1 + P2 * 1) + d * 1 = (L + P2) + d bit for bit (x * 1 = x, and a NaN or subnormal
  // operand reads the same in the adder whether or not it went through the multiplier), so
  // culling needs no adder of its own.
  logic outside_r;
  if (Cull != 0) begin : gen_cull
    localparam int unsigned TCullOr = TNorm + CmpStages + Fold - 1;  // outside bit ready
    logic [NumDot-1:0] neg;
    for (genvar c = 0; c < NumCross; c++) begin : gen_pair_sum
      // the lane-2 products wait while lanes 0 and 1 subtract
      fp_t [1:0] p2_d;
      logic unused_p2_valid;
      trisect_pipe #(.Width(2 * FpBits), .Depth(AddStages)) u_p2_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i(cross_prod[c][5:4]),
        .valid_o(unused_p2_valid), .data_o(p2_d));
      for (genvar k = 0; k < 2; k++) begin : gen_plane
        assign cull_a[2*c+k] = {cull_d[c][k], p2_d[k], cross_c[c][k]};
      end
    end
    for (genvar k = 0; k < NumDot; k++) begin : gen_sign
      logic [5:0] unused_c;
      fp_t unused_mn, unused_mx;
      logic unused_cmp;
      trisect_fp_cmp #(.Stages(CmpStages)) u_lt0 (
        .clk_i, .rst_ni, .valid_i(dot_valid[k]), .a_i(dot_y[k]), .b_i(Zero), .tag_i(1'b0),
        .valid_o(unused_c[0]), .lt_o(neg[k]), .le_o(unused_c[1]), .eq_o(unused_c[2]),
        .min_o(unused_mn), .max_o(unused_mx), .tag_o(unused_c[3]));
      assign unused_c[5:4] = '0;
      assign unused_cmp = ^{unused_mn, unused_mx, unused_c};
    end
    logic outside_d, unused_out_valid;
    if (Fold == 2) begin : gen_or2
      // outside = (planes 0, 1 of phase A) | (planes 2, 3 of phase B)
      logic neg_a_q;
      always_ff @(posedge clk_i) begin
        neg_a_q <= |neg;
      end
      assign outside_d = neg_a_q || (|neg);
    end else begin : gen_or1
      assign outside_d = |neg;
    end
    trisect_pipe #(.Width(1), .Depth(Latency - TCullOr)) u_out_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(outside_d), .valid_o(unused_out_valid),
      .data_o(outside_r));
  end else begin : gen_no_cull
    logic unused_cull;
    assign unused_cull = ^{cull_d, cross_prod, cull_at_dot};
    assign cull_a = '0;
    assign outside_r = 1'b0;
  end

  // ---- normalize: inv = REC(det); t, u, v = (t', u', v') * inv; uv = u + v ------------------
  fp_t inv, t_r, u_r, v_r;
  logic [1:0] unused_norm;
  logic uv_valid, uv_tag_unused, uv_c_valid;
  trisect_fp_rec #(.Stages(RecStages)) u_rec (
    .clk_i, .rst_ni, .valid_i(req_valid[TNorm]), .a_i(det_n), .tag_i(1'b0),
    .valid_o(unused_norm[0]), .y_o(inv), .tag_o(unused_norm[1]));
  trisect_pipe #(.Width(FpBits), .Depth(RecWait - RecStages)) u_inv_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i(inv), .valid_o(unused_rec_dly), .data_o(inv_s));
  // (the scaling multipliers and t's alignment are in gen_fold1 / gen_fold2 above)
  trisect_fp_add #(.Stages(AddStages)) u_add_uv (
    .clk_i, .rst_ni, .valid_i(scale_valid), .sub_i(1'b0), .a_i(u_m), .b_i(v_m), .tag_i(1'b0),
    .valid_o(uv_valid), .y_o(uv), .tag_o(uv_tag_unused));
  trisect_pipe #(.Width(2 * FpBits), .Depth(AddStages)) u_uv_c_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i({u_m, v_m}), .valid_o(uv_c_valid),
    .data_o({u_c, v_c}));

  // det finite and non-zero, decided at TNorm, waits for the comparators
  logic det_ok_n, det_ok_r, det_ok_valid;
  assign det_ok_n = is_normal(det_n);
  trisect_pipe #(.Width(1), .Depth(Latency - TNorm)) u_det_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i(det_ok_n), .valid_o(det_ok_valid), .data_o(det_ok_r));

  // hit test: 0 <= u, 0 <= v, u + v <= 1, tmin <= t, t < tmax (false on NaN)
  logic [4:0] cmp_ok;
  fp_t [4:0] cmp_a, cmp_b;
  logic [4:0] cmp_use_lt;
  assign cmp_a = {t_c, tmin_c, uv, Zero, Zero};
  assign cmp_b = {tmax_c, t_c, One, v_c, u_c};
  assign cmp_use_lt = 5'b10000;
  for (genvar k = 0; k < 5; k++) begin : gen_hit_cmp
    logic lt, le, unused_eq, unused_v, unused_t;
    fp_t unused_mn, unused_mx;
    logic unused_cmp;
    trisect_fp_cmp #(.Stages(CmpStages)) u_cmp (
      .clk_i, .rst_ni, .valid_i(uv_valid), .a_i(cmp_a[k]), .b_i(cmp_b[k]), .tag_i(1'b0),
      .valid_o(unused_v), .lt_o(lt), .le_o(le), .eq_o(unused_eq), .min_o(unused_mn),
      .max_o(unused_mx), .tag_o(unused_t));
    assign cmp_ok[k] = cmp_use_lt[k] ? lt : le;
    assign unused_cmp = ^{unused_mn, unused_mx, unused_eq, unused_v, unused_t};
  end
  logic tuv_r_valid;
  trisect_pipe #(.Width($bits(vec3_t)), .Depth(CmpStages)) u_tuv_r_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i({t_c, u_c, v_c}), .valid_o(tuv_r_valid),
    .data_o({t_r, u_r, v_r}));

  // ---- result FIFO ---------------------------------------------------------------------------
  // An entry is allocated at acceptance (the credit counter guarantees a free one) and takes
  // the tag and id then; the computed fields are written Latency cycles later, in order.
  typedef struct packed {
    logic [TagBits-1:0] tag;
    logic [IdBits-1:0]  id;
  } early_t;
  typedef struct packed {
    logic               cull;
    logic               hit;
    fp_t         t, u, v;
    logic               outside;
  } late_t;
  typedef struct packed {
    early_t early;
    late_t  late;
  } result_t;

  early_t early_d;
  late_t  res_d;
  result_t res_q;
  logic res_cull;
  assign early_d.tag = in_tag_i;
  assign early_d.id  = ((Cull != 0) && in_cull_i) ? '0 : tri_id_i;
  assign res_cull = req_cull[Latency];
  always_comb begin
    res_d      = '0;
    res_d.cull = res_cull;
    if (res_cull) begin
      res_d.outside = outside_r;
    end else begin
      res_d.hit = det_ok_r && (&cmp_ok);
      res_d.t   = t_r;
      res_d.u   = u_r;
      res_d.v   = v_r;
    end
  end

  logic [$clog2(Depth + 1)-1:0] fifo_count;
  trisect_fifo #(.Width($bits(result_t)), .Depth(Depth), .EarlyWidth($bits(early_t))) u_out_fifo (
    .clk_i, .rst_ni, .alloc_i(accept), .early_i(early_d),
    .push_i(req_valid[Latency]), .data_i(res_d), .pop_i(out_ready_i),
    .valid_o(out_valid_o), .data_o(res_q), .count_o(fifo_count));

  assign out_tag_o     = res_q.early.tag;
  assign out_id_o      = res_q.early.id;
  assign out_cull_o    = res_q.late.cull;
  assign out_hit_o     = res_q.late.hit;
  assign out_t_o       = res_q.late.t;
  assign out_u_o       = res_q.late.u;
  assign out_v_o       = res_q.late.v;
  assign out_outside_o = res_q.late.outside;

  logic unused_misc;
  assign unused_misc = ^{pre_valid, d_x_valid, cross_valid, dot_valid, unused_norm, unused_scale,
                         unused_rec_dly, uv_tag_unused, uv_c_valid, det_ok_valid, tuv_r_valid,
                         fifo_count, req_cull[Latency-1:0]};

`ifndef SYNTHESIS
  // Elaboration checks and run-time invariants (Verilator --assert).
  initial begin
    assert (Fold == 1 || Fold == 2) else $fatal(1, "trisect_iu: Fold must be 1 or 2");
    assert (TResult == Latency)
      else $fatal(1, "trisect_iu: the timeline ends at %0d, iu_pipeline_latency gives %0d", TResult,
                  Latency);
    assert (Fold == 1 || AddStages >= 1)
      else $fatal(1, "trisect_iu: Fold 2 needs AddStages >= 1 (phase-B operands and t wait in adders)");
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      // constant when Depth + 1 is a power of two: the check is then trivially true
      /* verilator lint_off CMPCONST */
      assert (credit_q <= CntBits'(Depth)) else $error("trisect_iu: credit counter overflow");
      /* verilator lint_on CMPCONST */
      assert (CntBits'(fifo_count) <= credit_q) else $error("trisect_iu: FIFO holds unaccounted results");
      if (Fold == 2) begin
        assert (!(accept && req_valid[1])) else $error("trisect_iu: two requests in consecutive cycles");
      end
      assert (dot_valid[0] == (req_valid[TNorm] || (Fold == 2 && req_valid[TNorm+1])))
        else $error("trisect_iu: dot module out of step with the request timeline");
    end
  end
`endif

endmodule
