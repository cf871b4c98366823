// The word of a special result: canonical NaN, or +-Inf / +-0 with the given sign; SpNone
// passes the unit's own result through. One copy of the encoding for every FP unit.
module fp_special #(
  parameter int unsigned ExpBits = trisect_pkg::FpExpBits,
  parameter int unsigned ManBits = trisect_pkg::FpManBits,
  localparam int unsigned Width  = 1 + ExpBits + ManBits
) (
  input  fp_pkg::special_e special_i,
  input  logic             sign_i,
  input  logic [Width-1:0] y_i,
  output logic [Width-1:0] y_o
);

  always_comb begin
    unique case (special_i)
      fp_pkg::SpNan:  y_o = {1'b0, {ExpBits{1'b1}}, 1'b1, {(ManBits-1){1'b0}}};
      fp_pkg::SpInf:  y_o = {sign_i, {ExpBits{1'b1}}, {ManBits{1'b0}}};
      fp_pkg::SpZero: y_o = {sign_i, {(Width-1){1'b0}}};
      default:        y_o = y_i;
    endcase
  end

endmodule
