// FIFO of thread ids for the thread scheduler (trisect_sched): capacity Threads, because a
// thread waits in one queue at most. Several threads may enter in one cycle (push_i is a
// mask, bit t = thread t enters); they enter in thread order, as the simulator's wake-up
// queue orders the events of one cycle (cpp/sim/sim.cpp: (cycle, unit, thread)). One pop per
// cycle (the head). The head reads 0 while the queue is empty.
//
// Kept as membership bits and an age matrix (older_q[t][u]: member u entered before member t)
// rather than a ring of ids: an entering thread's row is its pushes' 2:1 select, with no
// prefix count of the mask, no place adder and no slot decoder after push_i, which comes late
// in the scheduler's cycle (a visit result through the stack's ready). The head is a register
// (computed from the next membership and ages), so the requests it selects start at a
// flip-flop.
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

  logic [Threads-1:0]              member_q, member_d;
  logic [Threads-1:0][Threads-1:0] older_q, older_d;
  logic [TidBits-1:0]              head_q, head_d;
  logic                            valid_q, valid_d;
  logic                            pop;

  assign valid_o = valid_q;
  assign head_o  = head_q;
  assign pop     = pop_i && valid_q;

  always_comb begin
    member_d = member_q;
    if (pop) member_d[head_q] = 1'b0;
    member_d = member_d | push_i;
    for (int unsigned t = 0; t < Threads; t++) begin
      for (int unsigned u = 0; u < Threads; u++) begin
        if (push_i[t]) begin
          // everyone already waiting is older; of this cycle's entries, the lower threads
          older_d[t][u] = push_i[u] ? (u < t) : member_q[u] && !(pop && head_q == TidBits'(u));
        end else begin
          // an entering thread is younger than every waiting one
          older_d[t][u] = push_i[u] ? 1'b0 : older_q[t][u];
        end
      end
    end
  end

  // The next head: the member with no older member (exactly one while the queue is not empty).
  always_comb begin
    valid_d = member_d != '0;
    head_d  = '0;
    for (int unsigned t = 0; t < Threads; t++) begin
      if (member_d[t] && (older_d[t] & member_d) == '0) head_d = head_d | TidBits'(t);
    end
  end

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      member_q <= '0;
      older_q  <= '0;
      head_q   <= '0;
      valid_q  <= 1'b0;
    end else begin
      member_q <= member_d;
      older_q  <= older_d;
      head_q   <= head_d;
      valid_q  <= valid_d;
    end
  end

`ifndef SYNTHESIS
  // Reference: the queue as a list of ids, pushed one by one in thread order. The head must be
  // its first entry; a thread enters at most once (it waits in one queue at most).
  int unsigned ref_q[$];
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      ref_q.delete();
    end else begin
      if (pop) void'(ref_q.pop_front());
      for (int unsigned t = 0; t < Threads; t++) if (push_i[t]) ref_q.push_back(t);
    end
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      assert ((push_i & member_q & ~(pop ? Threads'(1) << head_o : '0)) == '0)
        else $error("trisect_tid_queue: a thread enters a queue it is already in");
      assert (!pop_i || valid_o) else $error("trisect_tid_queue: pop of an empty queue");
      assert (valid_o == (ref_q.size() != 0)) else $error("trisect_tid_queue: valid != reference");
      assert (!valid_o || 32'(head_o) == ref_q[0]) else $error("trisect_tid_queue: head != the reference's first");
      assert (valid_o || head_o == '0) else $error("trisect_tid_queue: head of an empty queue not 0");
      assert (32'($countones(member_q)) == ref_q.size()) else $error("trisect_tid_queue: members != reference");
    end
  end
`endif

endmodule
