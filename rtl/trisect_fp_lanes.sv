// Lanes FP units of one operation in lockstep (CVFPU's lane idea): y[i] = a[i] op b[i].
// Every lane sees the same valid and the same timing, so one tag and one valid (lane 0's)
// describe them all. Op: OpMul (trisect_fp_mul), OpAdd or OpSub (trisect_fp_add).
module trisect_fp_lanes #(
  parameter int unsigned          Lanes   = 3,
  parameter trisect_fp_pkg::op_e  Op      = trisect_fp_pkg::OpMul,
  parameter int unsigned          Stages  = 2,
  parameter int unsigned          TagBits = 1
) (
  input  logic                            clk_i,
  input  logic                            rst_ni,
  input  logic                            valid_i,
  input  trisect_fp_pkg::fp_t [Lanes-1:0] a_i,
  input  trisect_fp_pkg::fp_t [Lanes-1:0] b_i,
  input  logic [TagBits-1:0]              tag_i,
  output logic                            valid_o,
  output trisect_fp_pkg::fp_t [Lanes-1:0] y_o,
  output logic [TagBits-1:0]              tag_o
);

  import trisect_fp_pkg::*;  // fp_t, op_e

  logic [Lanes-1:0]   lane_valid;
  logic [TagBits-1:0] lane_tag [Lanes];

  for (genvar i = 0; i < Lanes; i++) begin : gen_lane
    if (Op == OpMul) begin : gen_mul
      trisect_fp_mul #(.Stages(Stages), .TagBits(TagBits)) u_mul (
        .clk_i, .rst_ni, .valid_i, .a_i(a_i[i]), .b_i(b_i[i]), .tag_i,
        .valid_o(lane_valid[i]), .y_o(y_o[i]), .tag_o(lane_tag[i])
      );
    end else begin : gen_add
      trisect_fp_add #(.Stages(Stages), .TagBits(TagBits)) u_add (
        .clk_i, .rst_ni, .valid_i, .sub_i(Op == OpSub), .a_i(a_i[i]), .b_i(b_i[i]), .tag_i,
        .valid_o(lane_valid[i]), .y_o(y_o[i]), .tag_o(lane_tag[i])
      );
    end
  end

  assign valid_o = lane_valid[0];
  assign tag_o   = lane_tag[0];

  // The other lanes' valid and tag equal lane 0's (synthesis removes their registers).
  if (Lanes > 1) begin : gen_unused
    logic unused_lanes;
    always_comb begin
      unused_lanes = ^lane_valid[Lanes-1:1];
      for (int i = 1; i < Lanes; i++) begin
        unused_lanes ^= ^lane_tag[i];
      end
    end
  end

endmodule
