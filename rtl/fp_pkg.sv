// Types shared by the FP units (docs/fp-semantics.md).
package fp_pkg;

  // A result that the operand classes alone decide. Two bits of class instead of the whole
  // word cross a unit's first pipeline register; each unit's back half encodes the word
  // inline (in a shared module the encoding cost +1.3 % IU area and 4 % clock: its mux could
  // not merge with the unit's overflow / underflow selection).
  typedef enum logic [1:0] {SpNone, SpNan, SpInf, SpZero} special_e;

endpackage
