// FIFO of thread ids for the thread scheduler (trisect_sched): capacity Threads, because a
// thread waits in one queue at most. Several threads may enter in one cycle (push_i is a
// mask, bit t = thread t enters); they enter in thread order, as the simulator's wake-up
// queue orders the events of one cycle (cpp/sim/sim.cpp: (cycle, unit, thread)). One pop per
// cycle (the head). The head reads 0 while the queue is empty. The head comes from a register
// (a copy of the head entry), so the requests it selects start at a flip-flop.
module trisect_tid_queue #(
  parameter int unsigned Threads = 8,
  localparam int unsigned TidBits = (Threads > 1) ? $clog2(Threads) : 1
) (
  input  logic               clk_i,
  input  logic               rst_ni,
  input  logic [Threads-1:0] push_i,
  input  logic               pop_i,    // ignored while empty
  output logic               valid_o,
  output logic [TidBits-1:0] head_o
);

  // A ring of 2^TidBits >= Threads slots; the count has one bit more.
  localparam int unsigned Slots = 1 << TidBits;

  logic [Slots-1:0][TidBits-1:0] buf_q;
  logic [TidBits-1:0]            head_q, tail_q;
  logic [TidBits-1:0]            head_val_q, head_val_d;  // buf_q[head_q] while not empty, else 0
  logic [TidBits:0]              count_q, pushes;
  logic [Threads-1:0][TidBits:0] rank;  // entering threads below t
  logic                          pop;

  // rank[t]: the entering threads below t, as a prefix count over the mask (log depth; a running
  // sum would chain Threads adders).
  always_comb begin
    logic [Threads-1:0][TidBits:0] incl;  // entering threads up to and including t
    for (int unsigned t = 0; t < Threads; t++) incl[t] = (TidBits+1)'(push_i[t]);
    for (int unsigned step = 1; step < Threads; step *= 2) begin
      for (int t = int'(Threads) - 1; t >= int'(step); t--) incl[t] = incl[t] + incl[t - int'(step)];
    end
    for (int unsigned t = 0; t < Threads; t++) rank[t] = incl[t] - (TidBits+1)'(push_i[t]);
    pushes = incl[Threads-1];
  end

  assign valid_o = count_q != '0;
  assign pop     = pop_i && valid_o;
  assign head_o  = head_val_q;

  // The next head: the old entry after the head (pop) or the head itself while old entries
  // remain, else the lowest entering thread (the first in thread order), else none.
  logic [TidBits-1:0] head_nx;  // wraps at 2^TidBits
  assign head_nx = head_q + 1'b1;
  always_comb begin
    head_val_d = '0;
    if (count_q > (TidBits+1)'(pop)) begin
      head_val_d = pop ? buf_q[head_nx] : head_val_q;
    end else begin
      for (int t = int'(Threads) - 1; t >= 0; t--) if (push_i[t]) head_val_d = TidBits'(t);
    end
  end

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      head_q     <= '0;
      tail_q     <= '0;
      count_q    <= '0;
      head_val_q <= '0;
    end else begin
      head_val_q <= head_val_d;
      if (pop) head_q <= head_nx;
      tail_q  <= tail_q + TidBits'(pushes);
      count_q <= count_q + pushes - (TidBits+1)'(pop);
    end
  end

  // The entries written this cycle, assembled with blocking assignments (several writes at
  // computed indices: one non-blocking write per entry in a loop is what simulators may merge).
  logic [Slots-1:0][TidBits-1:0] buf_d;
  // Each slot takes the one entering thread whose place it is (at most one: the places of one
  // cycle are distinct), selected in parallel rather than by a chain of Threads writes.
  always_comb begin
    logic [TidBits-1:0] slot;  // the index wraps at 2^TidBits: computed at that width
    logic [Slots-1:0]   taken;
    logic [Slots-1:0][TidBits-1:0] tid;
    taken = '0;
    tid   = '0;
    for (int unsigned t = 0; t < Threads; t++) begin
      slot = tail_q + TidBits'(rank[t]);
      for (int unsigned k = 0; k < Slots; k++) begin
        if (push_i[t] && slot == TidBits'(k)) begin
          taken[k] = 1'b1;
          tid[k]   = tid[k] | TidBits'(t);
        end
      end
    end
    for (int unsigned k = 0; k < Slots; k++) buf_d[k] = taken[k] ? tid[k] : buf_q[k];
  end
  always_ff @(posedge clk_i) begin
    buf_q <= buf_d;
  end

`ifndef SYNTHESIS
  // Which threads are in the queue: a thread enters at most once (it waits in one queue at
  // most), the count never exceeds Threads, a pop finds something.
  logic [Threads-1:0] member_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      member_q <= '0;
    end else begin
      member_q <= (member_q & ~(pop ? Threads'(1) << head_o : '0)) | push_i;
    end
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      assert ((push_i & member_q & ~(pop ? Threads'(1) << head_o : '0)) == '0)
        else $error("trisect_tid_queue: a thread enters a queue it is already in");
      assert (32'(count_q) + 32'(pushes) - 32'(pop) <= Threads)
        else $error("trisect_tid_queue: overflow");
      assert (!pop_i || valid_o) else $error("trisect_tid_queue: pop of an empty queue");
      assert (32'(count_q) == 32'($countones(member_q)))
        else $error("trisect_tid_queue: count and members disagree");
      assert (!valid_o || member_q[head_o]) else $error("trisect_tid_queue: head not a member");
      assert (head_o == (valid_o ? buf_q[head_q] : '0)) else $error("trisect_tid_queue: head register != head entry");
    end
  end
`endif

endmodule
