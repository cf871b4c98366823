// Leaf fetch and triangle buffer of the ray tracing unit (docs/storage.md "Leaf fetch and
// triangle buffer"; reference model cpp/sim/leaf_ref.hpp, cycle by cycle).
//
// A leaf request (thread, first triangle, count) takes one of Slots leaf slots. The slot goes
// through two request stages, each a FIFO of slots served one request per cycle:
//   index stage:  the index lines covering [index_base + 12 first, + 12 count), ascending;
//   vertex stage: for triangle 0..count-1, vertex 0..2, the vertex lines covering its 12 bytes,
//                 ascending, each line once per leaf (the simulator's add_lines list);
// a slot leaves a stage's port when its whole list is accepted (the next slot is served in
// the next cycle) and waits for its lines there, so several slots wait for lines at once.
// Returned lines are captured into the slot's registers (each index as its vertex's address,
// then the nine binary32 of each triangle); a slot whose vertices are all in is copied to the
// triangle buffer (trisect_sram, one row per thread and triangle), one triangle per cycle, and
// done_valid_o pulses with the copy of its last triangle. A vertex index >= vertex_count_i ends
// the leaf without vertex requests: done_valid_o with done_err_o, and error_o (sticky).
//
// Cache ids: {slot, list entry}. A hit's line arrives on rsp_* with that id; a miss or merge
// waits on its fill entry (req_entry_i). The caches must deliver at most one fill per cycle
// (true behind trisect_mem_port: one R beat per cycle, fills usable in issue order).
module trisect_leaf_fetch #(
  parameter int unsigned Threads    = 8,   // the top sets these from the configuration
  parameter int unsigned MaxLeaf    = 6,   // bvh.max_leaf_size (the node format allows 15)
  parameter int unsigned Slots      = 4,   // leaves in flight
  parameter int unsigned ILineBytes = 32,  // cache.index.line_bytes
  parameter int unsigned VLineBytes = 32,  // cache.vertex.line_bytes
  parameter int unsigned IMshrs     = 8,   // cache.index.mshrs (fill entries of the cache)
  parameter int unsigned VMshrs     = 8,   // cache.vertex.mshrs
  parameter int unsigned IdBits     = 8,   // the caches' IdBits
  parameter int unsigned AddrBits   = 32,
  localparam int unsigned ThrBits   = (Threads > 1) ? $clog2(Threads) : 1,
  localparam int unsigned CntBits   = $clog2(MaxLeaf + 1),
  localparam int unsigned TriBits   = (MaxLeaf > 1) ? $clog2(MaxLeaf) : 1,
  localparam int unsigned ILineBits = ILineBytes * 8,
  localparam int unsigned VLineBits = VLineBytes * 8,
  localparam int unsigned IEnt      = 1 << $clog2(2 * IMshrs),
  localparam int unsigned VEnt      = 1 << $clog2(2 * VMshrs),
  localparam int unsigned IEntBits  = $clog2(IEnt),
  localparam int unsigned VEntBits  = $clog2(VEnt),
  localparam int unsigned TriWidth  = 288
) (
  input  logic                           clk_i,
  input  logic                           rst_ni,
  // scene (control registers)
  input  logic [AddrBits-1:0]            index_base_i,
  input  logic [AddrBits-1:0]            vertex_base_i,
  input  logic [31:0]                    vertex_count_i,
  // leaf request from the scheduler
  input  logic                           leaf_valid_i,
  output logic                           leaf_ready_o,
  input  logic [ThrBits-1:0]             leaf_thread_i,
  input  logic [26:0]                    leaf_first_i,   // leaf reference bits 30..4
  input  logic [CntBits-1:0]             leaf_count_i,   // 1..MaxLeaf
  // leaf ready: the thread's triangles are in the buffer (a read from this cycle on sees them)
  output logic                           done_valid_o,
  output logic [ThrBits-1:0]             done_thread_o,
  output logic                           done_err_o,
  output logic                           error_o,
  output logic                           idle_o,
  // triangle buffer read (IU feeder): data in the next cycle only
  input  logic                           rd_req_i,
  input  logic [ThrBits-1:0]             rd_thread_i,
  input  logic [TriBits-1:0]             rd_tri_i,
  output logic [TriWidth-1:0]            rd_data_o,      // v0.x (bits 31:0) .. v2.z
  // index cache
  output logic                           ic_req_valid_o,
  input  logic                           ic_req_ready_i,
  output logic [AddrBits-1:0]            ic_req_addr_o,
  output logic [IdBits-1:0]              ic_req_id_o,
  input  logic [2:0]                     ic_req_status_i,
  input  logic [IEntBits-1:0]            ic_req_entry_i,
  input  logic                           ic_rsp_valid_i,
  input  logic [IdBits-1:0]              ic_rsp_id_i,
  input  logic [ILineBits-1:0]           ic_rsp_data_i,
  input  logic [IEnt-1:0]                ic_fill_valid_i,
  input  logic [IEnt-1:0][ILineBits-1:0] ic_fill_data_i,
  // vertex cache
  output logic                           vc_req_valid_o,
  input  logic                           vc_req_ready_i,
  output logic [AddrBits-1:0]            vc_req_addr_o,
  output logic [IdBits-1:0]              vc_req_id_o,
  input  logic [2:0]                     vc_req_status_i,
  input  logic [VEntBits-1:0]            vc_req_entry_i,
  input  logic                           vc_rsp_valid_i,
  input  logic [IdBits-1:0]              vc_rsp_id_i,
  input  logic [VLineBits-1:0]           vc_rsp_data_i,
  input  logic [VEnt-1:0]                vc_fill_valid_i,
  input  logic [VEnt-1:0][VLineBits-1:0] vc_fill_data_i
);

  localparam int unsigned SlotBits = (Slots > 1) ? $clog2(Slots) : 1;
  localparam int unsigned NIdx     = 3 * MaxLeaf;             // index words of a leaf
  localparam int unsigned NVtx     = 3 * MaxLeaf;             // vertices of a leaf
  localparam int unsigned NCand    = 2 * NVtx;                // vertex line candidates
  localparam int unsigned IOff     = $clog2(ILineBytes);
  localparam int unsigned VOff     = $clog2(VLineBytes);
  localparam int unsigned IWords   = ILineBytes / 4;
  localparam int unsigned VWords   = VLineBytes / 4;
  localparam int unsigned ILines   = (ILineBytes - 4 + 12 * MaxLeaf - 1) / ILineBytes + 1;
  localparam int unsigned IJBits   = (ILines > 1) ? $clog2(ILines) : 1;
  localparam int unsigned JBits    = $clog2(NCand);           // vertex list entry
  localparam int unsigned VLAddr   = AddrBits - VOff;         // vertex line number
  localparam int unsigned Rows     = Threads * MaxLeaf;
  localparam int unsigned RowBits  = (Rows > 1) ? $clog2(Rows) : 1;
  localparam logic [2:0]  StHit    = 3'd0;

  typedef enum logic [2:0] {
    SFree, SIdx, SIdxWait, SVtxQ, SVtxIss, SVtxWait, SCopyQ
  } slot_e;

  // ---- slot state ----
  slot_e [Slots-1:0]        st_q;
  logic [ThrBits-1:0]       thr_q [Slots];
  logic [CntBits-1:0]       cnt_q [Slots];
  logic [AddrBits-1:0]      a0_q [Slots];          // index byte address of the first triangle
  logic [AddrBits-IOff-1:0] inl_q [Slots];         // index line of the slot's next request
  logic                     err_q [Slots];
  // per index word: its vertex's byte address (vertex_base + 12 index) and whether the index
  // is outside the vertex array, computed as the word is captured (the control registers are
  // stable while a frame runs), so the list builder starts from registered addresses
  logic [Slots-1:0][NIdx-1:0][AddrBits-1:0] va_q;
  logic [Slots-1:0][NIdx-1:0] bad_q;
  logic [Slots-1:0][ILines-1:0] ipend_q, ifill_q;
  logic [IEntBits-1:0]      ient_q [Slots][ILines];
  logic [Slots-1:0][NCand-1:0][JBits-1:0] jmap_q;  // list entry of each vertex line candidate
  logic [Slots-1:0][NCand-1:0] vpend_q, vfill_q;
  logic [VEntBits-1:0]      vent_q [Slots][NCand];
  logic [Slots-1:0][MaxLeaf-1:0][8:0][31:0] vtx_q;

  // ---- queues of slots (FIFO rings; several pushes per cycle go in slot order) ----
  logic [Slots-1:0][SlotBits-1:0] iq_q, vq_q, cq_q;
  logic [SlotBits:0]   iq_head_q, iq_tail_q, vq_head_q, vq_tail_q, cq_head_q, cq_tail_q;
  logic                iq_ne, vq_ne, cq_ne;
  logic [SlotBits-1:0] iq_h, vq_h, cq_h;

  function automatic logic [SlotBits-1:0] ring_idx(input logic [SlotBits:0] p);
    return SlotBits'(32'(p) % Slots);
  endfunction
  function automatic logic [SlotBits:0] ring_inc(input logic [SlotBits:0] p);
    return (32'(p) == 2 * Slots - 1) ? '0 : p + 1'b1;
  endfunction

  // x * 12 as two shifted adds (a constant product: no multiplier, on an FPGA no DSP block)
  function automatic logic [AddrBits-1:0] times12(input logic [31:0] x);
    return (AddrBits'(x) << 3) + (AddrBits'(x) << 2);
  endfunction
  // An index line rotated down by r words ([k] = word k + r mod IWords): the words of a leaf,
  // which start at word r of its first line, then sit at fixed positions (word w at w mod
  // IWords of its line), one log shifter per line source instead of a word mux per index word.
  function automatic logic [IWords-1:0][31:0] rotate_index(input logic [IWords-1:0][31:0] x,
                                                           input logic [IOff-3:0] r);
    logic [IWords-1:0][31:0] y;
    for (int unsigned b = 0; b < IOff - 2; b++) begin
      for (int unsigned k = 0; k < IWords; k++) y[k] = r[b] ? x[(k + (1 << b)) % IWords] : x[k];
      x = y;
    end
    return x;
  endfunction
  // The three words of a vertex that starts at word p of a vertex line ([d] = word p + d mod
  // VWords: a word past the line's end is that word of the next line, which gets the same
  // window). A pruned log shifter: the stage of shift 2^b keeps the 2^b + 2 words the smaller
  // shifts can still reach.
  function automatic logic [2:0][31:0] vertex_window(input logic [VWords-1:0][31:0] x,
                                                     input logic [VOff-3:0] p);
    logic [VWords-1:0][31:0] y;
    for (int b = int'(VOff) - 3; b >= 0; b--) begin
      y = x;
      for (int unsigned k = 0; k < VWords; k++) begin
        if (k < (1 << b) + 2) y[k] = p[b] ? x[(k + (1 << b)) % VWords] : x[k];
      end
      x = y;
    end
    return x[2:0];
  endfunction

  assign iq_ne = iq_head_q != iq_tail_q;
  assign vq_ne = vq_head_q != vq_tail_q;
  assign cq_ne = cq_head_q != cq_tail_q;
  assign iq_h  = iq_q[ring_idx(iq_head_q)];
  assign vq_h  = vq_q[ring_idx(vq_head_q)];
  assign cq_h  = cq_q[ring_idx(cq_head_q)];

  // ---- leaf request: the lowest free slot ----
  logic                free_any;
  logic [SlotBits-1:0] free_slot;
  always_comb begin
    free_any  = 1'b0;
    free_slot = '0;
    for (int s = int'(Slots) - 1; s >= 0; s--) begin
      if (st_q[s] == SFree) begin
        free_any  = 1'b1;
        free_slot = SlotBits'(s);
      end
    end
  end
  logic leaf_acc;
  logic [AddrBits-1:0] a0_new;
  assign a0_new       = index_base_i + times12(32'(leaf_first_i));
  assign leaf_ready_o = free_any;
  assign leaf_acc     = leaf_valid_i && free_any;

  // ---- index stage: the head slot's lines, one request per cycle ----
  logic [IJBits-1:0]   ij_q;
  logic [IOff+8:0]     ih_span;
  logic [IJBits-1:0]   ih_last;
  logic                ic_acc, ic_last;
  always_comb begin
    // Lines - 1 of the head: (offset in the first line + 12 count - 1) / line.
    ih_span = (IOff+9)'(a0_q[iq_h][IOff-1:0]) + (IOff+9)'(12 * 32'(cnt_q[iq_h])) - 1'b1;
    ih_last = IJBits'(ih_span >> IOff);
  end
  assign ic_req_valid_o = iq_ne;
  // From a register (counted up per accepted line), so the index cache's tag lookup starts at
  // a flip-flop rather than after a line adder.
  assign ic_req_addr_o  = {inl_q[iq_h], IOff'(0)};
  assign ic_req_id_o    = IdBits'({iq_h, JBits'(ij_q)});
  assign ic_acc         = iq_ne && ic_req_ready_i;
  assign ic_last        = ic_acc && ij_q == ih_last;

  // ---- vertex stage: the issuer holds one slot's candidates (loaded from the vertex queue head) ----
  // The list is deduplicated as it is issued: when a line is accepted as entry vj, every
  // remaining candidate with that line takes entry vj (jmap) and leaves rem_q, so the lowest
  // remaining candidate is always the next new line (the reference's list, in its order) with
  // one line comparator per candidate rather than one per pair. The request's line comes from a
  // register (vline_q: the lowest remaining candidate's), so the vertex cache's tag lookup
  // starts at a flip-flop.
  logic                cur_valid_q;
  logic [SlotBits-1:0] cur_q;
  logic [NCand-1:0]    rem_q;                    // candidates whose line is not yet accepted
  logic [JBits-1:0]    vj_q;                     // next list entry number
  logic [NCand-1:0][VLAddr-1:0] cline_q;
  logic [VLAddr-1:0]   vline_q;                  // = cline_q[lowest set bit of rem_q]
  logic [$clog2(NCand)-1:0] vc_n;                // the lowest candidate left after an accept
  logic [NCand-1:0]    same_line, rem_next;
  logic                vc_acc, vc_last, load;
  always_comb begin
    for (int unsigned c = 0; c < NCand; c++) same_line[c] = rem_q[c] && cline_q[c] == vline_q;
    rem_next = rem_q & ~same_line;               // the requested line's candidates cleared
    vc_n = '0;
    for (int c = int'(NCand) - 1; c >= 0; c--) begin
      if (rem_next[c]) vc_n = $clog2(NCand)'(c);
    end
  end
  assign vc_req_valid_o = cur_valid_q;
  assign vc_req_addr_o  = {vline_q, VOff'(0)};
  assign vc_req_id_o    = IdBits'({cur_q, vj_q});
  assign vc_acc         = cur_valid_q && vc_req_ready_i;
  assign vc_last        = vc_acc && rem_next == '0;
  assign load           = vq_ne && (!cur_valid_q || vc_last);

  // The candidates of the vertex queue head: 2 (3 t + k) + h, h = 1 only if the vertex
  // crosses into a second line.
  logic [NCand-1:0][VLAddr-1:0] b_line;
  logic [NCand-1:0]    b_valid;
  logic                b_err;
  always_comb begin
    b_err = 1'b0;
    for (int unsigned v = 0; v < NVtx; v++) begin
      automatic logic [AddrBits-1:0] va = va_q[vq_h][v];
      automatic logic [VOff:0] endoff = (VOff+1)'(va[VOff-1:0]) + (VOff+1)'(11);
      automatic logic live = v < 3 * 32'(cnt_q[vq_h]);
      b_line[2*v]      = va[AddrBits-1:VOff];
      b_line[2*v+1]    = va[AddrBits-1:VOff] + 1'b1;
      b_valid[2*v]     = live;
      b_valid[2*v+1]   = live && endoff[VOff];
      if (live && bad_q[vq_h][v]) b_err = 1'b1;
    end
  end

  // ---- arrivals: a hit's line by id, a fill's line by entry (one fill per cycle) ----
  logic [ILineBits-1:0] ifl;
  logic [VLineBits-1:0] vfl;
  always_comb begin
    ifl = '0;
    for (int unsigned e = 0; e < IEnt; e++) if (ic_fill_valid_i[e]) ifl |= ic_fill_data_i[e];
    vfl = '0;
    for (int unsigned e = 0; e < VEnt; e++) if (vc_fill_valid_i[e]) vfl |= vc_fill_data_i[e];
  end
  logic [SlotBits-1:0] irsp_s, vrsp_s;
  logic [IJBits-1:0]   irsp_j;
  logic [JBits-1:0]    vrsp_j;
  assign irsp_s = ic_rsp_id_i[JBits +: SlotBits];
  assign irsp_j = ic_rsp_id_i[IJBits-1:0];
  assign vrsp_s = vc_rsp_id_i[JBits +: SlotBits];
  assign vrsp_j = vc_rsp_id_i[JBits-1:0];

  logic [ILines-1:0] iar_r [Slots];
  logic [ILines-1:0] iar_f [Slots];
  logic [NCand-1:0]  var_r [Slots];
  logic [NCand-1:0]  var_f [Slots];
  logic [Slots-1:0][ILines-1:0] ipend_d;
  logic [Slots-1:0][NCand-1:0]  vpend_d;
  always_comb begin
    for (int unsigned s = 0; s < Slots; s++) begin
      for (int unsigned j = 0; j < ILines; j++) begin
        iar_r[s][j] = ipend_q[s][j] && !ifill_q[s][j] && ic_rsp_valid_i && irsp_s == SlotBits'(s) &&
                      irsp_j == IJBits'(j);
        iar_f[s][j] = ipend_q[s][j] && ifill_q[s][j] && ic_fill_valid_i[ient_q[s][j]];
      end
      for (int unsigned j = 0; j < NCand; j++) begin
        var_r[s][j] = vpend_q[s][j] && !vfill_q[s][j] && vc_rsp_valid_i && vrsp_s == SlotBits'(s) &&
                      vrsp_j == JBits'(j);
        var_f[s][j] = vpend_q[s][j] && vfill_q[s][j] && vc_fill_valid_i[vent_q[s][j]];
      end
      ipend_d[s] = ipend_q[s] & ~(iar_r[s] | iar_f[s]);
      vpend_d[s] = vpend_q[s] & ~(var_r[s] | var_f[s]);
      if (ic_acc && iq_h == SlotBits'(s)) ipend_d[s][ij_q] = 1'b1;
      if (vc_acc && cur_q == SlotBits'(s)) vpend_d[s][vj_q] = 1'b1;
    end
  end

  // ---- copier: the copy queue head, one triangle per cycle ----
  logic [TriBits-1:0] ci_q;
  logic               cp_last, cp_write;
  assign cp_write = cq_ne && !err_q[cq_h];
  assign cp_last  = cq_ne && (err_q[cq_h] || 32'(ci_q) + 1 == 32'(cnt_q[cq_h]));
  assign done_valid_o  = cp_last;
  assign done_thread_o = thr_q[cq_h];
  assign done_err_o    = cq_ne && err_q[cq_h];

  // ---- queue pushes of this cycle: several go in slot order ----
  logic [Slots-1:0]    to_vq, to_cq;
  logic [SlotBits:0]   vq_pos [Slots];
  logic [SlotBits:0]   cq_pos [Slots];
  logic [SlotBits:0]   vq_tail_d, cq_tail_d;
  always_comb begin
    vq_tail_d = vq_tail_q;
    cq_tail_d = cq_tail_q;
    for (int unsigned s = 0; s < Slots; s++) begin
      to_vq[s]  = st_q[s] == SIdxWait && ipend_d[s] == '0;
      to_cq[s]  = (st_q[s] == SVtxWait && vpend_d[s] == '0) || (load && b_err && vq_h == SlotBits'(s));
      vq_pos[s] = vq_tail_d;
      cq_pos[s] = cq_tail_d;
      if (to_vq[s]) vq_tail_d = ring_inc(vq_tail_d);
      if (to_cq[s]) cq_tail_d = ring_inc(cq_tail_d);
    end
  end

  // ---- where each captured word sits: its list entry, and its word in the arriving line ----
  // A hit's line is for one slot (rotated once, by that slot's offset); a fill may serve
  // several slots (rotated per slot).
  logic [IJBits-1:0] iw_j [Slots][NIdx];
  logic [JBits-1:0]  vw_j [Slots][NVtx][3];
  logic [IWords-1:0][31:0] irot_rsp;
  logic [Slots-1:0][IWords-1:0][31:0] irot_fill;
  logic [Slots-1:0][NVtx-1:0][2:0][31:0] vwin_rsp, vwin_fill;
  always_comb begin
    irot_rsp = rotate_index(ic_rsp_data_i, a0_q[irsp_s][IOff-1:2]);
    for (int unsigned s = 0; s < Slots; s++) begin
      // index word w at (offset of the first line) + 4 w
      irot_fill[s] = rotate_index(ifl, a0_q[s][IOff-1:2]);
      for (int unsigned w = 0; w < NIdx; w++) begin
        automatic logic [IOff+8:0] pos = (IOff+9)'(a0_q[s][IOff-1:0]) + (IOff+9)'(4 * w);
        iw_j[s][w] = IJBits'(pos >> IOff);
      end
      // word d of vertex v at its address + 4 d: in the vertex's first or second line
      for (int unsigned v = 0; v < NVtx; v++) begin
        automatic logic [VOff-1:0] vlo = va_q[s][v][VOff-1:0];
        vwin_rsp[s][v]  = vertex_window(vc_rsp_data_i, vlo[VOff-1:2]);
        vwin_fill[s][v] = vertex_window(vfl, vlo[VOff-1:2]);
        for (int unsigned d = 0; d < 3; d++) begin
          automatic logic [VOff:0] pos = (VOff+1)'(vlo) + (VOff+1)'(4 * d);
          vw_j[s][v][d] = jmap_q[s][2 * v + 32'(pos[VOff])];
        end
      end
    end
  end

  // ---- registers: control ----
  logic error_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      st_q        <= {Slots{SFree}};
      ipend_q     <= '0;
      vpend_q     <= '0;
      iq_head_q   <= '0;
      iq_tail_q   <= '0;
      vq_head_q   <= '0;
      vq_tail_q   <= '0;
      cq_head_q   <= '0;
      cq_tail_q   <= '0;
      ij_q        <= '0;
      cur_valid_q <= 1'b0;
      rem_q       <= '0;
      vj_q        <= '0;
      ci_q        <= '0;
      error_q     <= 1'b0;
    end else begin
      ipend_q <= ipend_d;
      vpend_q <= vpend_d;
      // leaf request
      if (leaf_acc) begin
        st_q[free_slot]          <= SIdx;
        iq_q[ring_idx(iq_tail_q)] <= free_slot;
        iq_tail_q                <= ring_inc(iq_tail_q);
      end
      // index stage
      if (ic_acc) ij_q <= ic_last ? '0 : ij_q + 1'b1;
      if (ic_last) begin
        st_q[iq_h] <= SIdxWait;
        iq_head_q  <= ring_inc(iq_head_q);
      end
      // index lines all in: to the vertex queue (same cycle: slot order)
      for (int unsigned s = 0; s < Slots; s++) begin
        if (to_vq[s]) st_q[s] <= SVtxQ;
      end
      vq_tail_q <= vq_tail_d;
      // vertex stage
      if (vc_acc) begin
        rem_q <= rem_next;
        vj_q  <= vj_q + 1'b1;
      end
      if (vc_last) st_q[cur_q] <= SVtxWait;
      if (load) begin
        vq_head_q <= ring_inc(vq_head_q);
        if (b_err) begin
          cur_valid_q <= 1'b0;
        end else begin
          st_q[vq_h]  <= SVtxIss;
          cur_valid_q <= 1'b1;
          rem_q       <= b_valid;
          vj_q        <= '0;
        end
      end else if (vc_last) begin
        cur_valid_q <= 1'b0;
      end
      // vertex lines all in, or a bad index: to the copy queue (slot order)
      for (int unsigned s = 0; s < Slots; s++) begin
        if (to_cq[s]) st_q[s] <= SCopyQ;
      end
      cq_tail_q <= cq_tail_d;
      // copier
      if (cq_ne) ci_q <= cp_last ? '0 : ci_q + 1'b1;
      if (cp_last) begin
        if (err_q[cq_h]) error_q <= 1'b1;
        st_q[cq_h] <= SFree;
        cq_head_q  <= ring_inc(cq_head_q);
      end
    end
  end

  // ---- registers: payload (no reset) ----
  always_ff @(posedge clk_i) begin
    if (leaf_acc) begin
      thr_q[free_slot] <= leaf_thread_i;
      cnt_q[free_slot] <= leaf_count_i;
      a0_q[free_slot]  <= a0_new;
      inl_q[free_slot] <= a0_new[AddrBits-1:IOff];
    end
    if (ic_acc) inl_q[iq_h] <= inl_q[iq_h] + 1'b1;
    if (load) begin
      err_q[vq_h] <= b_err;
      cur_q       <= vq_h;
      cline_q <= b_line;
      vline_q <= b_line[0];                    // candidate 0 (vertex 0's first line) is always new
    end else if (vc_acc) begin
      vline_q <= cline_q[vc_n];
    end
    // A candidate's entry is set when its line is accepted, before that line can arrive (hit
    // latency >= 1); until then its words may capture another entry's line, overwritten later.
    if (vc_acc) begin
      for (int unsigned c = 0; c < NCand; c++) if (same_line[c]) jmap_q[cur_q][c] <= vj_q;
    end
    if (leaf_acc) err_q[free_slot] <= 1'b0;
    if (ic_acc) begin
      ifill_q[iq_h][ij_q] <= ic_req_status_i != StHit;
      ient_q[iq_h][ij_q]  <= ic_req_entry_i;
    end
    if (vc_acc) begin
      vfill_q[cur_q][vj_q] <= vc_req_status_i != StHit;
      vent_q[cur_q][vj_q]  <= vc_req_entry_i;
    end
    for (int unsigned s = 0; s < Slots; s++) begin
      if (to_vq[s]) vq_q[ring_idx(vq_pos[s])] <= SlotBits'(s);
      if (to_cq[s]) cq_q[ring_idx(cq_pos[s])] <= SlotBits'(s);
      for (int unsigned w = 0; w < NIdx; w++) begin
        if (iar_r[s][iw_j[s][w]] || iar_f[s][iw_j[s][w]]) begin
          automatic logic [31:0] idx = iar_r[s][iw_j[s][w]] ? irot_rsp[w % IWords] : irot_fill[s][w % IWords];
          va_q[s][w]  <= vertex_base_i + times12(idx);
          bad_q[s][w] <= idx >= vertex_count_i;
        end
      end
      for (int unsigned v = 0; v < NVtx; v++) begin
        for (int unsigned d = 0; d < 3; d++) begin
          if (var_r[s][vw_j[s][v][d]]) vtx_q[s][v / 3][3 * (v % 3) + d] <= vwin_rsp[s][v][d];
          else if (var_f[s][vw_j[s][v][d]]) vtx_q[s][v / 3][3 * (v % 3) + d] <= vwin_fill[s][v][d];
        end
      end
    end
  end
  assign error_o = error_q;

  always_comb begin
    idle_o = 1'b1;
    for (int unsigned s = 0; s < Slots; s++) if (st_q[s] != SFree) idle_o = 1'b0;
  end

  // ---- triangle buffer: row thread * MaxLeaf + triangle; port a writes, port b reads ----
  logic [TriWidth-1:0] wr_data;
  logic [RowBits-1:0]  wr_row, rd_row;
  always_comb begin
    for (int unsigned w = 0; w < 9; w++) wr_data[32 * w +: 32] = vtx_q[cq_h][ci_q][w];
  end
  assign wr_row = RowBits'(32'(thr_q[cq_h]) * MaxLeaf + 32'(ci_q));
  assign rd_row = RowBits'(32'(rd_thread_i) * MaxLeaf + 32'(rd_tri_i));
  logic [TriWidth-1:0] unused_a_rdata;
  trisect_sram #(.Words(Rows), .Width(TriWidth), .Ports(2), .ByteMask(0)) u_buf (
    .clk_i,
    .a_req_i  (cp_write),
    .a_we_i   (1'b1),
    .a_addr_i (wr_row),
    .a_wdata_i(wr_data),
    .a_wmask_i(1'b1),
    .a_rdata_o(unused_a_rdata),
    .b_req_i  (rd_req_i),
    .b_addr_i (rd_row),
    .b_rdata_o(rd_data_o)
  );

  logic unused;
  assign unused = ^{ic_rsp_id_i, vc_rsp_id_i, unused_a_rdata};

`ifndef SYNTHESIS
  initial begin
    assert (ILineBytes >= 16 && VLineBytes >= 16)
      else $error("trisect_leaf_fetch: line bytes >= 16 (a vertex spans at most two lines)");
    assert (MaxLeaf >= 1 && MaxLeaf <= 15) else $error("trisect_leaf_fetch: MaxLeaf 1..15");
    assert (IdBits >= SlotBits + JBits) else $error("trisect_leaf_fetch: IdBits < slot + list entry bits");
    assert (Slots >= 1) else $error("trisect_leaf_fetch: Slots >= 1");
  end
  logic                 was_q;
  logic                 lv_q;
  logic [ThrBits+27+CntBits-1:0] lp_q;
  always_ff @(posedge clk_i) begin
    was_q <= rst_ni;
    lv_q  <= leaf_valid_i && !leaf_ready_o;
    lp_q  <= {leaf_thread_i, leaf_first_i, leaf_count_i};
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni && was_q) begin
      if (lv_q) assert (leaf_valid_i && lp_q == {leaf_thread_i, leaf_first_i, leaf_count_i})
        else $error("trisect_leaf_fetch: leaf request dropped or changed before ready");
    end
    if (rst_ni) begin
      // (constant when MaxLeaf + 1 is a power of two)
      /* verilator lint_off CMPCONST */
      if (leaf_valid_i) assert (leaf_count_i >= 1 && 32'(leaf_count_i) <= MaxLeaf)
        else $error("trisect_leaf_fetch: leaf count outside 1..MaxLeaf");
      /* verilator lint_on CMPCONST */
      if (leaf_acc) begin
        for (int unsigned s = 0; s < Slots; s++) begin
          assert (st_q[s] == SFree || thr_q[s] != leaf_thread_i)
            else $error("trisect_leaf_fetch: a second leaf of thread %0d in flight", leaf_thread_i);
        end
      end
      assert ($onehot0(ic_fill_valid_i) && $onehot0(vc_fill_valid_i))
        else $error("trisect_leaf_fetch: more than one fill of a cache in one cycle");
      if (ic_rsp_valid_i) assert (ipend_q[irsp_s][irsp_j] && !ifill_q[irsp_s][irsp_j])
        else $error("trisect_leaf_fetch: index hit response for no waiting request");
      if (vc_rsp_valid_i) assert (vpend_q[vrsp_s][vrsp_j] && !vfill_q[vrsp_s][vrsp_j])
        else $error("trisect_leaf_fetch: vertex hit response for no waiting request");
      if (ic_acc) assert (ic_req_status_i <= 3'd2) else $error("trisect_leaf_fetch: index accept status");
      if (vc_acc) assert (vc_req_status_i <= 3'd2) else $error("trisect_leaf_fetch: vertex accept status");
      if (cur_valid_q) assert (rem_q != '0) else $error("trisect_leaf_fetch: issuer with an empty list");
      if (cur_valid_q) assert (vline_q == cline_q[$clog2(NCand)'($countones(rem_q ^ (rem_q - 1'b1)) - 1)])
        else $error("trisect_leaf_fetch: request line is not the lowest remaining candidate's");
    end
  end
`endif

endmodule
