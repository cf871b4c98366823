// Reciprocal REC (docs/fp-semantics.md): lookup table of 2^RecIndexBits segments plus a
// second-order Taylor correction, evaluated in integer fixed point exactly as the model
// does. Not IEEE-rounded (within 1 ulp). Binary32 only: the table is generated for the
// 23-bit significand from config/trisect.toml (trisect_pkg::RecC0/RecC1/RecC2).
//
// Front half: table lookup, c1*dx and dx^2. Back half: c2*dx^2 and the sum, then round and
// pack. With Stages >= 1 the first register sits between the halves; with Stages >= 2 the
// second splits the back half after the sum (its product and three-term sum alone are as
// long as a multiplier half); the rest follow at the output.
module trisect_fp_rec #(
  parameter int unsigned Stages  = trisect_pkg::IuRecStages,
  parameter int unsigned TagBits = 1
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  input  logic                 valid_i,
  input  trisect_fp_pkg::fp_t  a_i,
  input  logic [TagBits-1:0]   tag_i,
  output logic                 valid_o,
  output trisect_fp_pkg::fp_t  y_o,
  output logic [TagBits-1:0]   tag_o
);

  import trisect_pkg::*;     // the reciprocal table and its fixed-point widths
  import trisect_fp_pkg::*;  // ExpBits, ManBits, fp_t, classify, special_e

  localparam int unsigned K  = RecIndexBits;
  localparam int unsigned R  = ManBits - K;          // bits of the offset inside a segment
  localparam int unsigned W0 = RecC0FracBits;
  localparam int unsigned W1 = RecC1FracBits;
  localparam int unsigned W2 = RecC2FracBits;
  localparam int unsigned S  = RecSqDropBits;
  localparam int unsigned Sh1 = W1 + ManBits - W0;     // t1 = (c1*dxi) >> Sh1
  localparam int unsigned Sh2 = W2 + 2 * ManBits - S - W0;  // t2 = (c2*sq) >> Sh2
  localparam int unsigned DxW = R + 1;                 // signed dxi
  localparam int unsigned DxeW = 2 * DxW;              // dxi sign-extended for dxi^2
  localparam int unsigned P1W = W1 + 1 + DxW;          // signed c1*dxi
  localparam int unsigned SqW = 2 * R - S;             // dxi^2 <= 2^(2R), after >> S
  localparam int unsigned P2W = W2 + SqW + 1;          // c2*sq
  localparam int unsigned YW  = W0 + 2;                // signed y
  localparam int unsigned MidStages = (Stages > 0) ? 1 : 0;
  localparam int unsigned SumStages = (Stages > 1) ? 1 : 0;
  localparam int unsigned OutStages = Stages - MidStages - SumStages;

  // Special results (trisect_fp_pkg): canonical NaN (NaN in), +-Inf (zero or subnormal in), +-0 (Inf in).
  typedef struct packed {
    special_e               special;
    logic                   sign;
    exp_t                   exp;
    logic                   pow2;      // fraction zero: exact power of two
    logic [W0-1:0]          c0;
    logic [W2-1:0]          c2;
    logic signed [P1W-1:0]  t1;        // already shifted
    logic [SqW:0]           sq;
    logic [TagBits-1:0]     tag;
  } mid_t;

  mid_t mid_d, mid_q;
  logic mid_valid;

  // Front half ---------------------------------------------------------------------------
  exp_t                  ea;
  man_t                  fa;
  fp_class_t             ca;
  logic [K-1:0]          idx;
  logic signed [DxW-1:0] dxi;
  logic [W1-1:0]         c1;
  logic signed [P1W-1:0] p1;
  logic signed [DxeW-1:0] dxe;
  logic [DxeW-1:0]       dx2;

  always_comb begin
    ea  = a_i.exp;
    fa  = a_i.man;
    ca  = classify(a_i);
    idx = fa[ManBits-1 -: K];
    // dxi = r - 2^(R-1): the offset from the segment midpoint, in [-2^(R-1), 2^(R-1)).
    dxi = $signed({1'b0, fa[R-1:0]}) - $signed(DxW'(1 << (R - 1)));
    c1  = RecC1[idx];
    p1  = $signed({1'b0, c1}) * $signed(dxi);
    dxe = DxeW'(dxi);
    dx2 = $unsigned(dxe * dxe);

    mid_d      = '0;
    mid_d.tag  = tag_i;
    mid_d.sign = a_i.sign;
    mid_d.exp  = ea;
    mid_d.pow2 = (fa == '0);
    mid_d.c0   = RecC0[idx];
    mid_d.c2   = RecC2[idx];
    mid_d.t1   = p1 >>> Sh1;
    mid_d.sq   = (SqW+1)'(dx2 >> S);
    if (ca.nan) begin
      mid_d.special = SpNan;
    end else if (ca.zero) begin                      // zero or subnormal: 1/0
      mid_d.special = SpInf;
    end else if (ca.inf) begin                       // infinity: 1/inf
      mid_d.special = SpZero;
    end
  end

  trisect_pipe #(.Width($bits(mid_t)), .Depth(MidStages)) u_mid (
    .clk_i, .rst_ni, .valid_i, .data_i(mid_d), .valid_o(mid_valid), .data_o(mid_q)
  );

  // Back half, first part: c2*dx^2 and the three-term sum ------------------------------
  typedef struct packed {
    special_e               special;
    logic                   sign;
    exp_t                   exp;
    logic                   pow2;
    logic signed [YW-1:0]   y;
    logic [TagBits-1:0]     tag;
  } sum_t;

  logic [P2W-1:0] p2;
  sum_t sum_d, sum_q;
  logic sum_valid;

  always_comb begin
    p2 = P2W'(mid_q.c2) * P2W'(mid_q.sq);
    sum_d.special = mid_q.special;
    sum_d.sign    = mid_q.sign;
    sum_d.exp     = mid_q.exp;
    sum_d.pow2    = mid_q.pow2;
    sum_d.y       = $signed(YW'(mid_q.c0)) - YW'($signed(mid_q.t1)) + $signed(YW'(p2 >> Sh2));
    sum_d.tag     = mid_q.tag;
  end

  trisect_pipe #(.Width($bits(sum_t)), .Depth(SumStages)) u_sum (
    .clk_i, .rst_ni, .valid_i(mid_valid), .data_i(sum_d), .valid_o(sum_valid), .data_o(sum_q)
  );

  // Back half, second part: round and pack -----------------------------------------------
  logic [YW-1:0]        q;
  man_t                 frac;
  exp_w_t               exp_r;
  fp_t                  y_d;

  always_comb begin
    // q = (y + 2^(W0-25)) >> (W0-24): 24-bit significand of 1/m, round half up.
    q  = YW'($unsigned(sum_q.y + $signed(YW'(1 << (W0 - ManBits - 2)))) >> (W0 - ManBits - 1));
    if (sum_q.pow2 || q[ManBits+1]) begin
      // exact power of two, or the rounded significand reached 2.0 (q = 2^24): 1.0 * 2^+1
      frac  = '0;
      exp_r = exp_w_t'(2 * ((1 << (ExpBits - 1)) - 1)) - exp_w_t'(sum_q.exp);
    end else begin
      frac  = q[ManBits-1:0];
      exp_r = exp_w_t'(2 * ((1 << (ExpBits - 1)) - 1) - 1) - exp_w_t'(sum_q.exp);
    end
    // 1/x cannot overflow (the smallest normal's reciprocal is finite); 2^-127 and below
    // flush to zero.
    y_d = pack(sum_q.special, 1'b0, 1'b0, sum_q.sign, exp_r, frac);
  end

  trisect_pipe #(.Width($bits(fp_t) + TagBits), .Depth(OutStages)) u_out (
    .clk_i, .rst_ni, .valid_i(sum_valid), .data_i({y_d, sum_q.tag}),
    .valid_o(valid_o), .data_o({y_o, tag_o})
  );

endmodule
