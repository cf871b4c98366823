// Co-simulation top of trisect_result_wr (verif/result/result_cosim.cpp, docs/memory.md
// "Result writer"): the result writer as writer 1 of trisect_mem_port, the port's AXI4
// master on the ports. The port's readers are tied off; writer 0 (the stack spills) is
// driven by the harness (idle, or random bursts that compete for AW). The writer's client
// signals (wr_*) are outputs too, so the harness can check them every cycle.
module trisect_result_cosim_top #(
  parameter int unsigned DataWidth  = 256,
  parameter int unsigned MaxBursts  = 8,
  parameter int unsigned QueueDepth = 4,
  parameter int unsigned PixelBits  = 28,
  localparam int unsigned Strb      = DataWidth / 8,
  localparam int unsigned SlotCnt   = $clog2(DataWidth / 128 + 1),
  localparam int unsigned ByteCnt   = $clog2(Strb + 1)
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  // frame
  input  logic                 start_i,
  input  logic                 clear_i,
  input  logic [31:0]          result_base_i,
  input  logic [PixelBits:0]   frame_records_i,
  output logic                 busy_o,
  output logic                 done_o,
  output logic                 error_o,
  output logic                 idle_o,
  // records
  input  logic                 rec_valid_i,
  output logic                 rec_ready_o,
  input  logic [PixelBits-1:0] rec_pixel_i,
  input  logic [31:0]          rec_t_i,
  input  logic [31:0]          rec_u_i,
  input  logic [31:0]          rec_v_i,
  input  logic [31:0]          rec_prim_i,
  // counters
  output logic [63:0]          cnt_records_o,
  output logic [63:0]          cnt_hits_o,
  output logic [63:0]          cnt_beats_o,
  output logic [63:0]          cnt_bytes_o,
  output logic [SlotCnt-1:0]   inc_records_o,
  output logic [SlotCnt-1:0]   inc_hits_o,
  output logic [ByteCnt-1:0]   inc_bytes_o,
  // the result writer's client signals (writer 1), as the port sees them
  output logic                 wr_req_valid_o,
  output logic                 wr_req_ready_o,
  output logic [31:0]          wr_req_addr_o,
  output logic [7:0]           wr_req_len_o,
  output logic                 wr_data_valid_o,
  output logic                 wr_data_ready_o,
  output logic [DataWidth-1:0] wr_data_o,
  output logic [Strb-1:0]      wr_strb_o,
  output logic                 wr_done_o,
  // writer 0 (spills), from the harness
  input  logic                 sp_req_valid_i,
  output logic                 sp_req_ready_o,
  input  logic [31:0]          sp_req_addr_i,
  input  logic [7:0]           sp_req_len_i,
  input  logic                 sp_data_valid_i,
  output logic                 sp_data_ready_o,
  input  logic [DataWidth-1:0] sp_data_i,
  input  logic [Strb-1:0]      sp_strb_i,
  output logic                 sp_done_o,
  // port status
  input  logic                 port_error_clr_i,
  output logic                 port_error_o,
  output logic                 port_idle_o,
  // AXI4 write channels (the read channels are tied off inside)
  output logic                 axi_awvalid_o,
  input  logic                 axi_awready_i,
  output logic [3:0]           axi_awid_o,
  output logic [31:0]          axi_awaddr_o,
  output logic [7:0]           axi_awlen_o,
  output logic [2:0]           axi_awsize_o,
  output logic [1:0]           axi_awburst_o,
  output logic [3:0]           axi_awcache_o,
  output logic [2:0]           axi_awprot_o,
  output logic                 axi_wvalid_o,
  input  logic                 axi_wready_i,
  output logic [DataWidth-1:0] axi_wdata_o,
  output logic [Strb-1:0]      axi_wstrb_o,
  output logic                 axi_wlast_o,
  input  logic                 axi_bvalid_i,
  output logic                 axi_bready_o,
  input  logic [3:0]           axi_bid_i,
  input  logic [1:0]           axi_bresp_i,
  output logic                 axi_arvalid_o    // never raised (no reader requests)
);

  logic [1:0]                w_req_valid, w_req_ready, w_data_valid, w_data_ready, w_done;
  logic [1:0][31:0]          w_req_addr;
  logic [1:0][7:0]           w_req_len;
  logic [1:0][DataWidth-1:0] w_data;
  logic [1:0][Strb-1:0]      w_strb;

  trisect_result_wr #(
    .DataWidth (DataWidth),
    .AddrWidth (32),
    .PixelBits (PixelBits),
    .MaxBursts (MaxBursts),
    .QueueDepth(QueueDepth),
    .CntWidth  (64)
  ) u_result (
    .clk_i, .rst_ni,
    .start_i, .clear_i, .result_base_i, .frame_records_i, .busy_o, .done_o, .error_o, .idle_o,
    .rec_valid_i, .rec_ready_o, .rec_pixel_i, .rec_t_i, .rec_u_i, .rec_v_i, .rec_prim_i,
    .wr_req_valid_o (w_req_valid[1]),
    .wr_req_ready_i (w_req_ready[1]),
    .wr_req_addr_o  (w_req_addr[1]),
    .wr_req_len_o   (w_req_len[1]),
    .wr_data_valid_o(w_data_valid[1]),
    .wr_data_ready_i(w_data_ready[1]),
    .wr_data_o      (w_data[1]),
    .wr_strb_o      (w_strb[1]),
    .wr_done_i      (w_done[1]),
    .cnt_records_o, .cnt_hits_o, .cnt_beats_o, .cnt_bytes_o, .inc_records_o, .inc_hits_o,
    .inc_bytes_o
  );

  assign w_req_valid[0]  = sp_req_valid_i;
  assign w_req_addr[0]   = sp_req_addr_i;
  assign w_req_len[0]    = sp_req_len_i;
  assign w_data_valid[0] = sp_data_valid_i;
  assign w_data[0]       = sp_data_i;
  assign w_strb[0]       = sp_strb_i;
  assign sp_req_ready_o  = w_req_ready[0];
  assign sp_data_ready_o = w_data_ready[0];
  assign sp_done_o       = w_done[0];

  assign wr_req_valid_o  = w_req_valid[1];
  assign wr_req_ready_o  = w_req_ready[1];
  assign wr_req_addr_o   = w_req_addr[1];
  assign wr_req_len_o    = w_req_len[1];
  assign wr_data_valid_o = w_data_valid[1];
  assign wr_data_ready_o = w_data_ready[1];
  assign wr_data_o       = w_data[1];
  assign wr_strb_o       = w_strb[1];
  assign wr_done_o       = w_done[1];

  // Four readers, all idle (Verilator 5.006 sizes RdLineBytes by the default NumReaders).
  localparam int unsigned Line = 64 > Strb ? 64 : Strb;
  logic [3:0]       rd_ready, rd_valid, rd_done;
  logic [DataWidth-1:0] rd_data;
  logic [3:0]       ar_id;
  logic [31:0]      ar_addr;
  logic [7:0]       ar_len;
  logic [2:0]       ar_size, ar_prot;
  logic [1:0]       ar_burst;
  logic [3:0]       ar_cache;
  logic             r_ready;

  trisect_mem_port #(
    .NumReaders (4),
    .NumWriters (2),
    .DataWidth  (DataWidth),
    .IdWidth    (4),
    .AddrWidth  (32),
    .RdLineBytes('{Line, Line, Line, Line}),
    .QueueDepth (4)
  ) u_port (
    .clk_i, .rst_ni,
    .rd_req_valid_i (4'd0),
    .rd_req_ready_o (rd_ready),
    .rd_req_addr_i  ('0),
    .rd_valid_o     (rd_valid),
    .rd_data_o      (rd_data),
    .rd_done_o      (rd_done),
    .wr_req_valid_i (w_req_valid),
    .wr_req_ready_o (w_req_ready),
    .wr_req_addr_i  (w_req_addr),
    .wr_req_len_i   (w_req_len),
    .wr_data_valid_i(w_data_valid),
    .wr_data_ready_o(w_data_ready),
    .wr_data_i      (w_data),
    .wr_strb_i      (w_strb),
    .wr_done_o      (w_done),
    .error_clr_i    (port_error_clr_i),
    .error_o        (port_error_o),
    .idle_o         (port_idle_o),
    .axi_arvalid_o, .axi_arready_i(1'b1), .axi_arid_o(ar_id), .axi_araddr_o(ar_addr),
    .axi_arlen_o(ar_len), .axi_arsize_o(ar_size), .axi_arburst_o(ar_burst),
    .axi_arcache_o(ar_cache), .axi_arprot_o(ar_prot),
    .axi_rvalid_i(1'b0), .axi_rready_o(r_ready), .axi_rid_i(4'd0), .axi_rdata_i('0),
    .axi_rresp_i(2'd0), .axi_rlast_i(1'b0),
    .axi_awvalid_o, .axi_awready_i, .axi_awid_o, .axi_awaddr_o, .axi_awlen_o, .axi_awsize_o,
    .axi_awburst_o, .axi_awcache_o, .axi_awprot_o,
    .axi_wvalid_o, .axi_wready_i, .axi_wdata_o, .axi_wstrb_o, .axi_wlast_o,
    .axi_bvalid_i, .axi_bready_o, .axi_bid_i, .axi_bresp_i
  );

  logic unused;
  assign unused = ^{rd_ready, rd_valid, rd_data, rd_done, ar_id, ar_addr, ar_len, ar_size,
                    ar_prot, ar_burst, ar_cache, r_ready};

endmodule
