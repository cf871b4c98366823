// Traversal stack store of the ray tracing unit (docs/storage.md "Traversal stack"): one
// stack of Depth logical entries per thread, the top OnChip of them on chip, the rest in
// memory (short stack). An entry is {ref, ray mask, one tnear per ray}; its image, in memory
// and in the on-chip word, is bytes 0..3 ref, 4 + 4r.. tnear of ray r, then the P-bit mask
// (trisect_stack_pkg::used_bytes), padded in memory to entry_bytes (a power of two).
//
// Request port (valid / ready, the payload held until ready): push(tid, entry), pop(tid),
// clear(tid). A pop answers on rsp_* (no ready: the scheduler takes every response) with the
// top entry, or rsp_empty_o when the thread's stack is empty. A push onto a full on-chip part
// spills its bottom entry to memory (writer client of trisect_mem_port, posted); a pop that
// finds the on-chip part empty while entries are spilled refills up to OnChip of them with one
// aligned burst (reader client) and then answers. A push beyond Depth is dropped and sets
// error_o (sticky until error_clr_i).
//
// Timing (cycle n = the request's handshake), every figure a register stage of this file:
// * push: written in n + 1 (a pop in n + 1 reads it through the SRAM's write-first path);
// * pop with an on-chip entry, or of an empty stack: response in n + 1;
// * pop that refills: the line read is offered from n + 1 once every spill of the thread has
//   its B (lowest thread first, RefillsOut in flight); the burst's beats are written two
//   cycles after each arrives; the top is read in the cycle the last beat is written and
//   answered the cycle after: response = (cycle of the last beat, rd_done_i) + 3;
// * spill: the bottom is read in n, queued in n + 1, its command offered from n + 2, its
//   beats one cycle after the command is taken (one per cycle while wr_data_ready_i).
// Refused requests (req_ready_o low): any request of a thread whose refill is in progress;
// a push that writes while a refill beat arrived in n - 1 (the beat takes the write port in
// n + 1); a pop or a spilling push in the cycle the refill's top is read (the read port and
// the response slot); a spilling push while the spill queue is full.
// Hazard: a refill reads memory only when the thread's count of spills not yet acknowledged
// (accepted push, decremented with its wr_done_i, B order = command order) is zero.
module trisect_stack #(
  parameter int unsigned Threads    = 8,    // sim.threads; the top overrides these
  parameter int unsigned P          = 4,    // rays per packet, 1..64
  parameter int unsigned OnChip     = 4,    // sim.stack_entries, a power of two <= Depth
  parameter int unsigned Depth      = 64,   // traversal.stack_depth
  parameter int unsigned DataWidth  = 256,  // memory port beat
  parameter int unsigned AddrWidth  = 32,
  parameter int unsigned TagBits    = 4,    // travels from a pop to its response
  parameter int unsigned SpillQueue = 2,    // spilled entries waiting for the writer port
  parameter int unsigned SpillsOut  = 8,    // spill writes commanded, B not yet received
  parameter int unsigned RefillsOut = 4,    // refill bursts in flight
  localparam int unsigned TidBits   = (Threads > 1) ? $clog2(Threads) : 1,
  localparam int unsigned EntryBits = 32 + 33 * P,
  localparam int unsigned StrbWidth = DataWidth / 8
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  input  logic [AddrWidth-1:0] stack_base_i,   // aligned to the refill burst (refill_bytes)
  // requests
  input  logic                 req_valid_i,
  output logic                 req_ready_o,
  input  logic [1:0]           req_op_i,       // trisect_stack_pkg::stack_op_e
  input  logic [TidBits-1:0]   req_tid_i,
  input  logic [TagBits-1:0]   req_tag_i,
  input  logic [EntryBits-1:0] req_entry_i,    // push: {mask, tnear[P-1..0], ref}
  // pop responses
  output logic                 rsp_valid_o,
  output logic [TidBits-1:0]   rsp_tid_o,
  output logic [TagBits-1:0]   rsp_tag_o,
  output logic                 rsp_empty_o,
  output logic [EntryBits-1:0] rsp_entry_o,    // zero unless valid and not empty
  // refill: reader 0 of trisect_mem_port (RdLineBytes = refill_bytes)
  output logic                 rd_req_valid_o,
  input  logic                 rd_req_ready_i,
  output logic [AddrWidth-1:0] rd_req_addr_o,  // line address (byte address / refill bytes)
  input  logic                 rd_valid_i,
  input  logic [DataWidth-1:0] rd_data_i,
  input  logic                 rd_done_i,
  // spill: writer 0 of trisect_mem_port
  output logic                 wr_req_valid_o,
  input  logic                 wr_req_ready_i,
  output logic [AddrWidth-1:0] wr_req_addr_o,
  output logic [7:0]           wr_req_len_o,
  output logic                 wr_data_valid_o,
  input  logic                 wr_data_ready_i,
  output logic [DataWidth-1:0] wr_data_o,
  output logic [StrbWidth-1:0] wr_strb_o,
  input  logic                 wr_done_i,
  // status
  input  logic                 error_clr_i,
  output logic                 error_o,        // a push beyond Depth (sticky)
  output logic                 idle_o          // no refill, spill or write acknowledgement pending
);

  import trisect_stack_pkg::*;

  localparam int unsigned UB        = used_bytes(P);      // bytes of an entry
  localparam int unsigned SramWidth = 8 * UB;
  localparam int unsigned EB        = entry_bytes(P);     // bytes of an entry in memory
  localparam int unsigned BB        = StrbWidth;          // bytes of a beat
  localparam int unsigned EPB       = (EB < BB) ? BB / EB : 1;  // entries per beat
  localparam int unsigned BPE       = (EB > BB) ? EB / BB : 1;  // beats per entry
  localparam int unsigned NB        = (EPB < OnChip) ? EPB : OnChip;  // SRAM banks
  localparam int unsigned RE        = refill_entries(P, OnChip, DataWidth);
  localparam int unsigned RB        = RE * EB;            // refill burst bytes
  localparam int unsigned RBeats    = RB / BB;
  localparam int unsigned RPT       = OnChip / NB;        // rows per thread in each bank
  localparam int unsigned BankWords = (Threads * RPT < 2) ? 2 : Threads * RPT;
  localparam int unsigned RowBits   = $clog2(BankWords);
  localparam int unsigned BankBits  = (NB > 1) ? $clog2(NB) : 1;
  localparam int unsigned SpBits    = $clog2(Depth + 1);
  localparam int unsigned OcBits    = $clog2(OnChip + 1);
  localparam int unsigned ScBits    = $clog2(SpillQueue + SpillsOut + 1);
  localparam int unsigned ReBits    = $clog2(RE + 1);     // block index 0..RE
  localparam int unsigned BeatBits  = (RBeats > 1) ? $clog2(RBeats) : 1;
  localparam int unsigned SqBits    = (SpillQueue > 1) ? $clog2(SpillQueue) : 1;
  localparam int unsigned BfBits    = (SpillsOut > 1) ? $clog2(SpillsOut) : 1;
  localparam int unsigned RfBits    = (RefillsOut > 1) ? $clog2(RefillsOut) : 1;
  localparam int unsigned PartBits  = (BPE > 1) ? $clog2(BPE) : 1;
  localparam int unsigned ImgBits   = 8 * ((EB > BB) ? EB : BB);  // a spilled entry's beats
  localparam logic [AddrWidth-1:0] BeatMask = AddrWidth'(BB - 1);

  // ---------------------------------------------------------------- level -> bank, row
  // Level k of thread t: slot k mod OnChip, bank slot mod NB, row t * RPT + slot / NB
  // (consecutive levels in consecutive banks, so one beat's entries go to different banks).
  function automatic logic [BankBits-1:0] bank_of(input logic [SpBits-1:0] lvl);
    return (NB > 1) ? BankBits'(lvl % SpBits'(NB)) : '0;
  endfunction
  function automatic logic [RowBits-1:0] row_of(input logic [TidBits-1:0] tid, input logic [SpBits-1:0] lvl);
    return RowBits'(32'(tid) * RPT + (32'(lvl) % OnChip) / NB);
  endfunction
  // Global entry index t * Depth + k (the memory position in entries).
  function automatic logic [AddrWidth-1:0] gidx(input logic [TidBits-1:0] tid, input logic [SpBits-1:0] lvl);
    return AddrWidth'(32'(tid) * Depth) + AddrWidth'(lvl);
  endfunction

  // ---------------------------------------------------------------- per-thread state
  logic [Threads-1:0][SpBits-1:0]  sp_q;    // entries on the stack (on chip + spilled)
  logic [Threads-1:0][OcBits-1:0]  oc_q;    // of which on chip
  logic [Threads-1:0][ScBits-1:0]  spc_q;   // spills accepted and not yet acknowledged (B)
  logic [Threads-1:0]              busy_q;  // a refill pop not yet answered
  logic [Threads-1:0]              want_q;  // its line read not yet issued
  logic [Threads-1:0][TagBits-1:0] tag_q;   // its tag

  // ---------------------------------------------------------------- shared stages
  logic                 b1_valid_q, b1_last_q, b2_valid_q, b2_last_q;  // refill beat stages
  logic [DataWidth-1:0] b1_data_q, b2_data_q;
  logic [BeatBits-1:0]  b1_idx_q, b2_idx_q;
  logic [TidBits-1:0]   b1_tid_q, b2_tid_q;
  logic [SpBits-1:0]    b1_top_q, b2_top_q;
  logic [ReBits-1:0]    b1_lo_q, b1_hi_q, b2_lo_q, b2_hi_q;
  logic                 int_read;  // the refill's top is read this cycle

  assign int_read = b2_valid_q && b2_last_q;

  // Spill queue fill level (registers only: the entry read this cycle is written next cycle).
  logic [SqBits:0] sq_cnt_q;
  logic            spill_pend_q;
  logic            sq_full;
  assign sq_full = 32'(sq_cnt_q) + 32'(spill_pend_q) >= SpillQueue;

  // ---------------------------------------------------------------- request decode
  logic               tid_ok;
  logic [SpBits-1:0]  s_cur;
  logic [OcBits-1:0]  o_cur;
  logic               is_push, is_pop;
  logic               push_over, push_spill, push_wr, pop_empty, pop_hit, pop_refill;
  logic               accept;
  logic [AddrWidth-1:0] g_top_req;
  logic [ReBits-1:0]  hi_req;
  logic [OcBits-1:0]  n_req;  // entries the refill brings
  logic [Threads-1:0] full_t, spills_t;  // per thread: a push would overflow / would spill
  always_comb begin
    for (int unsigned t = 0; t < Threads; t++) begin
      full_t[t]   = 32'(sp_q[t]) == Depth;
      spills_t[t] = !full_t[t] && 32'(oc_q[t]) == OnChip;
    end
  end

  always_comb begin
    tid_ok = 32'(req_tid_i) < Threads;
    s_cur  = tid_ok ? sp_q[req_tid_i] : '0;
    o_cur  = tid_ok ? oc_q[req_tid_i] : '0;
    is_push  = req_op_i == OpPush;
    is_pop   = req_op_i == OpPop;
    // From per-thread flags selected by the thread (a 1-bit select after the compares, rather
    // than the compares after the pointers' select): the requester's thread comes late in the
    // cycle, and these decide req_ready_o.
    push_over  = is_push && tid_ok && full_t[req_tid_i];
    push_spill = is_push && tid_ok && spills_t[req_tid_i];
    push_wr    = is_push && !push_over;
    pop_empty  = is_pop && s_cur == '0;
    pop_hit    = is_pop && s_cur != '0 && o_cur != '0;
    pop_refill = is_pop && s_cur != '0 && o_cur == '0;
    // The refill's block holds the top spilled entry (global index g_top); it brings the
    // entries of this thread from the block's start up to the top, at most OnChip.
    g_top_req = gidx(req_tid_i, s_cur - 1'b1);
    hi_req    = ReBits'(32'(g_top_req) % RE) + 1'b1;
    n_req     = OcBits'(OnChip);
    if (32'(s_cur) < 32'(n_req)) n_req = OcBits'(s_cur);
    if (32'(hi_req) < 32'(n_req)) n_req = OcBits'(hi_req);

    req_ready_o = !(tid_ok && busy_q[req_tid_i]) &&
                  !(push_wr && b1_valid_q) &&
                  !((is_pop || push_spill) && int_read) &&
                  !(push_spill && sq_full);
  end
  assign accept = req_valid_i && req_ready_o && tid_ok;

  // ---------------------------------------------------------------- on-chip SRAM banks
  logic [NB-1:0]                a_req, b_req;
  logic [NB-1:0][RowBits-1:0]   a_addr, b_addr;
  logic [NB-1:0][SramWidth-1:0] a_wdata, b_rdata;
  logic [NB-1:0][UB-1:0]        a_wmask;

  // Push write register: the push accepted last cycle.
  logic                 pw_valid_q;
  logic [BankBits-1:0]  pw_bank_q;
  logic [RowBits-1:0]   pw_row_q;
  logic [EntryBits-1:0] pw_data_q;

  // Beat stage 2: which entries of the beat this thread wants, in which bank and row.
  logic [NB-1:0]                bw_en;
  logic [NB-1:0][RowBits-1:0]   bw_row;
  logic [NB-1:0][SramWidth-1:0] bw_data;
  logic [NB-1:0][UB-1:0]        bw_mask;
  always_comb begin
    logic [31:0]         i;
    logic [31:0]         part;
    logic [SpBits-1:0]   lvl;
    logic                want;
    bw_en   = '0;
    bw_row  = '0;
    bw_data = '0;
    bw_mask = '0;
    part = 32'(b2_idx_q) % BPE;
    for (int unsigned e = 0; e < EPB; e++) begin
      i    = (32'(b2_idx_q) / BPE) * EPB + e;
      want = b2_valid_q && i >= 32'(b2_lo_q) && i < 32'(b2_hi_q) && part * BB < UB;
      // level = top - (hi - 1 - i), modulo 2^SpBits (only its residue mod OnChip is used)
      lvl  = b2_top_q + SpBits'(i) + 1'b1 - SpBits'(b2_hi_q);
      for (int unsigned bk = 0; bk < NB; bk++) begin
        if (want && bank_of(lvl) == BankBits'(bk)) begin
          bw_en[bk]  = 1'b1;
          bw_row[bk] = row_of(b2_tid_q, lvl);
          // byte k of the entry is byte e * EB + k - part * BB of the beat
          for (int unsigned k = 0; k < UB; k++) begin
            for (int unsigned pp = 0; pp < BPE; pp++) begin
              if (part == pp && e * EB + k >= pp * BB && e * EB + k < pp * BB + BB) begin
                bw_mask[bk][k] = 1'b1;
                bw_data[bk][8*k +: 8] = b2_data_q[8*(e * EB + k - pp * BB) +: 8];
              end
            end
          end
        end
      end
    end
  end

  // Read port: the refill's top, else a pop's top, else a spilling push's bottom.
  logic                rd_any;
  logic [BankBits-1:0] rd_bank;
  logic [RowBits-1:0]  rd_row;
  always_comb begin
    rd_any  = 1'b0;
    rd_bank = '0;
    rd_row  = '0;
    if (int_read) begin
      rd_any  = 1'b1;
      rd_bank = bank_of(b2_top_q);
      rd_row  = row_of(b2_tid_q, b2_top_q);
    end else if (accept && pop_hit) begin
      rd_any  = 1'b1;
      rd_bank = bank_of(s_cur - 1'b1);
      rd_row  = row_of(req_tid_i, s_cur - 1'b1);
    end else if (accept && push_spill) begin
      rd_any  = 1'b1;
      rd_bank = bank_of(s_cur - SpBits'(OnChip));
      rd_row  = row_of(req_tid_i, s_cur - SpBits'(OnChip));
    end
  end

  for (genvar bk = 0; bk < NB; bk++) begin : gen_bank
    always_comb begin
      a_req[bk]   = bw_en[bk] || (pw_valid_q && pw_bank_q == BankBits'(bk));
      a_addr[bk]  = bw_en[bk] ? bw_row[bk] : pw_row_q;
      a_wdata[bk] = bw_en[bk] ? bw_data[bk] : SramWidth'(pw_data_q);
      a_wmask[bk] = bw_en[bk] ? bw_mask[bk] : '1;
      b_req[bk]   = rd_any && rd_bank == BankBits'(bk);
      b_addr[bk]  = rd_row;
    end
    logic [SramWidth-1:0] a_rdata_unused;
    trisect_sram #(
      .Words   (BankWords),
      .Width   (SramWidth),
      .Ports   (2),
      .ByteMask(1)
    ) u_sram (
      .clk_i,
      .a_req_i  (a_req[bk]),
      .a_we_i   (1'b1),
      .a_addr_i (a_addr[bk]),
      .a_wdata_i(a_wdata[bk]),
      .a_wmask_i(a_wmask[bk]),
      .a_rdata_o(a_rdata_unused),
      .b_req_i  (b_req[bk]),
      .b_addr_i (b_addr[bk]),
      .b_rdata_o(b_rdata[bk])
    );
    logic unused_a_rdata;
    assign unused_a_rdata = ^a_rdata_unused;
  end

  // The word read last cycle (defined only then).
  logic [BankBits-1:0]  rdb_bank_q;
  logic [SramWidth-1:0] rd_word;
  assign rd_word = b_rdata[rdb_bank_q];
  if (SramWidth > EntryBits) begin : gen_word_pad
    logic unused_pad;
    assign unused_pad = ^rd_word[SramWidth-1:EntryBits];
  end

  // ---------------------------------------------------------------- responses
  logic                 rsp_valid_q, rsp_empty_q;
  logic [TidBits-1:0]   rsp_tid_q;
  logic [TagBits-1:0]   rsp_tag_q;
  assign rsp_valid_o = rsp_valid_q;
  assign rsp_tid_o   = rsp_valid_q ? rsp_tid_q : '0;
  assign rsp_tag_o   = rsp_valid_q ? rsp_tag_q : '0;
  assign rsp_empty_o = rsp_valid_q && rsp_empty_q;
  assign rsp_entry_o = (rsp_valid_q && !rsp_empty_q) ? rd_word[EntryBits-1:0] : '0;

  // ---------------------------------------------------------------- refill issue
  logic [RefillsOut-1:0][TidBits-1:0] rf_tid_q;
  logic [RefillsOut-1:0][SpBits-1:0]  rf_top_q;
  logic [RefillsOut-1:0][ReBits-1:0]  rf_lo_q, rf_hi_q;
  logic [RfBits-1:0]                  rf_head_q, rf_tail_q;
  logic [RfBits:0]                    rf_cnt_q;
  logic [BeatBits-1:0]                rf_beat_q;

  function automatic logic [RfBits-1:0] rf_next(input logic [RfBits-1:0] p);
    return (32'(p) == RefillsOut - 1) ? '0 : p + 1'b1;
  endfunction

  logic                 iss_any, issue;
  logic [TidBits-1:0]   iss_tid;
  logic [AddrWidth-1:0] iss_g;
  logic [ReBits-1:0]    iss_hi, iss_lo;
  logic [SpBits-1:0]    iss_top;
  always_comb begin
    iss_any = 1'b0;
    iss_tid = '0;
    for (int t = Threads - 1; t >= 0; t--) begin
      if (want_q[t] && spc_q[t] == '0) begin
        iss_any = 1'b1;
        iss_tid = TidBits'(t);
      end
    end
    // After the pop: sp = top level, oc = entries brought - 1.
    iss_top = sp_q[iss_tid];
    iss_g   = gidx(iss_tid, iss_top);
    iss_hi  = ReBits'(32'(iss_g) % RE) + 1'b1;
    iss_lo  = iss_hi - ReBits'(oc_q[iss_tid]) - 1'b1;
    rd_req_valid_o = iss_any && 32'(rf_cnt_q) < RefillsOut;
    rd_req_addr_o  = rd_req_valid_o ? (stack_base_i >> $clog2(RB)) + (iss_g >> $clog2(RE)) : '0;
  end
  assign issue = rd_req_valid_o && rd_req_ready_i;

  // ---------------------------------------------------------------- spill queue and writer
  logic [SpillQueue-1:0][AddrWidth-1:0] sq_addr_q;
  logic [SpillQueue-1:0][TidBits-1:0]   sq_tid_q;
  logic [SpillQueue-1:0][EntryBits-1:0] sq_data_q;
  logic [SqBits-1:0]                    sq_head_q;
  logic [SqBits:0]                      sq_cmd_q;   // entries from the head already commanded
  logic [PartBits-1:0]                  sq_beat_q;  // next beat of the head entry
  logic [AddrWidth-1:0]                 spill_addr_q;
  logic [TidBits-1:0]                   spill_tid_q;
  logic [SpillsOut-1:0][TidBits-1:0]    bf_tid_q;   // commanded spills awaiting B, in order
  logic [BfBits-1:0]                    bf_head_q, bf_tail_q;
  logic [BfBits:0]                      bf_cnt_q;

  function automatic logic [SqBits-1:0] sq_at(input logic [SqBits-1:0] p, input logic [SqBits:0] off);
    logic [SqBits+1:0] q;
    q = (SqBits+2)'(p) + (SqBits+2)'(off);
    return (32'(q) >= SpillQueue) ? SqBits'(32'(q) - SpillQueue) : SqBits'(q);
  endfunction
  function automatic logic [BfBits-1:0] bf_next(input logic [BfBits-1:0] p);
    return (32'(p) == SpillsOut - 1) ? '0 : p + 1'b1;
  endfunction

  logic [SqBits-1:0]    sq_cmd_idx;
  logic                 cmd_take, data_take, data_last;
  logic [ImgBits-1:0]   head_img;
  logic [AddrWidth-1:0] head_addr;
  always_comb begin
    sq_cmd_idx     = sq_at(sq_head_q, sq_cmd_q);
    wr_req_valid_o = sq_cmd_q < sq_cnt_q && 32'(bf_cnt_q) < SpillsOut;
    wr_req_addr_o  = wr_req_valid_o ? (sq_addr_q[sq_cmd_idx] & ~BeatMask) : '0;
    wr_req_len_o   = 8'(BPE - 1);
    // The head entry's image, shifted to its byte offset in the beat when it is narrower.
    head_addr = sq_addr_q[sq_head_q];
    head_img  = ImgBits'(sq_data_q[sq_head_q]);
    if (EB < BB) head_img = head_img << (8 * (head_addr & BeatMask));
    wr_data_valid_o = sq_cmd_q != '0;
    wr_data_o = '0;
    wr_strb_o = '0;
    if (wr_data_valid_o) begin
      for (int unsigned pp = 0; pp < BPE; pp++) begin
        if (32'(sq_beat_q) == pp) wr_data_o = head_img[pp * DataWidth +: DataWidth];
      end
      for (int unsigned j = 0; j < BB; j++) begin
        if (EB < BB) wr_strb_o[j] = 32'(j) >= 32'(head_addr & BeatMask) && 32'(j) < 32'(head_addr & BeatMask) + UB;
        else wr_strb_o[j] = 32'(sq_beat_q) * BB + j < UB;
      end
    end
  end
  // Handshakes apart from the valids (no path from a ready back to a valid).
  assign cmd_take  = wr_req_valid_o && wr_req_ready_i;
  assign data_take = wr_data_valid_o && wr_data_ready_i;
  assign data_last = data_take && 32'(sq_beat_q) == BPE - 1;

  // ---------------------------------------------------------------- registers
  logic error_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      sp_q         <= '0;
      oc_q         <= '0;
      spc_q        <= '0;
      busy_q       <= '0;
      want_q       <= '0;
      b1_valid_q   <= 1'b0;
      b2_valid_q   <= 1'b0;
      pw_valid_q   <= 1'b0;
      rsp_valid_q  <= 1'b0;
      rf_head_q    <= '0;
      rf_tail_q    <= '0;
      rf_cnt_q     <= '0;
      rf_beat_q    <= '0;
      sq_head_q    <= '0;
      sq_cnt_q     <= '0;
      sq_cmd_q     <= '0;
      sq_beat_q    <= '0;
      spill_pend_q <= 1'b0;
      bf_head_q    <= '0;
      bf_tail_q    <= '0;
      bf_cnt_q     <= '0;
      error_q      <= 1'b0;
    end else begin
      // requests
      if (accept) begin
        unique case (req_op_i)
          OpPush: begin
            if (push_wr) begin
              sp_q[req_tid_i] <= s_cur + 1'b1;
              if (!push_spill) oc_q[req_tid_i] <= o_cur + 1'b1;
            end
          end
          OpPop: begin
            if (pop_hit) begin
              sp_q[req_tid_i] <= s_cur - 1'b1;
              oc_q[req_tid_i] <= o_cur - 1'b1;
            end else if (pop_refill) begin
              sp_q[req_tid_i]   <= s_cur - 1'b1;
              oc_q[req_tid_i]   <= n_req - 1'b1;
              busy_q[req_tid_i] <= 1'b1;
              want_q[req_tid_i] <= 1'b1;
            end
          end
          OpClear: begin
            sp_q[req_tid_i] <= '0;
            oc_q[req_tid_i] <= '0;
          end
          default: ;
        endcase
      end
      if (int_read) busy_q[b2_tid_q] <= 1'b0;
      if (issue) want_q[iss_tid] <= 1'b0;
      // outstanding spills per thread: + accepted spilling push, - its B
      for (int unsigned t = 0; t < Threads; t++) begin
        spc_q[t] <= spc_q[t] + ScBits'(accept && push_spill && req_tid_i == TidBits'(t))
                             - ScBits'(wr_done_i && bf_cnt_q != '0 && bf_tid_q[bf_head_q] == TidBits'(t));
      end
      if (accept && push_over) error_q <= 1'b1;
      else if (error_clr_i) error_q <= 1'b0;

      pw_valid_q  <= accept && push_wr;
      rsp_valid_q <= int_read || (accept && (pop_hit || pop_empty));

      // refill bursts in flight; beat stages
      if (issue) rf_tail_q <= rf_next(rf_tail_q);
      if (rd_valid_i && rd_done_i) rf_head_q <= rf_next(rf_head_q);
      rf_cnt_q <= rf_cnt_q + (RfBits+1)'(issue) - (RfBits+1)'(rd_valid_i && rd_done_i);
      if (rd_valid_i) rf_beat_q <= rd_done_i ? '0 : rf_beat_q + 1'b1;
      b1_valid_q <= rd_valid_i;
      b2_valid_q <= b1_valid_q;

      // spill queue
      spill_pend_q <= accept && push_spill;
      sq_cnt_q  <= sq_cnt_q + (SqBits+1)'(spill_pend_q) - (SqBits+1)'(data_last);
      sq_cmd_q  <= sq_cmd_q + (SqBits+1)'(cmd_take) - (SqBits+1)'(data_last);
      if (data_last) begin
        sq_head_q <= sq_at(sq_head_q, (SqBits+1)'(1));
        sq_beat_q <= '0;
      end else if (data_take) begin
        sq_beat_q <= sq_beat_q + 1'b1;
      end
      if (cmd_take) bf_tail_q <= bf_next(bf_tail_q);
      if (wr_done_i && bf_cnt_q != '0) bf_head_q <= bf_next(bf_head_q);
      bf_cnt_q <= bf_cnt_q + (BfBits+1)'(cmd_take) - (BfBits+1)'(wr_done_i && bf_cnt_q != '0);
    end
  end

  // Payload registers (no reset: each is read only under a reset valid).
  always_ff @(posedge clk_i) begin
    if (accept && pop_refill) tag_q[req_tid_i] <= req_tag_i;
    if (accept) begin
      pw_bank_q <= bank_of(s_cur);
      pw_row_q  <= row_of(req_tid_i, s_cur);
      pw_data_q <= req_entry_i;
    end
    if (rd_any) rdb_bank_q <= rd_bank;
    rsp_tid_q   <= int_read ? b2_tid_q : req_tid_i;
    rsp_tag_q   <= int_read ? tag_q[b2_tid_q] : req_tag_i;
    rsp_empty_q <= !int_read && pop_empty;
    if (issue) begin
      rf_tid_q[rf_tail_q] <= iss_tid;
      rf_top_q[rf_tail_q] <= iss_top;
      rf_lo_q[rf_tail_q]  <= iss_lo;
      rf_hi_q[rf_tail_q]  <= iss_hi;
    end
    if (rd_valid_i) begin
      b1_data_q <= rd_data_i;
      b1_idx_q  <= rf_beat_q;
      b1_last_q <= rd_done_i;
      b1_tid_q  <= rf_tid_q[rf_head_q];
      b1_top_q  <= rf_top_q[rf_head_q];
      b1_lo_q   <= rf_lo_q[rf_head_q];
      b1_hi_q   <= rf_hi_q[rf_head_q];
    end
    if (b1_valid_q) begin
      b2_data_q <= b1_data_q;
      b2_idx_q  <= b1_idx_q;
      b2_last_q <= b1_last_q;
      b2_tid_q  <= b1_tid_q;
      b2_top_q  <= b1_top_q;
      b2_lo_q   <= b1_lo_q;
      b2_hi_q   <= b1_hi_q;
    end
    if (accept && push_spill) begin
      spill_addr_q <= stack_base_i + gidx(req_tid_i, s_cur - SpBits'(OnChip)) * AddrWidth'(EB);
      spill_tid_q  <= req_tid_i;
    end
    if (spill_pend_q) begin
      sq_addr_q[sq_at(sq_head_q, sq_cnt_q)] <= spill_addr_q;
      sq_tid_q[sq_at(sq_head_q, sq_cnt_q)]  <= spill_tid_q;
      sq_data_q[sq_at(sq_head_q, sq_cnt_q)] <= rd_word[EntryBits-1:0];
    end
    if (cmd_take) bf_tid_q[bf_tail_q] <= sq_tid_q[sq_cmd_idx];
  end

  assign error_o = error_q;
  assign idle_o  = busy_q == '0 && rf_cnt_q == '0 && !b1_valid_q && !b2_valid_q &&
                   sq_cnt_q == '0 && !spill_pend_q && bf_cnt_q == '0;

`ifndef SYNTHESIS
  initial begin
    assert (Threads >= 1 && P >= 1 && P <= 64) else $error("trisect_stack: Threads >= 1, P in 1..64");
    assert (OnChip >= 1 && OnChip <= Depth && 2 ** $clog2(OnChip) == OnChip)
      else $error("trisect_stack: OnChip must be a power of two <= Depth");
    assert (DataWidth >= 32 && DataWidth <= 1024 && 2 ** $clog2(DataWidth) == DataWidth)
      else $error("trisect_stack: DataWidth a power of two, 32..1024");
    assert (BPE <= 256 && RBeats <= 256 && RB <= 4096 && RE >= 1)
      else $error("trisect_stack: an entry or refill burst longer than 256 beats or 4 KB");
    assert (SpillQueue >= 1 && SpillsOut >= 1 && RefillsOut >= 1 && TagBits >= 1)
      else $error("trisect_stack: queue depths and TagBits >= 1");
    assert (AddrWidth <= 32) else $error("trisect_stack: AddrWidth <= 32");
  end

  // Previous cycle's request, for the hold rule.
  logic                 req_wait_q;
  logic [1:0]           req_op_prev_q;
  logic [TidBits-1:0]   req_tid_prev_q;
  logic [TagBits-1:0]   req_tag_prev_q;
  logic [EntryBits-1:0] req_entry_prev_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) req_wait_q <= 1'b0;
    else req_wait_q <= req_valid_i && !req_ready_o;
    req_op_prev_q    <= req_op_i;
    req_tid_prev_q   <= req_tid_i;
    req_tag_prev_q   <= req_tag_i;
    req_entry_prev_q <= req_entry_i;
  end

  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      if (req_wait_q) assert (req_valid_i && req_op_i == req_op_prev_q && req_tid_i == req_tid_prev_q &&
                              req_tag_i == req_tag_prev_q && req_entry_i == req_entry_prev_q)
        else $error("trisect_stack: request dropped or changed before req_ready_o");
      if (req_valid_i) assert (tid_ok && req_op_i != 2'd3)
        else $error("trisect_stack: request with thread %0d >= Threads or op 3", req_tid_i);
      // one writer per bank per cycle: a push never meets a refill beat
      for (int unsigned bk = 0; bk < NB; bk++) begin
        assert (!(bw_en[bk] && pw_valid_q && pw_bank_q == BankBits'(bk)))
          else $error("trisect_stack: refill beat and push write the same bank");
      end
      if (rd_valid_i) assert (rf_cnt_q != '0) else $error("trisect_stack: refill beat with no refill in flight");
      if (rd_valid_i && rd_done_i) assert (32'(rf_beat_q) == RBeats - 1)
        else $error("trisect_stack: refill burst of %0d beats, expected %0d", rf_beat_q + 1, RBeats);
      if (wr_done_i) assert (bf_cnt_q != '0) else $error("trisect_stack: wr_done_i with no spill outstanding");
      assert (32'(sq_cnt_q) + 32'(spill_pend_q) <= SpillQueue) else $error("trisect_stack: spill queue overflow");
      assert ((stack_base_i & AddrWidth'(RB - 1)) == '0)
        else $error("trisect_stack: stack_base_i not aligned to the refill burst (%0d bytes)", RB);
      for (int unsigned t = 0; t < Threads; t++) begin
        assert (32'(oc_q[t]) <= 32'(sp_q[t]) && 32'(sp_q[t]) + 1 <= Depth + 1 && 32'(oc_q[t]) + 1 <= OnChip + 1)
          else $error("trisect_stack: thread %0d counters out of range", t);
        assert (spc_q[t] != '1) else $error("trisect_stack: thread %0d spill counter full", t);
      end
    end
  end
`endif

endmodule
