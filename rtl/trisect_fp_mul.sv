// Floating-point multiplier, docs/fp-semantics.md: DAZ inputs, round to nearest even,
// flush to zero with tininess detected after rounding, canonical NaN.
//
// Two combinational halves: the front classifies the operands and forms the exact
// significand product, the back normalizes, rounds and packs. With Stages >= 1 the first
// pipeline register sits between the halves (the product array is the long path); the
// remaining Stages - 1 registers follow the back half.
module trisect_fp_mul #(
  parameter int unsigned Stages  = trisect_pkg::IuMulStages,
  parameter int unsigned TagBits = 1
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  input  logic                 valid_i,
  input  trisect_fp_pkg::fp_t  a_i,
  input  trisect_fp_pkg::fp_t  b_i,
  input  logic [TagBits-1:0]   tag_i,
  output logic                 valid_o,
  output trisect_fp_pkg::fp_t  y_o,
  output logic [TagBits-1:0]   tag_o
);

  import trisect_fp_pkg::*;  // ExpBits, ManBits, fp_t, classify, special_e

  localparam int unsigned SigBits = ManBits + 1;
  localparam int unsigned ProdBits = 2 * SigBits;
  localparam exp_w_t Bias = exp_w_t'((1 << (ExpBits - 1)) - 1);
  localparam int unsigned MidStages = (Stages > 0) ? 1 : 0;
  localparam int unsigned OutStages = Stages - MidStages;

  // Front half ---------------------------------------------------------------------------
  // A special result is canonical NaN, +-Inf or +-0 (sign = the product's): two bits of
  // class (trisect_fp_pkg) instead of the whole word cross the register.
  typedef struct packed {
    special_e              special;   // result fully decided by the operand classes
    logic                  sign;
    exp_w_t                exp;       // ea + eb - bias, signed
    logic [ProdBits-1:0]   prod;      // exact significand product in [2^(2M), 2^(2M+2))
    logic [TagBits-1:0]    tag;
  } mid_t;

  mid_t mid_d, mid_q;
  logic mid_valid;

  fp_class_t ca, cb;

  always_comb begin
    // Subnormal inputs read as zero (classify).
    ca = classify(a_i);
    cb = classify(b_i);

    mid_d           = '0;
    mid_d.tag       = tag_i;
    mid_d.sign      = a_i.sign ^ b_i.sign;
    mid_d.exp       = exp_w_t'(a_i.exp) + exp_w_t'(b_i.exp) - Bias;
    mid_d.prod      = ProdBits'({1'b1, a_i.man}) * ProdBits'({1'b1, b_i.man});
    if (ca.nan || cb.nan || (ca.zero && cb.inf) || (ca.inf && cb.zero)) begin
      mid_d.special = SpNan;
    end else if (ca.inf || cb.inf) begin
      mid_d.special = SpInf;
    end else if (ca.zero || cb.zero) begin
      mid_d.special = SpZero;
    end
  end

  trisect_pipe #(.Width($bits(mid_t)), .Depth(MidStages)) u_mid (
    .clk_i, .rst_ni, .valid_i, .data_i(mid_d), .valid_o(mid_valid), .data_o(mid_q)
  );

  // Back half: pick the product's binade, round, pack ------------------------------------
  logic [SigBits-1:0] sig;
  logic               guard, sticky;
  exp_w_t             exp_n;
  fp_t                y_d;

  always_comb begin
    if (mid_q.prod[ProdBits-1]) begin
      sig    = mid_q.prod[ProdBits-1 -: SigBits];
      guard  = mid_q.prod[SigBits-1];
      sticky = |mid_q.prod[SigBits-2:0];
      exp_n  = mid_q.exp + exp_w_t'(1);
    end else begin
      sig    = mid_q.prod[ProdBits-2 -: SigBits];
      guard  = mid_q.prod[SigBits-2];
      sticky = |mid_q.prod[SigBits-3:0];
      exp_n  = mid_q.exp;
    end
    y_d = round_pack(mid_q.special, 1'b0, mid_q.sign, exp_n, sig, guard, sticky);
  end

  trisect_pipe #(.Width($bits(fp_t) + TagBits), .Depth(OutStages)) u_out (
    .clk_i, .rst_ni, .valid_i(mid_valid), .data_i({y_d, mid_q.tag}),
    .valid_o(valid_o), .data_o({y_o, tag_o})
  );

endmodule
