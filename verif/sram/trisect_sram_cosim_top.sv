// Both implementations of trisect_sram on the same inputs (verif/sram/sram_cosim.cpp): the
// behavioural array and the tiled macros (with the macro models of sky130_sram_macros_sim.sv).
module trisect_sram_cosim_top #(
  parameter int unsigned Words = 512,
  parameter int unsigned Width = 32,
  parameter int unsigned Ports = 1,
  parameter int unsigned ByteMask = 0,
  localparam int unsigned AddrBits = (Words > 1) ? $clog2(Words) : 1,
  localparam int unsigned MaskBits = (ByteMask != 0) ? Width / 8 : 1
) (
  input  logic                clk_i,
  input  logic                a_req_i,
  input  logic                a_we_i,
  input  logic [AddrBits-1:0] a_addr_i,
  input  logic [Width-1:0]    a_wdata_i,
  input  logic [MaskBits-1:0] a_wmask_i,
  input  logic                b_req_i,
  input  logic [AddrBits-1:0] b_addr_i,
  output logic [Width-1:0]    beh_a_rdata_o,
  output logic [Width-1:0]    beh_b_rdata_o,
  output logic [Width-1:0]    mac_a_rdata_o,
  output logic [Width-1:0]    mac_b_rdata_o
);
  trisect_sram #(.Words(Words), .Width(Width), .Ports(Ports), .ByteMask(ByteMask), .Macros(0))
  u_behav (
    .clk_i, .a_req_i, .a_we_i, .a_addr_i, .a_wdata_i, .a_wmask_i, .a_rdata_o(beh_a_rdata_o),
    .b_req_i, .b_addr_i, .b_rdata_o(beh_b_rdata_o));
  trisect_sram #(.Words(Words), .Width(Width), .Ports(Ports), .ByteMask(ByteMask), .Macros(1), .FlopMaxBits(0))
  u_macros (
    .clk_i, .a_req_i, .a_we_i, .a_addr_i, .a_wdata_i, .a_wmask_i, .a_rdata_o(mac_a_rdata_o),
    .b_req_i, .b_addr_i, .b_rdata_o(mac_b_rdata_o));
endmodule
