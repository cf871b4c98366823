// The one on-chip memory of the unit: Words x Width bits, synchronous (address, data and
// enables sampled at the rising edge; read data valid during the next cycle only, as the
// OpenRAM macros give it). Port a reads or writes (1rw); with Ports = 2 port b only reads
// (1rw1r). ByteMask = 1 writes only the bytes whose a_wmask_i bit is set (Width a multiple
// of 8), else whole words.
//
// Rules (docs/storage.md), the same for both implementations:
// * rdata of a port is defined only in the cycle after that port read; in other cycles it is
//   whatever the implementation gives (the macros: garbage), so no user may look at it then.
// * a write on port a does not change a_rdata_o's next-cycle meaning (no read took place).
// * a port-b read of the word port a writes in the same cycle returns the NEW data in the
//   written bytes and the old data in the others (write-first). The macros leave the written
//   bytes undefined, so the wrapper forwards them from a register (Ports = 2 only).
//
// Macros = 0: behavioural array (simulation; also what synthesis maps to flip-flops).
// Macros = 1: tiled OpenRAM SKY130 macros (rtl/sram_macros, config/sram_macros.toml):
// 32-bit macros side by side for the width, banks of 256 (Words <= 256) or 512 words for
// the depth, the bank of a read remembered for the output mux; except arrays of at most
// FlopMaxBits bits (config storage.flop_max_bits), which stay flip-flops, a macro tiling of
// them being mostly empty. Define TRISECT_SRAM_MACROS to make Macros = 1 the default for
// every instance.
module trisect_sram #(
  parameter int unsigned Words = 512,
  parameter int unsigned Width = 32,
  parameter int unsigned Ports = 1,
  parameter int unsigned ByteMask = 0,
`ifdef TRISECT_SRAM_MACROS
  parameter int unsigned Macros = 1,
`else
  parameter int unsigned Macros = 0,
`endif
  parameter int unsigned FlopMaxBits = trisect_unit_pkg::StorageFlopMaxBits,
  localparam int unsigned AddrBits = (Words > 1) ? $clog2(Words) : 1,
  localparam int unsigned MaskBits = (ByteMask != 0) ? Width / 8 : 1
) (
  input  logic                clk_i,
  input  logic                a_req_i,
  input  logic                a_we_i,
  input  logic [AddrBits-1:0] a_addr_i,
  input  logic [Width-1:0]    a_wdata_i,
  input  logic [MaskBits-1:0] a_wmask_i,
  output logic [Width-1:0]    a_rdata_o,
  input  logic                b_req_i,
  input  logic [AddrBits-1:0] b_addr_i,
  output logic [Width-1:0]    b_rdata_o
);

  // Bit mask of the bytes a write changes.
  logic [Width-1:0] wbits;
  always_comb begin
    wbits = '1;
    if (ByteMask != 0) begin
      for (int unsigned i = 0; i < Width; i++) wbits[i] = a_wmask_i[i / 8];
    end
  end

  logic [Width-1:0] b_raw;

  localparam bit UseMacros = Macros != 0 && Words * Width > FlopMaxBits;

  if (!UseMacros) begin : gen_behav
    logic [Width-1:0] mem_q [Words];
    logic [Width-1:0] a_rdata_q, b_rdata_q;
    always_ff @(posedge clk_i) begin
      if (a_req_i) begin
        if (a_we_i) begin
          mem_q[a_addr_i] <= (mem_q[a_addr_i] & ~wbits) | (a_wdata_i & wbits);
        end else begin
          a_rdata_q <= mem_q[a_addr_i];
        end
      end
      if (b_req_i && Ports == 2) begin
        b_rdata_q <= mem_q[b_addr_i];
      end
    end
    assign a_rdata_o = a_rdata_q;
    assign b_raw     = b_rdata_q;
  end else begin : gen_macros
    localparam int unsigned MacroWords = (Words <= 256) ? 256 : 512;
    localparam int unsigned MacroAddr  = $clog2(MacroWords);
    localparam int unsigned Across     = (Width + 31) / 32;
    localparam int unsigned Down       = (Words + MacroWords - 1) / MacroWords;
    localparam int unsigned BankBits   = (Down > 1) ? $clog2(Down) : 1;
    localparam int unsigned PadWidth   = Across * 32;

    logic [PadWidth-1:0]   wdata_pad;
    logic [Across*4-1:0]   wmask_pad;
    logic [MacroAddr-1:0]  a_row, b_row;
    logic [BankBits-1:0]   a_bank, b_bank, a_bank_q, b_bank_q;
    logic [Down-1:0][PadWidth-1:0] a_dout, b_dout;

    always_comb begin
      wdata_pad = '0;
      wdata_pad[Width-1:0] = a_wdata_i;
      wmask_pad = '0;
      for (int unsigned i = 0; i < Across * 4; i++) begin
        if (i * 8 < Width) wmask_pad[i] = (ByteMask != 0) ? a_wmask_i[i] : 1'b1;
      end
    end

    // Row inside a bank, and the bank (upper address bits).
    assign a_row = MacroAddr'(a_addr_i);
    assign b_row = MacroAddr'(b_addr_i);
    if (Down > 1) begin : gen_banks
      assign a_bank = BankBits'(a_addr_i >> MacroAddr);
      assign b_bank = BankBits'(b_addr_i >> MacroAddr);
    end else begin : gen_one_bank
      assign a_bank = '0;
      assign b_bank = '0;
    end

    if (Ports == 1) begin : gen_no_b_row
      logic unused_b_row;
      assign unused_b_row = ^b_row;
    end

    // The output mux follows the bank of the last read of each port.
    always_ff @(posedge clk_i) begin
      if (a_req_i && !a_we_i) a_bank_q <= a_bank;
      if (b_req_i) b_bank_q <= b_bank;
    end

    for (genvar d = 0; d < Down; d++) begin : gen_down
      logic csb0, csb1;
      assign csb0 = !(a_req_i && a_bank == BankBits'(d));
      assign csb1 = !(b_req_i && b_bank == BankBits'(d) && Ports == 2);
      if (Ports == 1) begin : gen_no_csb1
        logic unused_csb1;
        assign unused_csb1 = csb1;
      end
      for (genvar x = 0; x < Across; x++) begin : gen_across
        if (Ports == 1) begin : gen_1rw
          // The single-port macros' spare column (bit 32) and spare row (addr0's top bit) go unused.
          logic [32:0] dout0;
          if (MacroWords == 512) begin : gen_512
            sky130_sram_2kbyte_1rw_32x512_8 u_macro (
              .clk0(clk_i), .csb0(csb0), .web0(!a_we_i), .wmask0(wmask_pad[4*x +: 4]),
              .spare_wen0(1'b0), .addr0({1'b0, a_row}), .din0({1'b0, wdata_pad[32*x +: 32]}),
              .dout0(dout0));
          end else begin : gen_256
            sky130_sram_1kbyte_1rw_32x256_8 u_macro (
              .clk0(clk_i), .csb0(csb0), .web0(!a_we_i), .wmask0(wmask_pad[4*x +: 4]),
              .spare_wen0(1'b0), .addr0({1'b0, a_row}), .din0({1'b0, wdata_pad[32*x +: 32]}),
              .dout0(dout0));
          end
          assign a_dout[d][32*x +: 32] = dout0[31:0];
          assign b_dout[d][32*x +: 32] = '0;
          logic unused_spare;
          assign unused_spare = dout0[32];
        end else if (MacroWords == 512) begin : gen_1rw1r_512
          sky130_sram_2kbyte_1rw1r_32x512_8 u_macro (
            .clk0(clk_i), .csb0(csb0), .web0(!a_we_i), .wmask0(wmask_pad[4*x +: 4]),
            .addr0(a_row), .din0(wdata_pad[32*x +: 32]), .dout0(a_dout[d][32*x +: 32]),
            .clk1(clk_i), .csb1(csb1), .addr1(b_row), .dout1(b_dout[d][32*x +: 32]));
        end else begin : gen_1rw1r_256
          sky130_sram_1kbyte_1rw1r_32x256_8 u_macro (
            .clk0(clk_i), .csb0(csb0), .web0(!a_we_i), .wmask0(wmask_pad[4*x +: 4]),
            .addr0(a_row), .din0(wdata_pad[32*x +: 32]), .dout0(a_dout[d][32*x +: 32]),
            .clk1(clk_i), .csb1(csb1), .addr1(b_row), .dout1(b_dout[d][32*x +: 32]));
        end
      end
    end

    logic [PadWidth-1:0] a_sel, b_sel;
    assign a_sel     = a_dout[a_bank_q];
    assign b_sel     = b_dout[b_bank_q];
    assign a_rdata_o = a_sel[Width-1:0];
    assign b_raw     = b_sel[Width-1:0];
    if (PadWidth > Width) begin : gen_pad
      logic unused_pad;
      assign unused_pad = ^{a_sel[PadWidth-1:Width], b_sel[PadWidth-1:Width]};
    end
  end

  if (Ports == 2) begin : gen_fwd
    // Write-first forwarding of a same-word port-b read (the macros leave it undefined).
    logic             fwd_q;
    logic [Width-1:0] fwd_data_q, fwd_bits_q;
    always_ff @(posedge clk_i) begin
      fwd_q <= a_req_i && a_we_i && b_req_i && (a_addr_i == b_addr_i);
      if (a_req_i && a_we_i) begin
        fwd_data_q <= a_wdata_i;
        fwd_bits_q <= wbits;
      end
    end
    assign b_rdata_o = fwd_q ? ((b_raw & ~fwd_bits_q) | (fwd_data_q & fwd_bits_q)) : b_raw;
  end else begin : gen_no_fwd
    logic unused_b;
    assign unused_b  = ^{b_req_i, b_addr_i, b_raw, wbits};
    assign b_rdata_o = '0;
  end

`ifndef SYNTHESIS
  initial begin
    assert (Ports == 1 || Ports == 2) else $error("trisect_sram: Ports must be 1 or 2");
    assert (ByteMask == 0 || Width % 8 == 0) else $error("trisect_sram: ByteMask needs a Width that is a multiple of 8");
    assert (Words >= 2) else $error("trisect_sram: Words must be at least 2");
  end
  always_ff @(posedge clk_i) begin
    if (a_req_i) assert (32'(a_addr_i) < Words) else $error("trisect_sram: a_addr_i %0d >= Words", a_addr_i);
    if (b_req_i) assert (Ports == 2) else $error("trisect_sram: b_req_i on a 1rw memory");
    if (b_req_i) assert (32'(b_addr_i) < Words) else $error("trisect_sram: b_addr_i %0d >= Words", b_addr_i);
  end
`endif

endmodule
