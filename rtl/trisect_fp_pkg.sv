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
  // word cross a unit's first pipeline register; each unit's back half encodes the word
  // inline (in a shared module the encoding cost +1.3 % IU area and 4 % clock: its mux could
  // not merge with the unit's overflow / underflow selection).
  typedef enum logic [1:0] {SpNone, SpNan, SpInf, SpZero} special_e;

endpackage
