// Black-box declarations of the OpenRAM SKY130 SRAM macros that trisect_sram tiles
// (VLSIDA/sky130_sram_macros; port names and widths from each macro's .v and .lef, the
// commits listed in config/sram_macros.toml). Synthesis keeps them as black boxes of the LEF
// size; simulation replaces this file with verif/sram/sky130_sram_macros_sim.sv.
//
// The single-port macros have one spare column (bit 32 of din0/dout0, written by
// spare_wen0) and one spare row, which is why their addr0 is one bit wider than the word
// count needs (512 words: 10 bits); trisect_sram ties the spare inputs to 0.

(* blackbox *)
module sky130_sram_2kbyte_1rw_32x512_8 (
  input  logic        clk0,
  input  logic        csb0,
  input  logic        web0,
  input  logic [3:0]  wmask0,
  input  logic        spare_wen0,
  input  logic [9:0]  addr0,
  input  logic [32:0] din0,
  output logic [32:0] dout0
);
endmodule

(* blackbox *)
module sky130_sram_1kbyte_1rw_32x256_8 (
  input  logic        clk0,
  input  logic        csb0,
  input  logic        web0,
  input  logic [3:0]  wmask0,
  input  logic        spare_wen0,
  input  logic [8:0]  addr0,
  input  logic [32:0] din0,
  output logic [32:0] dout0
);
endmodule

(* blackbox *)
module sky130_sram_2kbyte_1rw1r_32x512_8 (
  input  logic        clk0,
  input  logic        csb0,
  input  logic        web0,
  input  logic [3:0]  wmask0,
  input  logic [8:0]  addr0,
  input  logic [31:0] din0,
  output logic [31:0] dout0,
  input  logic        clk1,
  input  logic        csb1,
  input  logic [8:0]  addr1,
  output logic [31:0] dout1
);
endmodule

(* blackbox *)
module sky130_sram_1kbyte_1rw1r_32x256_8 (
  input  logic        clk0,
  input  logic        csb0,
  input  logic        web0,
  input  logic [3:0]  wmask0,
  input  logic [7:0]  addr0,
  input  logic [31:0] din0,
  output logic [31:0] dout0,
  input  logic        clk1,
  input  logic        csb1,
  input  logic [7:0]  addr1,
  output logic [31:0] dout1
);
endmodule
