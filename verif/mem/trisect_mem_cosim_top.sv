// Co-simulation top of trisect_mem_port (verif/mem/mem_cosim.cpp, docs/memory.md): four
// readers (0 stack refill, 1 node, 2 index, 3 vertex), two writers (0 stack spill,
// 1 results), the AXI4 master on the ports. Caches = 0: every reader is driven by the
// harness (rd_req_*). Caches = 1: readers 1..3 are trisect_cache instances with the
// geometries of the N*/I*/V* parameters (the harness drives their request ports, n_/i_/v_*);
// rd_* still show the port's reader signals, so the harness sees each cache's line reads.
module trisect_mem_cosim_top #(
  parameter int unsigned Caches      = 0,
  parameter int unsigned DataWidth   = 256,
  parameter int unsigned QueueDepth  = 32,
  parameter int unsigned RefillBytes = 64,
  parameter int unsigned NLine = 64, NSize = 4096, NWays = 8, NBanks = 1, NHit = 1, NMshrs = 8, NRepl = 0,
  parameter int unsigned ILine = 32, ISize = 1024, IWays = 4, IBanks = 1, IHit = 1, IMshrs = 8, IRepl = 0,
  parameter int unsigned VLine = 32, VSize = 1024, VWays = 4, VBanks = 2, VHit = 1, VMshrs = 8, VRepl = 0,
  localparam int unsigned NEnt = 1 << $clog2(2 * NMshrs),
  localparam int unsigned IEnt = 1 << $clog2(2 * IMshrs),
  localparam int unsigned VEnt = 1 << $clog2(2 * VMshrs),
  localparam int unsigned Strb = DataWidth / 8
) (
  input  logic                      clk_i,
  input  logic                      rst_ni,
  input  logic [3:0]                rd_req_valid_i,
  output logic [3:0]                rd_req_ready_o,
  input  logic [3:0][31:0]          rd_req_addr_i,
  output logic [3:0]                rd_req_fire_o,   // a line read taken by the port
  output logic [3:0]                rd_valid_o,
  output logic [DataWidth-1:0]      rd_data_o,
  output logic [3:0]                rd_done_o,
  // caches (Caches = 1)
  input  logic                      n_req_valid_i, i_req_valid_i, v_req_valid_i,
  input  logic [31:0]               n_req_addr_i, i_req_addr_i, v_req_addr_i,
  output logic                      n_req_ready_o, i_req_ready_o, v_req_ready_o,
  output logic [2:0]                n_req_status_o, i_req_status_o, v_req_status_o,
  output logic [7:0]                n_req_entry_o, i_req_entry_o, v_req_entry_o,
  output logic                      n_rsp_valid_o, i_rsp_valid_o, v_rsp_valid_o,
  output logic [NLine*8-1:0]        n_rsp_data_o,
  output logic [ILine*8-1:0]        i_rsp_data_o,
  output logic [VLine*8-1:0]        v_rsp_data_o,
  output logic [63:0]               n_fill_valid_o, i_fill_valid_o, v_fill_valid_o,
  output logic [NEnt*NLine*8-1:0]   n_fill_data_o,
  output logic [IEnt*ILine*8-1:0]   i_fill_data_o,
  output logic [VEnt*VLine*8-1:0]   v_fill_data_o,
  // writers
  input  logic [1:0]                wr_req_valid_i,
  output logic [1:0]                wr_req_ready_o,
  input  logic [1:0][31:0]          wr_req_addr_i,
  input  logic [1:0][7:0]           wr_req_len_i,
  input  logic [1:0]                wr_data_valid_i,
  output logic [1:0]                wr_data_ready_o,
  input  logic [1:0][DataWidth-1:0] wr_data_i,
  input  logic [1:0][Strb-1:0]      wr_strb_i,
  output logic [1:0]                wr_done_o,
  input  logic                      error_clr_i,
  output logic                      error_o,
  output logic                      idle_o,
  // AXI4
  output logic                      axi_arvalid_o,
  input  logic                      axi_arready_i,
  output logic [3:0]                axi_arid_o,
  output logic [31:0]               axi_araddr_o,
  output logic [7:0]                axi_arlen_o,
  output logic [2:0]                axi_arsize_o,
  output logic [1:0]                axi_arburst_o,
  output logic [3:0]                axi_arcache_o,
  output logic [2:0]                axi_arprot_o,
  input  logic                      axi_rvalid_i,
  output logic                      axi_rready_o,
  input  logic [3:0]                axi_rid_i,
  input  logic [DataWidth-1:0]      axi_rdata_i,
  input  logic [1:0]                axi_rresp_i,
  input  logic                      axi_rlast_i,
  output logic                      axi_awvalid_o,
  input  logic                      axi_awready_i,
  output logic [3:0]                axi_awid_o,
  output logic [31:0]               axi_awaddr_o,
  output logic [7:0]                axi_awlen_o,
  output logic [2:0]                axi_awsize_o,
  output logic [1:0]                axi_awburst_o,
  output logic [3:0]                axi_awcache_o,
  output logic [2:0]                axi_awprot_o,
  output logic                      axi_wvalid_o,
  input  logic                      axi_wready_i,
  output logic [DataWidth-1:0]      axi_wdata_o,
  output logic [Strb-1:0]           axi_wstrb_o,
  output logic                      axi_wlast_o,
  input  logic                      axi_bvalid_i,
  output logic                      axi_bready_o,
  input  logic [3:0]                axi_bid_i,
  input  logic [1:0]                axi_bresp_i
);

  logic [3:0]       p_valid, p_ready;
  logic [3:0][31:0] p_addr;
  assign rd_req_ready_o = p_ready;
  assign rd_req_fire_o  = p_valid & p_ready;

  trisect_mem_port #(
    .NumReaders (4),
    .NumWriters (2),
    .DataWidth  (DataWidth),
    .IdWidth    (4),
    .AddrWidth  (32),
    .RdLineBytes('{RefillBytes, NLine, ILine, VLine}),
    .QueueDepth (QueueDepth)
  ) u_port (
    .clk_i, .rst_ni,
    .rd_req_valid_i (p_valid),
    .rd_req_ready_o (p_ready),
    .rd_req_addr_i  (p_addr),
    .rd_valid_o, .rd_data_o, .rd_done_o,
    .wr_req_valid_i, .wr_req_ready_o, .wr_req_addr_i, .wr_req_len_i,
    .wr_data_valid_i, .wr_data_ready_o, .wr_data_i, .wr_strb_i, .wr_done_o,
    .error_clr_i, .error_o, .idle_o,
    .axi_arvalid_o, .axi_arready_i, .axi_arid_o, .axi_araddr_o, .axi_arlen_o, .axi_arsize_o,
    .axi_arburst_o, .axi_arcache_o, .axi_arprot_o,
    .axi_rvalid_i, .axi_rready_o, .axi_rid_i, .axi_rdata_i, .axi_rresp_i, .axi_rlast_i,
    .axi_awvalid_o, .axi_awready_i, .axi_awid_o, .axi_awaddr_o, .axi_awlen_o, .axi_awsize_o,
    .axi_awburst_o, .axi_awcache_o, .axi_awprot_o,
    .axi_wvalid_o, .axi_wready_i, .axi_wdata_o, .axi_wstrb_o, .axi_wlast_o,
    .axi_bvalid_i, .axi_bready_o, .axi_bid_i, .axi_bresp_i
  );

  assign p_valid[0] = rd_req_valid_i[0];
  assign p_addr[0]  = rd_req_addr_i[0];

  if (Caches == 0) begin : gen_raw
    assign p_valid[3:1] = rd_req_valid_i[3:1];
    assign p_addr[3:1]  = rd_req_addr_i[3:1];
    assign {n_req_ready_o, i_req_ready_o, v_req_ready_o} = '0;
    assign {n_req_status_o, i_req_status_o, v_req_status_o} = '0;
    assign {n_req_entry_o, i_req_entry_o, v_req_entry_o} = '0;
    assign {n_rsp_valid_o, i_rsp_valid_o, v_rsp_valid_o} = '0;
    assign {n_rsp_data_o, i_rsp_data_o, v_rsp_data_o} = '0;
    assign {n_fill_valid_o, i_fill_valid_o, v_fill_valid_o} = '0;
    assign n_fill_data_o = '0;
    assign i_fill_data_o = '0;
    assign v_fill_data_o = '0;
    logic unused;
    assign unused = ^{n_req_valid_i, i_req_valid_i, v_req_valid_i, n_req_addr_i, i_req_addr_i, v_req_addr_i};
  end else begin : gen_caches
    `define TRISECT_MEM_COSIM_CACHE(P, K, L, SZ, W, B, H, M, R, E) \
      logic [$clog2(E):0]          P``_rdone; \
      logic [$clog2(E)-1:0]        P``_entry; \
      logic [E-1:0]                P``_fill; \
      logic [32-$clog2(L)-1:0]     P``_line; \
      logic [5:0]                  P``_rsp_id; \
      trisect_cache #(.LineBytes(L), .SizeBytes(SZ), .Ways(W), .Banks(B), .HitLatency(H), \
                      .Mshrs(M), .Replacement(R), .AddrBits(32), .MemWidth(DataWidth)) u_``P ( \
        .clk_i, .rst_ni, \
        .req_valid_i (P``_req_valid_i), .req_ready_o (P``_req_ready_o), \
        .req_addr_i  (P``_req_addr_i), .req_id_i (6'd0), \
        .req_status_o(P``_req_status_o), .req_entry_o (P``_entry), \
        .rsp_valid_o (P``_rsp_valid_o), .rsp_id_o (P``_rsp_id), .rsp_data_o (P``_rsp_data_o), \
        .fill_valid_o(P``_fill), .fill_data_o (P``_fill_data_o), \
        .mem_req_valid_o(p_valid[K]), .mem_req_ready_i(p_ready[K]), .mem_req_addr_o(P``_line), \
        .mem_rvalid_i(rd_valid_o[K]), .mem_rdata_i(rd_data_o), .mem_rdone_i(P``_rdone)); \
      assign p_addr[K]        = 32'(P``_line); \
      assign P``_rdone        = ($clog2(E)+1)'(rd_done_o[K]); \
      assign P``_req_entry_o  = 8'(P``_entry); \
      assign P``_fill_valid_o = 64'(P``_fill);
    `TRISECT_MEM_COSIM_CACHE(n, 1, NLine, NSize, NWays, NBanks, NHit, NMshrs, NRepl, NEnt)
    `TRISECT_MEM_COSIM_CACHE(i, 2, ILine, ISize, IWays, IBanks, IHit, IMshrs, IRepl, IEnt)
    `TRISECT_MEM_COSIM_CACHE(v, 3, VLine, VSize, VWays, VBanks, VHit, VMshrs, VRepl, VEnt)
    `undef TRISECT_MEM_COSIM_CACHE
    logic unused;
    assign unused = ^{rd_req_valid_i[3:1], rd_req_addr_i[3:1], n_rsp_id, i_rsp_id, v_rsp_id};
  end

endmodule
