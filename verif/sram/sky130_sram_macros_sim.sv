// Simulation-only cycle models of the OpenRAM SKY130 macros declared as black boxes in
// rtl/sram_macros/sky130_sram_macros_bb.sv (same module names and ports), written from the
// macros' documented behaviour, not copied: inputs sampled at the rising edge, a write
// stores the bytes selected by wmask0, a read's data is valid during the following cycle
// only. To catch a wrapper that relies on more than that, dout is garbage (a running
// pattern) in every cycle that does not follow a read, and a port-1 read of the row port 0
// writes in the same cycle returns garbage in the written bytes (the real macro's bitlines
// are undefined there) and the stored data in the others.

// The one cycle model of all four macros. Its ports are named as the macros' (not _i/_o) so
// that each macro module below connects them by name: the single-port macros tie off port 1,
// the dual-port ones the spare column (DataBits = 33 has it: bit 32, written by spare_wen0).
module trisect_sram_macro_sim #(
  parameter int unsigned Words = 512,
  parameter int unsigned DataBits = 32,
  parameter int unsigned AddrBits = 9
) (
  input  logic                clk0,
  input  logic                csb0,
  input  logic                web0,
  input  logic [3:0]          wmask0,
  input  logic                spare_wen0,
  input  logic [AddrBits-1:0] addr0,
  input  logic [DataBits-1:0] din0,
  output logic [DataBits-1:0] dout0,
  input  logic                clk1,
  input  logic                csb1,
  input  logic [AddrBits-1:0] addr1,
  output logic [DataBits-1:0] dout1
);
  logic [DataBits-1:0] mem_q [Words];
  logic [DataBits-1:0] junk_q;
  logic [DataBits-1:0] wbits;
  logic unused_clk1;
  assign unused_clk1 = clk1;  // one clock in this design: clk1 is tied to clk0

  always_comb begin
    wbits = '0;
    for (int unsigned b = 0; b < 4; b++) wbits[8*b +: 8] = {8{wmask0[b]}};
    if (DataBits > 32) wbits[DataBits-1] = spare_wen0;
  end

  always_ff @(posedge clk0) begin
    junk_q <= {junk_q[DataBits-2:0], ~junk_q[DataBits-1] ^ junk_q[0]};
    dout0 <= junk_q;
    dout1 <= ~junk_q;
    if (!csb0) begin
      assert (32'(addr0) < Words) else $error("macro model: addr0 %0d out of range", addr0);
      if (!web0) mem_q[addr0] <= (mem_q[addr0] & ~wbits) | (din0 & wbits);
      else dout0 <= mem_q[addr0];
    end
    if (!csb1) begin
      assert (32'(addr1) < Words) else $error("macro model: addr1 %0d out of range", addr1);
      if (!csb0 && !web0 && addr0 == addr1) dout1 <= mem_q[addr1] ^ (wbits & ~junk_q);
      else dout1 <= mem_q[addr1];
    end
  end
endmodule

module sky130_sram_2kbyte_1rw_32x512_8 (
  input  logic clk0, csb0, web0, spare_wen0,
  input  logic [3:0] wmask0,
  input  logic [9:0] addr0,
  input  logic [32:0] din0,
  output logic [32:0] dout0
);
  logic [32:0] unused_dout1;
  trisect_sram_macro_sim #(.Words(512), .DataBits(33), .AddrBits(10)) u_mem (.clk0, .csb0, .web0, .wmask0,
    .spare_wen0, .addr0, .din0, .dout0, .clk1(clk0), .csb1(1'b1), .addr1('0), .dout1(unused_dout1));
endmodule

module sky130_sram_1kbyte_1rw_32x256_8 (
  input  logic clk0, csb0, web0, spare_wen0,
  input  logic [3:0] wmask0,
  input  logic [8:0] addr0,
  input  logic [32:0] din0,
  output logic [32:0] dout0
);
  logic [32:0] unused_dout1;
  trisect_sram_macro_sim #(.Words(256), .DataBits(33), .AddrBits(9)) u_mem (.clk0, .csb0, .web0, .wmask0,
    .spare_wen0, .addr0, .din0, .dout0, .clk1(clk0), .csb1(1'b1), .addr1('0), .dout1(unused_dout1));
endmodule

module sky130_sram_2kbyte_1rw1r_32x512_8 (
  input  logic clk0, csb0, web0,
  input  logic [3:0] wmask0,
  input  logic [8:0] addr0,
  input  logic [31:0] din0,
  output logic [31:0] dout0,
  input  logic clk1, csb1,
  input  logic [8:0] addr1,
  output logic [31:0] dout1
);
  trisect_sram_macro_sim #(.Words(512), .DataBits(32), .AddrBits(9)) u_mem (.clk0, .csb0, .web0, .wmask0,
    .spare_wen0(1'b0), .addr0, .din0, .dout0, .clk1, .csb1, .addr1, .dout1);
endmodule

module sky130_sram_1kbyte_1rw1r_32x256_8 (
  input  logic clk0, csb0, web0,
  input  logic [3:0] wmask0,
  input  logic [7:0] addr0,
  input  logic [31:0] din0,
  output logic [31:0] dout0,
  input  logic clk1, csb1,
  input  logic [7:0] addr1,
  output logic [31:0] dout1
);
  trisect_sram_macro_sim #(.Words(256), .DataBits(32), .AddrBits(8)) u_mem (.clk0, .csb0, .web0, .wmask0,
    .spare_wen0(1'b0), .addr0, .din0, .dout0, .clk1, .csb1, .addr1, .dout1);
endmodule
