// Floating-point comparator (docs/fp-semantics.md): after the subnormal-input flush,
// lt/le/eq are the IEEE ordered predicates (false on any NaN, -0 == +0); min/max ignore a
// NaN operand (both NaN: canonical NaN), min(-0,+0) = -0, max(-0,+0) = +0, and return the
// flushed operand. Stages registers follow the combinational logic (default 0: the stage
// around the comparator registers it).
module fp_cmp #(
  parameter int unsigned ExpBits = trisect_pkg::FpExpBits,
  parameter int unsigned ManBits = trisect_pkg::FpManBits,
  parameter int unsigned Stages  = trisect_pkg::IuCmpStages,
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
  output logic               lt_o,
  output logic               le_o,
  output logic               eq_o,
  output logic [Width-1:0]   min_o,
  output logic [Width-1:0]   max_o,
  output logic [TagBits-1:0] tag_o
);

  localparam logic [Width-1:0] CanonNan = {1'b0, {ExpBits{1'b1}}, 1'b1, {(ManBits-1){1'b0}}};

  logic [Width-1:0] fa, fb, min_d, max_d;
  logic a_nan, b_nan, a_zero, b_zero, mag_lt, mag_eq, lt_raw, eq_raw, lt_d, le_d, eq_d;

  always_comb begin
    a_zero = (a_i[Width-2 -: ExpBits] == '0);
    b_zero = (b_i[Width-2 -: ExpBits] == '0);
    a_nan  = (a_i[Width-2 -: ExpBits] == '1) && (a_i[ManBits-1:0] != '0);
    b_nan  = (b_i[Width-2 -: ExpBits] == '1) && (b_i[ManBits-1:0] != '0);
    // Flushed operands: a subnormal becomes the zero of its sign.
    fa = a_zero ? {a_i[Width-1], {(Width-1){1'b0}}} : a_i;
    fb = b_zero ? {b_i[Width-1], {(Width-1){1'b0}}} : b_i;
    mag_lt = fa[Width-2:0] < fb[Width-2:0];
    mag_eq = fa[Width-2:0] == fb[Width-2:0];
    // Ordered total order on non-NaN values with -0 == +0.
    if (a_zero && b_zero) begin
      lt_raw = 1'b0;
      eq_raw = 1'b1;
    end else if (fa[Width-1] != fb[Width-1]) begin
      lt_raw = fa[Width-1];
      eq_raw = 1'b0;
    end else begin
      lt_raw = fa[Width-1] ? (!mag_lt && !mag_eq) : mag_lt;
      eq_raw = mag_eq;
    end
    lt_d = !a_nan && !b_nan && lt_raw;
    eq_d = !a_nan && !b_nan && eq_raw;
    le_d = lt_d || eq_d;

    // min/max: the sign decides between zeros of opposite sign.
    min_d = lt_raw ? fa : fb;
    max_d = lt_raw ? fb : fa;
    if (a_zero && b_zero) begin
      min_d = {fa[Width-1] || fb[Width-1], {(Width-1){1'b0}}};
      max_d = {fa[Width-1] && fb[Width-1], {(Width-1){1'b0}}};
    end
    if (a_nan && b_nan) begin
      min_d = CanonNan;
      max_d = CanonNan;
    end else if (a_nan) begin
      min_d = fb;
      max_d = fb;
    end else if (b_nan) begin
      min_d = fa;
      max_d = fa;
    end
  end

  trisect_pipe #(.Width(3 + 2 * Width + TagBits), .Depth(Stages)) u_out (
    .clk_i, .rst_ni,
    .valid_i(valid_i), .data_i({lt_d, le_d, eq_d, min_d, max_d, tag_i}),
    .valid_o(valid_o), .data_o({lt_o, le_o, eq_o, min_o, max_o, tag_o})
  );

endmodule
