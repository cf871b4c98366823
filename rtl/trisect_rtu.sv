// The ray tracing unit (docs/unit.md): the control slave, the ray generator, the thread
// scheduler with its ray-state store, the traversal control around the node step, the leaf
// fetch, the intersection unit, the node / index / vertex caches, the traversal stack, the
// result writer and the AXI4 memory master. The contract with the frame harness:
// /work/notes/top_contract.md (ports, parameters = the generated packages' names).
//
// Frame control. CTRL.START (accepted by trisect_ctrl_regs) is held as a pending start
// until the unit is idle; then the unit's own checks (STACK_BASE aligned to the stack's
// refill burst, every base below 2^MemAddrWidth) either fail the frame at once
// (MISALIGNED_BASE) or the blocks behind the control slave and the memory port are reset
// for one cycle (caches invalidated: the scene may have changed) and the generator and the
// result writer start. The frame is done when the result writer has every record written
// and acknowledged (done_i). An error (AXI response, stack overflow, a scene index out of
// range) ends the frame at once (error_i with its code); a soft reset ends it without one;
// either way the unit then drains (the scheduler takes no new packet and finishes every
// thread at its next decision, the result writer is cleared once the threads are free, the
// memory port's transactions complete) and resets the blocks, so no AXI transaction is cut.
//
// Frustum culling (the paper's organisation, docs/unit.md "Frustum culling") is built when
// IuCull is set and a packet can hold a probe's ProbeMin rays: at least SimCullMinRays and
// more than the traversal latency (a probe costs a round trip through the node step, which
// fewer rays would not win back). Then trisect_frustum builds each packet's planes and the
// scheduler sends culling requests to the IU; otherwise none of it exists, the IU's culling
// datapath included (it would never be used).
module trisect_rtu
  import trisect_regs_pkg::*;
#(
  parameter int unsigned SimThreads            = trisect_unit_pkg::SimThreads,
  parameter int unsigned SimPacketWidth        = trisect_unit_pkg::SimPacketWidth,
  parameter int unsigned SimCullMinRays        = trisect_unit_pkg::SimCullMinRays,
  parameter int unsigned SimStackEntries       = trisect_unit_pkg::SimStackEntries,
  parameter int unsigned TraversalStackDepth   = trisect_unit_pkg::TraversalStackDepth,
  parameter int unsigned RenderTile            = trisect_unit_pkg::RenderTile,
  parameter int unsigned BvhMaxLeafSize        = trisect_unit_pkg::BvhMaxLeafSize,
  parameter int unsigned CacheNodeSizeBytes    = trisect_unit_pkg::CacheNodeSizeBytes,
  parameter int unsigned CacheNodeLineBytes    = trisect_unit_pkg::CacheNodeLineBytes,
  parameter int unsigned CacheNodeWays         = trisect_unit_pkg::CacheNodeWays,
  parameter int unsigned CacheNodeBanks        = trisect_unit_pkg::CacheNodeBanks,
  parameter int unsigned CacheNodeReplacement  = trisect_unit_pkg::CacheNodeReplacement,
  parameter int unsigned CacheNodeHitLatency   = trisect_unit_pkg::CacheNodeHitLatency,
  parameter int unsigned CacheNodeMshrs        = trisect_unit_pkg::CacheNodeMshrs,
  parameter int unsigned CacheIndexSizeBytes   = trisect_unit_pkg::CacheIndexSizeBytes,
  parameter int unsigned CacheIndexLineBytes   = trisect_unit_pkg::CacheIndexLineBytes,
  parameter int unsigned CacheIndexWays        = trisect_unit_pkg::CacheIndexWays,
  parameter int unsigned CacheIndexBanks       = trisect_unit_pkg::CacheIndexBanks,
  parameter int unsigned CacheIndexReplacement = trisect_unit_pkg::CacheIndexReplacement,
  parameter int unsigned CacheIndexHitLatency  = trisect_unit_pkg::CacheIndexHitLatency,
  parameter int unsigned CacheIndexMshrs       = trisect_unit_pkg::CacheIndexMshrs,
  parameter int unsigned CacheVertexSizeBytes   = trisect_unit_pkg::CacheVertexSizeBytes,
  parameter int unsigned CacheVertexLineBytes   = trisect_unit_pkg::CacheVertexLineBytes,
  parameter int unsigned CacheVertexWays        = trisect_unit_pkg::CacheVertexWays,
  parameter int unsigned CacheVertexBanks       = trisect_unit_pkg::CacheVertexBanks,
  parameter int unsigned CacheVertexReplacement = trisect_unit_pkg::CacheVertexReplacement,
  parameter int unsigned CacheVertexHitLatency  = trisect_unit_pkg::CacheVertexHitLatency,
  parameter int unsigned CacheVertexMshrs       = trisect_unit_pkg::CacheVertexMshrs,
  parameter int unsigned IuFold                = trisect_pkg::IuFold,
  parameter int unsigned IuCull                = 32'(trisect_pkg::IuCull),
  parameter int unsigned IuAddStages           = trisect_pkg::IuAddStages,
  parameter int unsigned IuMulStages           = trisect_pkg::IuMulStages,
  parameter int unsigned IuRecStages           = trisect_pkg::IuRecStages,
  parameter int unsigned IuCmpStages           = trisect_pkg::IuCmpStages,
  parameter int unsigned IuTagBits             = trisect_pkg::IuTagBits,
  parameter int unsigned MemDataWidth          = 256,
  parameter int unsigned MemIdWidth            = 4,
  parameter int unsigned MemAddrWidth          = 32,
  // Ray-generator lanes (3: a ray per cycle) and the leaf fetch's leaves in flight.
  parameter int unsigned RaygenLanes           = trisect_unit_pkg::RaygenLanes,
  parameter int unsigned LeafSlots             = trisect_unit_pkg::LeafSlots,
  localparam int unsigned MemStrb              = MemDataWidth / 8
) (
  input  logic                    clk_i,
  input  logic                    rst_ni,
  // AXI4-Lite control slave
  input  reg_addr_t               s_axil_awaddr_i,
  input  logic [2:0]              s_axil_awprot_i,
  input  logic                    s_axil_awvalid_i,
  output logic                    s_axil_awready_o,
  input  reg_data_t               s_axil_wdata_i,
  input  logic [RegDataBits/8-1:0] s_axil_wstrb_i,
  input  logic                    s_axil_wvalid_i,
  output logic                    s_axil_wready_o,
  output logic [1:0]              s_axil_bresp_o,
  output logic                    s_axil_bvalid_o,
  input  logic                    s_axil_bready_i,
  input  reg_addr_t               s_axil_araddr_i,
  input  logic [2:0]              s_axil_arprot_i,
  input  logic                    s_axil_arvalid_i,
  output logic                    s_axil_arready_o,
  output reg_data_t               s_axil_rdata_o,
  output logic [1:0]              s_axil_rresp_o,
  output logic                    s_axil_rvalid_o,
  input  logic                    s_axil_rready_i,
  // AXI4 memory master
  output logic                    m_axi_arvalid_o,
  input  logic                    m_axi_arready_i,
  output logic [MemIdWidth-1:0]   m_axi_arid_o,
  output logic [MemAddrWidth-1:0] m_axi_araddr_o,
  output logic [7:0]              m_axi_arlen_o,
  output logic [2:0]              m_axi_arsize_o,
  output logic [1:0]              m_axi_arburst_o,
  output logic [3:0]              m_axi_arcache_o,
  output logic [2:0]              m_axi_arprot_o,
  input  logic                    m_axi_rvalid_i,
  output logic                    m_axi_rready_o,
  input  logic [MemIdWidth-1:0]   m_axi_rid_i,
  input  logic [MemDataWidth-1:0] m_axi_rdata_i,
  input  logic [1:0]              m_axi_rresp_i,
  input  logic                    m_axi_rlast_i,
  output logic                    m_axi_awvalid_o,
  input  logic                    m_axi_awready_i,
  output logic [MemIdWidth-1:0]   m_axi_awid_o,
  output logic [MemAddrWidth-1:0] m_axi_awaddr_o,
  output logic [7:0]              m_axi_awlen_o,
  output logic [2:0]              m_axi_awsize_o,
  output logic [1:0]              m_axi_awburst_o,
  output logic [3:0]              m_axi_awcache_o,
  output logic [2:0]              m_axi_awprot_o,
  output logic                    m_axi_wvalid_o,
  input  logic                    m_axi_wready_i,
  output logic [MemDataWidth-1:0] m_axi_wdata_o,
  output logic [MemStrb-1:0]      m_axi_wstrb_o,
  output logic                    m_axi_wlast_o,
  input  logic                    m_axi_bvalid_i,
  output logic                    m_axi_bready_o,
  input  logic [MemIdWidth-1:0]   m_axi_bid_i,
  input  logic [1:0]              m_axi_bresp_i,
  output logic                    irq_o
);

  import trisect_fp_pkg::fp_t;

  localparam int unsigned Threads   = SimThreads;
  localparam int unsigned P         = SimPacketWidth * SimPacketWidth;
  localparam int unsigned TidBits   = (Threads > 1) ? $clog2(Threads) : 1;
  localparam int unsigned RayBits   = (P > 1) ? $clog2(P) : 1;
  localparam int unsigned CountBits = $clog2(P + 1);
  localparam int unsigned TriBits   = (BvhMaxLeafSize > 1) ? $clog2(BvhMaxLeafSize) : 1;
  localparam int unsigned LeafCnt   = $clog2(BvhMaxLeafSize + 1);
  localparam int unsigned EntryBits = 32 + 33 * P;
  localparam int unsigned AW        = 32;  // the unit's byte addresses (stack, caches: 32 bits)
  localparam int unsigned TuLat     = trisect_pkg::tu_latency(IuAddStages, IuMulStages);
  localparam int unsigned ProbeMin  = trisect_unit_pkg::probe_min(SimCullMinRays, TuLat);
  localparam bit          Culling   = trisect_unit_pkg::culling_built(IuCull, ProbeMin, SimPacketWidth) != 0;
  localparam int unsigned CoordBits = 16;  // FRAME_WIDTH / FRAME_HEIGHT
  localparam int unsigned PixelBits = 32;
  localparam int unsigned RefillBytes =
      trisect_stack_pkg::refill_bytes(P, SimStackEntries, MemDataWidth);
  localparam int unsigned RefillsOut = 4;
  localparam int unsigned LeafIdBits =
      ((LeafSlots > 1) ? $clog2(LeafSlots) : 1) + $clog2(6 * BvhMaxLeafSize);
  localparam int unsigned NodeEnt   = 1 << $clog2(2 * CacheNodeMshrs);
  localparam int unsigned IndexEnt  = 1 << $clog2(2 * CacheIndexMshrs);
  localparam int unsigned VertexEnt = 1 << $clog2(2 * CacheVertexMshrs);
  localparam int unsigned NodeEB    = $clog2(NodeEnt);
  localparam int unsigned IndexEB   = $clog2(IndexEnt);
  localparam int unsigned VertexEB  = $clog2(VertexEnt);
  // Every reader's outstanding lines plus NumReaders - 1: the AR queue never refuses.
  localparam int unsigned MemQueue  = CacheNodeMshrs + CacheIndexMshrs + CacheVertexMshrs + RefillsOut + 3;

  // ================================================================ control slave
  cfg_t        cfg;
  logic        start_pulse, soft_reset, done, error;
  error_code_e error_code;
  logic [NumCntInputs-1:0][CntIncWidth-1:0] cnt_inc_d, cnt_inc_q;

  logic rst_n_q;  // rst_ni one cycle late (frame control, below)
  // The slave's and the memory port's handshake outputs, before the reset gate (below).
  logic lite_awready, lite_wready, lite_bvalid, lite_arready, lite_rvalid;
  logic mem_arvalid, mem_rready, mem_awvalid, mem_wvalid, mem_bready;

  trisect_ctrl_regs u_ctrl (
    .clk_i, .rst_ni(rst_n_q),
    .axi_awaddr_i (s_axil_awaddr_i),  .axi_awprot_i (s_axil_awprot_i), .axi_awvalid_i(s_axil_awvalid_i),
    .axi_awready_o(lite_awready), .axi_wdata_i  (s_axil_wdata_i),  .axi_wstrb_i  (s_axil_wstrb_i),
    .axi_wvalid_i (s_axil_wvalid_i),  .axi_wready_o (lite_wready), .axi_bresp_o  (s_axil_bresp_o),
    .axi_bvalid_o (lite_bvalid),  .axi_bready_i (s_axil_bready_i), .axi_araddr_i (s_axil_araddr_i),
    .axi_arprot_i (s_axil_arprot_i),  .axi_arvalid_i(s_axil_arvalid_i), .axi_arready_o(lite_arready),
    .axi_rdata_o  (s_axil_rdata_o),   .axi_rresp_o  (s_axil_rresp_o),  .axi_rvalid_o (lite_rvalid),
    .axi_rready_i (s_axil_rready_i),
    .cfg_o        (cfg),
    .start_o      (start_pulse),
    .soft_reset_o (soft_reset),
    .irq_o,
    .done_i       (done),
    .error_i      (error),
    .error_code_i (error_code),
    .cnt_inc_i    (cnt_inc_q)
  );

  // ================================================================ frame control
  typedef enum logic [2:0] {FIdle, FRstStart, FStart, FRun, FDrain, FDrainWr, FRstIdle} frame_e;
  frame_e frame_q, frame_d;
  logic   pend_q, pend_d;          // START accepted, frame not begun
  logic   mem_error, stack_error, scene_error, sched_idle, mem_idle, stack_idle, leaf_idle;
  logic   res_done, res_idle, res_busy_unused, res_error_unused;
  logic   unit_bad;                // the unit's start checks fail
  error_code_e run_code;

  // The reset, retimed so that every block's reset starts at a flip-flop. rst_n_q is rst_ni one
  // cycle late: the control slave, the memory port and the frame control reset on it. Each
  // other block has its own register, loaded one cycle early from frame_d, equal to rst_n_q and
  // not in FRstStart / FRstIdle. (A gate making one reset net for ten blocks drove all their
  // flops unbuffered: the flow maps each block alone, and the gate was sized for one load;
  // docs/synthesis.md "The whole unit".) keep: one register per block, not merged.
  localparam int unsigned NumRstBlocks = 10;
  typedef enum int unsigned {
    RstRaygen, RstNodeCache, RstIndexCache, RstVertexCache, RstLeaf, RstTuCtrl, RstStack, RstIu,
    RstResult, RstSched
  } rst_block_e;
  (* keep *) logic [NumRstBlocks-1:0] blk_rst_n_q;

  always_ff @(posedge clk_i) begin
    rst_n_q     <= rst_ni;
    blk_rst_n_q <= {NumRstBlocks{rst_ni && !(rst_n_q && (frame_d == FRstStart || frame_d == FRstIdle))}};
  end

`ifndef SYNTHESIS
  // The reset registers start asserted: the unit is in reset from the first cycle of rst_ni, as
  // it is with a reset one cycle long (their value before the first edge is undefined).
  initial begin
    rst_n_q     = 1'b0;
    blk_rst_n_q = '0;
  end
`endif

  // No handshake while the unit is in reset or enters it at the next edge (rst_ni low now or a
  // cycle ago): AXI has the valids low during reset, and a transfer in the cycle before the
  // unit's reset would be lost.
  logic axi_live;
  assign axi_live         = rst_ni && rst_n_q;
  assign s_axil_awready_o = axi_live && lite_awready;
  assign s_axil_wready_o  = axi_live && lite_wready;
  assign s_axil_bvalid_o  = axi_live && lite_bvalid;
  assign s_axil_arready_o = axi_live && lite_arready;
  assign s_axil_rvalid_o  = axi_live && lite_rvalid;
  assign m_axi_arvalid_o  = axi_live && mem_arvalid;
  assign m_axi_rready_o   = axi_live && mem_rready;
  assign m_axi_awvalid_o  = axi_live && mem_awvalid;
  assign m_axi_wvalid_o   = axi_live && mem_wvalid;
  assign m_axi_bready_o   = axi_live && mem_bready;

  // STACK_BASE aligned to the refill burst; every base inside the address space.
  assign unit_bad = (cfg.stack_base[AW-1:0] & AW'(RefillBytes - 1)) != '0 ||
                    cfg.stack_base[63:AW] != '0 || cfg.node_base[63:AW] != '0 ||
                    cfg.tri_index_base[63:AW] != '0 || cfg.vertex_base[63:AW] != '0 ||
                    cfg.result_base[63:AW] != '0;

  always_comb begin
    run_code = ErrNone;
    if (mem_error)        run_code = ErrAxiError;   // first: bad data may cause the others
    else if (scene_error) run_code = ErrSceneIndex;
    else if (stack_error) run_code = ErrStackOverflow;
  end

  always_comb begin
    frame_d    = frame_q;
    pend_d     = (pend_q || start_pulse) && !soft_reset;
    done       = 1'b0;
    error      = 1'b0;
    error_code = ErrNone;
    unique case (frame_q)
      FIdle: begin
        if (pend_q && !soft_reset) begin
          pend_d = start_pulse;
          if (unit_bad) begin
            error      = 1'b1;
            error_code = ErrMisalignedBase;
          end else begin
            frame_d = FRstStart;
          end
        end
      end
      FRstStart: frame_d = FStart;
      FStart:    frame_d = FRun;
      FRun: begin
        if (soft_reset) begin
          frame_d = FDrain;
        end else if (run_code != ErrNone) begin
          error      = 1'b1;
          error_code = run_code;
          frame_d    = FDrain;
        end else if (res_done) begin
          done    = 1'b1;
          frame_d = FIdle;
        end
      end
      FDrain:   if (sched_idle) frame_d = FDrainWr;  // then the writer's clear
      FDrainWr: if (mem_idle && stack_idle && leaf_idle && res_idle) frame_d = FRstIdle;
      FRstIdle: frame_d = FIdle;
      default:  frame_d = FIdle;
    endcase
  end

  always_ff @(posedge clk_i) begin
    if (!rst_n_q) begin
      frame_q <= FIdle;
      pend_q  <= 1'b0;
    end else begin
      frame_q <= frame_d;
      pend_q  <= pend_d;
    end
  end

  logic frame_start, abort, res_clear;
  assign frame_start = frame_q == FStart;
  assign abort       = frame_q == FDrain || frame_q == FDrainWr;
  assign res_clear   = frame_q == FDrain && frame_d == FDrainWr;

  // ================================================================ ray generator
  logic                 ray_valid, ray_ready, ray_first, ray_last;
  logic [CoordBits-1:0] ray_x, ray_y;
  logic [CountBits-1:0] ray_count;
  fp_t [2:0]            ray_d, ray_inv;
  logic [2:0]           ray_par, ray_free;
  logic                 rg_busy_unused, rg_done_unused;

  trisect_raygen #(
    .Lanes(RaygenLanes), .PacketWidth(SimPacketWidth), .Tile(RenderTile), .CoordBits(CoordBits),
    .AddStages(IuAddStages), .MulStages(IuMulStages), .RecStages(IuRecStages)
  ) u_raygen (
    .clk_i, .rst_ni(blk_rst_n_q[RstRaygen]),
    .start_i    (frame_start),
    .width_i    (cfg.frame_width),
    .height_i   (cfg.frame_height),
    .dir00_i    ({fp_t'(cfg.dir00_z), fp_t'(cfg.dir00_y), fp_t'(cfg.dir00_x)}),
    .dx_i       ({fp_t'(cfg.dir_dx_z), fp_t'(cfg.dir_dx_y), fp_t'(cfg.dir_dx_x)}),
    .dy_i       ({fp_t'(cfg.dir_dy_z), fp_t'(cfg.dir_dy_y), fp_t'(cfg.dir_dy_x)}),
    .busy_o     (rg_busy_unused),
    .done_o     (rg_done_unused),
    .ray_valid_o(ray_valid),
    .ray_ready_i(ray_ready),
    .ray_x_o    (ray_x),
    .ray_y_o    (ray_y),
    .ray_first_o(ray_first),
    .ray_last_o (ray_last),
    .ray_count_o(ray_count),
    .ray_d_o    (ray_d),
    .ray_inv_o  (ray_inv),
    .ray_par_o  (ray_par),
    .ray_free_o (ray_free)
  );

  fp_t [2:0] origin;
  assign origin = {fp_t'(cfg.origin_z), fp_t'(cfg.origin_y), fp_t'(cfg.origin_x)};

  // ================================================================ memory port
  localparam int unsigned NR = 4, NW = 2;  // readers: refill, node, index, vertex; writers: spill, result
  localparam int unsigned RdLineBytes [NR] =
      '{RefillBytes, CacheNodeLineBytes, CacheIndexLineBytes, CacheVertexLineBytes};
  logic [NR-1:0]                  rd_req_valid, rd_req_ready, rd_valid, rd_done;
  logic [NR-1:0][MemAddrWidth-1:0] rd_req_addr;
  logic [MemDataWidth-1:0]        rd_data;
  // split_var: the stack's command valid and the port's ready meet in one always block of
  // trisect_stack, which is no loop bit by bit
  logic [NW-1:0]                  wr_req_valid /*verilator split_var*/, wr_req_ready /*verilator split_var*/;
  logic [NW-1:0]                  wr_data_valid, wr_data_ready, wr_done;
  logic [NW-1:0][MemAddrWidth-1:0] wr_req_addr;
  logic [NW-1:0][7:0]             wr_req_len;
  logic [NW-1:0][MemDataWidth-1:0] wr_data;
  logic [NW-1:0][MemStrb-1:0]     wr_strb;

  trisect_mem_port #(
    .NumReaders(NR), .NumWriters(NW), .DataWidth(MemDataWidth), .IdWidth(MemIdWidth),
    .AddrWidth(MemAddrWidth), .RdLineBytes(RdLineBytes), .QueueDepth(MemQueue)
  ) u_mem (
    .clk_i, .rst_ni(rst_n_q),
    .rd_req_valid_i (rd_req_valid), .rd_req_ready_o(rd_req_ready), .rd_req_addr_i(rd_req_addr),
    .rd_valid_o     (rd_valid),     .rd_data_o     (rd_data),      .rd_done_o    (rd_done),
    .wr_req_valid_i (wr_req_valid), .wr_req_ready_o(wr_req_ready), .wr_req_addr_i(wr_req_addr),
    .wr_req_len_i   (wr_req_len),   .wr_data_valid_i(wr_data_valid), .wr_data_ready_o(wr_data_ready),
    .wr_data_i      (wr_data),      .wr_strb_i     (wr_strb),      .wr_done_o    (wr_done),
    .error_clr_i    (frame_start),
    .error_o        (mem_error),
    .idle_o         (mem_idle),
    .axi_arvalid_o  (mem_arvalid), .axi_arready_i(m_axi_arready_i), .axi_arid_o   (m_axi_arid_o),
    .axi_araddr_o   (m_axi_araddr_o),  .axi_arlen_o  (m_axi_arlen_o),   .axi_arsize_o (m_axi_arsize_o),
    .axi_arburst_o  (m_axi_arburst_o), .axi_arcache_o(m_axi_arcache_o), .axi_arprot_o (m_axi_arprot_o),
    .axi_rvalid_i   (m_axi_rvalid_i),  .axi_rready_o (mem_rready),  .axi_rid_i    (m_axi_rid_i),
    .axi_rdata_i    (m_axi_rdata_i),   .axi_rresp_i  (m_axi_rresp_i),   .axi_rlast_i  (m_axi_rlast_i),
    .axi_awvalid_o  (mem_awvalid), .axi_awready_i(m_axi_awready_i), .axi_awid_o   (m_axi_awid_o),
    .axi_awaddr_o   (m_axi_awaddr_o),  .axi_awlen_o  (m_axi_awlen_o),   .axi_awsize_o (m_axi_awsize_o),
    .axi_awburst_o  (m_axi_awburst_o), .axi_awcache_o(m_axi_awcache_o), .axi_awprot_o (m_axi_awprot_o),
    .axi_wvalid_o   (mem_wvalid),  .axi_wready_i (m_axi_wready_i),  .axi_wdata_o  (m_axi_wdata_o),
    .axi_wstrb_o    (m_axi_wstrb_o),   .axi_wlast_o  (m_axi_wlast_o),   .axi_bvalid_i (m_axi_bvalid_i),
    .axi_bready_o   (mem_bready),  .axi_bid_i    (m_axi_bid_i),     .axi_bresp_i  (m_axi_bresp_i)
  );

  // ================================================================ node cache
  localparam int unsigned NodeLineBits = CacheNodeLineBytes * 8;
  logic                 nc_req_valid, nc_req_ready, nc_rsp_valid;
  logic [AW-1:0]        nc_req_addr;
  logic [TidBits-1:0]   nc_req_id, nc_rsp_id;
  logic [2:0]           nc_status;
  logic [NodeEB-1:0]    nc_entry;
  logic [NodeLineBits-1:0] nc_rsp_data;
  logic [NodeEnt-1:0]   nc_fill_valid;
  logic [NodeEnt-1:0][NodeLineBits-1:0] nc_fill_data;
  logic [AW-$clog2(CacheNodeLineBytes)-1:0] nc_mem_addr;

  trisect_cache #(
    .LineBytes(CacheNodeLineBytes), .SizeBytes(CacheNodeSizeBytes), .Ways(CacheNodeWays),
    .Banks(CacheNodeBanks), .HitLatency(CacheNodeHitLatency), .Mshrs(CacheNodeMshrs),
    .Replacement(CacheNodeReplacement), .IdBits(TidBits), .AddrBits(AW), .MemWidth(MemDataWidth)
  ) u_node_cache (
    .clk_i, .rst_ni(blk_rst_n_q[RstNodeCache]),
    .req_valid_i(nc_req_valid), .req_ready_o(nc_req_ready), .req_addr_i(nc_req_addr), .req_id_i(nc_req_id),
    .req_status_o(nc_status), .req_entry_o(nc_entry),
    .rsp_valid_o(nc_rsp_valid), .rsp_id_o(nc_rsp_id), .rsp_data_o(nc_rsp_data),
    .fill_valid_o(nc_fill_valid), .fill_data_o(nc_fill_data),
    .mem_req_valid_o(rd_req_valid[1]), .mem_req_ready_i(rd_req_ready[1]), .mem_req_addr_o(nc_mem_addr),
    .mem_rvalid_i(rd_valid[1]), .mem_rdata_i(rd_data), .mem_rdone_i((NodeEB+1)'(rd_done[1]))
  );
  assign rd_req_addr[1] = MemAddrWidth'(nc_mem_addr);

  // ================================================================ index and vertex caches, leaf fetch
  localparam int unsigned ILineBits = CacheIndexLineBytes * 8, VLineBits = CacheVertexLineBytes * 8;
  logic                  ic_req_valid, ic_req_ready, ic_rsp_valid, vc_req_valid, vc_req_ready, vc_rsp_valid;
  logic [AW-1:0]         ic_req_addr, vc_req_addr;
  logic [LeafIdBits-1:0] ic_req_id, ic_rsp_id, vc_req_id, vc_rsp_id;
  logic [2:0]            ic_status, vc_status;
  logic [IndexEB-1:0]    ic_entry;
  logic [VertexEB-1:0]   vc_entry;
  logic [ILineBits-1:0]  ic_rsp_data;
  logic [VLineBits-1:0]  vc_rsp_data;
  logic [IndexEnt-1:0]   ic_fill_valid;
  logic [VertexEnt-1:0]  vc_fill_valid;
  logic [IndexEnt-1:0][ILineBits-1:0]  ic_fill_data;
  logic [VertexEnt-1:0][VLineBits-1:0] vc_fill_data;
  logic [AW-$clog2(CacheIndexLineBytes)-1:0]  ic_mem_addr;
  logic [AW-$clog2(CacheVertexLineBytes)-1:0] vc_mem_addr;

  trisect_cache #(
    .LineBytes(CacheIndexLineBytes), .SizeBytes(CacheIndexSizeBytes), .Ways(CacheIndexWays),
    .Banks(CacheIndexBanks), .HitLatency(CacheIndexHitLatency), .Mshrs(CacheIndexMshrs),
    .Replacement(CacheIndexReplacement), .IdBits(LeafIdBits), .AddrBits(AW), .MemWidth(MemDataWidth)
  ) u_index_cache (
    .clk_i, .rst_ni(blk_rst_n_q[RstIndexCache]),
    .req_valid_i(ic_req_valid), .req_ready_o(ic_req_ready), .req_addr_i(ic_req_addr), .req_id_i(ic_req_id),
    .req_status_o(ic_status), .req_entry_o(ic_entry),
    .rsp_valid_o(ic_rsp_valid), .rsp_id_o(ic_rsp_id), .rsp_data_o(ic_rsp_data),
    .fill_valid_o(ic_fill_valid), .fill_data_o(ic_fill_data),
    .mem_req_valid_o(rd_req_valid[2]), .mem_req_ready_i(rd_req_ready[2]), .mem_req_addr_o(ic_mem_addr),
    .mem_rvalid_i(rd_valid[2]), .mem_rdata_i(rd_data), .mem_rdone_i((IndexEB+1)'(rd_done[2]))
  );
  assign rd_req_addr[2] = MemAddrWidth'(ic_mem_addr);

  trisect_cache #(
    .LineBytes(CacheVertexLineBytes), .SizeBytes(CacheVertexSizeBytes), .Ways(CacheVertexWays),
    .Banks(CacheVertexBanks), .HitLatency(CacheVertexHitLatency), .Mshrs(CacheVertexMshrs),
    .Replacement(CacheVertexReplacement), .IdBits(LeafIdBits), .AddrBits(AW), .MemWidth(MemDataWidth)
  ) u_vertex_cache (
    .clk_i, .rst_ni(blk_rst_n_q[RstVertexCache]),
    .req_valid_i(vc_req_valid), .req_ready_o(vc_req_ready), .req_addr_i(vc_req_addr), .req_id_i(vc_req_id),
    .req_status_o(vc_status), .req_entry_o(vc_entry),
    .rsp_valid_o(vc_rsp_valid), .rsp_id_o(vc_rsp_id), .rsp_data_o(vc_rsp_data),
    .fill_valid_o(vc_fill_valid), .fill_data_o(vc_fill_data),
    .mem_req_valid_o(rd_req_valid[3]), .mem_req_ready_i(rd_req_ready[3]), .mem_req_addr_o(vc_mem_addr),
    .mem_rvalid_i(rd_valid[3]), .mem_rdata_i(rd_data), .mem_rdone_i((VertexEB+1)'(rd_done[3]))
  );
  assign rd_req_addr[3] = MemAddrWidth'(vc_mem_addr);

  logic                 leaf_valid, leaf_ready, leaf_done_valid, leaf_done_err, leaf_error_unused;
  logic [TidBits-1:0]   leaf_thread, leaf_done_thread, tri_rd_thread;
  logic [26:0]          leaf_first;
  logic [LeafCnt-1:0]   leaf_count;
  logic                 tri_rd_req;
  logic [TriBits-1:0]   tri_rd_tri;
  logic [287:0]         tri_rd_data;

  trisect_leaf_fetch #(
    .Threads(Threads), .MaxLeaf(BvhMaxLeafSize), .Slots(LeafSlots), .ILineBytes(CacheIndexLineBytes),
    .VLineBytes(CacheVertexLineBytes), .IMshrs(CacheIndexMshrs), .VMshrs(CacheVertexMshrs),
    .IdBits(LeafIdBits), .AddrBits(AW)
  ) u_leaf (
    .clk_i, .rst_ni(blk_rst_n_q[RstLeaf]),
    .index_base_i  (cfg.tri_index_base[AW-1:0]),
    .vertex_base_i (cfg.vertex_base[AW-1:0]),
    .vertex_count_i(cfg.scene_vertices),
    .leaf_valid_i  (leaf_valid), .leaf_ready_o(leaf_ready), .leaf_thread_i(leaf_thread),
    .leaf_first_i  (leaf_first), .leaf_count_i(leaf_count),
    .done_valid_o  (leaf_done_valid), .done_thread_o(leaf_done_thread), .done_err_o(leaf_done_err),
    .error_o       (leaf_error_unused), .idle_o(leaf_idle),
    .rd_req_i      (tri_rd_req), .rd_thread_i(tri_rd_thread), .rd_tri_i(tri_rd_tri), .rd_data_o(tri_rd_data),
    .ic_req_valid_o(ic_req_valid), .ic_req_ready_i(ic_req_ready), .ic_req_addr_o(ic_req_addr),
    .ic_req_id_o   (ic_req_id), .ic_req_status_i(ic_status), .ic_req_entry_i(ic_entry),
    .ic_rsp_valid_i(ic_rsp_valid), .ic_rsp_id_i(ic_rsp_id), .ic_rsp_data_i(ic_rsp_data),
    .ic_fill_valid_i(ic_fill_valid), .ic_fill_data_i(ic_fill_data),
    .vc_req_valid_o(vc_req_valid), .vc_req_ready_i(vc_req_ready), .vc_req_addr_o(vc_req_addr),
    .vc_req_id_o   (vc_req_id), .vc_req_status_i(vc_status), .vc_req_entry_i(vc_entry),
    .vc_rsp_valid_i(vc_rsp_valid), .vc_rsp_id_i(vc_rsp_id), .vc_rsp_data_i(vc_rsp_data),
    .vc_fill_valid_i(vc_fill_valid), .vc_fill_data_i(vc_fill_data)
  );

  // ================================================================ traversal control
  logic               tu_req_valid, tu_req_ready, rs_req, tu_res_valid, tu_res_ready;
  logic [TidBits-1:0] tu_req_tid, rs_tid, tu_res_tid;
  logic [511:0]       tu_req_node;
  logic [P-1:0]       tu_req_mask, tu_res_near_mask, tu_res_push_mask;
  logic [1:0]         tu_req_culled;
  logic [RayBits-1:0] rs_ray;
  fp_t [2:0]          rs_o, rs_inv;
  logic [2:0]         rs_par, rs_free;
  fp_t                rs_tmin, rs_tbest;
  logic               tu_res_near_valid, tu_res_push_valid;
  logic [31:0]        tu_res_near_ref, tu_res_push_ref;
  fp_t [P-1:0]        tu_res_push_tnear;

  trisect_tu_ctrl #(
    .Threads(Threads), .P(P), .AddStages(IuAddStages), .MulStages(IuMulStages)
  ) u_tu_ctrl (
    .clk_i, .rst_ni(blk_rst_n_q[RstTuCtrl]),
    .req_valid_i(tu_req_valid), .req_ready_o(tu_req_ready), .req_tid_i(tu_req_tid),
    .req_node_i(tu_req_node), .req_mask_i(tu_req_mask), .req_culled_i(tu_req_culled),
    .rs_req_o(rs_req), .rs_tid_o(rs_tid), .rs_ray_o(rs_ray),
    .rs_o_i(rs_o), .rs_inv_i(rs_inv), .rs_par_i(rs_par), .rs_free_i(rs_free),
    .rs_tmin_i(rs_tmin), .rs_tbest_i(rs_tbest),
    .res_valid_o(tu_res_valid), .res_ready_i(tu_res_ready), .res_tid_o(tu_res_tid),
    .res_near_valid_o(tu_res_near_valid), .res_near_ref_o(tu_res_near_ref), .res_near_mask_o(tu_res_near_mask),
    .res_push_valid_o(tu_res_push_valid), .res_push_ref_o(tu_res_push_ref), .res_push_mask_o(tu_res_push_mask),
    .res_push_tnear_o(tu_res_push_tnear)
  );

  // ================================================================ traversal stack
  logic                 st_req_valid, st_req_ready, st_rsp_valid, st_rsp_empty;
  logic [1:0]           st_req_op;
  logic [TidBits-1:0]   st_req_tid, st_rsp_tid;
  logic [EntryBits-1:0] st_req_entry, st_rsp_entry;
  logic                 st_rsp_tag_unused;
  logic [AW-1:0]        st_rd_addr;

  trisect_stack #(
    .Threads(Threads), .P(P), .OnChip(SimStackEntries), .Depth(TraversalStackDepth),
    .DataWidth(MemDataWidth), .AddrWidth(AW), .TagBits(1), .RefillsOut(RefillsOut)
  ) u_stack (
    .clk_i, .rst_ni(blk_rst_n_q[RstStack]),
    // (masked: a misaligned STACK_BASE never starts a frame, and the stack asserts alignment)
    .stack_base_i(cfg.stack_base[AW-1:0] & ~AW'(RefillBytes - 1)),
    .req_valid_i(st_req_valid), .req_ready_o(st_req_ready), .req_op_i(st_req_op), .req_tid_i(st_req_tid),
    .req_tag_i(1'b0), .req_entry_i(st_req_entry),
    .rsp_valid_o(st_rsp_valid), .rsp_tid_o(st_rsp_tid), .rsp_tag_o(st_rsp_tag_unused),
    .rsp_empty_o(st_rsp_empty), .rsp_entry_o(st_rsp_entry),
    .rd_req_valid_o(rd_req_valid[0]), .rd_req_ready_i(rd_req_ready[0]), .rd_req_addr_o(st_rd_addr),
    .rd_valid_i(rd_valid[0]), .rd_data_i(rd_data), .rd_done_i(rd_done[0]),
    .wr_req_valid_o(wr_req_valid[0]), .wr_req_ready_i(wr_req_ready[0]), .wr_req_addr_o(wr_req_addr[0]),
    .wr_req_len_o(wr_req_len[0]), .wr_data_valid_o(wr_data_valid[0]), .wr_data_ready_i(wr_data_ready[0]),
    .wr_data_o(wr_data[0]), .wr_strb_o(wr_strb[0]), .wr_done_i(wr_done[0]),
    .error_clr_i(1'b0), .error_o(stack_error), .idle_o(stack_idle)
  );
  assign rd_req_addr[0] = MemAddrWidth'(st_rd_addr);

  // ================================================================ intersection unit
  logic                 iu_valid, iu_ready, iu_out_valid, iu_out_ready, iu_out_cull, iu_out_hit, iu_out_outside;
  logic                 iu_cull;
  logic [IuTagBits-1:0] iu_tag, iu_out_tag;
  fp_t [2:0]            iu_ray_o, iu_ray_d, iu_v0, iu_v1, iu_v2, iu_lo, iu_hi;
  fp_t [3:0][3:0]       iu_plane;
  fp_t                  iu_tmin, iu_tmax, iu_out_t, iu_out_u, iu_out_v;
  logic [31:0]          iu_id, iu_out_id;

  trisect_iu #(
    .Fold(IuFold), .Cull(Culling ? 1 : 0), .TagBits(IuTagBits), .AddStages(IuAddStages), .MulStages(IuMulStages),
    .RecStages(IuRecStages), .CmpStages(IuCmpStages)
  ) u_iu (
    .clk_i, .rst_ni(blk_rst_n_q[RstIu]),
    .in_valid_i(iu_valid), .in_ready_o(iu_ready), .in_tag_i(iu_tag), .in_cull_i(iu_cull),
    .ray_o_i(iu_ray_o), .ray_d_i(iu_ray_d), .ray_tmin_i(iu_tmin), .ray_tmax_i(iu_tmax),
    .tri_v0_i(iu_v0), .tri_v1_i(iu_v1), .tri_v2_i(iu_v2), .tri_id_i(iu_id),
    .cull_plane_i(iu_plane), .cull_lo_i(iu_lo), .cull_hi_i(iu_hi),
    .out_valid_o(iu_out_valid), .out_ready_i(iu_out_ready), .out_tag_o(iu_out_tag), .out_cull_o(iu_out_cull),
    .out_hit_o(iu_out_hit), .out_t_o(iu_out_t), .out_u_o(iu_out_u), .out_v_o(iu_out_v), .out_id_o(iu_out_id),
    .out_outside_o(iu_out_outside)
  );

  // ================================================================ result writer
  logic                 rec_valid, rec_ready;
  logic [PixelBits-1:0] rec_pixel;
  logic [31:0]          rec_t, rec_u, rec_v, rec_prim;
  localparam int unsigned SlotCnt = $clog2(MemDataWidth / 128 + 1);
  localparam int unsigned ByteCnt = $clog2(MemStrb + 1);
  logic [SlotCnt-1:0]   inc_records_unused, inc_hits;
  logic [ByteCnt-1:0]   inc_bytes;
  logic [63:0]          cnt_rec_unused, cnt_hit_unused, cnt_beat_unused, cnt_byte_unused;

  trisect_result_wr #(
    .DataWidth(MemDataWidth), .AddrWidth(MemAddrWidth), .PixelBits(PixelBits)
  ) u_result (
    .clk_i, .rst_ni(blk_rst_n_q[RstResult]),
    .start_i(frame_start), .clear_i(res_clear),
    .result_base_i(cfg.result_base[MemAddrWidth-1:0]),
    .frame_records_i((PixelBits+1)'(32'(cfg.frame_width) * 32'(cfg.frame_height))),
    .busy_o(res_busy_unused), .done_o(res_done), .error_o(res_error_unused), .idle_o(res_idle),
    .rec_valid_i(rec_valid), .rec_ready_o(rec_ready), .rec_pixel_i(rec_pixel),
    .rec_t_i(rec_t), .rec_u_i(rec_u), .rec_v_i(rec_v), .rec_prim_i(rec_prim),
    .wr_req_valid_o(wr_req_valid[1]), .wr_req_ready_i(wr_req_ready[1]), .wr_req_addr_o(wr_req_addr[1]),
    .wr_req_len_o(wr_req_len[1]), .wr_data_valid_o(wr_data_valid[1]), .wr_data_ready_i(wr_data_ready[1]),
    .wr_data_o(wr_data[1]), .wr_strb_o(wr_strb[1]), .wr_done_i(wr_done[1]),
    .cnt_records_o(cnt_rec_unused), .cnt_hits_o(cnt_hit_unused), .cnt_beats_o(cnt_beat_unused),
    .cnt_bytes_o(cnt_byte_unused),
    .inc_records_o(inc_records_unused), .inc_hits_o(inc_hits), .inc_bytes_o(inc_bytes)
  );

  // ================================================================ frustum builder
  logic               fb_in_valid, fb_in_ready, fb_out_valid, fb_out_ok;
  logic [TidBits-1:0] fb_in_tag, fb_out_tag;
  fp_t [3:0][2:0]     fb_corner;
  fp_t                fb_mag;
  fp_t [3:0][3:0]     fb_plane;
  if (Culling) begin : gen_frustum
    trisect_frustum #(.AddStages(IuAddStages), .MulStages(IuMulStages), .TagBits(TidBits)) u_frustum (
      .clk_i, .rst_ni(blk_rst_n_q[RstSched]),
      .in_valid_i(fb_in_valid), .in_ready_o(fb_in_ready), .in_tag_i(fb_in_tag),
      .corner_i(fb_corner), .origin_i(origin), .mag_i(fb_mag),
      .out_valid_o(fb_out_valid), .out_ready_i(1'b1), .out_tag_o(fb_out_tag), .out_ok_o(fb_out_ok),
      .plane_o(fb_plane)
    );
  end else begin : gen_no_frustum
    assign fb_in_ready  = 1'b0;
    assign fb_out_valid = 1'b0;
    assign fb_out_tag   = '0;
    assign fb_out_ok    = 1'b0;
    assign fb_plane     = '0;
    logic unused_fb;
    assign unused_fb = ^{fb_in_valid, fb_in_tag, fb_corner, fb_mag};
  end

  // ================================================================ scheduler
  trisect_sched #(
    .Threads(Threads), .PacketWidth(SimPacketWidth), .MaxLeaf(BvhMaxLeafSize),
    .NodeLineBytes(CacheNodeLineBytes), .NodeMshrs(CacheNodeMshrs), .MulStages(IuMulStages),
    .IuTagBits(IuTagBits), .Culling(Culling), .ProbeMin(ProbeMin), .CoordBits(CoordBits),
    .PixelBits(PixelBits), .AddrBits(AW)
  ) u_sched (
    .clk_i, .rst_ni(blk_rst_n_q[RstSched]),
    .width_i(cfg.frame_width), .origin_i(origin), .node_base_i(cfg.node_base[AW-1:0]),
    .scene_nodes_i(cfg.scene_nodes), .scene_triangles_i(cfg.scene_triangles),
    .scene_bound_i(fp_t'(cfg.scene_bound)),
    .fb_in_valid_o(fb_in_valid), .fb_in_ready_i(fb_in_ready), .fb_in_tag_o(fb_in_tag),
    .fb_corner_o(fb_corner), .fb_mag_o(fb_mag), .fb_out_valid_i(fb_out_valid), .fb_out_tag_i(fb_out_tag),
    .fb_out_ok_i(fb_out_ok), .fb_plane_i(fb_plane),
    .abort_i(abort), .idle_o(sched_idle), .scene_error_o(scene_error),
    .ray_valid_i(ray_valid), .ray_ready_o(ray_ready), .ray_x_i(ray_x), .ray_y_i(ray_y),
    .ray_first_i(ray_first), .ray_last_i(ray_last), .ray_count_i(ray_count),
    .ray_d_i(ray_d), .ray_inv_i(ray_inv), .ray_par_i(ray_par), .ray_free_i(ray_free),
    .nc_req_valid_o(nc_req_valid), .nc_req_ready_i(nc_req_ready), .nc_req_addr_o(nc_req_addr),
    .nc_req_id_o(nc_req_id), .nc_req_status_i(nc_status), .nc_req_entry_i(nc_entry),
    .nc_rsp_valid_i(nc_rsp_valid), .nc_rsp_id_i(nc_rsp_id), .nc_rsp_data_i(nc_rsp_data),
    .nc_fill_valid_i(nc_fill_valid), .nc_fill_data_i(nc_fill_data),
    .tu_req_valid_o(tu_req_valid), .tu_req_ready_i(tu_req_ready), .tu_req_tid_o(tu_req_tid),
    .tu_req_node_o(tu_req_node), .tu_req_mask_o(tu_req_mask), .tu_req_culled_o(tu_req_culled),
    .rs_req_i(rs_req), .rs_tid_i(rs_tid), .rs_ray_i(rs_ray),
    .rs_o_o(rs_o), .rs_inv_o(rs_inv), .rs_par_o(rs_par), .rs_free_o(rs_free), .rs_tmin_o(rs_tmin),
    .rs_tbest_o(rs_tbest),
    .tu_res_valid_i(tu_res_valid), .tu_res_ready_o(tu_res_ready), .tu_res_tid_i(tu_res_tid),
    .tu_res_near_valid_i(tu_res_near_valid), .tu_res_near_ref_i(tu_res_near_ref),
    .tu_res_near_mask_i(tu_res_near_mask), .tu_res_push_valid_i(tu_res_push_valid),
    .tu_res_push_ref_i(tu_res_push_ref), .tu_res_push_mask_i(tu_res_push_mask),
    .tu_res_push_tnear_i(tu_res_push_tnear),
    .st_req_valid_o(st_req_valid), .st_req_ready_i(st_req_ready), .st_req_op_o(st_req_op),
    .st_req_tid_o(st_req_tid), .st_req_entry_o(st_req_entry),
    .st_rsp_valid_i(st_rsp_valid), .st_rsp_tid_i(st_rsp_tid), .st_rsp_empty_i(st_rsp_empty),
    .st_rsp_entry_i(st_rsp_entry),
    .leaf_valid_o(leaf_valid), .leaf_ready_i(leaf_ready), .leaf_thread_o(leaf_thread),
    .leaf_first_o(leaf_first), .leaf_count_o(leaf_count),
    .leaf_done_valid_i(leaf_done_valid), .leaf_done_thread_i(leaf_done_thread), .leaf_done_err_i(leaf_done_err),
    .tri_rd_req_o(tri_rd_req), .tri_rd_thread_o(tri_rd_thread), .tri_rd_tri_o(tri_rd_tri), .tri_rd_data_i(tri_rd_data),
    .iu_valid_o(iu_valid), .iu_ready_i(iu_ready), .iu_tag_o(iu_tag), .iu_ray_o_o(iu_ray_o), .iu_ray_d_o(iu_ray_d),
    .iu_tmin_o(iu_tmin), .iu_tmax_o(iu_tmax), .iu_v0_o(iu_v0), .iu_v1_o(iu_v1), .iu_v2_o(iu_v2), .iu_id_o(iu_id),
    .iu_cull_o(iu_cull), .iu_plane_o(iu_plane), .iu_lo_o(iu_lo), .iu_hi_o(iu_hi),
    .iu_out_valid_i(iu_out_valid), .iu_out_ready_o(iu_out_ready), .iu_out_tag_i(iu_out_tag),
    .iu_out_cull_i(iu_out_cull), .iu_out_hit_i(iu_out_hit), .iu_out_t_i(iu_out_t), .iu_out_u_i(iu_out_u),
    .iu_out_v_i(iu_out_v), .iu_out_id_i(iu_out_id), .iu_out_outside_i(iu_out_outside),
    .rec_valid_o(rec_valid), .rec_ready_i(rec_ready), .rec_pixel_o(rec_pixel),
    .rec_t_o(rec_t), .rec_u_o(rec_u), .rec_v_o(rec_v), .rec_prim_o(rec_prim)
  );

  // ================================================================ performance counters
  // Each cnt_inc_i entry: the increment of a cycle (config/registers.toml [counters]), handed to
  // the slave one cycle later: the events are handshakes decided late in their cycle (a cache's
  // hit or miss), which the counters' 64-bit adders would otherwise follow in the same cycle. A
  // counter is read over AXI-Lite at least a cycle after the frame's last event (the done
  // interrupt, then STATUS, comes first), so what a host reads is unchanged.
  logic [8:0] spill_bytes;
  always_comb begin
    spill_bytes = '0;
    if (wr_data_valid[0] && wr_data_ready[0]) spill_bytes = 9'($countones(wr_strb[0]));
  end
  always_comb begin
    cnt_inc_d = '0;
    cnt_inc_d[CntInNodeCacheHits]          = CntIncWidth'(nc_req_valid && nc_req_ready && nc_status == 3'd0);
    cnt_inc_d[CntInNodeCacheMisses]        = CntIncWidth'(nc_req_valid && nc_req_ready && nc_status == 3'd1);
    cnt_inc_d[CntInNodeCacheBankConflicts] = CntIncWidth'(nc_req_valid && nc_status == 3'd3);
    cnt_inc_d[CntInIndexCacheHits]          = CntIncWidth'(ic_req_valid && ic_req_ready && ic_status == 3'd0);
    cnt_inc_d[CntInIndexCacheMisses]        = CntIncWidth'(ic_req_valid && ic_req_ready && ic_status == 3'd1);
    cnt_inc_d[CntInIndexCacheBankConflicts] = CntIncWidth'(ic_req_valid && ic_status == 3'd3);
    cnt_inc_d[CntInVertexCacheHits]          = CntIncWidth'(vc_req_valid && vc_req_ready && vc_status == 3'd0);
    cnt_inc_d[CntInVertexCacheMisses]        = CntIncWidth'(vc_req_valid && vc_req_ready && vc_status == 3'd1);
    cnt_inc_d[CntInVertexCacheBankConflicts] = CntIncWidth'(vc_req_valid && vc_status == 3'd3);
    // one R beat per cycle at most (the readers share rd_data)
    cnt_inc_d[CntInDramReadBytes]  = (rd_valid != '0) ? CntIncWidth'(MemStrb) : '0;
    cnt_inc_d[CntInDramWriteBytes] = CntIncWidth'(32'(inc_bytes) + 32'(spill_bytes));
    cnt_inc_d[CntInTuSteps]        = CntIncWidth'(rs_req);
    cnt_inc_d[CntInIuTests]        = CntIncWidth'(iu_valid && iu_ready && !iu_cull);
    cnt_inc_d[CntInIuCulls]        = CntIncWidth'(iu_valid && iu_ready && iu_cull);
    cnt_inc_d[CntInRays]           = CntIncWidth'(ray_valid && ray_ready);
    cnt_inc_d[CntInResultHits]     = CntIncWidth'(inc_hits);
  end
  always_ff @(posedge clk_i) begin
    if (!rst_n_q) cnt_inc_q <= '0;
    else          cnt_inc_q <= cnt_inc_d;
  end

  logic unused;
  assign unused = ^{rg_busy_unused, rg_done_unused, leaf_error_unused, st_rsp_tag_unused, res_busy_unused,
                    res_error_unused, inc_records_unused, cnt_rec_unused, cnt_hit_unused, cnt_beat_unused,
                    cnt_byte_unused, cfg.frame_width, cfg.frame_height};

`ifndef SYNTHESIS
  initial begin
    assert (MemAddrWidth == 32) else $fatal(1, "trisect_rtu: MemAddrWidth must be 32 (the stack and caches address 32 bits)");
    assert (MemStrb <= (1 << CntIncWidth) - 1) else $fatal(1, "trisect_rtu: a beat's bytes exceed a counter increment");
    assert (2 ** MemIdWidth >= NR) else $fatal(1, "trisect_rtu: MemIdWidth too small for %0d readers", NR);
  end

  always_ff @(posedge clk_i) begin
    if (rst_n_q) begin
      assert (!(done && error)) else $error("trisect_rtu: done and error in one cycle");
      assert (!$isunknown({irq_o, s_axil_awready_o, s_axil_wready_o, s_axil_bvalid_o, s_axil_arready_o,
                           s_axil_rvalid_o, m_axi_arvalid_o, m_axi_awvalid_o, m_axi_wvalid_o,
                           m_axi_rready_o, m_axi_bready_o}))
        else $error("trisect_rtu: a handshake output is X");
      if (m_axi_arvalid_o) assert (!$isunknown({m_axi_arid_o, m_axi_araddr_o, m_axi_arlen_o}))
        else $error("trisect_rtu: AR payload X");
      if (m_axi_awvalid_o) assert (!$isunknown({m_axi_awid_o, m_axi_awaddr_o, m_axi_awlen_o}))
        else $error("trisect_rtu: AW payload X");
      if (m_axi_wvalid_o) assert (!$isunknown({m_axi_wdata_o, m_axi_wstrb_o, m_axi_wlast_o}))
        else $error("trisect_rtu: W payload X");
      // the frame ends only with every thread free
      if (done) assert (sched_idle) else $error("trisect_rtu: done with threads still busy");
    end
  end
`endif

endmodule
