// Types shared by the FP units (docs/fp-semantics.md).
package fp_pkg;

  // A result that the operand classes alone decide. Two bits of class instead of the whole
  // word cross a unit's first pipeline register; fp_special turns them into the word.
  typedef enum logic [1:0] {SpNone, SpNan, SpInf, SpZero} special_e;

endpackage
