// Floating-point multiplier, docs/fp-semantics.md: DAZ inputs, round to nearest even,
// flush to zero with tininess detected after rounding, canonical NaN.
//
// Two combinational halves: the front classifies the operands and forms the exact
// significand product, the back normalizes, rounds and packs. With Stages >= 1 the first
// pipeline register sits between the halves (the product array is the long path); the
// remaining Stages - 1 registers follow the back half.
module fp_mul #(
  parameter int unsigned ExpBits = trisect_pkg::FpExpBits,
  parameter int unsigned ManBits = trisect_pkg::FpManBits,
  parameter int unsigned Stages  = trisect_pkg::IuMulStages,
  parameter int unsigned TagBits = 1,
  localparam int unsigned Width  = 1 + ExpBits + ManBits
) (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic               valid_i,
  input  logic [Width-1:0]   a_i,
  input  logic [Width-1:0]   b_i,
  input  logic [TagBits-1:0] tag_i,
  output logic               valid_o,
  output logic [Width-1:0]   y_o,
  output logic [TagBits-1:0] tag_o
);

  localparam int unsigned SigBits = ManBits + 1;
  localparam int unsigned ProdBits = 2 * SigBits;
  localparam int unsigned ExpW = ExpBits + 2;  // signed, unbounded exponent range of a product
  localparam logic [ExpW-1:0] Bias = ExpW'((1 << (ExpBits - 1)) - 1);
  localparam logic [ExpW-1:0] ExpMax = ExpW'((1 << ExpBits) - 1);
  localparam logic [Width-1:0] CanonNan = {1'b0, {ExpBits{1'b1}}, 1'b1, {(ManBits-1){1'b0}}};
  localparam int unsigned MidStages = (Stages > 0) ? 1 : 0;
  localparam int unsigned OutStages = Stages - MidStages;

  // Front half ---------------------------------------------------------------------------
  // A special result is canonical NaN, +-Inf or +-0 (sign = the product's): two bits of
  // class (fp_pkg) instead of the whole word cross the register.
  import fp_pkg::*;

  typedef struct packed {
    special_e              special;   // result fully decided by the operand classes
    logic                  sign;
    logic [ExpW-1:0]       exp;       // ea + eb - bias, signed
    logic [ProdBits-1:0]   prod;      // exact significand product in [2^(2M), 2^(2M+2))
    logic [TagBits-1:0]    tag;
  } mid_t;

  mid_t mid_d, mid_q;

  logic [ExpBits-1:0] ea, eb;
  logic [ManBits-1:0] fa, fb;
  logic a_zero, b_zero, a_inf, b_inf, a_nan, b_nan;

  always_comb begin
    ea = a_i[Width-2 -: ExpBits];
    eb = b_i[Width-2 -: ExpBits];
    fa = a_i[ManBits-1:0];
    fb = b_i[ManBits-1:0];
    // Subnormal inputs read as zero (exponent field zero).
    a_zero = (ea == '0);
    b_zero = (eb == '0);
    a_inf  = (ea == '1) && (fa == '0);
    b_inf  = (eb == '1) && (fb == '0);
    a_nan  = (ea == '1) && (fa != '0);
    b_nan  = (eb == '1) && (fb != '0);

    mid_d           = '0;
    mid_d.tag       = tag_i;
    mid_d.sign      = a_i[Width-1] ^ b_i[Width-1];
    mid_d.exp       = ExpW'(ea) + ExpW'(eb) - Bias;
    mid_d.prod      = ProdBits'({1'b1, fa}) * ProdBits'({1'b1, fb});
    if (a_nan || b_nan || (a_zero && b_inf) || (a_inf && b_zero)) begin
      mid_d.special = SpNan;
    end else if (a_inf || b_inf) begin
      mid_d.special = SpInf;
    end else if (a_zero || b_zero) begin
      mid_d.special = SpZero;
    end
  end

  logic mid_valid;
  trisect_pipe #(.Width($bits(mid_t)), .Depth(MidStages)) u_mid (
    .clk_i, .rst_ni,
    .valid_i(valid_i), .data_i(mid_d),
    .valid_o(mid_valid), .data_o(mid_q)
  );

  // Back half ----------------------------------------------------------------------------
  logic [SigBits-1:0] sig;
  logic               guard, sticky, round_up;
  logic [SigBits:0]   sig_r;
  logic [ExpW-1:0]    exp_n, exp_r;
  logic [Width-1:0]   y_d;

  always_comb begin
    if (mid_q.prod[ProdBits-1]) begin
      sig    = mid_q.prod[ProdBits-1 -: SigBits];
      guard  = mid_q.prod[SigBits-1];
      sticky = |mid_q.prod[SigBits-2:0];
      exp_n  = mid_q.exp + ExpW'(1);
    end else begin
      sig    = mid_q.prod[ProdBits-2 -: SigBits];
      guard  = mid_q.prod[SigBits-2];
      sticky = |mid_q.prod[SigBits-3:0];
      exp_n  = mid_q.exp;
    end
    round_up = guard && (sticky || sig[0]);
    sig_r    = {1'b0, sig} + (SigBits+1)'(round_up);
    exp_r    = sig_r[SigBits] ? exp_n + ExpW'(1) : exp_n;

    y_d = {mid_q.sign, exp_r[ExpBits-1:0], sig_r[ManBits-1:0]};
    if (mid_q.special == SpNan) begin
      y_d = CanonNan;
    end else if (mid_q.special == SpInf) begin
      y_d = {mid_q.sign, {ExpBits{1'b1}}, {ManBits{1'b0}}};
    end else if (mid_q.special == SpZero) begin
      y_d = {mid_q.sign, {(Width-1){1'b0}}};
    end else if (!exp_r[ExpW-1] && (exp_r >= ExpMax)) begin
      y_d = {mid_q.sign, {ExpBits{1'b1}}, {ManBits{1'b0}}};      // overflow
    end else if (exp_r[ExpW-1] || (exp_r == '0)) begin
      y_d = {mid_q.sign, {(Width-1){1'b0}}};                     // tiny after rounding
    end
  end

  trisect_pipe #(.Width(Width + TagBits), .Depth(OutStages)) u_out (
    .clk_i, .rst_ni,
    .valid_i(mid_valid), .data_i({y_d, mid_q.tag}),
    .valid_o(valid_o), .data_o({y_o, tag_o})
  );

endmodule
