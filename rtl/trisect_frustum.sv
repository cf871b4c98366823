// Frustum builder: the four planes of a packet's frustum from its corner directions, its
// origin and the scene's magnitude bound, bit for bit model::packet_frustum
// (cpp/model/frustum.hpp; docs/rtl.md "Frustum builder"). trisect_rtu instantiates it when
// it builds frustum culling (the paper's organisation; docs/unit.md "Frustum culling").
//
// One binary32 adder and one multiplier run the program of trisect_frustum_pkg (generated
// by tools/gen_frustum.py): 145 operations on a 64-entry register file, issued one per cycle
// in program order. An operation waits while a source or its destination has a result in
// flight (a pending bit per register), so the program is correct at any AddStages /
// MulStages. Operands are read and modified (abs, negate, sign flipped by another register's
// sign) in the issue cycle and registered; the result is written AddStages or MulStages
// cycles after that register, and readable in the cycle after the write. Each write may be
// checked (finite and nonzero, or not NaN / Inf) into the packet's ok flag: ok_o is false
// exactly when packet_frustum returns false, and then the planes are not to be used.
//
// Cycle behaviour (cpp/sim/frustum_ref.hpp `latency` models it): a packet accepted in cycle
// 0 (in_valid_i && in_ready_o) has out_valid_o from cycle latency(AddStages, MulStages) on,
// whatever its values; the outputs hold until out_ready_i; in_ready_o is high only while no
// packet is inside (the cycle after the output is taken at the earliest).
module trisect_frustum
  import trisect_fp_pkg::fp_t;
  import trisect_frustum_pkg::*;
#(
  parameter int unsigned AddStages = trisect_pkg::IuAddStages,
  parameter int unsigned MulStages = trisect_pkg::IuMulStages,
  parameter int unsigned TagBits   = 1
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  // packet in: corner k (in order around the packet), component i; common origin; bound
  input  logic                in_valid_i,
  output logic                in_ready_o,
  input  logic [TagBits-1:0]  in_tag_i,
  input  fp_t [3:0][2:0]      corner_i,
  input  fp_t [2:0]           origin_i,
  input  fp_t                 mag_i,
  // planes out: plane k = {n0, n1, n2, d} at [k][0..3]; ok_o = usable for culling
  output logic                out_valid_o,
  input  logic                out_ready_i,
  output logic [TagBits-1:0]  out_tag_o,
  output logic                out_ok_o,
  output fp_t [3:0][3:0]      plane_o
);

  localparam int unsigned PcBits = $clog2(ProgLen + 1);
  localparam int unsigned OpTag  = $bits(reg_t) + $bits(check_e);

  // ---- control ----
  logic              busy_q;            // a packet is inside (running or waiting on out_ready_i)
  logic [PcBits-1:0] pc_q;
  logic [Regs-1:0]   pending_q, pending_d;
  logic              ok_q;
  logic [TagBits-1:0] tag_q;
  fp_t               regs_q [Regs];

  logic   in_acc, out_acc, running, issue;
  instr_t ins;
  fp_t    op_a, op_b;
  assign in_ready_o  = !busy_q;
  assign in_acc      = in_valid_i && in_ready_o;
  assign running     = busy_q && 32'(pc_q) < ProgLen;
  assign ins         = program_at(32'(pc_q));
  assign out_valid_o = busy_q && 32'(pc_q) == ProgLen && pending_q == '0;
  assign out_acc     = out_valid_o && out_ready_i;

  function automatic fp_t read_reg(input reg_t r);
    return (32'(r) == EpsReg) ? fp_t'(Margin) : regs_q[r];
  endfunction
  function automatic logic uses_flip(input mod_e a, input mod_e b);
    return a == MFlip || b == MFlip;
  endfunction
  function automatic fp_t modify(input fp_t v, input mod_e m, input logic flip_sign);
    fp_t r;
    r = v;
    unique case (m)
      MNone:   r = v;
      MAbs:    r.sign = 1'b0;
      MNeg:    r.sign = !v.sign;
      MFlip:   r.sign = v.sign ^ flip_sign;
      default: r = v;
    endcase
    return r;
  endfunction

  // An operation issues when its sources (and its flip register) and its destination have
  // nothing in flight; the constant operand is never pending.
  always_comb begin
    automatic logic flip_sign = regs_q[ins.flip].sign;
    issue = running && !pending_q[ins.a] && !pending_q[ins.b] && !pending_q[ins.dst] &&
            !(uses_flip(ins.amod, ins.bmod) && pending_q[ins.flip]);
    op_a  = modify(read_reg(ins.a), ins.amod, flip_sign);
    op_b  = modify(read_reg(ins.b), ins.bmod, flip_sign);
  end

  // ---- issue register ----
  logic   iss_add_q, iss_sub_q, iss_mul_q;
  fp_t    iss_a_q, iss_b_q;
  logic [OpTag-1:0] iss_tag_q;
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      iss_add_q <= 1'b0;
      iss_mul_q <= 1'b0;
    end else begin
      iss_add_q <= issue && ins.unit != UMul;
      iss_mul_q <= issue && ins.unit == UMul;
    end
  end
  always_ff @(posedge clk_i) begin
    if (issue) begin
      iss_sub_q <= ins.unit == USub;
      iss_a_q   <= op_a;
      iss_b_q   <= op_b;
      iss_tag_q <= {ins.dst, ins.check};
    end
  end

  // ---- the two FP units; the tag is the destination and the check ----
  logic             add_valid, mul_valid;
  fp_t              add_y, mul_y;
  logic [OpTag-1:0] add_tag, mul_tag;
  trisect_fp_add #(.Stages(AddStages), .TagBits(OpTag)) u_add (
    .clk_i, .rst_ni,
    .valid_i(iss_add_q), .sub_i(iss_sub_q), .a_i(iss_a_q), .b_i(iss_b_q), .tag_i(iss_tag_q),
    .valid_o(add_valid), .y_o(add_y), .tag_o(add_tag)
  );
  trisect_fp_mul #(.Stages(MulStages), .TagBits(OpTag)) u_mul (
    .clk_i, .rst_ni,
    .valid_i(iss_mul_q), .a_i(iss_a_q), .b_i(iss_b_q), .tag_i(iss_tag_q),
    .valid_o(mul_valid), .y_o(mul_y), .tag_o(mul_tag)
  );

  function automatic logic check_fails(input check_e c, input trisect_fp_pkg::exp_t e);
    unique case (c)
      CNone:          return 1'b0;
      CFiniteNonzero: return e == '0 || e == '1;
      CNotNanInf:     return e == '1;
      default:        return 1'b0;
    endcase
  endfunction

  reg_t   add_dst, mul_dst;
  check_e add_chk, mul_chk;
  assign {add_dst, add_chk} = add_tag;
  assign {mul_dst, mul_chk} = mul_tag;

  always_comb begin
    pending_d = pending_q;
    if (add_valid) pending_d[add_dst] = 1'b0;
    if (mul_valid) pending_d[mul_dst] = 1'b0;
    if (issue) pending_d[ins.dst] = 1'b1;
  end

  // ---- registers ----
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      busy_q    <= 1'b0;
      pc_q      <= '0;
      pending_q <= '0;
      ok_q      <= 1'b0;
    end else begin
      pending_q <= pending_d;
      if (in_acc) begin
        busy_q <= 1'b1;
        pc_q   <= '0;
        ok_q   <= 1'b1;
      end else begin
        if (issue) pc_q <= pc_q + 1'b1;
        if (out_acc) busy_q <= 1'b0;
        if ((add_valid && check_fails(add_chk, add_y.exp)) || (mul_valid && check_fails(mul_chk, mul_y.exp)))
          ok_q <= 1'b0;
      end
    end
  end

  // register file: the inputs at acceptance, the FP results as they come (no reset)
  always_ff @(posedge clk_i) begin
    if (in_acc) begin
      tag_q <= in_tag_i;
      for (int unsigned k = 0; k < 4; k++) begin
        regs_q[CornerReg[k][0]] <= corner_i[k][0];
        regs_q[CornerReg[k][1]] <= corner_i[k][1];
        regs_q[CornerReg[k][2]] <= corner_i[k][2];
      end
      for (int unsigned i = 0; i < 3; i++) regs_q[OriginReg[i]] <= origin_i[i];
      regs_q[MagReg] <= mag_i;
    end else begin
      if (add_valid) regs_q[add_dst] <= add_y;
      if (mul_valid) regs_q[mul_dst] <= mul_y;
    end
  end

  // ---- outputs: the normal turned towards the corners' sum by the sign of side ----
  always_comb begin
    for (int unsigned k = 0; k < 4; k++) begin
      automatic logic s = regs_q[SideReg[k]].sign;
      for (int unsigned i = 0; i < 3; i++) plane_o[k][i] = modify(regs_q[NormalReg[k][i]], MFlip, s);
      plane_o[k][3] = regs_q[OffsetReg[k]];
    end
  end
  assign out_tag_o = tag_q;
  assign out_ok_o  = ok_q;

`ifndef SYNTHESIS
  logic              was_q, in_stall_q, out_stall_q;
  logic [TagBits-1:0] in_tag_q;
  fp_t [3:0][2:0]    in_corner_q;
  fp_t [2:0]         in_origin_q;
  fp_t               in_mag_q;
  fp_t [3:0][3:0]    out_plane_q;
  logic              out_ok_hold_q;
  always_ff @(posedge clk_i) begin
    was_q         <= rst_ni;
    in_stall_q    <= in_valid_i && !in_ready_o;
    in_tag_q      <= in_tag_i;
    in_corner_q   <= corner_i;
    in_origin_q   <= origin_i;
    in_mag_q      <= mag_i;
    out_stall_q   <= out_valid_o && !out_ready_i;
    out_plane_q   <= plane_o;
    out_ok_hold_q <= out_ok_o;
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni && was_q) begin
      if (in_stall_q)
        assert (in_valid_i && in_tag_i == in_tag_q && corner_i == in_corner_q && origin_i == in_origin_q &&
                mag_i == in_mag_q)
          else $error("trisect_frustum: packet input dropped or changed before in_ready_o");
      if (out_stall_q)
        assert (out_valid_o && plane_o == out_plane_q && out_ok_o == out_ok_hold_q)
          else $error("trisect_frustum: output changed before out_ready_i");
      // a result only for a register waiting for it, never two for one register
      if (add_valid) assert (pending_q[add_dst]) else $error("trisect_frustum: adder result for no pending register");
      if (mul_valid) assert (pending_q[mul_dst]) else $error("trisect_frustum: multiplier result for no pending register");
      if (add_valid && mul_valid) assert (add_dst != mul_dst)
        else $error("trisect_frustum: two results for one register");
      assert (!$isunknown({in_ready_o, out_valid_o})) else $error("trisect_frustum: X on a handshake output");
      if (out_valid_o) assert (!$isunknown({out_ok_o, out_tag_o})) else $error("trisect_frustum: X on ok / tag");
    end
  end
`endif

endmodule
