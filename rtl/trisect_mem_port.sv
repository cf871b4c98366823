// The unit's AXI4 memory master (docs/memory.md): NumReaders line-read clients with the
// memory-side interface of trisect_cache, NumWriters burst-write clients, one AXI4 port.
//
// Reads. A client request (line address, accepted with rd_req_ready_o) becomes one INCR burst
// of RdLineBytes[c] bytes with ARID = c. At most one AR per cycle; requests go out oldest
// first, same-cycle requests by client index (0 first: the simulator's order is stack traffic,
// then the node, index and vertex caches). An AR queue holds the requests that could not go
// out in their own cycle; when it is empty the oldest new request is put on AR in the cycle
// it arrives (bypass), so with ARREADY high the k-th request of a cycle (counting the queue)
// is on AR k cycles later. ARVALID depends on the clients' request valids (combinational
// bypass) and on registers, never on ARREADY; once raised, the queue head holds it and its
// payload until the handshake.
// R beats are routed by RID (RREADY is always high: the clients take a beat every cycle);
// rd_done_o[c] is raised with the last beat of client c's burst, so the line is usable in
// the next cycle (trisect_cache's mem_rdone_i: "usable from c + 1"). Responses per ID come
// in issue order (AXI), which is the order each cache expects; different IDs may interleave.
//
// Writes. A client command (byte address, beats - 1) is taken into the AW register and its
// (client, length) into the W order queue; the client then hands its beats, which the port
// passes through the W register in AW order with WLAST from its own beat count. BREADY is
// always high; wr_done_o[w] pulses for each B of writer w. AWVALID and WVALID come from
// registers; AWREADY / WREADY reach the clients' ready outputs combinationally.
//
// Any RRESP / BRESP other than OKAY, or a response with an ID that is not outstanding, sets
// error_o until error_clr_i.
module trisect_mem_port #(
  parameter int unsigned NumReaders = 4,
  parameter int unsigned NumWriters = 2,
  parameter int unsigned DataWidth  = 256,
  parameter int unsigned IdWidth    = 4,
  parameter int unsigned AddrWidth  = 32,
  // Bytes of one burst of each reader: a power of two, a multiple of DataWidth / 8.
  parameter int unsigned RdLineBytes [NumReaders] = '{default: 64},
  // AR queue entries; with at least (requests a client can have outstanding, summed) +
  // NumReaders - 1 the queue never refuses a request.
  parameter int unsigned QueueDepth = 32,
  parameter int unsigned WrOrderDepth = 4,  // write bursts accepted ahead of their data
  parameter int unsigned CntWidth   = 8,    // outstanding bursts per client (idle_o, checks)
  localparam int unsigned StrbWidth = DataWidth / 8,
  localparam int unsigned QBits     = (QueueDepth > 1) ? $clog2(QueueDepth) : 1,
  localparam int unsigned WoBits    = (WrOrderDepth > 1) ? $clog2(WrOrderDepth) : 1,
  localparam int unsigned WrIdx     = (NumWriters > 1) ? $clog2(NumWriters) : 1
) (
  input  logic                                  clk_i,
  input  logic                                  rst_ni,
  // read clients: trisect_cache's memory side
  input  logic [NumReaders-1:0]                 rd_req_valid_i,
  output logic [NumReaders-1:0]                 rd_req_ready_o,
  input  logic [NumReaders-1:0][AddrWidth-1:0]  rd_req_addr_i,   // byte address / RdLineBytes[c]
  output logic [NumReaders-1:0]                 rd_valid_o,      // a beat for reader c
  output logic [DataWidth-1:0]                  rd_data_o,       // the beat (all readers)
  output logic [NumReaders-1:0]                 rd_done_o,       // its line usable next cycle
  // write clients
  input  logic [NumWriters-1:0]                 wr_req_valid_i,
  output logic [NumWriters-1:0]                 wr_req_ready_o,
  input  logic [NumWriters-1:0][AddrWidth-1:0]  wr_req_addr_i,   // byte address, beat aligned
  input  logic [NumWriters-1:0][7:0]            wr_req_len_i,    // beats - 1
  input  logic [NumWriters-1:0]                 wr_data_valid_i,
  output logic [NumWriters-1:0]                 wr_data_ready_o,
  input  logic [NumWriters-1:0][DataWidth-1:0]  wr_data_i,
  input  logic [NumWriters-1:0][StrbWidth-1:0]  wr_strb_i,
  output logic [NumWriters-1:0]                 wr_done_o,       // a B response, in order
  // status
  input  logic                                  error_clr_i,
  output logic                                  error_o,
  output logic                                  idle_o,          // nothing queued or outstanding
  // AXI4 master
  output logic                                  axi_arvalid_o,
  input  logic                                  axi_arready_i,
  output logic [IdWidth-1:0]                    axi_arid_o,
  output logic [AddrWidth-1:0]                  axi_araddr_o,
  output logic [7:0]                            axi_arlen_o,
  output logic [2:0]                            axi_arsize_o,
  output logic [1:0]                            axi_arburst_o,
  output logic [3:0]                            axi_arcache_o,
  output logic [2:0]                            axi_arprot_o,
  input  logic                                  axi_rvalid_i,
  output logic                                  axi_rready_o,
  input  logic [IdWidth-1:0]                    axi_rid_i,
  input  logic [DataWidth-1:0]                  axi_rdata_i,
  input  logic [1:0]                            axi_rresp_i,
  input  logic                                  axi_rlast_i,
  output logic                                  axi_awvalid_o,
  input  logic                                  axi_awready_i,
  output logic [IdWidth-1:0]                    axi_awid_o,
  output logic [AddrWidth-1:0]                  axi_awaddr_o,
  output logic [7:0]                            axi_awlen_o,
  output logic [2:0]                            axi_awsize_o,
  output logic [1:0]                            axi_awburst_o,
  output logic [3:0]                            axi_awcache_o,
  output logic [2:0]                            axi_awprot_o,
  output logic                                  axi_wvalid_o,
  input  logic                                  axi_wready_i,
  output logic [DataWidth-1:0]                  axi_wdata_o,
  output logic [StrbWidth-1:0]                  axi_wstrb_o,
  output logic                                  axi_wlast_o,
  input  logic                                  axi_bvalid_i,
  output logic                                  axi_bready_o,
  input  logic [IdWidth-1:0]                    axi_bid_i,
  input  logic [1:0]                            axi_bresp_i
);

  localparam logic [2:0] AxSize  = 3'($clog2(StrbWidth));
  localparam logic [1:0] BurstIncr = 2'b01;
  // Normal non-cacheable bufferable; unprivileged, non-secure, data.
  localparam logic [3:0] AxCache = 4'b0011;
  localparam logic [2:0] AxProt  = 3'b010;
  localparam logic [1:0] RespOkay = 2'b00;

  // Beats - 1 of reader c's burst (its ARLEN), constants.
  logic [NumReaders-1:0][7:0] rd_len;
  for (genvar c = 0; c < NumReaders; c++) begin : gen_rd_len
    assign rd_len[c] = 8'(RdLineBytes[c] / StrbWidth - 1);
  end

  // ---------------------------------------------------------------- AR queue and arbiter
  logic [IdWidth-1:0]   q_id_q   [QueueDepth];
  logic [AddrWidth-1:0] q_addr_q [QueueDepth];
  logic [QBits-1:0]     q_head_q;
  logic [QBits:0]       q_count_q;

  function automatic logic [QBits-1:0] q_wrap(input logic [QBits:0] i);
    return (i >= (QBits+1)'(QueueDepth)) ? QBits'(i - (QBits+1)'(QueueDepth)) : QBits'(i);
  endfunction

  // Ready from registers only: room for one request of every reader.
  logic rd_space;
  assign rd_space       = 32'(q_count_q) + NumReaders <= QueueDepth;
  assign rd_req_ready_o = {NumReaders{rd_space}};

  logic [NumReaders-1:0]                in_valid;
  logic [NumReaders-1:0][AddrWidth-1:0] in_addr;
  logic                                 q_empty, bypass, ar_fire, q_pop;
  logic [IdWidth-1:0]                   in_first_id;
  logic [AddrWidth-1:0]                 in_first_addr;
  always_comb begin
    in_first_id   = '0;
    in_first_addr = '0;
    for (int c = NumReaders - 1; c >= 0; c--) begin
      in_valid[c] = rd_req_valid_i[c] && rd_space;
      in_addr[c]  = rd_req_addr_i[c] << $clog2(RdLineBytes[c]);
      if (in_valid[c]) begin
        in_first_id   = IdWidth'(c);
        in_first_addr = in_addr[c];
      end
    end
  end
  assign q_empty = q_count_q == '0;
  assign bypass  = q_empty && (|in_valid);

  always_comb begin
    axi_arvalid_o = !q_empty || (|in_valid);
    axi_arid_o    = q_empty ? in_first_id   : q_id_q[q_head_q];
    axi_araddr_o  = q_empty ? in_first_addr : q_addr_q[q_head_q];
    axi_arlen_o   = '0;
    for (int unsigned c = 0; c < NumReaders; c++) begin
      if (axi_arid_o == IdWidth'(c)) axi_arlen_o = rd_len[c];
    end
  end
  assign axi_arsize_o  = AxSize;
  assign axi_arburst_o = BurstIncr;
  assign axi_arcache_o = AxCache;
  assign axi_arprot_o  = AxProt;
  assign ar_fire = axi_arvalid_o && axi_arready_i;
  assign q_pop   = ar_fire && !q_empty;

  // New requests enter the queue in client order behind the ones already waiting, except the
  // first when it went out on AR this cycle.
  logic [NumReaders-1:0]     push;
  logic [NumReaders-1:0][QBits:0] push_pos;
  logic [QBits:0]            n_push;
  always_comb begin
    n_push = '0;
    for (int unsigned c = 0; c < NumReaders; c++) begin
      push[c]     = in_valid[c] && !(bypass && ar_fire && in_first_id == IdWidth'(c));
      push_pos[c] = (QBits+1)'(q_head_q) + q_count_q + n_push;
      n_push      = n_push + (QBits+1)'(push[c]);
    end
  end

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      q_head_q  <= '0;
      q_count_q <= '0;
    end else begin
      if (q_pop) q_head_q <= q_wrap((QBits+1)'(q_head_q) + 1'b1);
      q_count_q <= q_count_q + n_push - (QBits+1)'(q_pop);
    end
  end
  always_ff @(posedge clk_i) begin
    for (int unsigned c = 0; c < NumReaders; c++) begin
      if (push[c]) begin
        q_id_q[q_wrap(push_pos[c])]   <= IdWidth'(c);
        q_addr_q[q_wrap(push_pos[c])] <= in_addr[c];
      end
    end
  end

  // ---------------------------------------------------------------- R routing
  logic [NumReaders-1:0][7:0]          rd_beat_q;
  logic [NumReaders-1:0][CntWidth-1:0] rd_out_q;
  logic [NumReaders-1:0]               r_hit;
  logic                                r_known, r_err;
  always_comb begin
    r_known = 1'b0;
    for (int unsigned c = 0; c < NumReaders; c++) begin
      r_hit[c]     = axi_rvalid_i && axi_rid_i == IdWidth'(c);
      r_known      = r_known || (r_hit[c] && rd_out_q[c] != '0);
      rd_valid_o[c] = r_hit[c];
      rd_done_o[c]  = r_hit[c] && rd_beat_q[c] == rd_len[c];
    end
    r_err = axi_rvalid_i && (!r_known || axi_rresp_i != RespOkay);
  end
  assign rd_data_o    = axi_rdata_i;
  assign axi_rready_o = 1'b1;

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      rd_beat_q <= '0;
      rd_out_q  <= '0;
    end else begin
      for (int unsigned c = 0; c < NumReaders; c++) begin
        if (rd_done_o[c]) rd_beat_q[c] <= '0;
        else if (r_hit[c]) rd_beat_q[c] <= rd_beat_q[c] + 1'b1;
        rd_out_q[c] <= rd_out_q[c] + CntWidth'(ar_fire && axi_arid_o == IdWidth'(c))
                                   - CntWidth'(rd_done_o[c] && rd_out_q[c] != '0);
      end
    end
  end

  // ---------------------------------------------------------------- AW, W order, W
  logic                 aw_valid_q;
  logic [IdWidth-1:0]   aw_id_q;
  logic [AddrWidth-1:0] aw_addr_q;
  logic [7:0]           aw_len_q;
  logic [WrIdx-1:0]     wo_id_q  [WrOrderDepth];
  logic [7:0]           wo_len_q [WrOrderDepth];
  logic [WoBits-1:0]    wo_head_q, wo_tail_q;
  logic [WoBits:0]      wo_count_q;
  logic                 w_valid_q, w_last_q;
  logic [DataWidth-1:0] w_data_q;
  logic [StrbWidth-1:0] w_strb_q;
  logic [7:0]           w_beat_q;

  function automatic logic [WoBits-1:0] wo_next(input logic [WoBits-1:0] p);
    return (p == WoBits'(WrOrderDepth - 1)) ? '0 : p + 1'b1;
  endfunction

  // Command: the lowest-index requesting writer, when the AW register and the order queue
  // have room.
  logic             aw_load, cmd_take;
  logic [WrIdx-1:0] cmd_w;
  always_comb begin
    aw_load  = (!aw_valid_q || axi_awready_i) && 32'(wo_count_q) < WrOrderDepth;
    cmd_take = 1'b0;
    cmd_w    = '0;
    for (int w = NumWriters - 1; w >= 0; w--) begin
      if (wr_req_valid_i[w]) begin
        cmd_take = aw_load;
        cmd_w    = WrIdx'(w);
      end
    end
    for (int unsigned w = 0; w < NumWriters; w++) begin
      wr_req_ready_o[w] = cmd_take && cmd_w == WrIdx'(w);
    end
  end

  // Data: the writer at the head of the order queue owns the W register.
  logic             w_load, w_take, w_end;
  logic [WrIdx-1:0] w_owner;
  assign w_owner = wo_id_q[wo_head_q];
  assign w_load  = (!w_valid_q || axi_wready_i) && wo_count_q != '0;
  always_comb begin
    for (int unsigned w = 0; w < NumWriters; w++) begin
      wr_data_ready_o[w] = w_load && w_owner == WrIdx'(w);
    end
  end
  assign w_take = w_load && wr_data_valid_i[w_owner];
  assign w_end  = w_take && w_beat_q == wo_len_q[wo_head_q];

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      aw_valid_q <= 1'b0;
      wo_head_q  <= '0;
      wo_tail_q  <= '0;
      wo_count_q <= '0;
      w_valid_q  <= 1'b0;
      w_beat_q   <= '0;
    end else begin
      if (cmd_take) aw_valid_q <= 1'b1;
      else if (axi_awready_i) aw_valid_q <= 1'b0;
      if (cmd_take) wo_tail_q <= wo_next(wo_tail_q);
      if (w_end) wo_head_q <= wo_next(wo_head_q);
      wo_count_q <= wo_count_q + (WoBits+1)'(cmd_take) - (WoBits+1)'(w_end);
      if (w_take) w_valid_q <= 1'b1;
      else if (axi_wready_i) w_valid_q <= 1'b0;
      if (w_end) w_beat_q <= '0;
      else if (w_take) w_beat_q <= w_beat_q + 1'b1;
    end
  end
  always_ff @(posedge clk_i) begin
    if (cmd_take) begin
      aw_id_q              <= IdWidth'(cmd_w);
      aw_addr_q            <= wr_req_addr_i[cmd_w];
      aw_len_q             <= wr_req_len_i[cmd_w];
      wo_id_q[wo_tail_q]   <= cmd_w;
      wo_len_q[wo_tail_q]  <= wr_req_len_i[cmd_w];
    end
    if (w_take) begin
      w_data_q <= wr_data_i[w_owner];
      w_strb_q <= wr_strb_i[w_owner];
      w_last_q <= w_end;
    end
  end

  // Payload outputs read zero while invalid, so no unreset register reaches the bus.
  assign axi_awvalid_o = aw_valid_q;
  assign axi_awid_o    = aw_valid_q ? aw_id_q : '0;
  assign axi_awaddr_o  = aw_valid_q ? aw_addr_q : '0;
  assign axi_awlen_o   = aw_valid_q ? aw_len_q : '0;
  assign axi_awsize_o  = AxSize;
  assign axi_awburst_o = BurstIncr;
  assign axi_awcache_o = AxCache;
  assign axi_awprot_o  = AxProt;
  assign axi_wvalid_o  = w_valid_q;
  assign axi_wdata_o   = w_valid_q ? w_data_q : '0;
  assign axi_wstrb_o   = w_valid_q ? w_strb_q : '0;
  assign axi_wlast_o   = w_valid_q && w_last_q;

  // ---------------------------------------------------------------- B, status
  logic [NumWriters-1:0][CntWidth-1:0] wr_out_q;  // commands taken, B not yet received
  logic                                b_known, b_err;
  always_comb begin
    b_known = 1'b0;
    for (int unsigned w = 0; w < NumWriters; w++) begin
      wr_done_o[w] = axi_bvalid_i && axi_bid_i == IdWidth'(w) && wr_out_q[w] != '0;
      b_known      = b_known || wr_done_o[w];
    end
    b_err = axi_bvalid_i && (!b_known || axi_bresp_i != RespOkay);
  end
  assign axi_bready_o = 1'b1;

  logic error_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      wr_out_q <= '0;
      error_q  <= 1'b0;
    end else begin
      for (int unsigned w = 0; w < NumWriters; w++) begin
        wr_out_q[w] <= wr_out_q[w] + CntWidth'(cmd_take && cmd_w == WrIdx'(w))
                                   - CntWidth'(wr_done_o[w]);
      end
      if (r_err || b_err) error_q <= 1'b1;
      else if (error_clr_i) error_q <= 1'b0;
    end
  end
  assign error_o = error_q;
  assign idle_o  = q_empty && rd_out_q == '0 && wr_out_q == '0 && !(|rd_req_valid_i) &&
                   !(|wr_req_valid_i);

`ifndef SYNTHESIS
  initial begin
    assert (NumReaders >= 1 && NumWriters >= 1 && QueueDepth >= NumReaders)
      else $error("trisect_mem_port: needs readers, writers and QueueDepth >= NumReaders");
    assert (2 ** IdWidth >= NumReaders && 2 ** IdWidth >= NumWriters)
      else $error("trisect_mem_port: IdWidth too small for one ID per client");
    assert (DataWidth >= 8 && 2 ** $clog2(DataWidth) == DataWidth && DataWidth <= 1024)
      else $error("trisect_mem_port: DataWidth must be a power of two, 8 to 1024");
    for (int unsigned c = 0; c < NumReaders; c++) begin
      assert (RdLineBytes[c] >= StrbWidth && RdLineBytes[c] % StrbWidth == 0 &&
              2 ** $clog2(RdLineBytes[c]) == RdLineBytes[c] && RdLineBytes[c] / StrbWidth <= 256 &&
              RdLineBytes[c] <= 4096)
        else $error("trisect_mem_port: reader %0d: RdLineBytes a power of two, 1..256 beats", c);
    end
  end

  // Previous cycle's handshake state: a valid without ready must stay, payload unchanged.
  logic                 ar_wait_q, aw_wait_q, w_wait_q;
  logic [IdWidth-1:0]   ar_id_prev_q;
  logic [AddrWidth-1:0] ar_addr_prev_q, aw_addr_prev_q;
  logic [7:0]           ar_len_prev_q, aw_len_prev_q;
  logic [IdWidth-1:0]   aw_id_prev_q;
  logic [DataWidth-1:0] w_data_prev_q;
  logic [StrbWidth-1:0] w_strb_prev_q;
  logic                 w_last_prev_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      ar_wait_q <= 1'b0;
      aw_wait_q <= 1'b0;
      w_wait_q  <= 1'b0;
    end else begin
      ar_wait_q <= axi_arvalid_o && !axi_arready_i;
      aw_wait_q <= axi_awvalid_o && !axi_awready_i;
      w_wait_q  <= axi_wvalid_o && !axi_wready_i;
    end
    ar_id_prev_q   <= axi_arid_o;
    ar_addr_prev_q <= axi_araddr_o;
    ar_len_prev_q  <= axi_arlen_o;
    aw_id_prev_q   <= axi_awid_o;
    aw_addr_prev_q <= axi_awaddr_o;
    aw_len_prev_q  <= axi_awlen_o;
    w_data_prev_q  <= axi_wdata_o;
    w_strb_prev_q  <= axi_wstrb_o;
    w_last_prev_q  <= axi_wlast_o;
  end

  // Per-ID write bursts still to finish on W (AXI4: W in AW order), for the WLAST check.
  logic [WoBits:0] w_bursts_left;
  assign w_bursts_left = wo_count_q;

  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      // AR, AW, W: valid held until ready, payload stable meanwhile.
      if (ar_wait_q) assert (axi_arvalid_o && axi_arid_o == ar_id_prev_q &&
                             axi_araddr_o == ar_addr_prev_q && axi_arlen_o == ar_len_prev_q)
        else $error("trisect_mem_port: AR dropped or changed before ARREADY");
      if (aw_wait_q) assert (axi_awvalid_o && axi_awid_o == aw_id_prev_q &&
                             axi_awaddr_o == aw_addr_prev_q && axi_awlen_o == aw_len_prev_q)
        else $error("trisect_mem_port: AW dropped or changed before AWREADY");
      if (w_wait_q) assert (axi_wvalid_o && axi_wdata_o == w_data_prev_q &&
                            axi_wstrb_o == w_strb_prev_q && axi_wlast_o == w_last_prev_q)
        else $error("trisect_mem_port: W dropped or changed before WREADY");
      // AR: the burst is one client line, aligned, within a 4 KB page.
      if (axi_arvalid_o) assert (32'(axi_arid_o) < NumReaders &&
                                 (axi_araddr_o & AddrWidth'((32'(axi_arlen_o) + 1) * StrbWidth - 1)) == '0)
        else $error("trisect_mem_port: AR burst misaligned or of no client");
      // AW: aligned to the beat, not crossing a 4 KB boundary.
      if (axi_awvalid_o) assert (axi_awaddr_o[$clog2(StrbWidth)-1:0] == '0 &&
                                 32'(axi_awaddr_o[11:0]) + (32'(axi_awlen_o) + 1) * StrbWidth <= 4096)
        else $error("trisect_mem_port: AW burst misaligned or crossing 4 KB");
      // The queue never overflows (ready is low without room).
      assert (32'(q_count_q) <= QueueDepth) else $error("trisect_mem_port: AR queue overflow");
      // Per ID: an R beat only for an outstanding burst of that ID, RLAST exactly at its end
      // (lines of one ID come back whole and in issue order, which the clients rely on).
      if (axi_rvalid_i) begin
        assert (r_known) else $error("trisect_mem_port: R beat for ID %0d with no burst outstanding", axi_rid_i);
        for (int unsigned c = 0; c < NumReaders; c++) begin
          if (r_hit[c]) assert (axi_rlast_i == rd_done_o[c])
            else $error("trisect_mem_port: RLAST of ID %0d not at beat %0d", c, rd_len[c]);
        end
      end
      if (axi_bvalid_i) assert (b_known)
        else $error("trisect_mem_port: B for ID %0d with no write outstanding", axi_bid_i);
      if (axi_wvalid_o) assert (w_bursts_left != '0 || w_last_q)
        else $error("trisect_mem_port: W beat of no burst");
      for (int unsigned c = 0; c < NumReaders; c++) begin
        assert (rd_out_q[c] != '1) else $error("trisect_mem_port: reader %0d outstanding counter full", c);
      end
      for (int unsigned w = 0; w < NumWriters; w++) begin
        assert (wr_out_q[w] != '1) else $error("trisect_mem_port: writer %0d outstanding counter full", w);
      end
    end
  end
`endif

endmodule
