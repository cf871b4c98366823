// The unit's result writer (docs/memory.md "Result writer", docs/unit.md "Memory image and
// result record"): takes the hit records of finished rays and writes each as 16 bytes
// {t, u, v, prim} (word 0 = t, little-endian) at result_base + 16 * pixel, through a
// burst-write client of trisect_mem_port (writer 1 of the unit).
//
// Coalescing. Every burst is one beat (AxLEN = 0) of DataWidth / 8 bytes, with WSTRB set on
// the records it carries. A record is held in the pending beat register while the next
// record may fall into the same beat (Slots = DataWidth / 128 records per beat): a record of
// the same beat is merged into it (its 16 strobes added), a record of another beat pushes the
// pending beat to the beat queue first. The pending beat is also pushed when it is full and
// in the cycle after the frame's last record (when no record can follow). Only consecutive
// records are merged; with DataWidth = 128 every record is its own beat.
//
// Timing (docs/memory.md): a record is taken in a cycle with rec_ready_o (from registers:
// a frame is running, records are missing, and the beat queue has a free entry); a beat
// pushed in cycle p is in the queue from p + 1; commands go out in queue order, one per
// cycle, while fewer than MaxBursts bursts are outstanding (command taken, B not received);
// the data of the oldest commanded beat is offered from the cycle after its command. done_o
// rises in the cycle after the B of the frame's last burst (two cycles after start_i for a
// frame of no records).
//
// Frame: start_i (with !busy_o) latches result_base_i and frame_records_i and clears the
// counters, done_o and error_o. A base that is not a multiple of 16 sets error_o (until the
// next start_i or clear_i): then no write is issued and every record offered is taken and
// dropped. clear_i aborts: the pending beat and the beats not yet commanded are dropped, the
// commanded ones still hand their data (the port waits for it) and their B responses are
// still counted, so the port is left consistent.
module trisect_result_wr #(
  parameter int unsigned DataWidth  = 256,
  parameter int unsigned AddrWidth  = 32,
  parameter int unsigned PixelBits  = 28,  // pixel index y * width + x: 16384 x 16384
  parameter int unsigned MaxBursts  = 8,   // outstanding bursts (command taken, B not yet)
  parameter int unsigned QueueDepth = 4,   // beats pushed, data not yet taken by the port
  parameter int unsigned CntWidth   = 64,  // performance counters
  localparam int unsigned StrbWidth = DataWidth / 8,
  localparam int unsigned Slots     = DataWidth / 128,             // records per beat
  localparam int unsigned SlotBits  = (Slots > 1) ? $clog2(Slots) : 1,
  localparam int unsigned SlotCnt   = $clog2(Slots + 1),           // 0..Slots
  localparam int unsigned ByteCnt   = $clog2(StrbWidth + 1)        // 0..StrbWidth
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  // frame control (the control block)
  input  logic                 start_i,          // with !busy_o: a frame starts
  input  logic                 clear_i,          // abort the frame (soft reset)
  input  logic [AddrWidth-1:0] result_base_i,    // byte address, a multiple of 16
  input  logic [PixelBits:0]   frame_records_i,  // records of the frame (width * height)
  output logic                 busy_o,           // a frame is running
  output logic                 done_o,           // every record written and acknowledged
  output logic                 error_o,          // the frame's base was misaligned
  output logic                 idle_o,           // nothing pending, queued or outstanding
  // hit records, in the order rays finish
  input  logic                 rec_valid_i,
  output logic                 rec_ready_o,
  input  logic [PixelBits-1:0] rec_pixel_i,
  input  logic [31:0]          rec_t_i,
  input  logic [31:0]          rec_u_i,
  input  logic [31:0]          rec_v_i,
  input  logic [31:0]          rec_prim_i,       // 0xffffffff: a miss
  // burst-write client of trisect_mem_port
  output logic                 wr_req_valid_o,
  input  logic                 wr_req_ready_i,
  output logic [AddrWidth-1:0] wr_req_addr_o,
  output logic [7:0]           wr_req_len_o,
  output logic                 wr_data_valid_o,
  input  logic                 wr_data_ready_i,
  output logic [DataWidth-1:0] wr_data_o,
  output logic [StrbWidth-1:0] wr_strb_o,
  input  logic                 wr_done_i,
  // performance counters (cleared by start_i and clear_i), counted when the port takes a
  // beat; inc_*: this cycle's increment (the control block's cnt_inc_i)
  output logic [CntWidth-1:0]  cnt_records_o,
  output logic [CntWidth-1:0]  cnt_hits_o,
  output logic [CntWidth-1:0]  cnt_beats_o,
  output logic [CntWidth-1:0]  cnt_bytes_o,
  output logic [SlotCnt-1:0]   inc_records_o,
  output logic [SlotCnt-1:0]   inc_hits_o,
  output logic [ByteCnt-1:0]   inc_bytes_o
);

  localparam int unsigned OffBits  = $clog2(StrbWidth);
  localparam int unsigned BeatBits = AddrWidth - OffBits;
  localparam int unsigned QBits    = (QueueDepth > 1) ? $clog2(QueueDepth) : 1;
  localparam int unsigned OutBits  = $clog2(MaxBursts + 1);
  localparam logic [31:0] NoPrim   = 32'hffff_ffff;

  typedef struct packed {
    logic [BeatBits-1:0]  beat;  // byte address / beat bytes
    logic [DataWidth-1:0] data;
    logic [Slots-1:0]     mask;  // records present (16 strobes each)
    logic [Slots-1:0]     hits;  // of them, hits
  } beat_t;

  // ---------------------------------------------------------------- state
  logic                 active_q, done_q, error_q;
  logic [AddrWidth-1:0] base_q;
  logic [PixelBits:0]   expect_q, taken_q;   // records of the frame, records taken
  logic                 pend_valid_q;
  beat_t                pend_q;
  beat_t                q_q [QueueDepth];
  logic [QBits-1:0]     q_head_q;
  logic [QBits:0]       q_count_q;           // beats in the queue
  logic [QBits:0]       q_cmd_q;             // of them (from the head), commanded
  logic [OutBits-1:0]   out_q;               // bursts commanded, B not yet received
  logic [CntWidth-1:0]  cnt_rec_q, cnt_hit_q, cnt_beat_q, cnt_byte_q;

  function automatic logic [QBits-1:0] q_wrap(input logic [QBits:0] i);
    return (i >= (QBits+1)'(QueueDepth)) ? QBits'(i - (QBits+1)'(QueueDepth)) : QBits'(i);
  endfunction

  function automatic logic [SlotCnt-1:0] ones(input logic [Slots-1:0] m);
    logic [SlotCnt-1:0] n;
    n = '0;
    for (int unsigned s = 0; s < Slots; s++) n = n + SlotCnt'(m[s]);
    return n;
  endfunction

  // ---------------------------------------------------------------- input and merging
  logic                 all_taken, rec_fire, drop;
  logic [AddrWidth-1:0] rec_addr;
  logic [BeatBits-1:0]  rec_beat;
  logic [SlotBits-1:0]  rec_slot;
  logic [127:0]         rec_word;
  assign all_taken   = taken_q == expect_q;
  assign drop        = error_q;  // misaligned base: take and drop
  assign rec_ready_o = drop || (active_q && !all_taken && 32'(q_count_q) < QueueDepth);
  assign rec_fire    = rec_valid_i && rec_ready_o;
  assign rec_addr    = base_q + AddrWidth'({rec_pixel_i, 4'b0000});
  assign rec_beat    = rec_addr[AddrWidth-1:OffBits];
  assign rec_slot    = SlotBits'(rec_addr >> 4) & SlotBits'(Slots - 1);
  assign rec_word    = {rec_prim_i, rec_v_i, rec_u_i, rec_t_i};

  // The record's beat: merged into the pending one when it is the same beat.
  logic  same;
  beat_t merged;
  always_comb begin
    same   = pend_valid_q && pend_q.beat == rec_beat;
    merged = same ? pend_q : '{beat: rec_beat, default: '0};
    merged.data[128 * 32'(rec_slot) +: 128] = rec_word;
    merged.mask[rec_slot] = 1'b1;
    merged.hits[rec_slot] = rec_prim_i != NoPrim;
  end

  // At most one beat enters the queue per cycle: a full merged beat, the pending beat when a
  // record of another beat comes, or the pending beat after the frame's last record.
  logic  push, pend_valid_d, flush_end;
  beat_t push_beat, pend_d;
  assign flush_end = pend_valid_q && active_q && all_taken && 32'(q_count_q) < QueueDepth;
  always_comb begin
    push         = 1'b0;
    push_beat    = pend_q;
    pend_valid_d = pend_valid_q;
    pend_d       = pend_q;
    if (rec_fire && !drop) begin
      if (pend_valid_q && !same) begin
        push         = 1'b1;        // the old beat; the record starts a new one
        pend_valid_d = 1'b1;        // (Slots > 1 here: a lone record never fills a beat)
        pend_d       = merged;
      end else if (&merged.mask) begin
        push         = 1'b1;
        push_beat    = merged;
        pend_valid_d = 1'b0;
      end else begin
        pend_valid_d = 1'b1;
        pend_d       = merged;
      end
    end else if (flush_end) begin
      push         = 1'b1;
      pend_valid_d = 1'b0;
    end
    if (clear_i) pend_valid_d = 1'b0;
  end

  // ---------------------------------------------------------------- queue, command, data
  logic      cmd_fire, data_fire;
  logic [QBits-1:0] cmd_idx;
  beat_t     head;
  logic [BeatBits-1:0] cmd_beat;
  assign cmd_idx   = q_wrap((QBits+1)'(q_head_q) + q_cmd_q);
  assign head      = q_q[q_head_q];
  assign cmd_beat  = q_q[cmd_idx].beat;

  // Command of the first beat not yet commanded, while the outstanding bursts have room;
  // data of the head beat once its command is taken (the port takes it only then).
  assign wr_req_valid_o  = q_count_q != q_cmd_q && 32'(out_q) < MaxBursts;
  assign wr_req_addr_o   = wr_req_valid_o ? {cmd_beat, OffBits'(0)} : '0;
  assign wr_req_len_o    = 8'd0;
  assign wr_data_valid_o = q_cmd_q != '0;
  always_comb begin
    wr_data_o = '0;
    wr_strb_o = '0;
    if (wr_data_valid_o) begin
      wr_data_o = head.data;
      for (int unsigned s = 0; s < Slots; s++) wr_strb_o[16 * s +: 16] = {16{head.mask[s]}};
    end
  end
  assign cmd_fire  = wr_req_valid_o && wr_req_ready_i;
  assign data_fire = wr_data_valid_o && wr_data_ready_i;

  logic [QBits:0] q_count_d, q_cmd_d;
  always_comb begin
    q_cmd_d   = q_cmd_q + (QBits+1)'(cmd_fire) - (QBits+1)'(data_fire);
    q_count_d = q_count_q + (QBits+1)'(push) - (QBits+1)'(data_fire);
    if (clear_i) q_count_d = q_cmd_d;  // beats not yet commanded are dropped
  end

  // ---------------------------------------------------------------- counters
  assign inc_records_o = data_fire ? ones(head.mask) : '0;
  assign inc_hits_o    = data_fire ? ones(head.hits) : '0;
  assign inc_bytes_o   = ByteCnt'({inc_records_o, 4'b0000});

  // ---------------------------------------------------------------- frame
  logic                 start, bad_base;
  logic [OutBits-1:0]   out_d;
  logic [PixelBits:0]   taken_d;
  logic                 frame_end;
  assign start     = start_i && !active_q && !clear_i;
  assign bad_base  = result_base_i[3:0] != 4'd0;
  assign out_d     = out_q + OutBits'(cmd_fire) - OutBits'(wr_done_i && out_q != '0);
  assign taken_d   = taken_q + (PixelBits+1)'(rec_fire && !drop);
  // Done in the cycle after the last B: every record taken, nothing pending, queued or
  // outstanding after this cycle.
  assign frame_end = active_q && taken_d == expect_q && !pend_valid_d && q_count_d == '0 && out_d == '0;

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      active_q     <= 1'b0;
      done_q       <= 1'b0;
      error_q      <= 1'b0;
      base_q       <= '0;
      expect_q     <= '0;
      taken_q      <= '0;
      pend_valid_q <= 1'b0;
      q_head_q     <= '0;
      q_count_q    <= '0;
      q_cmd_q      <= '0;
      out_q        <= '0;
      cnt_rec_q    <= '0;
      cnt_hit_q    <= '0;
      cnt_beat_q   <= '0;
      cnt_byte_q   <= '0;
    end else begin
      pend_valid_q <= pend_valid_d;
      if (data_fire) q_head_q <= q_wrap((QBits+1)'(q_head_q) + 1'b1);
      q_count_q <= q_count_d;
      q_cmd_q   <= q_cmd_d;
      out_q     <= out_d;
      if (clear_i || start) begin
        cnt_rec_q  <= '0;
        cnt_hit_q  <= '0;
        cnt_beat_q <= '0;
        cnt_byte_q <= '0;
      end else if (data_fire) begin
        cnt_rec_q  <= cnt_rec_q + CntWidth'(inc_records_o);
        cnt_hit_q  <= cnt_hit_q + CntWidth'(inc_hits_o);
        cnt_beat_q <= cnt_beat_q + 1'b1;
        cnt_byte_q <= cnt_byte_q + CntWidth'(inc_bytes_o);
      end
      if (clear_i) begin
        active_q <= 1'b0;
        done_q   <= 1'b0;
        error_q  <= 1'b0;
      end else if (start) begin
        active_q <= !bad_base;
        done_q   <= 1'b0;
        error_q  <= bad_base;
        base_q   <= result_base_i;
        expect_q <= frame_records_i;
        taken_q  <= '0;
      end else begin
        taken_q <= taken_d;
        if (frame_end) begin
          active_q <= 1'b0;
          done_q   <= 1'b1;
        end
      end
    end
  end
  always_ff @(posedge clk_i) begin
    pend_q <= pend_d;
    if (push) q_q[q_wrap((QBits+1)'(q_head_q) + q_count_q)] <= push_beat;
  end

  assign busy_o        = active_q;
  assign done_o        = done_q;
  assign error_o       = error_q;
  assign idle_o        = !pend_valid_q && q_count_q == '0 && out_q == '0;
  assign cnt_records_o = cnt_rec_q;
  assign cnt_hits_o    = cnt_hit_q;
  assign cnt_beats_o   = cnt_beat_q;
  assign cnt_bytes_o   = cnt_byte_q;

  logic unused_addr;
  assign unused_addr = ^{rec_addr[3:0], head.beat};  // zero: the base is a multiple of 16

`ifndef SYNTHESIS
  initial begin
    assert (DataWidth >= 128 && 2 ** $clog2(DataWidth) == DataWidth && DataWidth <= 1024)
      else $error("trisect_result_wr: DataWidth must be a power of two, 128 to 1024");
    assert (MaxBursts >= 1 && QueueDepth >= 1 && PixelBits >= 1 && AddrWidth > OffBits)
      else $error("trisect_result_wr: MaxBursts, QueueDepth, PixelBits must be >= 1");
  end

  // Previous cycle's handshake state: a valid without ready must stay, payload unchanged
  // (except across clear_i, which withdraws the beats not yet commanded).
  logic                 req_wait_q, data_wait_q, rec_wait_q;
  logic [AddrWidth-1:0] req_addr_prev_q;
  logic [DataWidth-1:0] data_prev_q;
  logic [StrbWidth-1:0] strb_prev_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      req_wait_q  <= 1'b0;
      data_wait_q <= 1'b0;
      rec_wait_q  <= 1'b0;
    end else begin
      req_wait_q  <= wr_req_valid_o && !wr_req_ready_i && !clear_i;
      data_wait_q <= wr_data_valid_o && !wr_data_ready_i;
      rec_wait_q  <= rec_valid_i && !rec_ready_o;
    end
    req_addr_prev_q <= wr_req_addr_o;
    data_prev_q     <= wr_data_o;
    strb_prev_q     <= wr_strb_o;
  end

  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      if (req_wait_q) assert (wr_req_valid_o && wr_req_addr_o == req_addr_prev_q)
        else $error("trisect_result_wr: command dropped or changed before ready");
      if (data_wait_q) assert (wr_data_valid_o && wr_data_o == data_prev_q && wr_strb_o == strb_prev_q)
        else $error("trisect_result_wr: data dropped or changed before ready");
      if (rec_wait_q) assert (rec_valid_i)
        else $error("trisect_result_wr: record withdrawn before rec_ready_o");
      assert (!(start_i && active_q && !clear_i))
        else $error("trisect_result_wr: start_i while a frame runs (ignored)");
      assert (32'(q_count_q) <= QueueDepth && q_cmd_q <= q_count_q)
        else $error("trisect_result_wr: queue count out of range");
      assert (!wr_done_i || out_q != '0)
        else $error("trisect_result_wr: wr_done_i with no burst outstanding");
      // The port asks for data only of a commanded burst, which is then at the head.
      assert (!wr_data_ready_i || wr_data_valid_o)
        else $error("trisect_result_wr: the port asks for data of a burst not commanded");
      // The record's address is inside the address space (no wrap past 2^AddrWidth).
      if (rec_fire && !drop)
        assert ((33 + PixelBits)'(base_q) + (33 + PixelBits)'({rec_pixel_i, 4'b0000}) <
                (33 + PixelBits)'(1) << AddrWidth)
          else $error("trisect_result_wr: record address wraps past 2^AddrWidth");
    end
  end
`endif

endmodule
