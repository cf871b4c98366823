// Ray generator: the primary rays of a frame in the simulator's order (cpp/sim/sim.cpp
// make_packets: tiles of Tile x Tile pixels in scanline order, inside a tile packets of
// PacketWidth x PacketWidth in scanline order, inside a packet rays in scanline order; pixels
// outside the image are absent), each with its ray setup (cpp/bvh/traverse.hpp setup_ray).
// Per ray, on the FP units (docs/fp-semantics.md), operation by operation as
// cpp/render/camera.hpp primary_ray:
//   d_i = (dir00_i + float(x) * dx_i) + float(y) * dy_i,
//   inv_i = rec(clamp(d_i)), par_i = (exp(d_i) == 0), free_i = (0 < exp(d_i) < 63),
// clamp = bvh::clamp_direction (|d_i| < 2^-64 -> +-2^-64). float(x) is exact (x < 2^16).
// The origin, tmin = 0 and tmax = +inf are the same for every ray of a frame: not repeated.
//
// Lanes = 3: one ray per cycle (6 mul, 6 add, 3 rec). Lanes = 1: one component per cycle,
// a ray every 3 cycles (2 mul, 2 add, 1 rec, operand muxes and a 2-component assembly
// register). Same bits either way.
//
// Timeline (Beats = 3 / Lanes; cycle 0 = the issue of a ray's first component):
//   0                          pixel counters -> float(x), float(y) (exact), registered
//   1                          x product: float(x) * dx   (float(y) waits AddStages)
//   1 + A                      y product: float(y) * dy
//   1 + M                      s = dir00 + x product
//   1 + M + A                  d = s + y product (the y product is ready then)
//   1 + M + 2A                 inv = rec(clamp(d))  (d waits RecStages)
//   Tp = 1 + M + 2A + R        the last component's inv: the ray is pushed into the FIFO
// Flow control: the datapath never stalls (the FP units have no enable). A ray is issued
// only while a credit counter (rays issued and not yet popped) is below the FIFO depth, so
// no ray is lost under any ray_ready_i pattern; the FIFO entry is allocated at issue and
// takes the pixel fields then (EarlyWidth), the computed fields at the push.
//
// Cycle behaviour (cpp/sim/raygen_ref.hpp models it exactly): start_i in cycle s (idle)
// -> busy_o from s + 1; ray k is issued in cycle s + 1 + k * Beats when the credit allows
// (with OutDepth = 0 it always does while ray_ready_i is held high); a ray issued in cycle a
// is valid on the output from cycle a + Beats + Tp (the cycle after its push); pops one ray
// per cycle. done_o pulses the cycle after the frame's last ray is popped, busy_o falls with
// it. A frame with width or height 0 has no rays: done_o pulses in s + 1.
module trisect_raygen #(
  parameter int unsigned Lanes       = 3,   // 3: a ray per cycle; 1: a component per cycle
  // The top sets PacketWidth and Tile from the configuration (sim.packet_width, render.tile;
  // the register map has no tile register: it is fixed at build). PacketWidth divides Tile.
  parameter int unsigned PacketWidth = 2,
  parameter int unsigned Tile        = 8,
  parameter int unsigned CoordBits   = 16,  // FRAME_WIDTH / FRAME_HEIGHT (config/registers.toml)
  parameter int unsigned AddStages   = trisect_pkg::IuAddStages,
  parameter int unsigned MulStages   = trisect_pkg::IuMulStages,
  parameter int unsigned RecStages   = trisect_pkg::IuRecStages,
  // 0 = the smallest depth that sustains full throughput (DefaultDepth below)
  parameter int unsigned OutDepth    = 0,
  localparam int unsigned CountBits  = $clog2(PacketWidth * PacketWidth + 1)
) (
  input  logic                       clk_i,
  input  logic                       rst_ni,
  // frame (stable from start_i until done_o: the registers are locked while STATUS.BUSY)
  input  logic                       start_i,
  input  logic [CoordBits-1:0]       width_i,
  input  logic [CoordBits-1:0]       height_i,
  input  trisect_fp_pkg::fp_t [2:0]  dir00_i,
  input  trisect_fp_pkg::fp_t [2:0]  dx_i,
  input  trisect_fp_pkg::fp_t [2:0]  dy_i,
  output logic                       busy_o,
  output logic                       done_o,
  // rays
  output logic                       ray_valid_o,
  input  logic                       ray_ready_i,
  output logic [CoordBits-1:0]       ray_x_o,
  output logic [CoordBits-1:0]       ray_y_o,
  output logic                       ray_first_o,  // first ray of its packet
  output logic                       ray_last_o,   // last ray of its packet
  output logic [CountBits-1:0]       ray_count_o,  // rays of its packet (edge packets fewer)
  output trisect_fp_pkg::fp_t [2:0]  ray_d_o,
  output trisect_fp_pkg::fp_t [2:0]  ray_inv_o,
  output logic [2:0]                 ray_par_o,
  output logic [2:0]                 ray_free_o
);

  import trisect_fp_pkg::*;  // fp_t, exp_t, man_t, ExpBits, ManBits

  localparam int unsigned Beats    = 3 / Lanes;
  localparam int unsigned BeatBits = (Beats > 1) ? $clog2(Beats) : 1;
  localparam int unsigned Tp       = 1 + MulStages + 2 * AddStages + RecStages;
  // Issue to visible: Beats + Tp cycles; one issue per Beats cycles.
  localparam int unsigned DefaultDepth = (Beats + Tp + Beats - 1) / Beats + 1;
  localparam int unsigned Depth    = (OutDepth != 0) ? OutDepth : DefaultDepth;
  localparam int unsigned CntBits  = $clog2(Depth + 1);
  localparam int unsigned Packets  = Tile / PacketWidth;  // per tile row
  localparam int unsigned OffBits  = (PacketWidth > 1) ? $clog2(PacketWidth) : 1;
  localparam int unsigned PktBits  = (Packets > 1) ? $clog2(Packets) : 1;
  localparam int unsigned SideBits = $clog2(PacketWidth + 1);
  localparam int unsigned FpBits   = $bits(fp_t);
  localparam int unsigned Bias     = (1 << (ExpBits - 1)) - 1;
  localparam exp_t DirFloorExp     = exp_t'(63);  // bvh::kDirFloorExp: |d| < 2^-64 is clamped

  typedef logic [CoordBits-1:0] coord_t;
  typedef logic [BeatBits-1:0]  beat_t;

  // float(v), exact: v < 2^CoordBits <= 2^24 has at most 24 significant bits.
  function automatic fp_t to_float(input coord_t v);
    fp_t  f;
    int unsigned msb;
    msb = 0;
    for (int unsigned i = 0; i < CoordBits; i++) begin
      if (v[i]) msb = i;
    end
    f.sign = 1'b0;
    f.exp  = (v == '0) ? '0 : exp_t'(Bias + msb);
    f.man  = man_t'(man_t'(v) << (ManBits - msb));  // the leading one shifted out
    return f;
  endfunction

  // bvh::clamp_direction
  function automatic fp_t clamp_dir(input fp_t d);
    fp_t c;
    c = d;
    if (d.exp < DirFloorExp) begin
      c.exp = DirFloorExp;
      c.man = '0;
    end
    return c;
  endfunction

  // ---- frame state and the pixel iterator ---------------------------------------------------
  logic   active_q, first_q, done_q;
  coord_t x_q, y_q, px_q, py_q, tx_q, ty_q;
  logic [OffBits-1:0] ox_q, oy_q;
  logic [PktBits-1:0] kx_q, ky_q;
  beat_t  beat_q;
  logic [CntBits-1:0] credit_q;  // rays issued and not yet popped

  logic   fire, alloc, step, pop, start, empty_frame, last_pop;
  logic   row_end, col_end, pkt_last, pkt_row_end, pkt_col_end, x_edge, y_edge;
  coord_t wm1, hm1;

  assign wm1 = width_i - coord_t'(1);
  assign hm1 = height_i - coord_t'(1);
  assign x_edge      = (x_q == wm1);
  assign y_edge      = (y_q == hm1);
  assign row_end     = (ox_q == OffBits'(PacketWidth - 1)) || x_edge;
  assign col_end     = (oy_q == OffBits'(PacketWidth - 1)) || y_edge;
  assign pkt_last    = row_end && col_end;
  assign pkt_row_end = (kx_q == PktBits'(Packets - 1)) || x_edge;
  assign pkt_col_end = (ky_q == PktBits'(Packets - 1)) || y_edge;

  assign busy_o      = active_q || (credit_q != '0);
  assign done_o      = done_q;
  assign start       = start_i && !busy_o;
  assign empty_frame = (width_i == '0) || (height_i == '0);
  // A ray's first component needs a credit; the others follow in the next cycles.
  assign fire  = active_q && ((beat_q != '0) || (credit_q < CntBits'(Depth)));
  assign alloc = fire && (beat_q == '0);
  assign step  = fire && (beat_q == beat_t'(Beats - 1));
  assign pop   = ray_valid_o && ray_ready_i;
  assign last_pop = pop && !active_q && (credit_q == CntBits'(1));

  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      active_q <= 1'b0;
      first_q  <= 1'b1;
      done_q   <= 1'b0;
      beat_q   <= '0;
      credit_q <= '0;
      {x_q, y_q, px_q, py_q, tx_q, ty_q} <= '0;
      {ox_q, oy_q, kx_q, ky_q} <= '0;
    end else begin
      done_q   <= last_pop || (start && empty_frame);
      credit_q <= credit_q + CntBits'(alloc) - CntBits'(pop);
      if (fire) begin
        beat_q <= (beat_q == beat_t'(Beats - 1)) ? '0 : beat_q + beat_t'(1);
      end
      if (start) begin
        active_q <= !empty_frame;
        first_q  <= 1'b1;
        {x_q, y_q, px_q, py_q, tx_q, ty_q} <= '0;
        {ox_q, oy_q, kx_q, ky_q} <= '0;
      end else if (step) begin
        first_q <= pkt_last;
        if (!row_end) begin                      // next ray of the packet row
          x_q  <= x_q + coord_t'(1);
          ox_q <= ox_q + OffBits'(1);
        end else if (!col_end) begin             // next row of the packet
          x_q  <= px_q;
          ox_q <= '0;
          y_q  <= y_q + coord_t'(1);
          oy_q <= oy_q + OffBits'(1);
        end else begin                           // the packet is done
          ox_q <= '0;
          oy_q <= '0;
          if (!pkt_row_end) begin                // next packet to the right
            x_q  <= x_q + coord_t'(1);
            px_q <= x_q + coord_t'(1);
            y_q  <= py_q;
            kx_q <= kx_q + PktBits'(1);
          end else if (!pkt_col_end) begin       // next packet row of the tile
            x_q  <= tx_q;
            px_q <= tx_q;
            y_q  <= y_q + coord_t'(1);
            py_q <= y_q + coord_t'(1);
            kx_q <= '0;
            ky_q <= ky_q + PktBits'(1);
          end else if (!x_edge) begin            // next tile to the right
            x_q  <= x_q + coord_t'(1);
            px_q <= x_q + coord_t'(1);
            tx_q <= x_q + coord_t'(1);
            y_q  <= ty_q;
            py_q <= ty_q;
            kx_q <= '0;
            ky_q <= '0;
          end else if (!y_edge) begin            // next row of tiles
            x_q  <= '0;
            px_q <= '0;
            tx_q <= '0;
            y_q  <= y_q + coord_t'(1);
            py_q <= y_q + coord_t'(1);
            ty_q <= y_q + coord_t'(1);
            kx_q <= '0;
            ky_q <= '0;
          end else begin                         // the frame's last ray
            active_q <= 1'b0;
          end
        end
      end
    end
  end

  // The packet's ray count from its origin: min(PW, W - px) * min(PW, H - py).
  logic [CountBits-1:0] count;
  always_comb begin
    coord_t rw, rh;
    logic [SideBits-1:0] cw, ch;
    rw = width_i - px_q;
    rh = height_i - py_q;
    cw = (rw >= coord_t'(PacketWidth)) ? SideBits'(PacketWidth) : SideBits'(rw);
    ch = (rh >= coord_t'(PacketWidth)) ? SideBits'(PacketWidth) : SideBits'(rh);
    count = CountBits'(cw) * CountBits'(ch);
  end

  // ---- datapath ---------------------------------------------------------------------------------
  // Component of lane j in beat b: b * Lanes + j. The beat index travels as the units' tag.
  fp_t  fx_c, fy_c, fy_y;
  beat_t beat_c, beat_y, beat_m, beat_s, beat_d;
  logic  valid_c, valid_y, valid_m, valid_my, valid_s, valid_d, valid_r;
  trisect_pipe #(.Width(2 * FpBits + BeatBits), .Depth(1)) u_conv (
    .clk_i, .rst_ni, .valid_i(fire), .data_i({to_float(x_q), to_float(y_q), beat_q}),
    .valid_o(valid_c), .data_o({fx_c, fy_c, beat_c}));
  // float(y) waits for the first adder, so the y product arrives with its partial sum.
  trisect_pipe #(.Width(FpBits + BeatBits), .Depth(AddStages)) u_fy_dly (
    .clk_i, .rst_ni, .valid_i(valid_c), .data_i({fy_c, beat_c}), .valid_o(valid_y),
    .data_o({fy_y, beat_y}));

  fp_t [Lanes-1:0] dx_c, dy_y, dir00_m, mx, my, s, d, d_r, inv_r;
  fp_t [Lanes-1:0] fx_l, fy_l, clamped;
  for (genvar j = 0; j < Lanes; j++) begin : gen_operands
    assign fx_l[j] = fx_c;
    assign fy_l[j] = fy_y;
    if (Beats == 1) begin : gen_direct
      assign dx_c[j]    = dx_i[j];
      assign dy_y[j]    = dy_i[j];
      assign dir00_m[j] = dir00_i[j];
    end else begin : gen_mux
      // Beats == 3, Lanes == 1: the component of the beat (index 3 never occurs)
      assign dx_c[j]    = (beat_c == beat_t'(0)) ? dx_i[0] : (beat_c == beat_t'(1)) ? dx_i[1] : dx_i[2];
      assign dy_y[j]    = (beat_y == beat_t'(0)) ? dy_i[0] : (beat_y == beat_t'(1)) ? dy_i[1] : dy_i[2];
      assign dir00_m[j] = (beat_m == beat_t'(0)) ? dir00_i[0] :
                          (beat_m == beat_t'(1)) ? dir00_i[1] : dir00_i[2];
    end
    assign clamped[j] = clamp_dir(d[j]);
  end

  beat_t unused_beat_my;
  trisect_fp_lanes #(.Lanes(Lanes), .Op(OpMul), .Stages(MulStages), .TagBits(BeatBits)) u_mul_x (
    .clk_i, .rst_ni, .valid_i(valid_c), .a_i(fx_l), .b_i(dx_c), .tag_i(beat_c),
    .valid_o(valid_m), .y_o(mx), .tag_o(beat_m));
  trisect_fp_lanes #(.Lanes(Lanes), .Op(OpMul), .Stages(MulStages), .TagBits(BeatBits)) u_mul_y (
    .clk_i, .rst_ni, .valid_i(valid_y), .a_i(fy_l), .b_i(dy_y), .tag_i(beat_y),
    .valid_o(valid_my), .y_o(my), .tag_o(unused_beat_my));
  trisect_fp_lanes #(.Lanes(Lanes), .Op(OpAdd), .Stages(AddStages), .TagBits(BeatBits)) u_add_x (
    .clk_i, .rst_ni, .valid_i(valid_m), .a_i(dir00_m), .b_i(mx), .tag_i(beat_m),
    .valid_o(valid_s), .y_o(s), .tag_o(beat_s));
  trisect_fp_lanes #(.Lanes(Lanes), .Op(OpAdd), .Stages(AddStages), .TagBits(BeatBits)) u_add_y (
    .clk_i, .rst_ni, .valid_i(valid_s), .a_i(s), .b_i(my), .tag_i(beat_s),
    .valid_o(valid_d), .y_o(d), .tag_o(beat_d));

  logic [Lanes-1:0] rec_valid;
  beat_t [Lanes-1:0] rec_beat;
  for (genvar j = 0; j < Lanes; j++) begin : gen_rec
    trisect_fp_rec #(.Stages(RecStages), .TagBits(BeatBits)) u_rec (
      .clk_i, .rst_ni, .valid_i(valid_d), .a_i(clamped[j]), .tag_i(beat_d),
      .valid_o(rec_valid[j]), .y_o(inv_r[j]), .tag_o(rec_beat[j]));
  end
  logic unused_d_valid;
  trisect_pipe #(.Width(Lanes * FpBits), .Depth(RecStages)) u_d_dly (
    .clk_i, .rst_ni, .valid_i(1'b0), .data_i(d), .valid_o(unused_d_valid), .data_o(d_r));
  assign valid_r = rec_valid[0];

  // ---- assembly of the components and the output FIFO ----------------------------------------
  typedef struct packed {
    coord_t               x, y;
    logic                 first, last;
    logic [CountBits-1:0] count;
  } early_t;
  typedef struct packed {
    fp_t [2:0]  d, inv;
    logic [2:0] par, free;
  } late_t;
  typedef struct packed {
    early_t early;
    late_t  late;
  } entry_t;

  fp_t [2:0] d_all, inv_all;
  logic push;
  if (Beats == 1) begin : gen_whole
    assign d_all   = d_r;
    assign inv_all = inv_r;
    assign push    = valid_r;
  end else begin : gen_assemble
    // Components 0 and 1 wait for component 2 (the beats of one ray are consecutive).
    fp_t [1:0] d_q, inv_q;
    always_ff @(posedge clk_i) begin
      if (valid_r && (rec_beat[0] == beat_t'(0))) begin
        d_q[0]   <= d_r[0];
        inv_q[0] <= inv_r[0];
      end
      if (valid_r && (rec_beat[0] == beat_t'(1))) begin
        d_q[1]   <= d_r[0];
        inv_q[1] <= inv_r[0];
      end
    end
    assign d_all   = {d_r[0], d_q[1], d_q[0]};
    assign inv_all = {inv_r[0], inv_q[1], inv_q[0]};
    assign push    = valid_r && (rec_beat[0] == beat_t'(2));
  end

  early_t early_d;
  late_t  late_d;
  entry_t entry_q;
  assign early_d = '{x: x_q, y: y_q, first: first_q, last: pkt_last, count: count};
  always_comb begin
    late_d.d   = d_all;
    late_d.inv = inv_all;
    for (int i = 0; i < 3; i++) begin
      late_d.par[i]  = (d_all[i].exp == '0);
      late_d.free[i] = (d_all[i].exp != '0) && (d_all[i].exp < DirFloorExp);
    end
  end

  logic [CntBits-1:0] fifo_count;
  trisect_fifo #(.Width($bits(entry_t)), .Depth(Depth), .EarlyWidth($bits(early_t))) u_out_fifo (
    .clk_i, .rst_ni, .alloc_i(alloc), .early_i(early_d), .push_i(push), .data_i(late_d),
    .pop_i(ray_ready_i), .valid_o(ray_valid_o), .data_o(entry_q), .count_o(fifo_count));

  assign ray_x_o     = entry_q.early.x;
  assign ray_y_o     = entry_q.early.y;
  assign ray_first_o = entry_q.early.first;
  assign ray_last_o  = entry_q.early.last;
  assign ray_count_o = entry_q.early.count;
  assign ray_d_o     = entry_q.late.d;
  assign ray_inv_o   = entry_q.late.inv;
  assign ray_par_o   = entry_q.late.par;
  assign ray_free_o  = entry_q.late.free;

  logic unused_misc;
  assign unused_misc = ^{unused_beat_my, beat_c, beat_y, beat_m, valid_my, unused_d_valid, rec_valid, rec_beat, fifo_count};

`ifndef SYNTHESIS
  initial begin
    assert (Lanes == 1 || Lanes == 3) else $fatal(1, "trisect_raygen: Lanes must be 1 or 3");
    assert (PacketWidth >= 1 && PacketWidth <= 8)
      else $fatal(1, "trisect_raygen: PacketWidth must be 1..8 (a packet's mask is one 64-bit word)");
    assert (Tile >= 1 && Tile % PacketWidth == 0)
      else $fatal(1, "trisect_raygen: PacketWidth must divide Tile (as sim.packet_width divides render.tile)");
    assert (CoordBits >= 1 && CoordBits <= ManBits + 1)
      else $fatal(1, "trisect_raygen: float(x) is exact only for CoordBits <= 24");
    assert (Depth >= 1) else $fatal(1, "trisect_raygen: OutDepth");
  end

  // The frame's inputs, sampled at the start, must not change until the frame is done.
  coord_t    width_s, height_s;
  fp_t [2:0] dir00_s, dx_s, dy_s;
  always_ff @(posedge clk_i) begin
    if (start) begin
      {width_s, height_s, dir00_s, dx_s, dy_s} <= {width_i, height_i, dir00_i, dx_i, dy_i};
    end
  end

  logic             past_valid_q, past_hold_q;
  logic [$bits(entry_t)-1:0] past_entry_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      past_valid_q <= 1'b0;
      past_hold_q  <= 1'b0;
    end else begin
      past_valid_q <= 1'b1;
      past_hold_q  <= ray_valid_o && !ray_ready_i;
    end
    past_entry_q <= entry_q;
  end

  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      /* verilator lint_off CMPCONST */
      assert (credit_q <= CntBits'(Depth)) else $error("trisect_raygen: credit counter overflow");
      /* verilator lint_on CMPCONST */
      assert (fifo_count <= credit_q) else $error("trisect_raygen: FIFO holds unaccounted rays");
      assert (!(push && (fifo_count == CntBits'(Depth)) && !pop))
        else $error("trisect_raygen: push into a full FIFO");
      // The y product meets its partial sum; every lane of the reciprocal is in step.
      assert (valid_my == valid_s) else $error("trisect_raygen: y product out of step");
      assert (rec_valid == {Lanes{valid_r}}) else $error("trisect_raygen: reciprocal lanes out of step");
      // A valid ray waits, unchanged, until it is taken.
      if (past_valid_q && past_hold_q) begin
        assert (ray_valid_o) else $error("trisect_raygen: ray_valid_o dropped before ray_ready_i");
        assert (entry_q == past_entry_q) else $error("trisect_raygen: ray payload changed while waiting");
      end
      if (busy_o) begin
        assert ({width_i, height_i, dir00_i, dx_i, dy_i} == {width_s, height_s, dir00_s, dx_s, dy_s})
          else $error("trisect_raygen: frame inputs changed during the frame");
      end
      if (active_q) begin
        assert (x_q < width_i && y_q < height_i) else $error("trisect_raygen: pixel outside the image");
      end
      if (!ray_valid_o) begin
        assert (entry_q == '0) else $error("trisect_raygen: outputs not zero while invalid");
      end
    end
  end
`endif

endmodule
