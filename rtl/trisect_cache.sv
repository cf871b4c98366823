// Set-associative, non-blocking, read-only cache, cycle-exact with trisect::sim::Cache
// (cpp/sim/cache.cpp; interfaces and timing: docs/storage.md).
//
// One request per cycle. The outcome of a request is decided in its own cycle (req_status_o,
// combinational from the request and state, as the model decides it in access()):
//   fill conflict: a fill writes the request's bank this cycle -> rejected, retry;
//   hit: accepted, line on rsp_* at now + HitLatency;
//   merge: hit on a line still being filled -> accepted, req_entry_o names the fill entry,
//          whose fill_valid_o bit rises in the fill's ready cycle;
//   MSHR full: Mshrs lines in flight, or every way of the set is being filled -> rejected;
//   miss: a victim way is allocated, the line read issued on mem_req_* in the same cycle,
//         answered like a merge.
// Tags, valid and in-fill bits and the replacement state are registers: the model decides
// hit or miss in the access cycle and returns a hit one cycle later, which leaves the one
// cycle of a synchronous data array and none for a tag array. The line data is in
// trisect_sram, one 1rw instance per bank (Sets x Ways lines interleaved by line number).
//
// Memory side: mem_req_* carries the line address (byte address >> log2(LineBytes)). The
// line returns on mem_rvalid_i / mem_rdata_i in LineBits / MemWidth beats (low beat first,
// lines in issue order, any cycle after the issue), and mem_rdone_i in cycle c says how many
// more lines (in issue order) memory considers usable from cycle c + 1; their beats must all
// have arrived by then. The cache keeps the model's floor ready >= issue + HitLatency.
module trisect_cache #(
  parameter int unsigned LineBytes   = 64,
  parameter int unsigned SizeBytes   = 4096,
  parameter int unsigned Ways        = 8,
  parameter int unsigned Banks       = 1,
  parameter int unsigned HitLatency  = 1,
  parameter int unsigned Mshrs       = 8,
  parameter int unsigned Replacement = 0,  // cfg::Replacement: 0 lru, 1 fifo, 2 random
  parameter int unsigned IdBits      = 6,
  parameter int unsigned AddrBits    = 32,
  parameter int unsigned MemWidth    = LineBytes * 8,
  localparam int unsigned LineBits   = LineBytes * 8,
  localparam int unsigned Sets       = SizeBytes / LineBytes / Ways,
  localparam int unsigned OffBits    = $clog2(LineBytes),
  // One set (fully associative) or one way (direct mapped): the index is 0 bits wide, its
  // signals 1 bit wide and held at 0.
  localparam int unsigned SetLog     = $clog2(Sets),
  localparam int unsigned SetBits    = (SetLog > 0) ? SetLog : 1,
  localparam int unsigned WayLog     = $clog2(Ways),
  localparam int unsigned WayBits    = (WayLog > 0) ? WayLog : 1,
  localparam int unsigned BankLog    = $clog2(Banks),
  localparam int unsigned BankBits   = (Banks > 1) ? BankLog : 1,
  localparam int unsigned LineAddr   = AddrBits - OffBits,
  localparam int unsigned TagBits    = LineAddr - SetLog,
  // Fill entries: Mshrs in flight plus at most Mshrs waiting for their write slot (ring, 2^k).
  localparam int unsigned Entries    = 1 << $clog2(2 * Mshrs),
  localparam int unsigned EntBits    = $clog2(Entries),
  localparam int unsigned Beats      = LineBits / MemWidth,
  localparam int unsigned BeatBits   = (Beats > 1) ? $clog2(Beats) : 1,
  localparam int unsigned RowLog     = $clog2(Sets / Banks * Ways),
  localparam int unsigned RowBits    = (RowLog > 0) ? RowLog : 1,  // trisect_sram's AddrBits
  localparam int unsigned BankRows   = (RowLog > 0) ? Sets / Banks * Ways : 2,
  localparam int unsigned TailBits   = EntBits + 2
) (
  input  logic                  clk_i,
  input  logic                  rst_ni,
  // request
  input  logic                  req_valid_i,
  output logic                  req_ready_o,
  input  logic [AddrBits-1:0]   req_addr_i,
  input  logic [IdBits-1:0]     req_id_i,
  output logic [2:0]            req_status_o,
  output logic [EntBits-1:0]    req_entry_o,
  // hit response, HitLatency cycles after acceptance
  output logic                  rsp_valid_o,
  output logic [IdBits-1:0]     rsp_id_o,
  output logic [LineBits-1:0]   rsp_data_o,
  // fill entries: bit e rises for one cycle at entry e's ready cycle
  output logic [Entries-1:0]    fill_valid_o,
  output logic [Entries-1:0][LineBits-1:0] fill_data_o,
  // memory
  output logic                  mem_req_valid_o,
  input  logic                  mem_req_ready_i,
  output logic [LineAddr-1:0]   mem_req_addr_o,
  input  logic                  mem_rvalid_i,
  input  logic [MemWidth-1:0]   mem_rdata_i,
  input  logic [EntBits:0]      mem_rdone_i
);

  // req_status_o
  localparam logic [2:0] StHit = 3'd0, StMiss = 3'd1, StMerge = 3'd2, StFill = 3'd3,
                         StMshr = 3'd4, StMem = 3'd5;
  localparam logic [63:0] LcgMul = 64'd6364136223846793005;
  localparam logic [63:0] LcgInc = 64'd1442695040888963407;
  localparam logic [63:0] LcgSeed = 64'h2545F4914F6CDD1D;
  localparam int unsigned AgeBits = $clog2(HitLatency + 1);

  // Register arrays are written whole from a next-state value (or one element outside a
  // loop): Verilator refuses a delayed assignment to an array element in a loop it does not
  // unroll (more than 64 iterations: Mshrs > 32, Ways or Sets > 64).
  function automatic logic [Ways-1:0][WayBits-1:0] age_init();
    for (int unsigned w = 0; w < Ways; w++) age_init[w] = WayBits'(w);
  endfunction
  localparam logic [Ways-1:0][WayBits-1:0] AgeInit = age_init();

  // ---- state ----
  logic [Sets-1:0][Ways-1:0] valid_q, pend_q;
  logic [TagBits-1:0]        tag_q [Sets][Ways];
  logic [Ways-1:0][WayBits-1:0] age_q [Sets];  // LRU/FIFO order, 0 = newest (a permutation)
  logic [63:0]               lcg_q;

  logic [Entries-1:0]        e_valid_q, e_usable_q, e_mdone_q, e_full_q, e_pulse_q;
  logic [SetBits-1:0]        e_set_q [Entries];
  logic [WayBits-1:0]        e_way_q [Entries];
  logic [TailBits-1:0]       e_wait_q [Entries];
  logic [AgeBits-1:0]        e_age_q [Entries];
  logic [Entries-1:0][LineBits-1:0] e_data_q;
  logic [EntBits-1:0]        alloc_ptr_q, done_ptr_q, mdone_ptr_q, beat_ptr_q;
  logic [BeatBits-1:0]       beat_cnt_q;
  logic [TailBits-1:0]       tail_q [Banks];  // cycles from now through the bank's last fill write

  // ---- request decode ----
  logic [LineAddr-1:0] line;
  logic [SetBits-1:0]  set;
  logic [TagBits-1:0]  tag;
  logic [BankBits-1:0] bank;
  assign line = req_addr_i[AddrBits-1:OffBits];
  logic unused_offset;
  assign unused_offset = ^req_addr_i[OffBits-1:0];  // a response is the whole line
  if (Sets > 1) begin : gen_set_idx
    assign set = line[SetLog-1:0];
  end else begin : gen_one_set_idx
    assign set = '0;
  end
  assign tag  = line[LineAddr-1:SetLog];
  if (Banks > 1) begin : gen_bank_idx
    assign bank = line[BankBits-1:0];
  end else begin : gen_one_bank_idx
    assign bank = '0;
  end

  function automatic logic [BankBits-1:0] set_bank(input logic [SetBits-1:0] s);
    return BankBits'(s & SetBits'(Banks - 1));
  endfunction

  // Data row of (set, way) in its bank: {set / Banks, way}, no way bits when direct mapped.
  // Ones in v, summed as a balanced tree (a running sum would be a chain of Entries adders).
  function automatic logic [TailBits-1:0] popcount(input logic [Entries-1:0] v);
    logic [TailBits-1:0] s [Entries];
    for (int unsigned i = 0; i < Entries; i++) s[i] = TailBits'(v[i]);
    for (int unsigned step = 1; step < Entries; step *= 2) begin
      for (int unsigned i = 0; i + step < Entries; i += 2 * step) s[i] = s[i] + s[i + step];
    end
    return s[0];
  endfunction

  function automatic logic [RowBits-1:0] bank_row(input logic [SetBits-1:0] s,
                                                  input logic [WayBits-1:0] w);
    logic [SetBits-1:0] s_hi;
    s_hi = s >> BankLog;
    if (WayLog == 0) return RowBits'(s_hi);
    return RowBits'({s_hi, w});
  endfunction

  // Fill write of each bank this cycle (at most one: write slots of a bank are distinct).
  logic [Banks-1:0]        wr_bank;
  logic [EntBits-1:0]      wr_ent [Banks];
  always_comb begin
    for (int unsigned b = 0; b < Banks; b++) begin
      wr_bank[b] = 1'b0;
      wr_ent[b]  = '0;
    end
    for (int unsigned e = 0; e < Entries; e++) begin
      if (e_valid_q[e] && e_usable_q[e] && e_wait_q[e] == '0) begin
        wr_bank[set_bank(e_set_q[e])] = 1'b1;
        wr_ent[set_bank(e_set_q[e])]  = EntBits'(e);
      end
    end
  end

  // Lookup.
  logic               hit, pend_hit;
  logic [WayBits-1:0] hit_way;
  always_comb begin
    hit     = 1'b0;
    hit_way = '0;
    for (int unsigned w = 0; w < Ways; w++) begin
      if (valid_q[set][w] && tag_q[set][w] == tag) begin
        hit     = 1'b1;
        hit_way = WayBits'(w);
      end
    end
    pend_hit = hit && pend_q[set][hit_way];
  end

  // Lines in flight (the model's MSHRs: fills not yet at their ready cycle).
  logic [EntBits:0] inflight;
  always_comb begin
    inflight = '0;
    for (int unsigned e = 0; e < Entries; e++) begin
      inflight += (EntBits+1)'(e_valid_q[e] && !e_usable_q[e]);
    end
  end

  // LRU / FIFO candidate of every set from the registered state alone (the request only selects
  // the set): the first way of the largest age among those not being filled, the way the model
  // picks it, by pairwise comparisons: one level of comparators, not a chain over the ways.
  logic [Sets-1:0][Ways-1:0] oldest;  // one-hot per set; zero when every way is being filled
  always_comb begin
    for (int unsigned s = 0; s < Sets; s++) begin
      for (int unsigned w = 0; w < Ways; w++) begin
        oldest[s][w] = !pend_q[s][w];
        for (int unsigned v = 0; v < Ways; v++) begin
          if (v < w) oldest[s][w] = oldest[s][w] && (pend_q[s][v] || age_q[s][w] > age_q[s][v]);
          if (v > w) oldest[s][w] = oldest[s][w] && (pend_q[s][v] || age_q[s][w] >= age_q[s][v]);
        end
      end
    end
  end

  // Victim: the first invalid way, else by policy among the ways not being filled.
  logic               has_invalid, victim_ok, lcg_step;
  logic [WayBits-1:0] victim;
  logic [63:0]        lcg_next;
  logic [WayBits-1:0] rand_start, rand_way;
  // The way indices wrap at Ways (WayBits is 1 for one way: the mask keeps them at 0).
  localparam logic [WayBits-1:0] WayMask = WayBits'(Ways - 1);
  assign lcg_next   = lcg_q * LcgMul + LcgInc;
  assign rand_start = lcg_next[33 +: WayBits] & WayMask;
  always_comb begin
    has_invalid = 1'b0;
    victim_ok   = 1'b0;
    victim      = '0;
    rand_way    = '0;
    for (int w = int'(Ways) - 1; w >= 0; w--) begin
      if (!valid_q[set][w]) begin
        has_invalid = 1'b1;
        victim      = WayBits'(w);
      end
    end
    if (has_invalid) begin
      victim_ok = 1'b1;
    end else if (Replacement == 2) begin
      for (int k = int'(Ways) - 1; k >= 0; k--) begin
        // The way index wraps at Ways: computed into a WayBits-wide variable first (an index
        // sum is evaluated wider than its self-determined width by the Verilator we use).
        rand_way = (rand_start + WayBits'(k)) & WayMask;
        if (!pend_q[set][rand_way]) begin
          victim_ok = 1'b1;
          victim    = rand_way;
        end
      end
    end else begin
      for (int unsigned w = 0; w < Ways; w++) begin
        if (oldest[set][w]) begin  // one-hot: the OR of the indices is the index
          victim_ok = 1'b1;
          victim    = victim | WayBits'(w);
        end
      end
    end
  end

  // Outcome.
  logic fill_conf, mshr_full, accept, do_hit, do_miss, touch;
  always_comb begin
    fill_conf = wr_bank[bank];
    mshr_full = inflight >= (EntBits+1)'(Mshrs);
    // In the model's order of checks.
    if (fill_conf) begin
      req_status_o = StFill;
    end else if (hit) begin
      req_status_o = pend_hit ? StMerge : StHit;
    end else if (mshr_full || !victim_ok) begin
      req_status_o = StMshr;
    end else if (!mem_req_ready_i) begin
      req_status_o = StMem;
    end else begin
      req_status_o = StMiss;
    end
    mem_req_valid_o = req_valid_i && !fill_conf && !hit && !mshr_full && victim_ok;
    accept   = req_valid_i && (req_status_o == StHit || req_status_o == StMerge ||
                               req_status_o == StMiss);
    do_hit   = accept && req_status_o == StHit;
    do_miss  = accept && req_status_o == StMiss;
    // The model draws a random number when the MSHR check passes and the set is full.
    lcg_step = req_valid_i && Replacement == 2 && !fill_conf && !hit && !mshr_full &&
               !has_invalid && (!victim_ok || mem_req_ready_i);
    touch    = do_miss || (accept && hit && Replacement == 0);
  end

  // Replacement order of the request's set after a touch: the touched way becomes the newest.
  logic [WayBits-1:0]           touch_way;
  logic [Ways-1:0][WayBits-1:0] age_row, age_row_d;
  always_comb begin
    touch_way = do_miss ? victim : hit_way;
    age_row   = age_q[set];
    age_row_d = age_row;
    for (int unsigned w = 0; w < Ways; w++) begin
      if (age_row[w] < age_row[touch_way]) age_row_d[w] = age_row[w] + 1'b1;
    end
    age_row_d[touch_way] = '0;
  end

  assign req_ready_o    = accept;
  assign mem_req_addr_o = line;

  // The fill entry a merge waits on.
  always_comb begin
    req_entry_o = alloc_ptr_q;
    for (int unsigned e = 0; e < Entries; e++) begin
      if (pend_hit && e_valid_q[e] && !e_usable_q[e] && e_set_q[e] == set && e_way_q[e] == hit_way) begin
        req_entry_o = EntBits'(e);
      end
    end
  end

  // ---- fills becoming usable, their write slots ----
  logic [Entries-1:0]  mdone_now, usable_next;
  logic [EntBits-1:0]  n_usable;  // mod Entries, as done_ptr_q advances
  logic [TailBits-1:0] e_wait_d [Entries];
  logic [AgeBits-1:0]  e_age_d [Entries];
  logic [TailBits-1:0] tail_d [Banks], tail_n [Banks], tail_base [Banks];
  logic [Entries-1:0][EntBits-1:0]  rot_e;     // entry at issue-order position i
  logic [Entries-1:0]               rot_use;
  logic [Entries-1:0][BankBits-1:0] rot_bank;
  always_comb begin
    for (int unsigned b = 0; b < Banks; b++) tail_base[b] = ((tail_q[b] > 1) ? tail_q[b] : TailBits'(1)) - 1'b1;
  end
  always_comb begin
    // Defaults first: the loops below write every entry, but through a rotated index that
    // synthesis cannot prove covers them all (it would infer a loop through the old value).
    mdone_now = '0;
    for (int unsigned e = 0; e < Entries; e++) e_wait_d[e] = e_wait_q[e];
    for (int unsigned i = 0; i < Entries; i++) begin
      // The entry index wraps at Entries: into an EntBits-wide variable first (see rand_way).
      automatic logic [EntBits-1:0] e = mdone_ptr_q + EntBits'(i);
      mdone_now[e] = i < 32'(mem_rdone_i);
    end
    for (int unsigned e = 0; e < Entries; e++) begin
      usable_next[e] = e_valid_q[e] && !e_usable_q[e] && (e_mdone_q[e] || mdone_now[e]) &&
                       32'(e_age_q[e]) + 1 >= HitLatency;
    end
    // In issue order each fill writes its bank at ready or at the bank's next free cycle: the
    // k-th usable fill of bank b (k = its rank among this cycle's usable fills of b) waits
    // max(tail, 1) - 1 + k. Ranks are prefix counts, not a chain through the entries (the
    // chain was the unit's longest path, docs/synthesis.md).
    n_usable = EntBits'(popcount(usable_next));
    for (int unsigned i = 0; i < Entries; i++) begin
      rot_e[i]      = done_ptr_q + EntBits'(i);
      rot_use[i]    = usable_next[rot_e[i]];
      rot_bank[i]   = set_bank(e_set_q[rot_e[i]]);
    end
    for (int unsigned i = 0; i < Entries; i++) begin
      automatic logic [Entries-1:0] ahead = '0;
      for (int unsigned j = 0; j < i; j++) ahead[j] = rot_use[j] && rot_bank[j] == rot_bank[i];
      if (rot_use[i]) e_wait_d[rot_e[i]] = tail_base[rot_bank[i]] + popcount(ahead);
    end
    for (int unsigned b = 0; b < Banks; b++) begin
      automatic logic [Entries-1:0] in_bank = '0;
      automatic logic [TailBits-1:0] cnt;
      for (int unsigned i = 0; i < Entries; i++) in_bank[i] = rot_use[i] && rot_bank[i] == BankBits'(b);
      cnt = popcount(in_bank);
      tail_d[b] = (cnt != '0) ? tail_base[b] + 1'b1 + cnt : tail_q[b];
    end
    // Usable fills count down to their write slot.
    for (int unsigned e = 0; e < Entries; e++) begin
      if (e_usable_q[e] && e_wait_q[e] != '0) e_wait_d[e] = e_wait_q[e] - 1'b1;
    end
    for (int unsigned b = 0; b < Banks; b++) tail_n[b] = (tail_d[b] > 0) ? tail_d[b] - 1'b1 : '0;
  end

  // Cycles since issue, up to HitLatency (the model's floor ready >= issue + HitLatency).
  always_comb begin
    for (int unsigned e = 0; e < Entries; e++) begin
      e_age_d[e] = e_age_q[e];
      if (e_valid_q[e] && 32'(e_age_q[e]) < HitLatency) e_age_d[e] = e_age_q[e] + 1'b1;
    end
    if (do_miss) e_age_d[alloc_ptr_q] = AgeBits'(1);
  end

  // ---- registers ----
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      valid_q     <= (Sets * Ways)'(0);  // not '0: see rsp_data_o
      pend_q      <= (Sets * Ways)'(0);
      lcg_q       <= LcgSeed;
      e_valid_q   <= '0;
      e_usable_q  <= '0;
      e_mdone_q   <= '0;
      e_full_q    <= '0;
      e_pulse_q   <= '0;
      alloc_ptr_q <= '0;
      done_ptr_q  <= '0;
      mdone_ptr_q <= '0;
      beat_ptr_q  <= '0;
      beat_cnt_q  <= '0;
      age_q       <= '{default: AgeInit};
      tail_q      <= '{default: '0};
    end else begin
      if (lcg_step) lcg_q <= lcg_next;
      if (touch && Replacement != 2) age_q[set] <= age_row_d;
      tail_q    <= tail_n;
      e_pulse_q <= usable_next;
      e_wait_q  <= e_wait_d;
      e_age_q   <= e_age_d;
      for (int unsigned e = 0; e < Entries; e++) begin
        if (mdone_now[e]) e_mdone_q[e] <= 1'b1;
        if (usable_next[e]) begin
          e_usable_q[e] <= 1'b1;
          pend_q[e_set_q[e]][e_way_q[e]] <= 1'b0;
        end
        if (e_valid_q[e] && e_usable_q[e] && e_wait_q[e] == '0) e_valid_q[e] <= 1'b0;  // written
      end
      done_ptr_q  <= done_ptr_q + n_usable;
      mdone_ptr_q <= mdone_ptr_q + EntBits'(mem_rdone_i);
      if (mem_rvalid_i) begin
        if (32'(beat_cnt_q) == Beats - 1) begin
          beat_cnt_q <= '0;
          beat_ptr_q <= beat_ptr_q + 1'b1;
          e_full_q[beat_ptr_q] <= 1'b1;
        end else begin
          beat_cnt_q <= beat_cnt_q + 1'b1;
        end
      end
      if (do_miss) begin
        valid_q[set][victim] <= 1'b1;
        pend_q[set][victim]  <= 1'b1;
        e_valid_q[alloc_ptr_q]  <= 1'b1;
        e_usable_q[alloc_ptr_q] <= 1'b0;
        e_mdone_q[alloc_ptr_q]  <= 1'b0;
        e_full_q[alloc_ptr_q]   <= 1'b0;
        alloc_ptr_q <= alloc_ptr_q + 1'b1;
      end
    end
  end

  // Unreset payload of the tag array and the fill entries.
  always_ff @(posedge clk_i) begin
    if (do_miss) begin
      tag_q[set][victim]   <= tag;
      e_set_q[alloc_ptr_q] <= set;
      e_way_q[alloc_ptr_q] <= victim;
    end
    if (mem_rvalid_i) begin
      e_data_q[beat_ptr_q][32'(beat_cnt_q) * MemWidth +: MemWidth] <= mem_rdata_i;
    end
  end

  assign fill_valid_o = e_pulse_q;
  assign fill_data_o  = e_data_q;

  // ---- data banks ----
  logic [Banks-1:0][LineBits-1:0] bank_rdata;
  logic [Banks-1:0][LineBits-1:0] unused_b_rdata;
  for (genvar b = 0; b < Banks; b++) begin : gen_bank
    logic                hit_rd;
    logic [RowBits-1:0]  row;
    logic [WayBits-1:0]  wr_way;
    logic [SetBits-1:0]  wr_set;
    assign hit_rd = do_hit && bank == BankBits'(b);
    assign wr_set = e_set_q[wr_ent[b]];
    assign wr_way = e_way_q[wr_ent[b]];
    assign row = wr_bank[b] ? bank_row(wr_set, wr_way) : bank_row(set, hit_way);
    // A bank of one line (Sets = Banks, one way) still takes two words: trisect_sram's minimum
    // (the macros hold 256 or more either way); row 1 is never used.
    trisect_sram #(.Words(BankRows), .Width(LineBits), .Ports(1), .ByteMask(0)) u_data (
      .clk_i,
      .a_req_i  (hit_rd || wr_bank[b]),
      .a_we_i   (wr_bank[b]),
      .a_addr_i (row),
      .a_wdata_i(e_data_q[wr_ent[b]]),
      .a_wmask_i(1'b1),
      .a_rdata_o(bank_rdata[b]),
      .b_req_i  (1'b0),
      .b_addr_i ('0),
      .b_rdata_o(unused_b_rdata[b])
    );
  end

  // ---- hit response pipeline: the SRAM's cycle, then HitLatency - 1 registers ----
  logic                 h_valid_q [HitLatency];
  logic [IdBits-1:0]    h_id_q [HitLatency];
  logic [BankBits-1:0]  h_bank_q;
  logic [LineBits-1:0]  h_data [HitLatency];
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      for (int unsigned k = 0; k < HitLatency; k++) h_valid_q[k] <= 1'b0;
    end else begin
      h_valid_q[0] <= do_hit;
      for (int unsigned k = 1; k < HitLatency; k++) h_valid_q[k] <= h_valid_q[k-1];
    end
  end
  always_ff @(posedge clk_i) begin
    h_id_q[0] <= req_id_i;
    if (do_hit) h_bank_q <= bank;
    for (int unsigned k = 1; k < HitLatency; k++) h_id_q[k] <= h_id_q[k-1];
  end
  assign h_data[0] = bank_rdata[h_bank_q];
  for (genvar k = 1; k < HitLatency; k++) begin : gen_hit_pipe
    logic [LineBits-1:0] data_q;
    always_ff @(posedge clk_i) data_q <= h_data[k-1];
    assign h_data[k] = data_q;
  end
  assign rsp_valid_o = h_valid_q[HitLatency-1];
  assign rsp_id_o    = rsp_valid_o ? h_id_q[HitLatency-1] : '0;
  // LineBits'(0), not '0: Verilator reads a fill over 8k bits as a suspicious replication.
  assign rsp_data_o  = rsp_valid_o ? h_data[HitLatency-1] : LineBits'(0);

  // ---- geometry, refused at elaboration: the simulator's rules (check_cache_geometry in
  // cpp/sim/config.cpp) and the RTL's own (Banks <= Sets, whole beats, a tag bit) ----
  function automatic bit is_pow2(input int unsigned v);
    return v != 0 && (v & (v - 1)) == 0;
  endfunction
  localparam bit Pow2Ok  = is_pow2(LineBytes) && is_pow2(SizeBytes) && is_pow2(Ways) && is_pow2(Banks);
  localparam bit SetsOk  = 64'(SizeBytes) >= 64'(LineBytes) * 64'(Ways);
  localparam bit BanksOk = !SetsOk || Banks <= Sets;
  localparam bit BeatOk  = MemWidth != 0 && LineBits >= MemWidth && LineBits % MemWidth == 0;
  localparam bit TimeOk  = HitLatency >= 1 && Mshrs >= 1 && Replacement <= 2;
  localparam bit TagOk   = OffBits + SetLog < AddrBits;
  localparam bit GeometryOk = Pow2Ok && SetsOk && BanksOk && BeatOk && TimeOk && TagOk;
  if (!Pow2Ok) begin : gen_err_pow2
    $error("trisect_cache: LineBytes (%0d), SizeBytes (%0d), Ways (%0d) and Banks (%0d) must be powers of two",
           LineBytes, SizeBytes, Ways, Banks);
  end
  if (!SetsOk) begin : gen_err_sets
    $error("trisect_cache: SizeBytes (%0d) must be >= LineBytes * Ways (%0d): at least one set",
           SizeBytes, LineBytes * Ways);
  end
  // The simulator allows Banks up to the number of lines; here a bank holds whole sets (bank =
  // set mod Banks), with more banks than sets the ways of a set would spread over banks by tag.
  if (!BanksOk) begin : gen_err_banks
    $error("trisect_cache: Banks (%0d) must not exceed the sets, SizeBytes / (LineBytes * Ways) = %0d (not built in RTL)",
           Banks, Sets);
  end
  if (!BeatOk) begin : gen_err_beat
    $error("trisect_cache: the line (LineBytes %0d = %0d bits) must be a whole number of MemWidth (%0d-bit) beats",
           LineBytes, LineBits, MemWidth);
  end
  if (!TimeOk) begin : gen_err_time
    $error("trisect_cache: HitLatency (%0d) and Mshrs (%0d) must be >= 1, Replacement (%0d) 0 lru, 1 fifo, 2 random",
           HitLatency, Mshrs, Replacement);
  end
  if (!TagOk) begin : gen_err_tag
    $error("trisect_cache: AddrBits (%0d) leaves no tag bit above line offset and set index", AddrBits);
  end

`ifndef SYNTHESIS
  // Harness builds run Verilator with -Wno-fatal, which lets an elaboration $error pass.
  initial begin
    assert (GeometryOk) else $error("trisect_cache: geometry not supported (see the elaboration error)");
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      assert (!req_ready_o || req_valid_i) else $error("trisect_cache: ready without valid");
      assert (inflight <= (EntBits+1)'(Mshrs)) else $error("trisect_cache: more fills in flight than MSHRs");
      assert (!do_miss || !e_valid_q[alloc_ptr_q]) else $error("trisect_cache: fill entry still busy");
      assert (!(do_hit && wr_bank[bank])) else $error("trisect_cache: hit read meets a fill write");
      for (int unsigned e = 0; e < Entries; e++) begin
        if (usable_next[e]) assert (e_full_q[e] || (mem_rvalid_i && beat_ptr_q == EntBits'(e) &&
                                   32'(beat_cnt_q) == Beats - 1))
          else $error("trisect_cache: fill %0d usable before its data arrived", e);
        if (mdone_now[e]) assert (e_valid_q[e] && !e_mdone_q[e])
          else $error("trisect_cache: mem_rdone_i for fill %0d that is not waiting", e);
      end
      // Fills become usable in issue order.
      assert (usable_next == '0 || usable_next[done_ptr_q])
        else $error("trisect_cache: fill ready out of order");
      if (mem_rvalid_i) assert (e_valid_q[beat_ptr_q] && !e_full_q[beat_ptr_q])
        else $error("trisect_cache: line data with no fill waiting");
    end
  end
`endif

endmodule
