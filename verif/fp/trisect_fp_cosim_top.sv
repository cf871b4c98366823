// Co-simulation wrapper: the four FP units side by side on the same operand stream, each
// with its own tag pipeline, so one Verilator build checks all of them.
module trisect_fp_cosim_top #(
  parameter int unsigned AddStages = trisect_pkg::IuAddStages,
  parameter int unsigned MulStages = trisect_pkg::IuMulStages,
  parameter int unsigned RecStages = trisect_pkg::IuRecStages,
  parameter int unsigned CmpStages = trisect_pkg::IuCmpStages,
  localparam int unsigned TagBits  = 16  // the harness's vector counter, modulo 2^16
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  input  logic                valid_i,
  input  logic                sub_i,
  input  trisect_fp_pkg::fp_t a_i,
  input  trisect_fp_pkg::fp_t b_i,
  input  logic [TagBits-1:0]  tag_i,
  output logic                add_valid_o,
  output trisect_fp_pkg::fp_t add_y_o,
  output logic [TagBits-1:0]  add_tag_o,
  output logic                mul_valid_o,
  output trisect_fp_pkg::fp_t mul_y_o,
  output logic [TagBits-1:0]  mul_tag_o,
  output logic                rec_valid_o,
  output trisect_fp_pkg::fp_t rec_y_o,
  output logic [TagBits-1:0]  rec_tag_o,
  output logic                cmp_valid_o,
  output logic                cmp_lt_o,
  output logic                cmp_le_o,
  output logic                cmp_eq_o,
  output trisect_fp_pkg::fp_t cmp_min_o,
  output trisect_fp_pkg::fp_t cmp_max_o,
  output logic [TagBits-1:0]  cmp_tag_o
);

  trisect_fp_add #(.Stages(AddStages), .TagBits(TagBits)) u_add (
    .clk_i, .rst_ni, .valid_i, .sub_i, .a_i, .b_i, .tag_i,
    .valid_o(add_valid_o), .y_o(add_y_o), .tag_o(add_tag_o)
  );

  trisect_fp_mul #(.Stages(MulStages), .TagBits(TagBits)) u_mul (
    .clk_i, .rst_ni, .valid_i, .a_i, .b_i, .tag_i,
    .valid_o(mul_valid_o), .y_o(mul_y_o), .tag_o(mul_tag_o)
  );

  trisect_fp_rec #(.Stages(RecStages), .TagBits(TagBits)) u_rec (
    .clk_i, .rst_ni, .valid_i, .a_i, .tag_i,
    .valid_o(rec_valid_o), .y_o(rec_y_o), .tag_o(rec_tag_o)
  );

  trisect_fp_cmp #(.Stages(CmpStages), .TagBits(TagBits)) u_cmp (
    .clk_i, .rst_ni, .valid_i, .a_i, .b_i, .tag_i,
    .valid_o(cmp_valid_o), .lt_o(cmp_lt_o), .le_o(cmp_le_o), .eq_o(cmp_eq_o),
    .min_o(cmp_min_o), .max_o(cmp_max_o), .tag_o(cmp_tag_o)
  );

endmodule
