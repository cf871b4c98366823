// Cross product c = a x b = (a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0): 6 multipliers,
// 3 subtractors, the model's operation order (cpp/model/intersect.hpp VecOps::cross).
// Latency MulStages + AddStages; the tag rides with the first lane.
//
// Direct = 1 adds the resource-sharing port used by frustum culling: with direct_i set the
// six multipliers take the operand pairs (x_i[i], y_i[i]) instead of the cross-product
// permutation, so lane k computes x[2k] y[2k] - x[2k+1] y[2k+1], and the raw products are
// visible on prod_o (MulStages after the inputs). Direct = 0 ignores those ports.
module trisect_cross3 #(
  parameter int unsigned MulStages = trisect_pkg::IuMulStages,
  parameter int unsigned AddStages = trisect_pkg::IuAddStages,
  parameter int unsigned TagBits   = 1,
  parameter int unsigned Direct    = 0
) (
  input  logic                      clk_i,
  input  logic                      rst_ni,
  input  logic                      valid_i,
  input  trisect_fp_pkg::fp_t [2:0] a_i,
  input  trisect_fp_pkg::fp_t [2:0] b_i,
  input  logic [TagBits-1:0]        tag_i,
  input  logic                      direct_i,
  input  trisect_fp_pkg::fp_t [5:0] x_i,
  input  trisect_fp_pkg::fp_t [5:0] y_i,
  output logic                      valid_o,
  output trisect_fp_pkg::fp_t [2:0] c_o,
  output trisect_fp_pkg::fp_t [5:0] prod_o,
  output logic [TagBits-1:0]        tag_o
);

  import trisect_fp_pkg::*;  // fp_t, op_e

  fp_t [5:0]          prod;
  logic               prod_valid;
  logic [TagBits-1:0] prod_tag;
  fp_t [5:0]          op_x, op_y;

  // Products in pairs: lane k computes op_x[2k]*op_y[2k] - op_x[2k+1]*op_y[2k+1].
  fp_t [5:0] cross_x, cross_y;
  assign cross_x = {a_i[1], a_i[0], a_i[0], a_i[2], a_i[2], a_i[1]};
  assign cross_y = {b_i[0], b_i[1], b_i[2], b_i[0], b_i[1], b_i[2]};
  if (Direct != 0) begin : gen_direct
    assign op_x = direct_i ? x_i : cross_x;
    assign op_y = direct_i ? y_i : cross_y;
  end else begin : gen_cross_only
    logic unused_direct;
    assign unused_direct = ^{direct_i, x_i, y_i};
    assign op_x = cross_x;
    assign op_y = cross_y;
  end
  assign prod_o = prod;

  trisect_fp_lanes #(.Lanes(6), .Op(OpMul), .Stages(MulStages), .TagBits(TagBits)) u_mul (
    .clk_i, .rst_ni, .valid_i, .a_i(op_x), .b_i(op_y), .tag_i,
    .valid_o(prod_valid), .y_o(prod), .tag_o(prod_tag)
  );

  trisect_fp_lanes #(.Lanes(3), .Op(OpSub), .Stages(AddStages), .TagBits(TagBits)) u_sub (
    .clk_i, .rst_ni, .valid_i(prod_valid),
    .a_i({prod[4], prod[2], prod[0]}), .b_i({prod[5], prod[3], prod[1]}), .tag_i(prod_tag),
    .valid_o, .y_o(c_o), .tag_o
  );

endmodule
