// Dot product (a0 b0 + a1 b1) + a2 b2: 3 multipliers, 2 adders, the model's adder tree
// (cpp/model/intersect.hpp VecOps::dot). Latency MulStages + 2 * AddStages; the third
// product waits in a delay line while the first sum forms.
module trisect_dot3 #(
  parameter int unsigned MulStages = trisect_pkg::IuMulStages,
  parameter int unsigned AddStages = trisect_pkg::IuAddStages,
  parameter int unsigned TagBits   = 1
) (
  input  logic                      clk_i,
  input  logic                      rst_ni,
  input  logic                      valid_i,
  input  trisect_fp_pkg::fp_t [2:0] a_i,
  input  trisect_fp_pkg::fp_t [2:0] b_i,
  input  logic [TagBits-1:0]        tag_i,
  output logic                      valid_o,
  output trisect_fp_pkg::fp_t       y_o,
  output logic [TagBits-1:0]        tag_o
);

  import trisect_fp_pkg::*;  // fp_t, op_e

  fp_t [2:0]          prod;
  logic               prod_valid;
  logic [TagBits-1:0] prod_tag, sum_tag;
  fp_t                sum01, prod2_q;
  logic               sum_valid;

  trisect_fp_lanes #(.Lanes(3), .Op(OpMul), .Stages(MulStages), .TagBits(TagBits)) u_mul (
    .clk_i, .rst_ni, .valid_i, .a_i, .b_i, .tag_i,
    .valid_o(prod_valid), .y_o(prod), .tag_o(prod_tag)
  );

  trisect_fp_add #(.Stages(AddStages), .TagBits(TagBits)) u_add01 (
    .clk_i, .rst_ni, .valid_i(prod_valid), .sub_i(1'b0),
    .a_i(prod[0]), .b_i(prod[1]), .tag_i(prod_tag),
    .valid_o(sum_valid), .y_o(sum01), .tag_o(sum_tag)
  );

  // The third product waits while the first sum forms (its valid is the first sum's).
  logic prod2_valid;
  trisect_pipe #(.Width($bits(fp_t)), .Depth(AddStages)) u_prod2_dly (
    .clk_i, .rst_ni, .valid_i(prod_valid), .data_i(prod[2]),
    .valid_o(prod2_valid), .data_o(prod2_q)
  );

  trisect_fp_add #(.Stages(AddStages), .TagBits(TagBits)) u_add2 (
    .clk_i, .rst_ni, .valid_i(sum_valid), .sub_i(1'b0),
    .a_i(sum01), .b_i(prod2_q), .tag_i(sum_tag),
    .valid_o, .y_o, .tag_o
  );

  logic unused_valid;
  assign unused_valid = prod2_valid;

endmodule
