// Floating-point adder/subtractor, docs/fp-semantics.md: y = a + b, or a - b when sub_i.
// DAZ inputs, round to nearest even, flush to zero with tininess after rounding, canonical
// NaN, x + (-x) = +0.
//
// Front half: classify, order by exponent, align the smaller significand with guard,
// round and sticky bits, add or subtract. Back half: count leading zeros, normalize, round,
// pack. With Stages >= 1 the first register sits between the halves, the rest at the output.
module trisect_fp_add #(
  parameter int unsigned Stages  = trisect_pkg::IuAddStages,
  parameter int unsigned TagBits = 1
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  input  logic                 valid_i,
  input  logic                 sub_i,
  input  trisect_fp_pkg::fp_t  a_i,
  input  trisect_fp_pkg::fp_t  b_i,
  input  logic [TagBits-1:0]   tag_i,
  output logic                 valid_o,
  output trisect_fp_pkg::fp_t  y_o,
  output logic [TagBits-1:0]   tag_o
);

  import trisect_fp_pkg::*;  // ExpBits, ManBits, fp_t, classify, special_e

  localparam int unsigned SigBits = ManBits + 1;
  localparam int unsigned ExtBits = SigBits + 3;   // significand + guard, round, sticky
  localparam int unsigned SumBits = ExtBits + 1;   // + carry
  localparam int unsigned LzBits = $clog2(SumBits + 1);
  localparam int unsigned MidStages = (Stages > 0) ? 1 : 0;
  localparam int unsigned OutStages = Stages - MidStages;

  // A zero (or subnormal, DAZ) operand enters the datapath with significand 0, so x + 0 = x
  // leaves the normal path exactly (no shift, no rounding): only NaN, Inf and 0 + 0 are
  // special, and two bits of class (trisect_fp_pkg) instead of a whole word cross the register.
  typedef struct packed {
    special_e            special;    // result fully decided by the operand classes
    logic                sign;       // sign of the larger magnitude operand (of a special)
    exp_t                exp;        // its exponent
    logic [SumBits-1:0]  sum;        // exact up to the sticky bit
    logic [TagBits-1:0]  tag;
  } mid_t;

  mid_t mid_d, mid_q;
  logic mid_valid;

  // Front half ---------------------------------------------------------------------------
  // Ordered by exponent only (an 8-bit compare, not the full magnitude): with equal exponents
  // a is taken as the larger, and when b's significand is in fact larger a second subtractor
  // on the unshifted significands gives the positive difference. The sticky bit comes from
  // the trailing-zero count of the smaller significand against the shift distance, in
  // parallel with the alignment shifter rather than after it.
  logic               sa, sb, a_big, eff_sub, rev;
  exp_t               ea, eb, d_ab, d_ba, shift;
  man_t               fa, fb;
  fp_class_t          ca, cb;
  logic [ExtBits-1:0] m_a, m_b, m_big, m_small, m_aligned;
  logic               small_zero;
  logic [LzBits-1:0]  tz_a, tz_b, tz_small;
  logic               sticky_al;
  logic [SumBits-1:0] sum_main, sum_rev;

  // trailing zeros of {1, f, 000}: 3 + tz(f), 3 + ManBits when f = 0
  function automatic logic [LzBits-1:0] ext_tz(input man_t f);
    logic [LzBits-1:0] n;
    n = LzBits'(ManBits + 3);
    for (int i = ManBits - 1; i >= 0; i--) begin
      if (f[i]) begin
        n = LzBits'(i + 3);
      end
    end
    return n;
  endfunction

  always_comb begin
    sa = a_i.sign;
    sb = b_i.sign ^ sub_i;
    ea = a_i.exp;
    eb = b_i.exp;
    fa = a_i.man;
    fb = b_i.man;
    ca = classify(a_i);
    cb = classify(b_i);
    eff_sub = sa ^ sb;

    a_big    = ea >= eb;
    d_ab     = ea - eb;
    d_ba     = eb - ea;
    shift    = a_big ? d_ab : d_ba;
    m_a      = ca.zero ? '0 : {1'b1, fa, 3'b000};
    m_b      = cb.zero ? '0 : {1'b1, fb, 3'b000};
    m_big    = a_big ? m_a : m_b;
    m_small  = a_big ? m_b : m_a;
    small_zero = a_big ? cb.zero : ca.zero;
    tz_a     = ext_tz(fa);
    tz_b     = ext_tz(fb);
    tz_small = a_big ? tz_b : tz_a;
    // a bit is lost when the shift exceeds the trailing zeros (always once shift >= ExtBits)
    sticky_al = !small_zero && (ExpBits'(tz_small) < shift);
    m_aligned = (shift >= ExpBits'(ExtBits)) ? '0 : (m_small >> shift);
    m_aligned[0] = m_aligned[0] | sticky_al;
    sum_main = eff_sub ? ({1'b0, m_big} - {1'b0, m_aligned})
                       : ({1'b0, m_big} + {1'b0, m_aligned});
    // equal exponents, effective subtraction, |b| > |a|: exact b - a, b's sign
    rev      = eff_sub && (ea == eb) && (fb > fa);
    sum_rev  = {2'b00, fb, 3'b000} - {2'b00, fa, 3'b000};

    mid_d      = '0;
    mid_d.tag  = tag_i;
    mid_d.sign = rev ? sb : (a_big ? sa : sb);
    mid_d.exp  = a_big ? ea : eb;
    mid_d.sum  = rev ? sum_rev : sum_main;

    if (ca.nan || cb.nan || (ca.inf && cb.inf && (sa != sb))) begin
      mid_d.special = SpNan;
    end else if (ca.inf) begin
      mid_d.special = SpInf;
      mid_d.sign    = sa;
    end else if (cb.inf) begin
      mid_d.special = SpInf;
      mid_d.sign    = sb;
    end else if (ca.zero && cb.zero) begin
      mid_d.special = SpZero;
      mid_d.sign    = sa && sb;
    end
  end

  trisect_pipe #(.Width($bits(mid_t)), .Depth(MidStages)) u_mid (
    .clk_i, .rst_ni, .valid_i, .data_i(mid_d), .valid_o(mid_valid), .data_o(mid_q)
  );

  // Back half: normalize, round, pack ------------------------------------------------------
  logic [LzBits-1:0]  lz;
  logic [SumBits-1:0] norm;
  exp_w_t             exp_n;
  fp_t                y_d;

  always_comb begin
    // Leading zero count of the sum (the carry bit is position SumBits-1).
    lz = LzBits'(SumBits);
    for (int i = 0; i < SumBits; i++) begin
      if (mid_q.sum[i]) begin
        lz = LzBits'(SumBits - 1 - i);
      end
    end
    norm  = mid_q.sum << lz;
    exp_n = exp_w_t'(mid_q.exp) + exp_w_t'(1) - exp_w_t'(lz);
    y_d   = round_pack(mid_q.special, mid_q.sum == '0, mid_q.sign, exp_n,
                       norm[SumBits-1 -: SigBits], norm[SumBits-1-SigBits],
                       |norm[SumBits-2-SigBits:0]);
  end

  trisect_pipe #(.Width($bits(fp_t) + TagBits), .Depth(OutStages)) u_out (
    .clk_i, .rst_ni, .valid_i(mid_valid), .data_i({y_d, mid_q.tag}),
    .valid_o(valid_o), .data_o({y_o, tag_o})
  );

endmodule
