// The floating-point format of every FP unit and its special values, defined once
// (docs/fp-semantics.md): binary32 from the generated configuration, the classes of an
// operand after the subnormal-input flush (DAZ), the canonical NaN, and the 2-bit class of a
// result that the operand classes alone decide.
package trisect_fp_pkg;

  localparam int unsigned ExpBits = trisect_pkg::FpExpBits;
  localparam int unsigned ManBits = trisect_pkg::FpManBits;

  typedef logic [ExpBits-1:0] exp_t;
  typedef logic [ManBits-1:0] man_t;

  typedef struct packed {
    logic sign;
    exp_t exp;
    man_t man;
  } fp_t;

  localparam fp_t CanonNan = fp_t'(trisect_pkg::FpCanonicalNan);

  // What an operand is once subnormals read as zero. The three are mutually exclusive; a
  // word that is none of them is a normal number.
  typedef struct packed {
    logic zero;  // exponent field zero: +-0 or a subnormal
    logic inf;
    logic nan;
  } fp_class_t;

  // (the sign does not decide a class: Verilator would flag the argument's unused bit)
  /* verilator lint_off UNUSEDSIGNAL */
  function automatic fp_class_t classify(input fp_t x);
  /* verilator lint_on UNUSEDSIGNAL */
    fp_class_t c;
    c.zero = (x.exp == '0);
    c.inf  = (x.exp == '1) && (x.man == '0);
    c.nan  = (x.exp == '1) && (x.man != '0);
    return c;
  endfunction

  // Finite and not zero (after the flush): a usable divisor.
  /* verilator lint_off UNUSEDSIGNAL */
  function automatic logic is_normal(input fp_t x);
  /* verilator lint_on UNUSEDSIGNAL */
    return (x.exp != '0) && (x.exp != '1);
  endfunction

  function automatic fp_t inf(input logic sign);
    return '{sign: sign, exp: '1, man: '0};
  endfunction

  function automatic fp_t zero(input logic sign);
    return '{sign: sign, exp: '0, man: '0};
  endfunction

  // The sign flipped: exact negation (also of a NaN's sign bit).
  function automatic fp_t negate(input fp_t x);
    return '{sign: !x.sign, exp: x.exp, man: x.man};
  endfunction

  // A result that the operand classes alone decide. Two bits of class instead of the whole
  // word cross a unit's first pipeline register; each unit's back half encodes the word with
  // pack() (a function, inlined: as a module of its own the encoding cost +1.3 % IU area and
  // 4 % clock, its mux could not merge with the overflow / underflow selection).
  typedef enum logic [1:0] {SpNone, SpNan, SpInf, SpZero} special_e;

  // The operation of a row of lanes (trisect_fp_lanes).
  typedef enum logic [1:0] {OpMul, OpAdd, OpSub} op_e;

  // A result's exponent before packing: signed, two bits wider than the field, so that
  // overflow and underflow stay visible.
  localparam int unsigned ExpW = ExpBits + 2;
  typedef logic [ExpW-1:0] exp_w_t;
  localparam exp_w_t ExpMax = exp_w_t'((1 << ExpBits) - 1);

  // The word of a result, in priority order: the class the operands decided, an exact zero
  // sum (x + (-x) = +0), overflow to Inf (only where the unit can overflow), flush to zero
  // with tininess after rounding. man is the fraction without the hidden bit.
  function automatic fp_t pack(input special_e special, input logic exact_zero,
                               input logic can_overflow, input logic sign, input exp_w_t exp_r,
                               input man_t man);
    fp_t y;
    y = '{sign: sign, exp: exp_r[ExpBits-1:0], man: man};
    if (special == SpNan) begin
      y = CanonNan;
    end else if (special == SpInf) begin
      y = inf(sign);
    end else if (special == SpZero) begin
      y = zero(sign);
    end else if (exact_zero) begin
      y = zero(1'b0);
    end else if (can_overflow && !exp_r[ExpW-1] && (exp_r >= ExpMax)) begin
      y = inf(sign);
    end else if (exp_r[ExpW-1] || (exp_r == '0)) begin
      y = zero(sign);
    end
    return y;
  endfunction

  // Round to nearest even, then pack: sig is the significand with its hidden bit, guard and
  // sticky the bits below it; a carry out of the significand bumps the exponent.
  function automatic fp_t round_pack(input special_e special, input logic exact_zero,
                                     input logic sign, input exp_w_t exp_n,
                                     input logic [ManBits:0] sig, input logic guard,
                                     input logic sticky);
    logic            round_up;
    logic [ManBits+1:0] sig_r;
    exp_w_t          exp_r;
    round_up = guard && (sticky || sig[0]);
    sig_r    = {1'b0, sig} + (ManBits+2)'(round_up);
    exp_r    = sig_r[ManBits+1] ? exp_n + exp_w_t'(1) : exp_n;
    return pack(special, exact_zero, 1'b1, sign, exp_r, sig_r[ManBits-1:0]);
  endfunction

endpackage
