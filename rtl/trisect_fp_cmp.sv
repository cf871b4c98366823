// Floating-point comparator (docs/fp-semantics.md): after the subnormal-input flush,
// lt/le/eq are the IEEE ordered predicates (false on any NaN, -0 == +0); min/max ignore a
// NaN operand (both NaN: canonical NaN), min(-0,+0) = -0, max(-0,+0) = +0, and return the
// flushed operand. Stages registers follow the combinational logic (default 0: the stage
// around the comparator registers it).
module trisect_fp_cmp #(
  parameter int unsigned Stages  = trisect_pkg::IuCmpStages,
  parameter int unsigned TagBits = 1
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  input  logic                 valid_i,
  input  trisect_fp_pkg::fp_t  a_i,
  input  trisect_fp_pkg::fp_t  b_i,
  input  logic [TagBits-1:0]   tag_i,
  output logic                 valid_o,
  output logic                 lt_o,
  output logic                 le_o,
  output logic                 eq_o,
  output trisect_fp_pkg::fp_t  min_o,
  output trisect_fp_pkg::fp_t  max_o,
  output logic [TagBits-1:0]   tag_o
);

  import trisect_fp_pkg::*;  // fp_t, classify, CanonNan, zero

  fp_t fa, fb, min_d, max_d;
  fp_class_t ca, cb;
  logic mag_lt, mag_eq, lt_raw, eq_raw, lt_d, le_d, eq_d;

  always_comb begin
    ca = classify(a_i);
    cb = classify(b_i);
    // Flushed operands: a subnormal becomes the zero of its sign.
    fa = ca.zero ? zero(a_i.sign) : a_i;
    fb = cb.zero ? zero(b_i.sign) : b_i;
    // magnitudes: exponent and significand together order like unsigned integers
    mag_lt = {fa.exp, fa.man} < {fb.exp, fb.man};
    mag_eq = {fa.exp, fa.man} == {fb.exp, fb.man};
    // Ordered total order on non-NaN values with -0 == +0.
    if (ca.zero && cb.zero) begin
      lt_raw = 1'b0;
      eq_raw = 1'b1;
    end else if (fa.sign != fb.sign) begin
      lt_raw = fa.sign;
      eq_raw = 1'b0;
    end else begin
      lt_raw = fa.sign ? (!mag_lt && !mag_eq) : mag_lt;
      eq_raw = mag_eq;
    end
    lt_d = !ca.nan && !cb.nan && lt_raw;
    eq_d = !ca.nan && !cb.nan && eq_raw;
    le_d = lt_d || eq_d;

    // min/max: the sign decides between zeros of opposite sign.
    min_d = lt_raw ? fa : fb;
    max_d = lt_raw ? fb : fa;
    if (ca.zero && cb.zero) begin
      min_d = zero(fa.sign || fb.sign);
      max_d = zero(fa.sign && fb.sign);
    end
    if (ca.nan && cb.nan) begin
      min_d = CanonNan;
      max_d = CanonNan;
    end else if (ca.nan) begin
      min_d = fb;
      max_d = fb;
    end else if (cb.nan) begin
      min_d = fa;
      max_d = fa;
    end
  end

  // comparisons and min/max do not depend on whether an operand is infinite
  logic unused_inf;
  assign unused_inf = ca.inf ^ cb.inf;

  trisect_pipe #(.Width(3 + 2 * $bits(fp_t) + TagBits), .Depth(Stages)) u_out (
    .clk_i, .rst_ni, .valid_i, .data_i({lt_d, le_d, eq_d, min_d, max_d, tag_i}),
    .valid_o(valid_o), .data_o({lt_o, le_o, eq_o, min_o, max_o, tag_o})
  );

endmodule
