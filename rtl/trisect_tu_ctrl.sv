// Traversal control around the node step (docs/rtl.md "Traversal control", docs/unit.md): a
// visit of an inner node by a packet is one node step per active ray of its mask, issued one
// per cycle into trisect_tu_step in ray order, the visits of the threads in request (FIFO)
// order, each visit's steps back to back and the next visit's first step in the cycle after
// (no bubble). The results of a visit are collected in ray order into one visit result
// (cpp/sim/sim.cpp Phase::kStepped; for P = 1 exactly bvh::node_step):
//   cm[c]  = rays whose slab test visits child c (empty child or culled: never);
//   f      = the near child of the first ray (in ray order) that visits anything: the child
//            it visits, child 1 if it visits both and tnear1 < tnear0; s = 1 - f;
//   result = nothing visited: pop; else near {child[f], cm[f]} and, if cm[s] != 0, the far
//            entry {child[s], cm[s], tnear of child s per ray of cm[s]} to push.
// Fields that do not apply read zero (the near fields of a pop, the far fields without a
// push, the tnear of a ray not in cm[s]), so every output bit is defined.
//
// Timing (cycle a = the request's handshake; L = trisect_pkg::tu_latency(A, M) = 9):
//   * the request is written into the visit store in a; its first ray-state read is
//     requested in a + 1 at the earliest (rs_req_o, one ray per cycle; the steps of the
//     visits before it go first);
//   * the ray state (o, 1/d, par, free, tmin, tbest) arrives in the cycle after its read
//     (an SRAM-like port of the scheduler's ray-state store), and that ray's step enters
//     trisect_tu_step in that cycle: step issue = read + 1;
//   * the step's outputs are registered (L + 1), collected in that cycle and the visit
//     result written into the result store: res_valid_o rises L + 2 cycles after the visit's
//     last step entered the node step (if no earlier result still waits for res_ready_i).
// So an isolated visit of k active rays accepted in cycle a has its result valid in
// a + k + L + 3. A mask of 0 is served as one step of ray 0 with both children skipped
// (result: pop); the scheduler does not send one.
//
// Flow control: a credit of Threads visits from acceptance to the result taken (req_ready_o
// = fewer than Threads visits accepted and not yet taken), so the result store (Threads
// entries) never overflows and the node step, which cannot stall, is never stopped. With at
// most one visit per thread outstanding (the scheduler's rule) a thread that may send a
// request always finds req_ready_o high.
module trisect_tu_ctrl #(
  // Sizes from config/trisect.toml; the top overrides them.
  parameter int unsigned Threads   = trisect_unit_pkg::SimThreads,
  parameter int unsigned P         = trisect_unit_pkg::SimPacketWidth * trisect_unit_pkg::SimPacketWidth,
  parameter int unsigned AddStages = trisect_pkg::IuAddStages,
  parameter int unsigned MulStages = trisect_pkg::IuMulStages,
  // Width of the node step's tag, which carries {last step of the visit, ray index}.
  parameter int unsigned TagBits   = ((P > 1) ? $clog2(P) : 1) + 1,
  localparam int unsigned TidBits  = (Threads > 1) ? $clog2(Threads) : 1,
  localparam int unsigned RayBits  = (P > 1) ? $clog2(P) : 1,
  localparam int unsigned CntBits  = $clog2(Threads + 1)
) (
  input  logic                           clk_i,
  input  logic                           rst_ni,
  // visit requests (payload held until ready)
  input  logic                           req_valid_i,
  output logic                           req_ready_o,
  input  logic [TidBits-1:0]             req_tid_i,
  input  logic [511:0]                   req_node_i,    // the node's line, byte k = bits 8k+7:8k
  input  logic [P-1:0]                   req_mask_i,    // rays of the packet taking part
  input  logic [1:0]                     req_culled_i,  // child c outside the packet frustum
  // ray-state read port: (thread, ray) requested in cycle n, data in n + 1
  output logic                           rs_req_o,
  output logic [TidBits-1:0]             rs_tid_o,
  output logic [RayBits-1:0]             rs_ray_o,
  input  trisect_fp_pkg::fp_t [2:0]      rs_o_i,
  input  trisect_fp_pkg::fp_t [2:0]      rs_inv_i,
  input  logic [2:0]                     rs_par_i,
  input  logic [2:0]                     rs_free_i,
  input  trisect_fp_pkg::fp_t            rs_tmin_i,
  input  trisect_fp_pkg::fp_t            rs_tbest_i,
  // visit results (payload held until ready; all zero while res_valid_o is low)
  output logic                           res_valid_o,
  input  logic                           res_ready_i,
  output logic [TidBits-1:0]             res_tid_o,
  output logic                           res_near_valid_o,  // 0: nothing visited, pop
  output logic [31:0]                    res_near_ref_o,
  output logic [P-1:0]                   res_near_mask_o,
  output logic                           res_push_valid_o,
  output logic [31:0]                    res_push_ref_o,
  output logic [P-1:0]                   res_push_mask_o,
  output trisect_fp_pkg::fp_t [P-1:0]    res_push_tnear_o   // ray r: tnear of the far child
);

  import trisect_fp_pkg::fp_t;

  localparam int unsigned PtrBits = (Threads > 1) ? $clog2(Threads) : 1;

  function automatic logic [PtrBits-1:0] next_ptr(input logic [PtrBits-1:0] p);
    return (p == PtrBits'(Threads - 1)) ? '0 : p + PtrBits'(1);
  endfunction

  // Index of the lowest set bit (0 when none).
  function automatic logic [RayBits-1:0] lowest(input logic [P-1:0] m);
    logic [RayBits-1:0] r;
    r = '0;
    for (int i = P - 1; i >= 0; i--) begin
      if (m[i]) r = RayBits'(i);
    end
    return r;
  endfunction

  // ---- visit store: accepted visits, from acceptance to their last result -----------------
  // Three pointers: write (acceptance), issue (the visit whose rays are read), retire (the
  // visit whose results are collected). Visits complete in issue order.
  fp_t [Threads-1:0][1:0][5:0]   v_box_q;
  logic [Threads-1:0][1:0][31:0] v_child_q;
  logic [Threads-1:0][TidBits-1:0] v_tid_q;
  logic [Threads-1:0][P-1:0]     v_mask_q;   // the rays to step (ray 0 for a mask of 0)
  logic [Threads-1:0][1:0]       v_skip_q;   // child not visited: empty, culled, or mask 0
  logic [PtrBits-1:0] wptr_q, iptr_q, rptr_q;
  logic [CntBits-1:0] unissued_q;            // accepted, rays not all read
  logic [CntBits-1:0] credits_q;             // accepted, result not yet taken

  logic req_fire, res_fire;
  assign req_ready_o = credits_q < CntBits'(Threads);
  assign req_fire    = req_valid_i && req_ready_o;

  // The padding child (an empty leaf) is never visited.
  logic [1:0] req_empty;
  for (genvar c = 0; c < 2; c++) begin : gen_empty
    assign req_empty[c] = trisect_node_pkg::is_empty(trisect_node_pkg::child_ref(req_node_i, c));
  end
  logic unused_pad;
  assign unused_pad = ^req_node_i[511:448];  // the node's 8 zero bytes

  always_ff @(posedge clk_i) begin
    if (req_fire) begin
      v_box_q[wptr_q]   <= req_node_i[trisect_node_pkg::BoxBits-1:0];
      v_child_q[wptr_q] <= req_node_i[trisect_node_pkg::BoxBits +: 64];
      v_tid_q[wptr_q]   <= req_tid_i;
      v_mask_q[wptr_q]  <= (req_mask_i == '0) ? P'(1) : req_mask_i;
      v_skip_q[wptr_q]  <= req_empty | req_culled_i | {2{req_mask_i == '0}};
    end
  end

  // ---- read stage: one ray-state read per cycle, the visit at the issue pointer ----------
  logic            started_q;   // the issue visit has rays read already
  logic [P-1:0]    rem_q;       // its rays still to read (valid while started_q)
  logic [P-1:0]    rem, rem_next;
  logic            rd_valid, rd_last;
  logic [RayBits-1:0] rd_ray;

  assign rd_valid = unissued_q != '0;
  assign rem      = started_q ? rem_q : v_mask_q[iptr_q];
  assign rd_ray   = lowest(rem);
  assign rem_next = rem & (rem - P'(1));
  assign rd_last  = rem_next == '0;

  assign rs_req_o = rd_valid;
  assign rs_tid_o = rd_valid ? v_tid_q[iptr_q] : '0;
  assign rs_ray_o = rd_valid ? rd_ray : '0;

  // ---- step stage: the ray state arrives, the step enters the node step ------------------
  logic               s_valid_q, s_last_q;
  logic [RayBits-1:0] s_ray_q;
  fp_t [1:0][5:0]     s_box_q;
  logic [1:0]         s_skip_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      s_valid_q <= 1'b0;
    end else begin
      s_valid_q <= rd_valid;
    end
  end
  always_ff @(posedge clk_i) begin
    if (rd_valid) begin
      s_last_q <= rd_last;
      s_ray_q  <= rd_ray;
      s_box_q  <= v_box_q[iptr_q];
      s_skip_q <= v_skip_q[iptr_q];
    end
  end

  logic               st_valid, st_near1;
  logic [TagBits-1:0] st_tag;
  logic [1:0]         st_visit;
  fp_t [1:0]          st_tnear;
  trisect_tu_step #(.AddStages(AddStages), .MulStages(MulStages), .TagBits(TagBits)) u_step (
    .clk_i, .rst_ni,
    .valid_i   (s_valid_q),
    .tag_i     (TagBits'({s_last_q, s_ray_q})),
    .ray_o_i   (rs_o_i),
    .ray_inv_i (rs_inv_i),
    .ray_par_i (rs_par_i),
    .ray_free_i(rs_free_i),
    .ray_tmin_i(rs_tmin_i),
    .tbest_i   (rs_tbest_i),
    .box_i     (s_box_q),
    .skip_i    (s_skip_q),
    .valid_o   (st_valid),
    .tag_o     (st_tag),
    .visit_o   (st_visit),
    .tnear_o   (st_tnear),
    .near1_o   (st_near1)
  );

  // ---- collect stage: the step's outputs registered, folded into the visit's result ------
  logic               c_valid_q, c_last_q, c_near1_q;
  logic [RayBits-1:0] c_ray_q;
  logic [1:0]         c_visit_q;
  fp_t [1:0]          c_tnear_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      c_valid_q <= 1'b0;
    end else begin
      c_valid_q <= st_valid;
    end
  end
  always_ff @(posedge clk_i) begin
    if (st_valid) begin
      c_last_q  <= st_tag[RayBits];
      c_ray_q   <= st_tag[RayBits-1:0];
      c_visit_q <= st_visit;
      c_tnear_q <= st_tnear;
      c_near1_q <= st_near1;
    end
  end
  if (TagBits > RayBits + 1) begin : gen_tag_unused
    logic unused_tag;
    assign unused_tag = ^st_tag[TagBits-1:RayBits+1];
  end

  logic [1:0][P-1:0] cm_q, cm_d;   // rays visiting child c so far
  logic              lead_q, lead_d;  // some ray visited a child: f is fixed
  logic              f_q, f_d, f_new, s_d;
  logic [P-1:0]      ray_bit;

  assign ray_bit = P'(1) << c_ray_q;
  assign f_new   = c_visit_q[0] ? c_near1_q : 1'b1;   // this ray's near child
  assign lead_d  = lead_q || (c_visit_q != 2'b00);
  assign f_d     = lead_q ? f_q : f_new;
  assign s_d     = !f_d;
  always_comb begin
    cm_d = cm_q;
    for (int c = 0; c < 2; c++) begin
      if (c_visit_q[c]) cm_d[c] = cm_q[c] | ray_bit;
    end
  end

  logic collect, finish;
  assign collect = c_valid_q;
  assign finish  = c_valid_q && c_last_q;

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      cm_q   <= '0;
      lead_q <= 1'b0;
      f_q    <= 1'b0;
    end else if (finish) begin
      cm_q   <= '0;
      lead_q <= 1'b0;
      f_q    <= 1'b0;
    end else if (collect) begin
      cm_q   <= cm_d;
      lead_q <= lead_d;
      f_q    <= f_d;
    end
  end

  // ---- result store: Threads entries, header written at the visit's last result, the far
  // child's tnear lane by lane as the results arrive (into the entry at the write pointer,
  // free by the credit rule) -------------------------------------------------------------
  typedef struct packed {
    logic [TidBits-1:0] tid;
    logic               near_valid;
    logic [31:0]        near_ref;
    logic [P-1:0]       near_mask;
    logic               push_valid;
    logic [31:0]        push_ref;
    logic [P-1:0]       push_mask;
  } res_hdr_t;

  res_hdr_t [Threads-1:0]      o_hdr_q;
  fp_t [Threads-1:0][P-1:0]    o_tnear_q;
  logic [PtrBits-1:0]          owptr_q, orptr_q;
  logic [CntBits-1:0]          ocount_q;
  res_hdr_t                    hdr_d;

  always_comb begin
    hdr_d = '0;
    hdr_d.tid = v_tid_q[rptr_q];
    if (lead_d) begin
      hdr_d.near_valid = 1'b1;
      hdr_d.near_ref   = v_child_q[rptr_q][f_d];
      hdr_d.near_mask  = cm_d[f_d];
      if (cm_d[s_d] != '0) begin
        hdr_d.push_valid = 1'b1;
        hdr_d.push_ref   = v_child_q[rptr_q][s_d];
        hdr_d.push_mask  = cm_d[s_d];
      end
    end
  end

  always_ff @(posedge clk_i) begin
    if (collect) begin
      o_tnear_q[owptr_q][c_ray_q] <= c_tnear_q[s_d];
    end
    if (finish) begin
      o_hdr_q[owptr_q] <= hdr_d;
    end
  end

  // The result valid and the head's payload come straight from flip-flops (the payload is zeroed
  // in its register when the buffer empties, not gated at the output): they are the first inputs
  // of the scheduler's push/pop decision, which then goes through the stack's ready.
  logic                out_valid, out_valid_q;
  logic [CntBits-1:0]  ocount_d;
  assign out_valid = out_valid_q;
  assign res_fire  = out_valid && res_ready_i;
  assign ocount_d  = ocount_q + CntBits'(finish) - CntBits'(res_fire);

  // The head entry (the one at orptr_q) mirrored in registers, so that the result outputs come
  // from flip-flops: read through the pointer, the Threads:1 multiplexers and the buffer tree of
  // the pointer's fanout (every result bit) sat in front of the scheduler's decision, the unit's
  // critical path. The mirror takes every write to the head's entry, and on a pop the next
  // entry with this cycle's write to it; the outputs are the same in every cycle.
  res_hdr_t                 head_hdr_q, head_hdr_d;
  fp_t [P-1:0]              head_tn_q, head_tn_d;
  logic [PtrBits-1:0]       orptr_nx;
  assign orptr_nx = next_ptr(orptr_q);
  always_comb begin
    if (res_fire) begin
      head_hdr_d = (finish && owptr_q == orptr_nx) ? hdr_d : o_hdr_q[orptr_nx];
      head_tn_d  = o_tnear_q[orptr_nx];
      if (collect && owptr_q == orptr_nx) head_tn_d[c_ray_q] = c_tnear_q[s_d];
    end else begin
      head_hdr_d = (finish && owptr_q == orptr_q) ? hdr_d : head_hdr_q;
      head_tn_d  = head_tn_q;
      if (collect && owptr_q == orptr_q) head_tn_d[c_ray_q] = c_tnear_q[s_d];
    end
    if (ocount_d == '0) head_hdr_d = '0;
  end
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      head_hdr_q  <= '0;
      out_valid_q <= 1'b0;
    end else begin
      head_hdr_q  <= head_hdr_d;
      out_valid_q <= ocount_d != '0;
    end
  end
  always_ff @(posedge clk_i) begin
    head_tn_q <= head_tn_d;
  end

  res_hdr_t hdr_o;
  assign hdr_o = head_hdr_q;  // zero while the buffer is empty
  assign res_valid_o      = out_valid;
  assign res_tid_o        = hdr_o.tid;
  assign res_near_valid_o = hdr_o.near_valid;
  assign res_near_ref_o   = hdr_o.near_ref;
  assign res_near_mask_o  = hdr_o.near_mask;
  assign res_push_valid_o = hdr_o.push_valid;
  assign res_push_ref_o   = hdr_o.push_ref;
  assign res_push_mask_o  = hdr_o.push_mask;
  for (genvar r = 0; r < P; r++) begin : gen_tnear_out
    assign res_push_tnear_o[r] = hdr_o.push_mask[r] ? head_tn_q[r] : '0;
  end

  // ---- pointers and counts -------------------------------------------------------------
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      wptr_q     <= '0;
      iptr_q     <= '0;
      rptr_q     <= '0;
      owptr_q    <= '0;
      orptr_q    <= '0;
      unissued_q <= '0;
      credits_q  <= '0;
      ocount_q   <= '0;
      started_q  <= 1'b0;
      rem_q      <= '0;
    end else begin
      if (req_fire) wptr_q <= next_ptr(wptr_q);
      if (rd_valid) begin
        if (rd_last) begin
          iptr_q    <= next_ptr(iptr_q);
          started_q <= 1'b0;
        end else begin
          started_q <= 1'b1;
          rem_q     <= rem_next;
        end
      end
      unissued_q <= unissued_q + CntBits'(req_fire) - CntBits'(rd_valid && rd_last);
      credits_q  <= credits_q + CntBits'(req_fire) - CntBits'(res_fire);
      if (finish) begin
        rptr_q  <= next_ptr(rptr_q);
        owptr_q <= next_ptr(owptr_q);
      end
      if (res_fire) orptr_q <= next_ptr(orptr_q);
      ocount_q <= ocount_d;
    end
  end

`ifndef SYNTHESIS
  initial begin
    assert (Threads >= 1) else $fatal(1, "trisect_tu_ctrl: Threads must be >= 1");
    assert (P >= 1 && P <= 64) else $fatal(1, "trisect_tu_ctrl: P must be 1..64");
    assert (TagBits >= RayBits + 1)
      else $fatal(1, "trisect_tu_ctrl: TagBits %0d < %0d (ray index + last flag)", TagBits, RayBits + 1);
  end

  // Handshakes: a request / result offered and not taken stays, with the same payload.
  logic req_wait_q, res_wait_q;
  logic [TidBits+512+P+2-1:0] req_pay_q;
  logic [$bits(res_hdr_t)+32*P-1:0] res_pay_q;
  logic [$bits(res_hdr_t)+32*P-1:0] res_pay;
  assign res_pay = {hdr_o, res_push_tnear_o};
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      req_wait_q <= 1'b0;
      res_wait_q <= 1'b0;
    end else begin
      req_wait_q <= req_valid_i && !req_ready_o;
      res_wait_q <= res_valid_o && !res_ready_i;
    end
    req_pay_q <= {req_tid_i, req_node_i, req_mask_i, req_culled_i};
    res_pay_q <= res_pay;
  end
  logic mid_q;  // results of the visit being collected have arrived
  logic [RayBits-1:0] prev_ray_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      mid_q <= 1'b0;
    end else if (collect) begin
      mid_q <= !c_last_q;
    end
    if (collect) prev_ray_q <= c_ray_q;
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      if (req_wait_q) begin
        assert (req_valid_i) else $error("trisect_tu_ctrl: request withdrawn before ready");
        assert (req_pay_q == {req_tid_i, req_node_i, req_mask_i, req_culled_i})
          else $error("trisect_tu_ctrl: request payload changed while waiting");
      end
      if (res_wait_q) begin
        assert (res_valid_o) else $error("trisect_tu_ctrl: result withdrawn before ready");
        assert (res_pay_q == res_pay) else $error("trisect_tu_ctrl: result payload changed while waiting");
      end
      // The head registers mirror the head entry; empty, the valid is low and the header zero.
      assert (out_valid_q == (ocount_q != '0)) else $error("trisect_tu_ctrl: result valid register != count");
      assert (out_valid || head_hdr_q == '0) else $error("trisect_tu_ctrl: header not zero while empty");
      if (out_valid) begin
        assert (head_hdr_q == o_hdr_q[orptr_q]) else $error("trisect_tu_ctrl: head header differs from its entry");
        for (int r = 0; r < int'(P); r++) begin
          if (head_hdr_q.push_mask[r])
            assert (head_tn_q[r] == o_tnear_q[orptr_q][r]) else $error("trisect_tu_ctrl: head tnear differs from its entry");
        end
      end
      // Invariants: counts within the stores, results only for visits issued.
      assert (32'(credits_q) <= Threads) else $error("trisect_tu_ctrl: credits above Threads");
      assert (unissued_q <= credits_q) else $error("trisect_tu_ctrl: more visits to issue than accepted");
      assert (ocount_q <= credits_q) else $error("trisect_tu_ctrl: more results than visits");
      assert (!finish || ocount_q < CntBits'(Threads) || res_fire)
        else $error("trisect_tu_ctrl: result store overflow");
      assert (!rd_valid || rem != '0) else $error("trisect_tu_ctrl: a visit with no ray to step");
      assert (!collect || credits_q > ocount_q) else $error("trisect_tu_ctrl: a step result with no visit");
      // A visit's results come in ray order.
      assert (!collect || !mid_q || c_ray_q > prev_ray_q)
        else $error("trisect_tu_ctrl: step results of a visit out of ray order");
    end
  end
`endif

endmodule
