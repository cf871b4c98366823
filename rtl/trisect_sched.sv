// Thread scheduler of the ray tracing unit (docs/unit.md "The scheduler and the top"): the
// thread table, the ray-state store, the node fetch, the leaf requests, the IU feeder, the
// stack orchestration and the hand-off of the finished packets' records. Simulator
// counterpart: Thread, Phase and the wake-up queue of cpp/sim/sim.cpp (P = PacketWidth^2 rays
// per thread); the functional rules are cpp/bvh/traverse.hpp's (node steps in
// trisect_tu_ctrl, test_triangle + accept_hit here, pop_visit here).
//
// A thread is in exactly one state at a time (tstate_e); each state waits for one event:
//   TLoad      the packet's rays from trisect_raygen (one per cycle, written to the store)
//   TNodeQ     the node queue: one node-cache request per cycle, queue order
//   TNodeWait  the node line (a hit's response by id, or the fill entry the miss / merge got)
//   TTuQ       the queue into trisect_tu_ctrl (bypassed when empty: the line goes in the
//              cycle it arrives)
//   TStep      the visit in trisect_tu_ctrl; its result pushes the far child (stack) and
//              starts the near visit, or pops
//   TCullQ     the IU feeder (ahead of the IU queue), after a leader probe that missed
//   TCullWait  the two culling results: both children out (or empty) pop, else the visit
//   TLeafQ     the leaf queue into trisect_leaf_fetch
//   TLeafWait  the leaf's triangles in the triangle buffer
//   TIuQ       the IU queue
//   TTest      the feeder issues ray by ray over the leaf's triangles, one request per Fold
//              cycles; the results update the records; the last result (through the scaled-t
//              multiplier) ends the wait
//   TPopQ      the queue to the stack's pop port
//   TPopWait   the pop response: per ray pop_visit = le(tnear, tbest * kSlabScale); no ray
//              left: pop again; empty stack: finish
//   TFinQ      the finish queue; TFin: the packet's records to trisect_result_wr
// Events of one cycle enter a queue in thread order (trisect_tid_queue), the simulator's
// wake-up order. Free threads take packets lowest id first.
//
// Per (thread, ray): the node step's ray state (1/d, par, free) and d (for the IU) in two
// trisect_sram (written by the generator; read by trisect_tu_ctrl's ray-state port and by the
// feeder); u, v in a third (written by IU results, read by the record sender); best t, its
// scaled copy mul(t, kSlabScale) (for the pop test of all P rays at once), the hit flag and
// the triangle in registers. Origin, tmin = 0 and tmax = +inf are the frame's.
//
// Frustum culling (Culling = 1, the paper's organisation; docs/unit.md "Frustum culling"): a
// packet's four corner directions are kept while it loads and trisect_frustum turns them
// into its planes (a queue of threads in front of it). A visit of at least ProbeMin rays by a
// packet with usable planes first sends its leader (lowest ray) alone: if the leader visits
// a child, the whole visit follows; if not, the IU tests both child boxes against the
// planes, and the visit follows with the culled children skipped, or, both out, the thread
// pops. The probe's own result is never pushed. A thread whose planes are still being built
// is not free for the next packet, so planes always belong to the packet in the thread.
//
// abort_i (an error or a soft reset ended the frame): no new packet starts (rays are taken
// and dropped), and every thread finishes at its next decision (instead of a visit or a pop);
// requests already offered to a block are completed, so every handshake rule holds and idle_o
// comes once the threads are free. Checks: a node reference >= SCENE_NODES, a leaf beyond
// SCENE_TRIANGLES or larger than MaxLeaf, a leaf with a bad vertex index (trisect_leaf_fetch)
// kill the thread and pulse scene_error_o.
module trisect_sched #(
  // Sizes from config/trisect.toml; the top overrides them.
  parameter int unsigned Threads       = trisect_unit_pkg::SimThreads,
  parameter int unsigned PacketWidth   = trisect_unit_pkg::SimPacketWidth,
  parameter int unsigned MaxLeaf       = trisect_unit_pkg::BvhMaxLeafSize,
  parameter int unsigned NodeLineBytes = trisect_unit_pkg::CacheNodeLineBytes,
  parameter int unsigned NodeMshrs     = trisect_unit_pkg::CacheNodeMshrs,
  parameter int unsigned MulStages     = trisect_pkg::IuMulStages,
  parameter int unsigned IuTagBits     = trisect_pkg::IuTagBits,
  // Frustum culling on (the top decides: IuCull and ProbeMin <= P); a probe needs ProbeMin rays.
  parameter bit          Culling       = 1'b0,
  parameter int unsigned ProbeMin      = 2,
  parameter int unsigned CoordBits     = 16,
  parameter int unsigned PixelBits     = 32,
  parameter int unsigned AddrBits      = 32,
  localparam int unsigned P            = PacketWidth * PacketWidth,
  localparam int unsigned TidBits      = (Threads > 1) ? $clog2(Threads) : 1,
  localparam int unsigned RayBits      = (P > 1) ? $clog2(P) : 1,
  localparam int unsigned CountBits    = $clog2(P + 1),
  localparam int unsigned TriBits      = (MaxLeaf > 1) ? $clog2(MaxLeaf) : 1,
  localparam int unsigned LeafCntBits  = $clog2(MaxLeaf + 1),
  localparam int unsigned NodeLineBits = NodeLineBytes * 8,
  localparam int unsigned NodeEnt      = 1 << $clog2(2 * NodeMshrs),
  localparam int unsigned NodeEntBits  = $clog2(NodeEnt),
  localparam int unsigned EntryBits    = 32 + 33 * P
) (
  input  logic                              clk_i,
  input  logic                              rst_ni,
  // frame (the configuration registers, stable while the frame runs)
  input  logic [CoordBits-1:0]              width_i,
  input  trisect_fp_pkg::fp_t [2:0]         origin_i,
  input  logic [AddrBits-1:0]               node_base_i,
  input  logic [31:0]                       scene_nodes_i,
  input  logic [31:0]                       scene_triangles_i,
  input  trisect_fp_pkg::fp_t               scene_bound_i,  // SCENE_BOUND; 0: no culling
  input  logic                              abort_i,
  output logic                              idle_o,         // every thread free, no packet loading
  output logic                              scene_error_o,  // pulse: a thread killed by a scene check
  // ray generator
  input  logic                              ray_valid_i,
  output logic                              ray_ready_o,
  input  logic [CoordBits-1:0]              ray_x_i,
  input  logic [CoordBits-1:0]              ray_y_i,
  input  logic                              ray_first_i,
  input  logic                              ray_last_i,
  input  logic [CountBits-1:0]              ray_count_i,
  input  trisect_fp_pkg::fp_t [2:0]         ray_d_i,
  input  trisect_fp_pkg::fp_t [2:0]         ray_inv_i,
  input  logic [2:0]                        ray_par_i,
  input  logic [2:0]                        ray_free_i,
  // frustum builder (trisect_frustum, tag = thread; its output is always taken)
  output logic                              fb_in_valid_o,
  input  logic                              fb_in_ready_i,
  output logic [TidBits-1:0]                fb_in_tag_o,
  output trisect_fp_pkg::fp_t [3:0][2:0]    fb_corner_o,
  output trisect_fp_pkg::fp_t               fb_mag_o,
  input  logic                              fb_out_valid_i,
  input  logic [TidBits-1:0]                fb_out_tag_i,
  input  logic                              fb_out_ok_i,
  input  trisect_fp_pkg::fp_t [3:0][3:0]    fb_plane_i,
  // node cache (trisect_cache, id = thread)
  output logic                              nc_req_valid_o,
  input  logic                              nc_req_ready_i,
  output logic [AddrBits-1:0]               nc_req_addr_o,
  output logic [TidBits-1:0]                nc_req_id_o,
  input  logic [2:0]                        nc_req_status_i,
  input  logic [NodeEntBits-1:0]            nc_req_entry_i,
  input  logic                              nc_rsp_valid_i,
  input  logic [TidBits-1:0]                nc_rsp_id_i,
  input  logic [NodeLineBits-1:0]           nc_rsp_data_i,
  input  logic [NodeEnt-1:0]                nc_fill_valid_i,
  input  logic [NodeEnt-1:0][NodeLineBits-1:0] nc_fill_data_i,
  // traversal control (trisect_tu_ctrl)
  output logic                              tu_req_valid_o,
  input  logic                              tu_req_ready_i,
  output logic [TidBits-1:0]                tu_req_tid_o,
  output logic [511:0]                      tu_req_node_o,
  output logic [P-1:0]                      tu_req_mask_o,
  output logic [1:0]                        tu_req_culled_o,
  input  logic                              rs_req_i,
  input  logic [TidBits-1:0]                rs_tid_i,
  input  logic [RayBits-1:0]                rs_ray_i,
  output trisect_fp_pkg::fp_t [2:0]         rs_o_o,
  output trisect_fp_pkg::fp_t [2:0]         rs_inv_o,
  output logic [2:0]                        rs_par_o,
  output logic [2:0]                        rs_free_o,
  output trisect_fp_pkg::fp_t               rs_tmin_o,
  output trisect_fp_pkg::fp_t               rs_tbest_o,
  input  logic                              tu_res_valid_i,
  output logic                              tu_res_ready_o,
  input  logic [TidBits-1:0]                tu_res_tid_i,
  input  logic                              tu_res_near_valid_i,
  input  logic [31:0]                       tu_res_near_ref_i,
  input  logic [P-1:0]                      tu_res_near_mask_i,
  input  logic                              tu_res_push_valid_i,
  input  logic [31:0]                       tu_res_push_ref_i,
  input  logic [P-1:0]                      tu_res_push_mask_i,
  input  trisect_fp_pkg::fp_t [P-1:0]       tu_res_push_tnear_i,
  // traversal stack (trisect_stack)
  output logic                              st_req_valid_o,
  input  logic                              st_req_ready_i,
  output logic [1:0]                        st_req_op_o,
  output logic [TidBits-1:0]                st_req_tid_o,
  output logic [EntryBits-1:0]              st_req_entry_o,
  input  logic                              st_rsp_valid_i,
  input  logic [TidBits-1:0]                st_rsp_tid_i,
  input  logic                              st_rsp_empty_i,
  input  logic [EntryBits-1:0]              st_rsp_entry_i,
  // leaf fetch and triangle buffer (trisect_leaf_fetch)
  output logic                              leaf_valid_o,
  input  logic                              leaf_ready_i,
  output logic [TidBits-1:0]                leaf_thread_o,
  output logic [26:0]                       leaf_first_o,
  output logic [LeafCntBits-1:0]            leaf_count_o,
  input  logic                              leaf_done_valid_i,
  input  logic [TidBits-1:0]                leaf_done_thread_i,
  input  logic                              leaf_done_err_i,
  output logic                              tri_rd_req_o,
  output logic [TidBits-1:0]                tri_rd_thread_o,
  output logic [TriBits-1:0]                tri_rd_tri_o,
  input  logic [287:0]                      tri_rd_data_i,
  // intersection unit (trisect_iu; triangle tests and culling requests)
  output logic                              iu_valid_o,
  input  logic                              iu_ready_i,
  output logic [IuTagBits-1:0]              iu_tag_o,
  output trisect_fp_pkg::fp_t [2:0]         iu_ray_o_o,
  output trisect_fp_pkg::fp_t [2:0]         iu_ray_d_o,
  output trisect_fp_pkg::fp_t               iu_tmin_o,
  output trisect_fp_pkg::fp_t               iu_tmax_o,
  output trisect_fp_pkg::fp_t [2:0]         iu_v0_o,
  output trisect_fp_pkg::fp_t [2:0]         iu_v1_o,
  output trisect_fp_pkg::fp_t [2:0]         iu_v2_o,
  output logic [31:0]                       iu_id_o,
  output logic                              iu_cull_o,
  output trisect_fp_pkg::fp_t [3:0][3:0]    iu_plane_o,
  output trisect_fp_pkg::fp_t [2:0]         iu_lo_o,
  output trisect_fp_pkg::fp_t [2:0]         iu_hi_o,
  input  logic                              iu_out_valid_i,
  output logic                              iu_out_ready_o,
  input  logic [IuTagBits-1:0]              iu_out_tag_i,
  input  logic                              iu_out_cull_i,
  input  logic                              iu_out_hit_i,
  input  trisect_fp_pkg::fp_t               iu_out_t_i,
  input  trisect_fp_pkg::fp_t               iu_out_u_i,
  input  trisect_fp_pkg::fp_t               iu_out_v_i,
  input  logic [31:0]                       iu_out_id_i,
  input  logic                              iu_out_outside_i,
  // hit records (trisect_result_wr)
  output logic                              rec_valid_o,
  input  logic                              rec_ready_i,
  output logic [PixelBits-1:0]              rec_pixel_o,
  output logic [31:0]                       rec_t_o,
  output logic [31:0]                       rec_u_o,
  output logic [31:0]                       rec_v_o,
  output logic [31:0]                       rec_prim_o
);

  import trisect_fp_pkg::*;

  localparam int unsigned Words    = Threads * P;             // ray-state words
  localparam int unsigned WBits    = (Words > 1) ? $clog2(Words) : 1;
  localparam int unsigned SideBits = $clog2(PacketWidth + 1);
  localparam int unsigned NodeSel  = NodeLineBytes / 64;       // nodes per node-cache line
  localparam fp_t PosInf    = '{sign: 1'b0, exp: '1, man: '0};
  localparam fp_t SlabScale = fp_t'(32'h3f80_0008);            // bvh::kSlabScale = 1 + 2^-20
  localparam logic [31:0] NoPrim = 32'hffff_ffff;
  localparam logic [1:0]  OpPush = 2'd0, OpPop = 2'd1;        // trisect_stack_pkg::stack_op_e
  localparam logic [2:0]  StHit = 3'd0, StMiss = 3'd1, StMerge = 3'd2;

  typedef enum logic [3:0] {
    TFree, TLoad, TNodeQ, TNodeWait, TTuQ, TStep, TCullQ, TCullWait, TLeafQ, TLeafWait, TIuQ,
    TTest, TPopQ, TPopWait, TFinQ, TFin
  } tstate_e;

  // ---------------------------------------------------------------- helpers
  // The comparator's predicates (trisect_fp_cmp, docs/fp-semantics.md): subnormals read as
  // zero, -0 == +0, false on NaN.
  function automatic logic [1:0] fp_lt_eq(input fp_t a, input fp_t b);
    /* verilator lint_off UNUSEDSIGNAL */
    fp_class_t ca, cb;  // the inf bit is not needed: magnitudes order infinities
    /* verilator lint_on UNUSEDSIGNAL */
    logic lt, eq, mag_lt, mag_eq;
    ca = classify(a);
    cb = classify(b);
    mag_lt = {a.exp, a.man} < {b.exp, b.man};
    mag_eq = {a.exp, a.man} == {b.exp, b.man};
    if (ca.zero && cb.zero) begin
      lt = 1'b0;
      eq = 1'b1;
    end else if (ca.zero || cb.zero) begin
      // one zero (a subnormal reads as zero): the other's sign decides
      lt = ca.zero ? !b.sign : a.sign;
      eq = 1'b0;
    end else if (a.sign != b.sign) begin
      lt = a.sign;
      eq = 1'b0;
    end else begin
      lt = a.sign ? (!mag_lt && !mag_eq) : mag_lt;
      eq = mag_eq;
    end
    return {!ca.nan && !cb.nan && lt, !ca.nan && !cb.nan && eq};
  endfunction

  function automatic logic [RayBits-1:0] lowest(input logic [P-1:0] m);
    logic [RayBits-1:0] r;
    r = '0;
    for (int i = P - 1; i >= 0; i--) begin
      if (m[i]) r = RayBits'(i);
    end
    return r;
  endfunction

  function automatic logic [WBits-1:0] waddr(input logic [TidBits-1:0] t, input logic [RayBits-1:0] r);
    return WBits'(32'(t) * P + 32'(r));
  endfunction

  // bvh.hpp references: bit 31 leaf; a leaf's first triangle in bits 30..4, count in 3..0.
  // A state change is a one-hot move (bit s: to state s), so each queue's push is an OR of
  // the events that lead into it, and no event that cannot (a node request's acceptance
  // cannot lead to the pop queue) is in its logic.
  localparam int unsigned NStates = int'(TFin) + 1;  // TFin is the last state
  typedef logic [NStates-1:0] move_t;
  function automatic move_t to(input tstate_e s);
    return move_t'(1) << s;
  endfunction

  // Where a visit of ref goes: the node queue, the leaf queue, or (abort, failed check) finish.
  typedef struct packed {
    move_t mv;
    logic  bad;
  } visit_t;
  function automatic visit_t visit(input logic [31:0] r, input logic abort);
    visit_t v;
    trisect_node_pkg::node_ref_t nr;
    logic [32:0] end_tri;
    nr      = trisect_node_pkg::node_ref_t'(r);
    end_tri = 33'(nr.first) + 33'(nr.count);
    if (!nr.leaf) v.bad = r >= scene_nodes_i;
    else          v.bad = nr.count == 4'd0 || 32'(nr.count) > MaxLeaf || end_tri > 33'(scene_triangles_i);
    v.mv = (v.bad || abort) ? to(TFinQ) : nr.leaf ? to(TLeafQ) : to(TNodeQ);
    return v;
  endfunction

  // ---------------------------------------------------------------- thread table
  tstate_e [Threads-1:0]                st_q, st_d;
  logic [Threads-1:0][31:0]             ref_q;      // node or leaf being visited
  // Its node's byte address, registered with it: the adder is not in the node request's path
  // (the request's address decides the cache's ready in the same cycle). NODE_BASE cannot
  // change while a frame runs (a write then gets SLVERR), so it is the address of ref_q.
  logic [Threads-1:0][AddrBits-1:0]     naddr_q;
  logic [Threads-1:0][P-1:0]            mask_q;     // rays taking part in the visit
  logic [Threads-1:0][CountBits-1:0]    cnt_q;      // rays of the packet
  logic [Threads-1:0][PixelBits-1:0]    pix0_q;     // pixel index of ray 0
  logic [Threads-1:0][SideBits-1:0]     wp_q;       // pixels per packet row (edge: fewer)
  logic [Threads-1:0]                   hitwait_q;  // node request was a hit (else a fill)
  logic [Threads-1:0][NodeEntBits-1:0]  went_q;     // its fill entry
  logic [Threads-1:0][511:0]            nline_q;    // the node, once it arrived
  // per ray: best t (+inf without a hit), its scaled copy, hit flag, triangle
  fp_t [Threads-1:0][P-1:0]             tb_q, ts_q;
  logic [Threads-1:0][P-1:0]            hit_q;
  logic [Threads-1:0][P-1:0][31:0]      prim_q;
  // frustum culling (all constant without Culling)
  fp_t [Threads-1:0][3:0][3:0]          fr_q;       // the corners (in plane k's n) while loading, then the planes
  logic [Threads-1:0]                   fok_q;      // the planes are usable
  logic [Threads-1:0]                   fbusy_q;    // queued for the builder or in it
  logic [Threads-1:0]                   many_q;     // the visit has >= ProbeMin rays
  logic [Threads-1:0][P-1:0]            lead_q;     // its lowest ray
  logic [Threads-1:0]                   probed_q;   // this visit's leader probe was sent
  logic [Threads-1:0]                   inprobe_q;  // the visit in trisect_tu_ctrl is the probe
  logic [Threads-1:0][1:0]              culled_q;   // children outside the planes

  logic [Threads-1:0] free_mask;
  logic               free_any;
  logic [TidBits-1:0] free_tid;
  always_comb begin
    free_any = 1'b0;
    free_tid = '0;
    for (int t = Threads - 1; t >= 0; t--) begin
      free_mask[t] = st_q[t] == TFree && !fbusy_q[t];
      if (free_mask[t]) begin
        free_any = 1'b1;
        free_tid = TidBits'(t);
      end
    end
  end

  // ---------------------------------------------------------------- ray loader
  logic               ld_active_q;   // a packet is being loaded into ld_tid_q
  logic [TidBits-1:0] ld_tid_q, ld_tid;
  logic [RayBits-1:0] ld_ray_q, ld_ray;
  logic               ray_take, ld_into;
  logic [PixelBits-1:0] ld_pix0;
  logic [CoordBits-1:0] ld_room;
  logic [SideBits-1:0]  ld_wp;

  assign ray_ready_o = ld_active_q || free_any || abort_i;
  assign ray_take    = ray_valid_i && ray_ready_o;
  // abort: a packet not yet started is dropped
  assign ld_into     = ray_take && (ld_active_q || (free_any && !abort_i));
  assign ld_tid      = ld_active_q ? ld_tid_q : free_tid;
  assign ld_ray      = ld_active_q ? ld_ray_q : '0;
  assign ld_pix0     = PixelBits'(32'(ray_y_i) * 32'(width_i) + 32'(ray_x_i));
  assign ld_room     = width_i - ray_x_i;
  assign ld_wp       = (32'(ld_room) < PacketWidth) ? SideBits'(ld_room) : SideBits'(PacketWidth);

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      ld_active_q <= 1'b0;
      ld_tid_q    <= '0;
      ld_ray_q    <= '0;
    end else if (ld_into) begin
      ld_active_q <= !ray_last_i;
      ld_tid_q    <= ld_tid;
      ld_ray_q    <= ld_ray + 1'b1;
    end
  end

  // ---------------------------------------------------------------- frustum builder
  // A packet of two rows and two columns at least gets planes. Its corner rays 0, w - 1,
  // n - 1 and n - w (in order around it) are kept in the thread's plane slots as they load;
  // after the last ray the thread waits in the builder's queue.
  logic [Threads-1:0]   fr_push;
  logic                 frq_valid, frq_pop;
  logic [TidBits-1:0]   frq_head;
  logic [CountBits-1:0] ld_n;
  logic [SideBits-1:0]  ld_w;
  logic                 bound_ok;
  assign ld_n     = ld_active_q ? cnt_q[ld_tid] : ray_count_i;
  assign ld_w     = ld_active_q ? wp_q[ld_tid] : ld_wp;
  assign bound_ok = {scene_bound_i.exp, scene_bound_i.man} != '0;
  always_comb begin
    for (int unsigned t = 0; t < Threads; t++) begin
      fr_push[t] = Culling && ld_into && ray_last_i && !abort_i && ld_tid == TidBits'(t) &&
                   32'(ld_w) >= 2 && 32'(ld_n) > 32'(ld_w) && bound_ok;
    end
  end

  // The planes' magnitude bound (model::frustum_magnitude): the largest |coordinate| of the
  // scene bound and the origin, NaN as +inf.
  function automatic logic [30:0] magnitude(input logic [30:0] a);  // |v|: exponent and mantissa
    return (a >= 31'h7f80_0000) ? 31'h7f80_0000 : a;
  endfunction
  logic [30:0] mag;
  always_comb begin
    mag = magnitude({scene_bound_i.exp, scene_bound_i.man});
    for (int unsigned i = 0; i < 3; i++) begin
      if (magnitude({origin_i[i].exp, origin_i[i].man}) > mag) mag = magnitude({origin_i[i].exp, origin_i[i].man});
    end
  end

  assign fb_in_valid_o = frq_valid;
  assign fb_in_tag_o   = frq_valid ? frq_head : '0;
  assign fb_mag_o      = frq_valid ? fp_t'({1'b0, mag}) : '0;
  always_comb begin
    for (int unsigned k = 0; k < 4; k++) fb_corner_o[k] = frq_valid ? fr_q[frq_head][k][2:0] : '0;
  end
  assign frq_pop = frq_valid && fb_in_ready_i;

  // Ray state stores: written by the loader (port a), read on port b.
  logic [101:0] rs_rdata;
  logic [95:0]  d_rdata;
  logic [WBits-1:0] ld_addr;
  assign ld_addr = waddr(ld_tid, ld_ray);

  logic [101:0] rs_a_rdata_unused;
  trisect_sram #(.Words(Words), .Width(102), .Ports(2)) u_rs_store (
    .clk_i,
    .a_req_i  (ld_into),
    .a_we_i   (1'b1),
    .a_addr_i (ld_addr),
    .a_wdata_i({ray_par_i, ray_free_i, ray_inv_i}),
    .a_wmask_i(1'b1),
    .a_rdata_o(rs_a_rdata_unused),
    .b_req_i  (rs_req_i),
    .b_addr_i (waddr(rs_tid_i, rs_ray_i)),
    .b_rdata_o(rs_rdata)
  );

  // ---------------------------------------------------------------- node fetch
  logic               nq_valid, nq_pop;
  logic [TidBits-1:0] nq_head;
  logic [AddrBits-1:0] nq_addr;
  logic               nc_acc;
  assign nq_addr        = naddr_q[nq_head];
  assign nc_req_valid_o = nq_valid;
  assign nc_req_addr_o  = nq_valid ? nq_addr : '0;
  assign nc_req_id_o    = nq_head;
  assign nc_acc         = nq_valid && nc_req_ready_i;
  assign nq_pop         = nc_acc;

  // Node lines back: a hit's response (by id) or the fill entry's line; several threads may
  // get theirs in one cycle (merged fills, a hit beside a fill).
  logic [Threads-1:0]        arr;
  logic [Threads-1:0][511:0] arr_node;
  always_comb begin
    for (int unsigned t = 0; t < Threads; t++) begin
      logic [NodeLineBits-1:0] line;
      logic [31:0]             sel;
      arr[t] = st_q[t] == TNodeWait &&
               (hitwait_q[t] ? (nc_rsp_valid_i && nc_rsp_id_i == TidBits'(t)) : nc_fill_valid_i[went_q[t]]);
      line = hitwait_q[t] ? nc_rsp_data_i : nc_fill_data_i[went_q[t]];
      sel  = (32'(node_base_i >> 6) + ref_q[t]) % NodeSel;
      arr_node[t] = line[512 * sel +: 512];
    end
  end

  // ---------------------------------------------------------------- into trisect_tu_ctrl
  logic               tq_valid, tq_pop;
  logic [TidBits-1:0] tq_head;
  logic               arr_any, tu_fire, tu_bypass;
  logic [TidBits-1:0] arr_tid, tu_tid;
  always_comb begin
    arr_any = 1'b0;
    arr_tid = '0;
    for (int t = Threads - 1; t >= 0; t--) begin
      if (arr[t]) begin
        arr_any = 1'b1;
        arr_tid = TidBits'(t);
      end
    end
  end
  assign tu_bypass       = !tq_valid && arr_any;   // queue empty: the arriving line goes in now
  assign tu_tid          = tq_valid ? tq_head : arr_tid;
  assign tu_req_valid_o  = tq_valid || arr_any;
  assign tu_req_tid_o    = tu_req_valid_o ? tu_tid : '0;
  assign tu_req_node_o   = !tu_req_valid_o ? '0 : (tq_valid ? nline_q[tq_head] : arr_node[arr_tid]);
  // A probe sends the leader alone; the visit after it the whole mask with the culled children.
  logic tu_probe;
  assign tu_probe        = Culling && tu_req_valid_o && fok_q[tu_tid] && many_q[tu_tid] && !probed_q[tu_tid];
  assign tu_req_mask_o   = !tu_req_valid_o ? '0 : (tu_probe ? lead_q[tu_tid] : mask_q[tu_tid]);
  assign tu_req_culled_o = (Culling && tu_req_valid_o) ? culled_q[tu_tid] : 2'b00;
  assign tu_fire         = tu_req_valid_o && tu_req_ready_i;
  assign tq_pop          = tu_fire && tq_valid;

  // Ray-state port: data the cycle after the read.
  logic [TidBits-1:0] rs_tid_q;
  logic [RayBits-1:0] rs_ray_q;
  always_ff @(posedge clk_i) begin
    if (rs_req_i) begin
      rs_tid_q <= rs_tid_i;
      rs_ray_q <= rs_ray_i;
    end
  end
  assign rs_o_o     = origin_i;
  assign rs_inv_o   = rs_rdata[95:0];
  assign rs_free_o  = rs_rdata[98:96];
  assign rs_par_o   = rs_rdata[101:99];
  assign rs_tmin_o  = '0;
  assign rs_tbest_o = tb_q[rs_tid_q][rs_ray_q];

  // ---------------------------------------------------------------- stack port
  // One request per cycle: the far child of a visit result (push), or the pop queue's head.
  // A request offered and refused is offered again, unchanged (the stack's hold rule).
  logic               pq_valid, pq_pop;
  logic [TidBits-1:0] pq_head;
  logic               push_want, sel_push, st_fire, push_fire;
  logic [1:0]         lock_q;  // 0 none, 1 push held, 2 pop held
  logic               res_probe;  // the result is a leader probe's: never pushed
  assign res_probe      = Culling && tu_res_valid_i && inprobe_q[tu_res_tid_i];
  assign push_want      = tu_res_valid_i && tu_res_push_valid_i && !res_probe;
  assign sel_push       = (lock_q == 2'd1) || (lock_q == 2'd0 && push_want);
  assign st_req_valid_o = sel_push ? push_want : pq_valid;
  assign st_req_op_o    = sel_push ? OpPush : OpPop;
  assign st_req_tid_o   = !st_req_valid_o ? '0 : (sel_push ? tu_res_tid_i : pq_head);
  assign st_req_entry_o = (st_req_valid_o && sel_push) ?
                          {tu_res_push_mask_i, tu_res_push_tnear_i, tu_res_push_ref_i} : '0;
  assign st_fire        = st_req_valid_o && st_req_ready_i;
  assign push_fire      = st_fire && sel_push;
  assign pq_pop         = st_fire && !sel_push;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      lock_q <= 2'd0;
    end else begin
      lock_q <= (st_req_valid_o && !st_req_ready_i) ? (sel_push ? 2'd1 : 2'd2) : 2'd0;
    end
  end

  // Visit results: taken when no push is needed or the push goes to the stack now.
  logic res_take;
  assign tu_res_ready_o = tu_res_valid_i && (!tu_res_push_valid_i || res_probe || push_fire);
  assign res_take       = tu_res_ready_o;

  // Pop responses: the rays of the entry still worth visiting (pop_visit).
  logic [31:0]  rsp_ref;
  logic [P-1:0] rsp_mask, rsp_vis;
  fp_t [P-1:0]  rsp_tnear;
  assign rsp_ref   = st_rsp_entry_i[31:0];
  assign rsp_tnear = st_rsp_entry_i[32 +: 32 * P];
  assign rsp_mask  = st_rsp_entry_i[32 + 32 * P +: P];
  always_comb begin
    for (int unsigned r = 0; r < P; r++) begin
      logic [1:0] c;
      c = fp_lt_eq(rsp_tnear[r], ts_q[st_rsp_tid_i][r]);
      rsp_vis[r] = rsp_mask[r] && (c[1] || c[0]);  // le
    end
  end

  // ---------------------------------------------------------------- leaf requests
  logic               lq_valid, lq_pop;
  logic [TidBits-1:0] lq_head;
  assign leaf_valid_o  = lq_valid;
  assign leaf_thread_o = lq_head;
  assign leaf_first_o  = lq_valid ? ref_q[lq_head][30:4] : '0;
  assign leaf_count_o  = lq_valid ? LeafCntBits'(ref_q[lq_head][3:0]) : '0;
  assign lq_pop        = lq_valid && leaf_ready_i;

  // ---------------------------------------------------------------- IU feeder
  // A thread at the IU queue's head is taken when the feeder is idle; its tests are issued ray
  // by ray (ascending) over the leaf's triangles (ascending), each a triangle-buffer read and
  // a d read, the request to the IU the cycle after (held in f_hold_q while the IU is not
  // ready). At most one request is between read and acceptance. A thread at the culling
  // queue's head goes first: its two requests (child 0, then 1) take the planes and the
  // child's box from the thread's registers, which do not change while it waits.
  logic               iq_valid, iq_pop, cq_valid, cq_pop;
  logic [TidBits-1:0] iq_head, cq_head;
  logic               f_busy_q, f_s1_q, f_hv_q, f_cull_q, f_s1_cull_q;
  logic [TidBits-1:0] f_tid_q, f_s1_tid_q;
  logic [P-1:0]       f_rem_q;
  logic [TriBits-1:0] f_tri_q;   // the triangle, or the child of a culling job
  logic [31:0]        f_id_q, f_s1_id_q;
  logic               f_issue, f_last_issue, iu_acc, f_s1_c_q;
  logic [TriBits-1:0] f_n1;      // triangles of the leaf - 1 (culling: 1)
  typedef struct packed {
    fp_t [2:0]   d;
    logic [287:0] tris;
    logic [31:0] id;
    logic        cull;
    logic [TidBits-1:0] tid;     // culling: the thread and child the planes and box are of
    logic        c;
  } iu_pay_t;
  iu_pay_t f_hold_q, f_pay;
  logic [IuTagBits-1:0] f_seq_q;

  assign f_n1         = f_cull_q ? TriBits'(1) : TriBits'(ref_q[f_tid_q][3:0] - 4'd1);
  assign cq_pop       = cq_valid && !f_busy_q;
  assign iq_pop       = iq_valid && !f_busy_q && !cq_valid;
  assign iu_valid_o   = f_hv_q || f_s1_q;
  assign iu_acc       = iu_valid_o && iu_ready_i;
  assign f_issue      = f_busy_q && (!iu_valid_o || iu_acc);
  assign f_last_issue = f_issue && f_tri_q == f_n1 && (f_cull_q || (f_rem_q & (f_rem_q - 1'b1)) == '0);
  assign f_pay        = f_hv_q ? f_hold_q : '{d: d_rdata, tris: tri_rd_data_i, id: f_s1_id_q,
                                               cull: f_s1_cull_q, tid: f_s1_tid_q, c: f_s1_c_q};

  assign tri_rd_req_o    = f_issue && !f_cull_q;
  assign tri_rd_thread_o = f_tid_q;
  assign tri_rd_tri_o    = f_tri_q;

  logic [95:0] d_a_rdata_unused;
  trisect_sram #(.Words(Words), .Width(96), .Ports(2)) u_d_store (
    .clk_i,
    .a_req_i  (ld_into),
    .a_we_i   (1'b1),
    .a_addr_i (ld_addr),
    .a_wdata_i(ray_d_i),
    .a_wmask_i(1'b1),
    .a_rdata_o(d_a_rdata_unused),
    .b_req_i  (f_issue && !f_cull_q),
    .b_addr_i (waddr(f_tid_q, lowest(f_rem_q))),
    .b_rdata_o(d_rdata)
  );

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      f_busy_q <= 1'b0;
      f_s1_q   <= 1'b0;
      f_hv_q   <= 1'b0;
      f_seq_q  <= '0;
    end else begin
      f_s1_q <= f_issue;
      f_hv_q <= iu_valid_o && !iu_acc;
      if (iu_acc) f_seq_q <= f_seq_q + 1'b1;
      if (iq_pop || cq_pop) f_busy_q <= 1'b1;
      else if (f_last_issue) f_busy_q <= 1'b0;
    end
  end
  always_ff @(posedge clk_i) begin
    if (cq_pop) begin
      f_cull_q <= 1'b1;
      f_tid_q  <= cq_head;
      f_rem_q  <= '0;
      f_tri_q  <= '0;
      f_id_q   <= '0;
    end else if (iq_pop) begin
      f_cull_q <= 1'b0;
      f_tid_q  <= iq_head;
      f_rem_q  <= mask_q[iq_head];
      f_tri_q  <= '0;
      f_id_q   <= 32'(ref_q[iq_head][30:4]);
    end else if (f_issue) begin
      if (f_tri_q == f_n1) begin
        f_tri_q <= '0;
        f_rem_q <= f_rem_q & (f_rem_q - 1'b1);
        f_id_q  <= 32'(ref_q[f_tid_q][30:4]);
      end else begin
        f_tri_q <= f_tri_q + 1'b1;
        f_id_q  <= f_id_q + 32'd1;
      end
    end
    if (f_issue) begin
      f_s1_id_q   <= f_id_q;
      f_s1_cull_q <= f_cull_q;
      f_s1_tid_q  <= f_tid_q;
      f_s1_c_q    <= f_tri_q[0];
    end
    if (iu_valid_o && !iu_acc) f_hold_q <= f_pay;
  end

  logic iu_test;
  logic [191:0] cull_box;
  assign iu_test    = iu_valid_o && !f_pay.cull;
  assign iu_cull_o  = iu_valid_o && f_pay.cull;
  assign cull_box   = nline_q[f_pay.tid][192 * f_pay.c +: 192];  // bvh.hpp: box c = lo.xyz, hi.xyz
  assign iu_tag_o   = iu_valid_o ? f_seq_q : '0;
  assign iu_ray_o_o = iu_test ? origin_i : '0;
  assign iu_ray_d_o = iu_test ? f_pay.d : '0;
  assign iu_tmin_o  = '0;                          // +0: the primary ray's tmin
  assign iu_tmax_o  = iu_test ? PosInf : '0;       // +inf: tmax
  assign iu_v0_o    = iu_test ? f_pay.tris[95:0] : '0;
  assign iu_v1_o    = iu_test ? f_pay.tris[191:96] : '0;
  assign iu_v2_o    = iu_test ? f_pay.tris[287:192] : '0;
  assign iu_id_o    = iu_test ? f_pay.id : '0;
  assign iu_plane_o = iu_cull_o ? fr_q[f_pay.tid] : '0;
  assign iu_lo_o    = iu_cull_o ? cull_box[95:0] : '0;
  assign iu_hi_o    = iu_cull_o ? cull_box[191:96] : '0;

  // ---------------------------------------------------------------- IU results
  // In request order, so a second iterator walks the same (thread, ray, triangle) sequence:
  // the threads in feeder order (a FIFO), rays ascending, the leaf's triangles; a culling
  // job's two results set its culled bits.
  logic               r_valid, r_pop, r_started_q, r_cull, r_c_q;
  logic [TidBits-1:0] r_tid;
  logic [P-1:0]       r_rem_q, r_rem;
  logic [TriBits-1:0] r_tri_q;
  logic [RayBits-1:0] r_ray;
  logic               r_last_tri, r_last, r_acc;
  logic [IuTagBits-1:0] r_seq_q;
  logic [$clog2(Threads + 1)-1:0] r_count_unused;

  trisect_fifo #(.Width(TidBits + 1), .Depth(Threads)) u_res_threads (
    .clk_i, .rst_ni,
    .alloc_i(1'b0), .early_i(1'b0),
    .push_i (iq_pop || cq_pop),
    .data_i (cq_pop ? {1'b1, cq_head} : {1'b0, iq_head}),
    .pop_i  (r_pop),
    .valid_o(r_valid),
    .data_o ({r_cull, r_tid}),
    .count_o(r_count_unused)
  );

  assign iu_out_ready_o = 1'b1;  // the records always take a result
  assign r_rem      = r_started_q ? r_rem_q : mask_q[r_tid];
  assign r_ray      = lowest(r_rem);
  assign r_last_tri = r_tri_q == TriBits'(ref_q[r_tid][3:0] - 4'd1);
  assign r_last     = r_cull ? r_c_q : r_last_tri && (r_rem & (r_rem - 1'b1)) == '0;
  assign r_pop      = iu_out_valid_i && r_last;

  // The children of the culling thread's node that need no visit: empty (the padding leaf) or
  // outside the planes (child 0's result came the cycle before at the latest).
  logic [1:0] r_empty, r_out;
  for (genvar c = 0; c < 2; c++) begin : gen_cull_empty
    assign r_empty[c] = trisect_node_pkg::is_empty(trisect_node_pkg::child_ref(nline_q[r_tid], c));
  end
  assign r_out = r_empty | {iu_out_outside_i, culled_q[r_tid][0]};

  // accept_hit: no hit yet, or strictly nearer, or as near with a smaller triangle index
  always_comb begin
    logic [1:0] c;
    c = fp_lt_eq(iu_out_t_i, tb_q[r_tid][r_ray]);
    r_acc = iu_out_valid_i && iu_out_hit_i &&
            (!hit_q[r_tid][r_ray] || c[1] || (c[0] && iu_out_id_i < prim_q[r_tid][r_ray]));
  end

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      r_started_q <= 1'b0;
      r_rem_q     <= '0;
      r_tri_q     <= '0;
      r_seq_q     <= '0;
      r_c_q       <= 1'b0;
    end else if (iu_out_valid_i) begin
      r_seq_q <= r_seq_q + 1'b1;
      if (r_cull) begin
        r_c_q <= !r_c_q;
      end else if (r_last) begin
        r_started_q <= 1'b0;
        r_tri_q     <= '0;
      end else if (r_last_tri) begin
        r_started_q <= 1'b1;
        r_rem_q     <= r_rem & (r_rem - 1'b1);
        r_tri_q     <= '0;
      end else begin
        r_started_q <= 1'b1;
        r_rem_q     <= r_rem;
        r_tri_q     <= r_tri_q + 1'b1;
      end
    end
  end

  // u, v of the records: written by accepted results, read by the record sender. The write
  // is registered first (accept_hit decides late in the cycle and every bit of the store
  // has its enable); the sender reads a thread's u, v only after its last result has been
  // through the scaled-t multiplier and the stack, cycles later (asserted below).
  logic [63:0] uv_rdata, uv_a_rdata_unused;
  logic        s_issue;
  logic [WBits-1:0] s_addr;
  logic        uv_we_q;
  logic [WBits-1:0] uv_wa_q;
  logic [63:0] uv_wd_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) uv_we_q <= 1'b0;
    else         uv_we_q <= r_acc;
  end
  always_ff @(posedge clk_i) begin
    uv_wa_q <= waddr(r_tid, r_ray);
    uv_wd_q <= {iu_out_v_i, iu_out_u_i};
  end
  trisect_sram #(.Words(Words), .Width(64), .Ports(2)) u_uv_store (
    .clk_i,
    .a_req_i  (uv_we_q),
    .a_we_i   (1'b1),
    .a_addr_i (uv_wa_q),
    .a_wdata_i(uv_wd_q),
    .a_wmask_i(1'b1),
    .a_rdata_o(uv_a_rdata_unused),
    .b_req_i  (s_issue),
    .b_addr_i (s_addr),
    .b_rdata_o(uv_rdata)
  );

  // The scaled best t for the pop test, mul(t, kSlabScale) on the FP multiplier; every result
  // goes through it (the tag says whether to write and whether the leaf ends), so the
  // thread's leaf ends in the cycle its last scaled t is written.
  logic               sc_valid, sc_wr, sc_last;
  logic [TidBits-1:0] sc_tid;
  logic [RayBits-1:0] sc_ray;
  fp_t                sc_y;
  trisect_fp_mul #(.Stages(MulStages), .TagBits(2 + TidBits + RayBits)) u_scale (
    .clk_i, .rst_ni,
    .valid_i(iu_out_valid_i && !r_cull),
    .a_i    (iu_out_t_i),
    .b_i    (SlabScale),
    .tag_i  ({r_acc, r_last, r_tid, r_ray}),
    .valid_o(sc_valid),
    .y_o    (sc_y),
    .tag_o  ({sc_wr, sc_last, sc_tid, sc_ray})
  );

  // ---------------------------------------------------------------- record sender
  // The finish queue's head thread: its P records in ray order, pixel y * width + x walked
  // from ray 0's; a uv read, the record the cycle after (held while the writer is not ready).
  logic               fq_valid, fq_pop;
  logic [TidBits-1:0] fq_head;
  logic               s_busy_q, s_s1_q, s_hv_q, s_last_issue, rec_fire;
  logic [TidBits-1:0] s_tid_q;
  logic [RayBits-1:0] s_r_q;
  logic [PixelBits-1:0] s_pix_q;
  logic [SideBits-1:0] s_col_q;
  typedef struct packed {
    logic [TidBits-1:0]   tid;
    logic [RayBits-1:0]   r;
    logic                 last;
    logic [PixelBits-1:0] pix;
  } s1_t;
  s1_t s1_q;
  typedef struct packed {
    logic [TidBits-1:0]   tid;
    logic                 last;
    logic [PixelBits-1:0] pix;
    logic [31:0]          t, u, v, prim;
  } rec_t;
  rec_t s_hold_q, s_rec;

  assign fq_pop       = fq_valid && !s_busy_q;
  assign rec_valid_o  = s_hv_q || s_s1_q;
  assign rec_fire     = rec_valid_o && rec_ready_i;
  assign s_issue      = s_busy_q && (!rec_valid_o || rec_fire);
  assign s_last_issue = s_issue && 32'(s_r_q) + 1 == 32'(cnt_q[s_tid_q]);
  assign s_addr       = waddr(s_tid_q, s_r_q);
  always_comb begin
    logic h;
    h = hit_q[s1_q.tid][s1_q.r];
    s_rec = '{tid: s1_q.tid, last: s1_q.last, pix: s1_q.pix,
              t: h ? tb_q[s1_q.tid][s1_q.r] : PosInf,
              u: h ? uv_rdata[31:0] : '0, v: h ? uv_rdata[63:32] : '0,
              prim: h ? prim_q[s1_q.tid][s1_q.r] : NoPrim};
    if (s_hv_q) s_rec = s_hold_q;
  end
  assign rec_pixel_o = rec_valid_o ? s_rec.pix : '0;
  assign rec_t_o     = rec_valid_o ? s_rec.t : '0;
  assign rec_u_o     = rec_valid_o ? s_rec.u : '0;
  assign rec_v_o     = rec_valid_o ? s_rec.v : '0;
  assign rec_prim_o  = rec_valid_o ? s_rec.prim : '0;

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      s_busy_q <= 1'b0;
      s_s1_q   <= 1'b0;
      s_hv_q   <= 1'b0;
    end else begin
      s_s1_q <= s_issue;
      s_hv_q <= rec_valid_o && !rec_fire;
      if (fq_pop) s_busy_q <= 1'b1;
      else if (s_last_issue) s_busy_q <= 1'b0;
    end
  end
  always_ff @(posedge clk_i) begin
    if (fq_pop) begin
      s_tid_q <= fq_head;
      s_r_q   <= '0;
      s_pix_q <= pix0_q[fq_head];
      s_col_q <= '0;
    end else if (s_issue) begin
      s_r_q <= s_r_q + 1'b1;
      if (s_col_q + 1'b1 == wp_q[s_tid_q]) begin
        s_col_q <= '0;
        s_pix_q <= s_pix_q + PixelBits'(width_i) - PixelBits'(wp_q[s_tid_q]) + 1'b1;
      end else begin
        s_col_q <= s_col_q + 1'b1;
        s_pix_q <= s_pix_q + 1'b1;
      end
    end
    if (s_issue) s1_q <= '{tid: s_tid_q, r: s_r_q, last: s_last_issue, pix: s_pix_q};
    if (rec_valid_o && !rec_fire) s_hold_q <= s_rec;
  end

  // ---------------------------------------------------------------- events -> next state
  visit_t v_root, v_near, v_pop;
  move_t  pop_again;  // after a leaf or an empty visit: the next stack entry, or finish on abort
  assign v_root    = visit(32'd0, abort_i);
  assign v_near    = visit(tu_res_near_ref_i, abort_i);
  assign v_pop     = visit(rsp_ref, abort_i);
  assign pop_again = abort_i ? to(TFinQ) : to(TPopQ);

  logic [Threads-1:0]        kill;
  move_t [Threads-1:0]       mv;  // the thread's move this cycle ('0: it stays)
  always_comb begin
    for (int unsigned t = 0; t < Threads; t++) begin
      logic [TidBits-1:0] tt;
      tt = TidBits'(t);
      mv[t]   = '0;
      kill[t] = 1'b0;
      unique case (st_q[t])
        TFree: begin
          if (ld_into && ld_tid == tt) mv[t] = ray_last_i ? v_root.mv : to(TLoad);
          if (ld_into && ld_tid == tt && ray_last_i) kill[t] = v_root.bad;
        end
        TLoad: begin
          if (ld_into && ld_tid == tt && ray_last_i) begin
            mv[t]   = v_root.mv;
            kill[t] = v_root.bad;
          end
        end
        TNodeQ:    if (nc_acc && nq_head == tt) mv[t] = to(TNodeWait);
        TNodeWait: if (arr[t]) mv[t] = (tu_fire && tu_bypass && arr_tid == tt) ? to(TStep) : to(TTuQ);
        TTuQ:      if (tq_pop && tq_head == tt) mv[t] = to(TStep);
        TStep: begin
          if (res_take && tu_res_tid_i == tt && res_probe) begin
            // the leader visits a child: the whole visit; it visits none: culling
            mv[t] = abort_i ? to(TFinQ) : tu_res_near_valid_i ? to(TTuQ) : to(TCullQ);
          end else if (res_take && tu_res_tid_i == tt) begin
            if (tu_res_near_valid_i) begin
              mv[t]   = v_near.mv;
              kill[t] = v_near.bad;
            end else begin
              mv[t] = pop_again;
            end
          end
        end
        TCullQ:    if (cq_pop && cq_head == tt) mv[t] = to(TCullWait);
        TCullWait: begin
          if (iu_out_valid_i && r_cull && r_c_q && r_tid == tt)
            mv[t] = (r_out == 2'b11) ? pop_again : abort_i ? to(TFinQ) : to(TTuQ);
        end
        TLeafQ:    if (lq_pop && lq_head == tt) mv[t] = to(TLeafWait);
        TLeafWait: begin
          if (leaf_done_valid_i && leaf_done_thread_i == tt) begin
            mv[t]   = (leaf_done_err_i || abort_i) ? to(TFinQ) : to(TIuQ);
            kill[t] = leaf_done_err_i;
          end
        end
        TIuQ:      if (iq_pop && iq_head == tt) mv[t] = to(TTest);
        TTest:     if (sc_valid && sc_last && sc_tid == tt) mv[t] = pop_again;
        TPopQ:     if (pq_pop && pq_head == tt) mv[t] = to(TPopWait);
        TPopWait: begin
          if (st_rsp_valid_i && st_rsp_tid_i == tt) begin
            if (st_rsp_empty_i) begin
              mv[t] = to(TFinQ);
            end else if (rsp_vis != '0) begin
              mv[t]   = v_pop.mv;
              kill[t] = v_pop.bad;
            end else begin
              mv[t] = pop_again;  // no ray left: the next entry
            end
          end
        end
        TFinQ:     if (fq_pop && fq_head == tt) mv[t] = to(TFin);
        TFin:      if (rec_fire && s_rec.last && s_rec.tid == tt) mv[t] = to(TFree);
        default: ;
      endcase
    end
  end

  // The next state: the move's target (at most one bit), else the state stays.
  always_comb begin
    for (int unsigned t = 0; t < Threads; t++) begin
      st_d[t] = st_q[t];
      for (int unsigned s = 0; s < NStates; s++) begin
        if (mv[t][s]) st_d[t] = tstate_e'(s);
      end
    end
  end

  // A queue's pushes: the threads moving into its state this cycle (every move changes state).
  function automatic logic [Threads-1:0] entering(input tstate_e s, input move_t [Threads-1:0] m);
    logic [Threads-1:0] e;
    for (int unsigned t = 0; t < Threads; t++) e[t] = m[t][s];
    return e;
  endfunction

  trisect_tid_queue #(.Threads(Threads)) u_node_q (
    .clk_i, .rst_ni, .push_i(entering(TNodeQ, mv)), .pop_i(nq_pop), .valid_o(nq_valid), .head_o(nq_head));
  trisect_tid_queue #(.Threads(Threads)) u_tu_q (
    .clk_i, .rst_ni, .push_i(entering(TTuQ, mv)), .pop_i(tq_pop), .valid_o(tq_valid), .head_o(tq_head));
  trisect_tid_queue #(.Threads(Threads)) u_cull_q (
    .clk_i, .rst_ni, .push_i(entering(TCullQ, mv)), .pop_i(cq_pop), .valid_o(cq_valid), .head_o(cq_head));
  trisect_tid_queue #(.Threads(Threads)) u_fr_q (
    .clk_i, .rst_ni, .push_i(fr_push), .pop_i(frq_pop), .valid_o(frq_valid), .head_o(frq_head));
  trisect_tid_queue #(.Threads(Threads)) u_leaf_q (
    .clk_i, .rst_ni, .push_i(entering(TLeafQ, mv)), .pop_i(lq_pop), .valid_o(lq_valid), .head_o(lq_head));
  trisect_tid_queue #(.Threads(Threads)) u_iu_q (
    .clk_i, .rst_ni, .push_i(entering(TIuQ, mv)), .pop_i(iq_pop), .valid_o(iq_valid), .head_o(iq_head));
  trisect_tid_queue #(.Threads(Threads)) u_pop_q (
    .clk_i, .rst_ni, .push_i(entering(TPopQ, mv)), .pop_i(pq_pop), .valid_o(pq_valid), .head_o(pq_head));
  trisect_tid_queue #(.Threads(Threads)) u_fin_q (
    .clk_i, .rst_ni, .push_i(entering(TFinQ, mv)), .pop_i(fq_pop), .valid_o(fq_valid), .head_o(fq_head));

  // ---------------------------------------------------------------- thread-table registers
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      for (int unsigned t = 0; t < Threads; t++) st_q[t] <= TFree;
    end else begin
      st_q <= st_d;
    end
  end

  // Next values of the table, with blocking assignments (several threads and rays are written
  // at computed indices in one cycle), registered whole.
  logic [Threads-1:0][31:0]            ref_d;
  logic [Threads-1:0][P-1:0]           mask_d, hit_d;
  logic [Threads-1:0][CountBits-1:0]   cnt_d;
  logic [Threads-1:0][PixelBits-1:0]   pix0_d;
  logic [Threads-1:0][SideBits-1:0]    wp_d;
  logic [Threads-1:0]                  hitwait_d;
  logic [Threads-1:0][NodeEntBits-1:0] went_d;
  logic [Threads-1:0][511:0]           nline_d;
  fp_t [Threads-1:0][P-1:0]            tb_d, ts_d;
  logic [Threads-1:0][P-1:0][31:0]     prim_d;
  fp_t [Threads-1:0][3:0][3:0]         fr_d;
  logic [Threads-1:0]                  fok_d, fbusy_d, probed_d, inprobe_d;
  logic [Threads-1:0][1:0]             culled_d;
  logic [Threads-1:0]                  newvis;  // a new mask: the next visit is a new node's
  always_comb begin
    ref_d     = ref_q;
    mask_d    = mask_q;
    cnt_d     = cnt_q;
    pix0_d    = pix0_q;
    wp_d      = wp_q;
    hitwait_d = hitwait_q;
    went_d    = went_q;
    nline_d   = nline_q;
    tb_d      = tb_q;
    ts_d      = ts_q;
    hit_d     = hit_q;
    prim_d    = prim_q;
    fr_d      = fr_q;
    fok_d     = fok_q;
    fbusy_d   = fbusy_q;
    probed_d  = probed_q;
    inprobe_d = inprobe_q;
    culled_d  = culled_q;
    newvis    = '0;
    if (ld_into) begin
      if (!ld_active_q) begin
        ref_d[ld_tid]  = 32'd0;  // the root is an inner node (bvh.hpp)
        mask_d[ld_tid] = P'((64'd1 << ray_count_i) - 64'd1);
        newvis[ld_tid] = 1'b1;
        fok_d[ld_tid]  = 1'b0;
        cnt_d[ld_tid]  = ray_count_i;
        pix0_d[ld_tid] = ld_pix0;
        wp_d[ld_tid]   = ld_wp;
      end
      tb_d[ld_tid][ld_ray]  = PosInf;
      ts_d[ld_tid][ld_ray]  = PosInf;  // mul(+inf, kSlabScale)
      hit_d[ld_tid][ld_ray] = 1'b0;
    end
    if (nc_acc) begin
      hitwait_d[nq_head] = nc_req_status_i == StHit;
      went_d[nq_head]    = nc_req_entry_i;
    end
    for (int unsigned t = 0; t < Threads; t++) begin
      if (arr[t]) nline_d[t] = arr_node[t];
    end
    if (res_take && tu_res_near_valid_i && !res_probe) begin
      ref_d[tu_res_tid_i]  = tu_res_near_ref_i;
      mask_d[tu_res_tid_i] = tu_res_near_mask_i;
      newvis[tu_res_tid_i] = 1'b1;
    end
    if (st_rsp_valid_i && !st_rsp_empty_i && rsp_vis != '0) begin
      ref_d[st_rsp_tid_i]  = rsp_ref;
      mask_d[st_rsp_tid_i] = rsp_vis;
      newvis[st_rsp_tid_i] = 1'b1;
    end
    if (Culling) begin
      if (ld_into) begin
        if (32'(ld_ray) == 0) fr_d[ld_tid][0][2:0] = ray_d_i;
        if (32'(ld_ray) + 1 == 32'(ld_w)) fr_d[ld_tid][1][2:0] = ray_d_i;
        if (32'(ld_ray) + 1 == 32'(ld_n)) fr_d[ld_tid][2][2:0] = ray_d_i;
        if (32'(ld_ray) + 32'(ld_w) == 32'(ld_n)) fr_d[ld_tid][3][2:0] = ray_d_i;
      end
      for (int unsigned t = 0; t < Threads; t++) begin
        if (fr_push[t]) fbusy_d[t] = 1'b1;
        if (newvis[t]) begin
          probed_d[t] = 1'b0;
          culled_d[t] = 2'b00;
        end
      end
      if (fb_out_valid_i) begin
        fr_d[fb_out_tag_i]    = fb_plane_i;
        fok_d[fb_out_tag_i]   = fb_out_ok_i;
        fbusy_d[fb_out_tag_i] = 1'b0;
      end
      if (tu_fire) begin
        inprobe_d[tu_tid] = tu_probe;
        if (tu_probe) probed_d[tu_tid] = 1'b1;
      end
      if (iu_out_valid_i && r_cull) culled_d[r_tid][r_c_q] = iu_out_outside_i;
    end
    if (r_acc) begin
      tb_d[r_tid][r_ray]   = iu_out_t_i;
      hit_d[r_tid][r_ray]  = 1'b1;
      prim_d[r_tid][r_ray] = iu_out_id_i;
    end
    if (sc_valid && sc_wr) ts_d[sc_tid][sc_ray] = sc_y;
  end

  always_ff @(posedge clk_i) begin
    ref_q     <= ref_d;
    for (int unsigned t = 0; t < Threads; t++) naddr_q[t] <= node_base_i + AddrBits'({ref_d[t], 6'b0});
    mask_q    <= mask_d;
    cnt_q     <= cnt_d;
    pix0_q    <= pix0_d;
    wp_q      <= wp_d;
    hitwait_q <= hitwait_d;
    went_q    <= went_d;
    nline_q   <= nline_d;
    tb_q      <= tb_d;
    ts_q      <= ts_d;
    hit_q     <= hit_d;
    prim_q    <= prim_d;
    fr_q      <= fr_d;
    probed_q  <= probed_d;
    inprobe_q <= inprobe_d;
    culled_q  <= culled_d;
    for (int unsigned t = 0; t < Threads; t++) begin
      many_q[t] <= Culling && 32'($countones(mask_d[t])) >= ProbeMin;
      lead_q[t] <= mask_d[t] & (~mask_d[t] + 1'b1);
    end
  end
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      fok_q   <= '0;
      fbusy_q <= '0;
    end else begin
      fok_q   <= fok_d;
      fbusy_q <= fbusy_d;
    end
  end

  logic [Threads-1:0] kill_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) kill_q <= '0;
    else kill_q <= kill;
  end
  assign scene_error_o = kill_q != '0;
  // Planes still being built do not keep the unit busy: the next frame's reset clears them.
  always_comb begin
    idle_o = !ld_active_q;
    for (int unsigned t = 0; t < Threads; t++) begin
      if (st_q[t] != TFree) idle_o = 1'b0;
    end
  end

  // The IU's mode echo and tag are checked by assertions only; a bound is a magnitude.
  logic unused;
  assign unused = ^{iu_out_cull_i, iu_out_tag_i, scene_bound_i.sign, r_seq_q, rs_a_rdata_unused,
                    d_a_rdata_unused, uv_a_rdata_unused, r_count_unused, f_id_q[31], StMiss, StMerge};

`ifndef SYNTHESIS
  initial begin
    assert (Threads >= 1 && PacketWidth >= 1 && PacketWidth <= 8)
      else $fatal(1, "trisect_sched: Threads >= 1, PacketWidth 1..8");
    assert (MaxLeaf >= 1 && MaxLeaf <= 15) else $fatal(1, "trisect_sched: MaxLeaf 1..15");
    assert (!Culling || (P >= 4 && ProbeMin >= 2 && ProbeMin <= P))
      else $fatal(1, "trisect_sched: culling needs packets of 2 x 2 rays or more and 2 <= ProbeMin <= P");
    assert (NodeLineBytes >= 64 && NodeLineBytes % 64 == 0)
      else $fatal(1, "trisect_sched: a node (64 bytes) must fit one node-cache line");
  end

  // Handshakes: an offered request / record stays, payload unchanged, until taken.
  logic leaf_wait_q, st_wait_q, iu_wait_q, rec_wait_q;
  logic [TidBits+27+LeafCntBits-1:0] leaf_pay_q;
  logic [2+TidBits+EntryBits-1:0]    st_pay_q;
  iu_pay_t                           iu_pay_q;
  logic [IuTagBits-1:0]              iu_tag_q;
  rec_t                              rec_pay_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      leaf_wait_q <= 1'b0;
      st_wait_q   <= 1'b0;
      iu_wait_q   <= 1'b0;
      rec_wait_q  <= 1'b0;
    end else begin
      leaf_wait_q <= leaf_valid_o && !leaf_ready_i;
      st_wait_q   <= st_req_valid_o && !st_req_ready_i;
      iu_wait_q   <= iu_valid_o && !iu_ready_i;
      rec_wait_q  <= rec_valid_o && !rec_ready_i;
    end
    leaf_pay_q <= {leaf_thread_o, leaf_first_o, leaf_count_o};
    st_pay_q   <= {st_req_op_o, st_req_tid_o, st_req_entry_o};
    iu_pay_q   <= f_pay;
    iu_tag_q   <= iu_tag_o;
    rec_pay_q  <= s_rec;
  end

  // Thread-table invariants: a thread waits in one queue at most (the queues check entry), the
  // queue heads are in their queue's state, events come for threads that wait for them.
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      if (leaf_wait_q) assert (leaf_valid_o && leaf_pay_q == {leaf_thread_o, leaf_first_o, leaf_count_o})
        else $error("trisect_sched: leaf request withdrawn or changed before ready");
      if (st_wait_q) assert (st_req_valid_o && st_pay_q == {st_req_op_o, st_req_tid_o, st_req_entry_o})
        else $error("trisect_sched: stack request withdrawn or changed before ready");
      if (iu_wait_q) assert (iu_valid_o && iu_pay_q == f_pay && iu_tag_q == iu_tag_o)
        else $error("trisect_sched: IU request withdrawn or changed before ready");
      if (rec_wait_q) assert (rec_valid_o && rec_pay_q == s_rec)
        else $error("trisect_sched: record withdrawn or changed before ready");
      for (int unsigned t = 0; t < Threads; t++) begin
        assert ($onehot0(mv[t]) && !mv[t][st_q[t]])
          else $error("trisect_sched: thread %0d moves to two states or to its own", t);
      end
      assert (!nq_valid || st_q[nq_head] == TNodeQ) else $error("trisect_sched: node queue head not in TNodeQ");
      assert (!tq_valid || st_q[tq_head] == TTuQ) else $error("trisect_sched: TU queue head not in TTuQ");
      assert (!lq_valid || st_q[lq_head] == TLeafQ) else $error("trisect_sched: leaf queue head not in TLeafQ");
      assert (!iq_valid || st_q[iq_head] == TIuQ) else $error("trisect_sched: IU queue head not in TIuQ");
      assert (!pq_valid || st_q[pq_head] == TPopQ) else $error("trisect_sched: pop queue head not in TPopQ");
      assert (!fq_valid || st_q[fq_head] == TFinQ) else $error("trisect_sched: finish queue head not in TFinQ");
      assert (!tu_req_valid_o || tu_req_ready_i)
        else $error("trisect_sched: trisect_tu_ctrl refused a visit (one per thread: never)");
      assert (!tu_req_valid_o || tu_req_mask_o != '0) else $error("trisect_sched: a visit without rays");
      assert (!tu_res_valid_i || st_q[tu_res_tid_i] == TStep)
        else $error("trisect_sched: visit result for thread %0d not stepping", tu_res_tid_i);
      assert (!rs_req_i || st_q[rs_tid_i] == TStep) else $error("trisect_sched: ray-state read of a thread not stepping");
      assert (!st_rsp_valid_i || st_q[st_rsp_tid_i] == TPopWait)
        else $error("trisect_sched: pop response for thread %0d not popping", st_rsp_tid_i);
      assert (!leaf_done_valid_i || st_q[leaf_done_thread_i] == TLeafWait)
        else $error("trisect_sched: leaf done for thread %0d not waiting", leaf_done_thread_i);
      assert (!iu_out_valid_i || (r_valid && st_q[r_tid] == (r_cull ? TCullWait : TTest)))
        else $error("trisect_sched: IU result without a testing or culling thread");
      assert (!iu_out_valid_i || iu_out_tag_i == r_seq_q) else $error("trisect_sched: IU results out of order");
      assert (!iu_out_valid_i || iu_out_cull_i == r_cull) else $error("trisect_sched: IU result of the other mode");
      assert (!iu_out_valid_i || r_cull || iu_out_id_i == 32'(ref_q[r_tid][30:4]) + 32'(r_tri_q))
        else $error("trisect_sched: IU result for another triangle");
      assert (!cq_valid || st_q[cq_head] == TCullQ) else $error("trisect_sched: culling queue head not in TCullQ");
      assert (!frq_valid || fbusy_q[frq_head]) else $error("trisect_sched: frustum queue head not waiting for planes");
      assert (!fb_out_valid_i || fbusy_q[fb_out_tag_i])
        else $error("trisect_sched: planes for thread %0d, which waits for none", fb_out_tag_i);
      assert (!(tu_probe && tu_fire) || $onehot(tu_req_mask_o)) else $error("trisect_sched: a probe of more than the leader");
      assert (Culling || (!cq_valid && !frq_valid && !tu_probe)) else $error("trisect_sched: culling without Culling");
      assert (!sc_valid || st_q[sc_tid] == TTest) else $error("trisect_sched: scaled t of a thread not testing");
      assert (!(s_issue && uv_we_q && s_addr == uv_wa_q))
        else $error("trisect_sched: a record's u, v read in the cycle of its registered write");
      assert (!(ray_valid_i && ray_ready_o && !ld_active_q && !abort_i) || ray_first_i)
        else $error("trisect_sched: a packet's first ray without ray_first_i");
      /* verilator lint_off CMPCONST */  // constant for P = 1
      assert (!(ld_into && !ld_active_q) || (ray_count_i != '0 && 32'(ray_count_i) <= P))
        else $error("trisect_sched: packet ray count out of range");
      /* verilator lint_on CMPCONST */
      assert (!(ld_into && ld_active_q) || !ray_first_i) else $error("trisect_sched: a new packet while loading");
      assert (!f_busy_q || st_q[f_tid_q] == (f_cull_q ? TCullWait : TTest))
        else $error("trisect_sched: feeder on a thread not testing or culling");
      assert (!s_busy_q || st_q[s_tid_q] == TFin) else $error("trisect_sched: sender on a thread not finishing");
      assert (!$isunknown({ray_ready_o, nc_req_valid_o, nc_req_addr_o, nc_req_id_o, tu_req_valid_o, tu_req_tid_o,
                           tu_req_mask_o, tu_res_ready_o, st_req_valid_o, st_req_op_o, st_req_tid_o,
                           leaf_valid_o, leaf_thread_o, leaf_first_o, leaf_count_o, tri_rd_req_o,
                           iu_valid_o, iu_tag_o, iu_cull_o, rec_valid_o, idle_o, scene_error_o, fb_in_valid_o}))
        else $error("trisect_sched: an output is X");
      if (tu_req_valid_o) assert (!$isunknown(tu_req_node_o)) else $error("trisect_sched: node line X");
      if (st_req_valid_o) assert (!$isunknown(st_req_entry_o)) else $error("trisect_sched: stack entry X");
      if (iu_valid_o) assert (!$isunknown({iu_ray_d_o, iu_v0_o, iu_v1_o, iu_v2_o, iu_id_o, iu_plane_o, iu_lo_o, iu_hi_o}))
        else $error("trisect_sched: IU request X");
      if (fb_in_valid_o) assert (!$isunknown({fb_in_tag_o, fb_corner_o, fb_mag_o})) else $error("trisect_sched: frustum input X");
      if (rec_valid_o) assert (!$isunknown({rec_pixel_o, rec_t_o, rec_u_o, rec_v_o, rec_prim_o}))
        else $error("trisect_sched: record X");
    end
  end
`endif

endmodule
