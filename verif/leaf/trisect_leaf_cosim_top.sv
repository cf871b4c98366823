// Co-simulation top of trisect_leaf_fetch (verif/leaf/leaf_cosim.cpp, docs/storage.md): the
// block between an index and a vertex trisect_cache (geometries I* / V*), both behind
// trisect_mem_port as readers 2 and 3 (0 stack refill and 1 node cache idle, one idle
// writer); the AXI4 read channels on the ports for the harness's memory. The block's cache
// requests and the caches' answers are outputs, so that the harness compares them with the
// reference model request by request.
module trisect_leaf_cosim_top #(
  parameter int unsigned Threads    = 8,
  parameter int unsigned MaxLeaf    = 6,
  parameter int unsigned Slots      = 4,
  parameter int unsigned DataWidth  = 256,
  parameter int unsigned QueueDepth = 32,
  parameter int unsigned ILine = 32, ISize = 1024, IWays = 4, IBanks = 1, IHit = 1, IMshrs = 8, IRepl = 0,
  parameter int unsigned VLine = 32, VSize = 1024, VWays = 4, VBanks = 2, VHit = 1, VMshrs = 8, VRepl = 0,
  localparam int unsigned ThrBits  = (Threads > 1) ? $clog2(Threads) : 1,
  localparam int unsigned CntBits  = $clog2(MaxLeaf + 1),
  localparam int unsigned TriBits  = (MaxLeaf > 1) ? $clog2(MaxLeaf) : 1,
  localparam int unsigned SlotBits = (Slots > 1) ? $clog2(Slots) : 1,
  localparam int unsigned IdBits   = SlotBits + $clog2(6 * MaxLeaf),
  localparam int unsigned IEnt     = 1 << $clog2(2 * IMshrs),
  localparam int unsigned VEnt     = 1 << $clog2(2 * VMshrs)
) (
  input  logic                  clk_i,
  input  logic                  rst_ni,
  input  logic [31:0]           index_base_i,
  input  logic [31:0]           vertex_base_i,
  input  logic [31:0]           vertex_count_i,
  input  logic                  leaf_valid_i,
  output logic                  leaf_ready_o,
  input  logic [ThrBits-1:0]    leaf_thread_i,
  input  logic [26:0]           leaf_first_i,
  input  logic [CntBits-1:0]    leaf_count_i,
  output logic                  done_valid_o,
  output logic [ThrBits-1:0]    done_thread_o,
  output logic                  done_err_o,
  output logic                  error_o,
  output logic                  idle_o,
  input  logic                  rd_req_i,
  input  logic [ThrBits-1:0]    rd_thread_i,
  input  logic [TriBits-1:0]    rd_tri_i,
  output logic [287:0]          rd_data_o,
  // observed: the block's cache requests and the caches' answers
  output logic                  ic_req_valid_o, vc_req_valid_o,
  output logic                  ic_req_ready_o, vc_req_ready_o,
  output logic [31:0]           ic_req_addr_o, vc_req_addr_o,
  output logic [15:0]           ic_req_id_o, vc_req_id_o,
  output logic [2:0]            ic_req_status_o, vc_req_status_o,
  output logic [3:0]            rd_req_fire_o,   // line reads taken by the port
  output logic                  mem_error_o,
  output logic                  mem_idle_o,
  // AXI4 read channels (write channels tied off: nothing writes)
  output logic                  axi_arvalid_o,
  input  logic                  axi_arready_i,
  output logic [3:0]            axi_arid_o,
  output logic [31:0]           axi_araddr_o,
  output logic [7:0]            axi_arlen_o,
  output logic [2:0]            axi_arsize_o,
  output logic [1:0]            axi_arburst_o,
  input  logic                  axi_rvalid_i,
  output logic                  axi_rready_o,
  input  logic [3:0]            axi_rid_i,
  input  logic [DataWidth-1:0]  axi_rdata_i,
  input  logic [1:0]            axi_rresp_i,
  input  logic                  axi_rlast_i
);

  logic [3:0]             p_valid, p_ready, rd_valid, rd_done;
  logic [3:0][31:0]       p_addr;
  logic [DataWidth-1:0]   rd_data;
  assign rd_req_fire_o = p_valid & p_ready;

  // caches <-> block
  logic              ic_valid, ic_ready, vc_valid, vc_ready;
  logic [31:0]       ic_addr, vc_addr;
  logic [IdBits-1:0] ic_id, vc_id, ic_rsp_id, vc_rsp_id;
  logic [2:0]        ic_status, vc_status;
  logic [$clog2(IEnt)-1:0] ic_entry;
  logic [$clog2(VEnt)-1:0] vc_entry;
  logic              ic_rsp_valid, vc_rsp_valid;
  logic [ILine*8-1:0] ic_rsp_data;
  logic [VLine*8-1:0] vc_rsp_data;
  logic [IEnt-1:0]   ic_fill_valid;
  logic [VEnt-1:0]   vc_fill_valid;
  logic [IEnt-1:0][ILine*8-1:0] ic_fill_data;
  logic [VEnt-1:0][VLine*8-1:0] vc_fill_data;

  trisect_leaf_fetch #(
    .Threads(Threads), .MaxLeaf(MaxLeaf), .Slots(Slots), .ILineBytes(ILine), .VLineBytes(VLine),
    .IMshrs(IMshrs), .VMshrs(VMshrs), .IdBits(IdBits), .AddrBits(32)
  ) u_leaf (
    .clk_i, .rst_ni,
    .index_base_i, .vertex_base_i, .vertex_count_i,
    .leaf_valid_i, .leaf_ready_o, .leaf_thread_i, .leaf_first_i, .leaf_count_i,
    .done_valid_o, .done_thread_o, .done_err_o, .error_o, .idle_o,
    .rd_req_i, .rd_thread_i, .rd_tri_i, .rd_data_o,
    .ic_req_valid_o(ic_valid), .ic_req_ready_i(ic_ready), .ic_req_addr_o(ic_addr), .ic_req_id_o(ic_id),
    .ic_req_status_i(ic_status), .ic_req_entry_i(ic_entry),
    .ic_rsp_valid_i(ic_rsp_valid), .ic_rsp_id_i(ic_rsp_id), .ic_rsp_data_i(ic_rsp_data),
    .ic_fill_valid_i(ic_fill_valid), .ic_fill_data_i(ic_fill_data),
    .vc_req_valid_o(vc_valid), .vc_req_ready_i(vc_ready), .vc_req_addr_o(vc_addr), .vc_req_id_o(vc_id),
    .vc_req_status_i(vc_status), .vc_req_entry_i(vc_entry),
    .vc_rsp_valid_i(vc_rsp_valid), .vc_rsp_id_i(vc_rsp_id), .vc_rsp_data_i(vc_rsp_data),
    .vc_fill_valid_i(vc_fill_valid), .vc_fill_data_i(vc_fill_data)
  );

  assign ic_req_valid_o  = ic_valid;
  assign vc_req_valid_o  = vc_valid;
  assign ic_req_ready_o  = ic_ready;
  assign vc_req_ready_o  = vc_ready;
  assign ic_req_addr_o   = ic_addr;
  assign vc_req_addr_o   = vc_addr;
  assign ic_req_id_o     = 16'(ic_id);
  assign vc_req_id_o     = 16'(vc_id);
  assign ic_req_status_o = ic_status;
  assign vc_req_status_o = vc_status;

  logic [31-$clog2(ILine):0] ic_line;
  logic [31-$clog2(VLine):0] vc_line;
  trisect_cache #(.LineBytes(ILine), .SizeBytes(ISize), .Ways(IWays), .Banks(IBanks), .HitLatency(IHit),
                  .Mshrs(IMshrs), .Replacement(IRepl), .IdBits(IdBits), .AddrBits(32), .MemWidth(DataWidth)) u_icache (
    .clk_i, .rst_ni,
    .req_valid_i(ic_valid), .req_ready_o(ic_ready), .req_addr_i(ic_addr), .req_id_i(ic_id),
    .req_status_o(ic_status), .req_entry_o(ic_entry),
    .rsp_valid_o(ic_rsp_valid), .rsp_id_o(ic_rsp_id), .rsp_data_o(ic_rsp_data),
    .fill_valid_o(ic_fill_valid), .fill_data_o(ic_fill_data),
    .mem_req_valid_o(p_valid[2]), .mem_req_ready_i(p_ready[2]), .mem_req_addr_o(ic_line),
    .mem_rvalid_i(rd_valid[2]), .mem_rdata_i(rd_data), .mem_rdone_i(($clog2(IEnt)+1)'(rd_done[2])));
  trisect_cache #(.LineBytes(VLine), .SizeBytes(VSize), .Ways(VWays), .Banks(VBanks), .HitLatency(VHit),
                  .Mshrs(VMshrs), .Replacement(VRepl), .IdBits(IdBits), .AddrBits(32), .MemWidth(DataWidth)) u_vcache (
    .clk_i, .rst_ni,
    .req_valid_i(vc_valid), .req_ready_o(vc_ready), .req_addr_i(vc_addr), .req_id_i(vc_id),
    .req_status_o(vc_status), .req_entry_o(vc_entry),
    .rsp_valid_o(vc_rsp_valid), .rsp_id_o(vc_rsp_id), .rsp_data_o(vc_rsp_data),
    .fill_valid_o(vc_fill_valid), .fill_data_o(vc_fill_data),
    .mem_req_valid_o(p_valid[3]), .mem_req_ready_i(p_ready[3]), .mem_req_addr_o(vc_line),
    .mem_rvalid_i(rd_valid[3]), .mem_rdata_i(rd_data), .mem_rdone_i(($clog2(VEnt)+1)'(rd_done[3])));
  assign p_valid[1:0] = '0;
  assign p_addr[1:0]  = '0;
  assign p_addr[2]    = 32'(ic_line);
  assign p_addr[3]    = 32'(vc_line);

  logic        unused_awvalid, unused_wvalid, unused_bready, unused_wlast;
  logic [3:0]  unused_awid, unused_arcache, unused_awcache;
  logic [31:0] unused_awaddr;
  logic [7:0]  unused_awlen;
  logic [2:0]  unused_awsize, unused_arprot, unused_awprot;
  logic [1:0]  unused_awburst;
  logic [DataWidth-1:0]   unused_wdata;
  logic [DataWidth/8-1:0] unused_wstrb;
  logic        unused_wr_ready, unused_wr_dready, unused_wr_done;
  trisect_mem_port #(
    .NumReaders (4),
    .NumWriters (1),
    .DataWidth  (DataWidth),
    .IdWidth    (4),
    .AddrWidth  (32),
    .RdLineBytes('{64, 64, ILine, VLine}),
    .QueueDepth (QueueDepth)
  ) u_port (
    .clk_i, .rst_ni,
    .rd_req_valid_i (p_valid),
    .rd_req_ready_o (p_ready),
    .rd_req_addr_i  (p_addr),
    .rd_valid_o     (rd_valid),
    .rd_data_o      (rd_data),
    .rd_done_o      (rd_done),
    .wr_req_valid_i (1'b0),
    .wr_req_ready_o (unused_wr_ready),
    .wr_req_addr_i  ('0),
    .wr_req_len_i   ('0),
    .wr_data_valid_i(1'b0),
    .wr_data_ready_o(unused_wr_dready),
    .wr_data_i      ('0),
    .wr_strb_i      ('0),
    .wr_done_o      (unused_wr_done),
    .error_clr_i    (1'b0),
    .error_o        (mem_error_o),
    .idle_o         (mem_idle_o),
    .axi_arvalid_o, .axi_arready_i, .axi_arid_o, .axi_araddr_o, .axi_arlen_o, .axi_arsize_o,
    .axi_arburst_o, .axi_arcache_o(unused_arcache), .axi_arprot_o(unused_arprot),
    .axi_rvalid_i, .axi_rready_o, .axi_rid_i, .axi_rdata_i, .axi_rresp_i, .axi_rlast_i,
    .axi_awvalid_o(unused_awvalid), .axi_awready_i(1'b1), .axi_awid_o(unused_awid),
    .axi_awaddr_o(unused_awaddr), .axi_awlen_o(unused_awlen), .axi_awsize_o(unused_awsize),
    .axi_awburst_o(unused_awburst), .axi_awcache_o(unused_awcache), .axi_awprot_o(unused_awprot),
    .axi_wvalid_o(unused_wvalid), .axi_wready_i(1'b1), .axi_wdata_o(unused_wdata),
    .axi_wstrb_o(unused_wstrb), .axi_wlast_o(unused_wlast),
    .axi_bvalid_i(1'b0), .axi_bready_o(unused_bready), .axi_bid_i('0), .axi_bresp_i('0)
  );

  logic unused;
  assign unused = ^{ic_rsp_id, vc_rsp_id, rd_valid[1:0], rd_done[1:0], unused_awvalid, unused_wvalid,
                    unused_bready, unused_wlast, unused_awid, unused_arcache, unused_awcache, unused_awaddr,
                    unused_awlen, unused_awsize, unused_arprot, unused_awprot, unused_awburst, unused_wdata,
                    unused_wstrb, unused_wr_ready, unused_wr_dready, unused_wr_done};

endmodule
