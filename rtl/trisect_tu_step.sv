// Traversal-unit node step: the ray against both child boxes of a BVH node, one step per
// cycle, in the model's operation order (cpp/bvh/traverse.hpp slab_test, node_step; rules in
// docs/bvh.md). Per child and axis: dlo = lo - o, dhi = hi - o; t0 = dlo * inv, t1 = dhi * inv,
// near = min(t0, t1), far = max(t0, t1) - or, on an axis whose direction was clamped (par:
// d reads as zero; free: 0 < |d| < 2^-64), the whole line or nothing from the subtractors'
// signs; tnear = max(max(max(near0, near1), near2), tmin), tfar = min(min(min(far0, far1),
// far2), tbest) * (1 + 2^-20); visit = tnear <= tfar and the child is not skipped (empty
// leaf or outside the packet frustum); near1 = both visited and tnear1 < tnear0 (child 1
// first; a tie goes to child 0).
//
// The ray constants (o, 1/d, the par/free flags, tmin) are the per-ray setup of
// bvh::setup_ray, held by the thread. Fixed latency, no stall: valid_o follows valid_i by
// Latency = AddStages + 2 * MulStages + 3 cycles (registers after the per-axis min/max and
// after each of the two levels of the tnear/tfar trees); with the configured stages that is
// traversal.latency, which the co-simulation checks. Results leave unregistered: the consumer registers them.
module trisect_tu_step #(
  parameter int unsigned AddStages = trisect_pkg::IuAddStages,
  parameter int unsigned MulStages = trisect_pkg::IuMulStages,
  parameter int unsigned TagBits   = trisect_pkg::IuTagBits
) (
  input  logic                            clk_i,
  input  logic                            rst_ni,
  input  logic                            valid_i,
  input  logic [TagBits-1:0]              tag_i,
  input  trisect_fp_pkg::fp_t [2:0]       ray_o_i,
  input  trisect_fp_pkg::fp_t [2:0]       ray_inv_i,
  input  logic [2:0]                      ray_par_i,
  input  logic [2:0]                      ray_free_i,
  input  trisect_fp_pkg::fp_t             ray_tmin_i,
  input  trisect_fp_pkg::fp_t             tbest_i,
  input  trisect_fp_pkg::fp_t [1:0][5:0]  box_i,    // child c: lo x, y, z, hi x, y, z
  input  logic [1:0]                      skip_i,   // child c is not visited (empty or culled)
  output logic                            valid_o,
  output logic [TagBits-1:0]              tag_o,
  output logic [1:0]                      visit_o,
  output trisect_fp_pkg::fp_t [1:0]       tnear_o,  // meaningful where skip_i was 0
  output logic                            near1_o
);

  import trisect_fp_pkg::*;  // fp_t, inf, zero

  // One comparator level per cycle (a comparator is about half a clock on SKY130; merged
  // with a multiplier half or a second comparator it would set the clock).
  localparam int unsigned TMul    = AddStages;             // dlo, dhi ready
  localparam int unsigned TMinMax = TMul + MulStages;      // t0, t1 ready: per-axis min/max
  localparam int unsigned TLevel1 = TMinMax + 1;           // near/far registered: tree level 1
  localparam int unsigned TLevel2 = TLevel1 + 1;           // level 1 registered: level 2
  localparam int unsigned TScale  = TLevel2 + 1;           // tnear/tfar registered: tfar * scale
  localparam int unsigned Latency = TScale + MulStages;    // the visit test, near1, outputs

  localparam int unsigned FpBits = $bits(fp_t);
  localparam fp_t Zero   = zero(1'b0);
  localparam fp_t PosInf = inf(1'b0);
  localparam fp_t NegInf = inf(1'b1);
  localparam fp_t SlabScale = fp_t'(32'h3f80_0008);  // bvh::kSlabScale = 1 + 2^-20

  // ---- per-ray operands that wait -----------------------------------------------------
  fp_t [2:0] inv_m;
  logic [5:0]       clamp_m;       // {free, par} at TMinMax
  fp_t [1:0]        bounds_c;      // {tmin, tbest} at TLevel1
  logic [1:0]       skip_s;
  logic [TagBits-1:0] tag_s;
  logic valid_s;
  logic [3:0] unused_dly_valid;
  trisect_pipe #(.Width(3 * FpBits), .Depth(TMul)) u_inv_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i(ray_inv_i), .valid_o(unused_dly_valid[0]),
    .data_o(inv_m));
  trisect_pipe #(.Width(6), .Depth(TMinMax)) u_clamp_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i({ray_free_i, ray_par_i}),
    .valid_o(unused_dly_valid[1]), .data_o(clamp_m));
  trisect_pipe #(.Width(2 * FpBits), .Depth(TLevel1)) u_bounds_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i({ray_tmin_i, tbest_i}),
    .valid_o(unused_dly_valid[2]), .data_o(bounds_c));
  trisect_pipe #(.Width(2 + TagBits), .Depth(Latency)) u_ctl_dly (
    .clk_i, .rst_ni, .valid_i, .data_i({skip_i, tag_i}), .valid_o(valid_s),
    .data_o({skip_s, tag_s}));
  assign unused_dly_valid[3] = 1'b0;

  // ---- both children -------------------------------------------------------------------------
  fp_t [1:0] tnear_s, tfar_s;
  for (genvar c = 0; c < 2; c++) begin : gen_child
    fp_t [2:0] near_d, far_d, near_q, far_q;
    for (genvar i = 0; i < 3; i++) begin : gen_axis
      fp_t dlo, dhi, t0, t1, mn, mx;
      logic lo_le0, hi_ge0, inside_a, inside_m;
      logic [16:0] unused_b;
      fp_t [5:0] unused_w;
      trisect_fp_add #(.Stages(AddStages)) u_dlo (
        .clk_i, .rst_ni, .valid_i(1'b0), .sub_i(1'b1), .a_i(box_i[c][i]), .b_i(ray_o_i[i]),
        .tag_i(1'b0), .valid_o(unused_b[0]), .y_o(dlo), .tag_o(unused_b[1]));
      trisect_fp_add #(.Stages(AddStages)) u_dhi (
        .clk_i, .rst_ni, .valid_i(1'b0), .sub_i(1'b1), .a_i(box_i[c][3+i]), .b_i(ray_o_i[i]),
        .tag_i(1'b0), .valid_o(unused_b[2]), .y_o(dhi), .tag_o(unused_b[3]));
      trisect_fp_mul #(.Stages(MulStages)) u_t0 (
        .clk_i, .rst_ni, .valid_i(1'b0), .a_i(dlo), .b_i(inv_m[i]), .tag_i(1'b0),
        .valid_o(unused_b[4]), .y_o(t0), .tag_o(unused_b[5]));
      trisect_fp_mul #(.Stages(MulStages)) u_t1 (
        .clk_i, .rst_ni, .valid_i(1'b0), .a_i(dhi), .b_i(inv_m[i]), .tag_i(1'b0),
        .valid_o(unused_b[6]), .y_o(t1), .tag_o(unused_b[7]));
      // Clamped axis: inside the closed slab when lo - o <= 0 <= hi - o (false on NaN), read
      // at TMul and carried to TMinMax beside the products.
      trisect_fp_cmp #(.Stages(0)) u_lo_le0 (
        .clk_i, .rst_ni, .valid_i(1'b0), .a_i(dlo), .b_i(Zero), .tag_i(1'b0),
        .valid_o(unused_b[8]), .lt_o(unused_b[9]), .le_o(lo_le0), .eq_o(unused_b[10]),
        .min_o(unused_w[0]), .max_o(unused_w[1]), .tag_o(unused_b[11]));
      trisect_fp_cmp #(.Stages(0)) u_hi_ge0 (
        .clk_i, .rst_ni, .valid_i(1'b0), .a_i(Zero), .b_i(dhi), .tag_i(1'b0),
        .valid_o(unused_b[12]), .lt_o(unused_b[13]), .le_o(hi_ge0), .eq_o(unused_b[14]),
        .min_o(unused_w[2]), .max_o(unused_w[3]), .tag_o(unused_b[15]));
      assign inside_a = lo_le0 && hi_ge0;
      trisect_pipe #(.Width(1), .Depth(MulStages)) u_inside_dly (
        .clk_i, .rst_ni, .valid_i(1'b0), .data_i(inside_a), .valid_o(unused_b[16]),
        .data_o(inside_m));
      logic [4:0] unused_m;
      trisect_fp_cmp #(.Stages(0)) u_minmax (
        .clk_i, .rst_ni, .valid_i(1'b0), .a_i(t0), .b_i(t1), .tag_i(1'b0),
        .valid_o(unused_m[0]), .lt_o(unused_m[1]), .le_o(unused_m[2]), .eq_o(unused_m[3]),
        .min_o(mn), .max_o(mx), .tag_o(unused_m[4]));
      logic par, free, whole;
      assign par   = clamp_m[i];
      assign free  = clamp_m[3+i];
      assign whole = free || inside_m;   // the axis does not constrain the ray
      assign near_d[i] = (par || free) ? (whole ? NegInf : PosInf) : mn;
      assign far_d[i]  = (par || free) ? (whole ? PosInf : NegInf) : mx;
      assign unused_w[5:4] = '0;
      logic unused_axis;
      assign unused_axis = ^{unused_b, unused_m, unused_w};
    end
    // tnear = max(max(max(n0, n1), n2), tmin), tfar = min(min(min(f0, f1), f2), tbest), formed
    // as the tree max(max(n0, n1), max(n2, tmin)): min and max here ignore NaN operands and
    // order signed zeros, so they are associative and commutative and the tree gives the
    // chain's bits with two comparator levels instead of three, one per cycle.
    always_ff @(posedge clk_i) begin
      near_q <= near_d;
      far_q  <= far_d;
    end
    fp_t [1:0] nl1_d, fl1_d, nl1_q, fl1_q;
    fp_t [3:0] tree_a, tree_b;
    fp_t [3:0] tree_min, tree_max;
    assign tree_a = {far_q[2], far_q[0], near_q[2], near_q[0]};
    assign tree_b = {bounds_c[0], far_q[1], bounds_c[1], near_q[1]};
    for (genvar k = 0; k < 4; k++) begin : gen_level1
      logic [4:0] unused_k;
      trisect_fp_cmp #(.Stages(0)) u_cmp (
        .clk_i, .rst_ni, .valid_i(1'b0), .a_i(tree_a[k]), .b_i(tree_b[k]), .tag_i(1'b0),
        .valid_o(unused_k[0]), .lt_o(unused_k[1]), .le_o(unused_k[2]), .eq_o(unused_k[3]),
        .min_o(tree_min[k]), .max_o(tree_max[k]), .tag_o(unused_k[4]));
      logic unused_l1;
      assign unused_l1 = ^unused_k;
    end
    assign nl1_d = {tree_max[1], tree_max[0]};
    assign fl1_d = {tree_min[3], tree_min[2]};
    always_ff @(posedge clk_i) begin
      nl1_q <= nl1_d;
      fl1_q <= fl1_d;
    end
    fp_t tnear_d, tfar_d, unused_nmin, unused_fmax;
    logic [9:0] unused_l2;
    trisect_fp_cmp #(.Stages(0)) u_tnear (
      .clk_i, .rst_ni, .valid_i(1'b0), .a_i(nl1_q[0]), .b_i(nl1_q[1]), .tag_i(1'b0),
      .valid_o(unused_l2[0]), .lt_o(unused_l2[1]), .le_o(unused_l2[2]), .eq_o(unused_l2[3]),
      .min_o(unused_nmin), .max_o(tnear_d), .tag_o(unused_l2[4]));
    trisect_fp_cmp #(.Stages(0)) u_tfar (
      .clk_i, .rst_ni, .valid_i(1'b0), .a_i(fl1_q[0]), .b_i(fl1_q[1]), .tag_i(1'b0),
      .valid_o(unused_l2[5]), .lt_o(unused_l2[6]), .le_o(unused_l2[7]), .eq_o(unused_l2[8]),
      .min_o(tfar_d), .max_o(unused_fmax), .tag_o(unused_l2[9]));
    logic unused_l2_all;
    assign unused_l2_all = ^{unused_l2, unused_nmin, unused_fmax, tree_min[1:0], tree_max[3:2]};
    fp_t tnear_q, tfar_q;
    always_ff @(posedge clk_i) begin
      tnear_q <= tnear_d;
      tfar_q  <= tfar_d;
    end

    logic [1:0] unused_sc;
    trisect_fp_mul #(.Stages(MulStages)) u_scale (
      .clk_i, .rst_ni, .valid_i(1'b0), .a_i(tfar_q), .b_i(SlabScale), .tag_i(1'b0),
      .valid_o(unused_sc[0]), .y_o(tfar_s[c]), .tag_o(unused_sc[1]));
    logic tn_valid_unused;
    trisect_pipe #(.Width(FpBits), .Depth(MulStages)) u_tnear_dly (
      .clk_i, .rst_ni, .valid_i(1'b0), .data_i(tnear_q), .valid_o(tn_valid_unused),
      .data_o(tnear_s[c]));
    logic unused_child;
    assign unused_child = ^{unused_sc, tn_valid_unused};
  end

  // ---- visit test and order ------------------------------------------------------------------
  logic [1:0] in_slab;
  for (genvar c = 0; c < 2; c++) begin : gen_visit
    logic [5:0] unused_v;
    fp_t unused_mn, unused_mx;
    trisect_fp_cmp #(.Stages(0)) u_le (
      .clk_i, .rst_ni, .valid_i(1'b0), .a_i(tnear_s[c]), .b_i(tfar_s[c]), .tag_i(1'b0),
      .valid_o(unused_v[0]), .lt_o(unused_v[1]), .le_o(in_slab[c]), .eq_o(unused_v[2]),
      .min_o(unused_mn), .max_o(unused_mx), .tag_o(unused_v[3]));
    assign unused_v[5:4] = '0;
    logic unused_visit;
    assign unused_visit = ^{unused_v, unused_mn, unused_mx};
  end
  logic n1_lt;
  logic [3:0] unused_o;
  fp_t unused_omn, unused_omx;
  trisect_fp_cmp #(.Stages(0)) u_order (
    .clk_i, .rst_ni, .valid_i(1'b0), .a_i(tnear_s[1]), .b_i(tnear_s[0]), .tag_i(1'b0),
    .valid_o(unused_o[0]), .lt_o(n1_lt), .le_o(unused_o[1]), .eq_o(unused_o[2]),
    .min_o(unused_omn), .max_o(unused_omx), .tag_o(unused_o[3]));

  assign valid_o = valid_s;
  assign tag_o   = tag_s;
  assign visit_o = in_slab & ~skip_s;
  assign tnear_o = tnear_s;
  assign near1_o = (&visit_o) && n1_lt;

  logic unused_misc;
  assign unused_misc = ^{unused_dly_valid, unused_o, unused_omn, unused_omx};

`ifndef SYNTHESIS
  initial begin
    assert (MulStages >= 1) else $fatal(1, "trisect_tu_step: MulStages must be >= 1");
    assert (Latency == trisect_pkg::tu_latency(AddStages, MulStages))
      else $fatal(1, "trisect_tu_step: the timeline ends at %0d, tu_latency gives %0d", Latency,
                  trisect_pkg::tu_latency(AddStages, MulStages));
  end
`endif

endmodule
