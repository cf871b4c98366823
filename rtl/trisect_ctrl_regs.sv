// Control registers of the ray tracing unit behind an AXI4-Lite slave (32-bit data). The
// register map is generated from config/registers.toml into trisect_regs_pkg; the rules
// (responses, start/done/error, counter reads, reset) are docs/registers.md.
//
// One transaction at a time per direction: the write side holds one AW address and one W
// beat (in either order or together) and performs the write the cycle after it holds both,
// raising BVALID at that edge; the read side samples the registers at the AR handshake and
// raises RVALID at that edge. Reads and writes are independent of each other.
//
// The unit sees every configuration register through cfg_o (trisect_regs_pkg::cfg_t), which
// is writable only while STATUS.BUSY is 0; start_o and soft_reset_o are one-cycle pulses;
// done_i / error_i (with error_code_i) end a frame; cnt_inc_i adds to the counter bank.
module trisect_ctrl_regs
  import trisect_regs_pkg::*;
(
  input  logic                                    clk_i,
  input  logic                                    rst_ni,
  // AXI4-Lite slave
  input  reg_addr_t                               axi_awaddr_i,
  input  logic [2:0]                              axi_awprot_i,
  input  logic                                    axi_awvalid_i,
  output logic                                    axi_awready_o,
  input  reg_data_t                               axi_wdata_i,
  input  logic [RegDataBits/8-1:0]                axi_wstrb_i,
  input  logic                                    axi_wvalid_i,
  output logic                                    axi_wready_o,
  output logic [1:0]                              axi_bresp_o,
  output logic                                    axi_bvalid_o,
  input  logic                                    axi_bready_i,
  input  reg_addr_t                               axi_araddr_i,
  input  logic [2:0]                              axi_arprot_i,
  input  logic                                    axi_arvalid_i,
  output logic                                    axi_arready_o,
  output reg_data_t                               axi_rdata_o,
  output logic [1:0]                              axi_rresp_o,
  output logic                                    axi_rvalid_o,
  input  logic                                    axi_rready_i,
  // the unit
  output cfg_t                                    cfg_o,
  output logic                                    start_o,
  output logic                                    soft_reset_o,
  output logic                                    irq_o,
  input  logic                                    done_i,
  input  logic                                    error_i,
  input  error_code_e                             error_code_i,
  input  logic [NumCntInputs-1:0][CntIncWidth-1:0] cnt_inc_i
);

  localparam logic [1:0] RespOkay   = 2'b00;
  localparam logic [1:0] RespSlverr = 2'b10;
  localparam int unsigned StrbBits  = RegDataBits / 8;
  localparam int unsigned IdxBits   = $clog2((NumCfgWords > NumCounters) ? NumCfgWords : NumCounters);
  localparam int unsigned CodeBits  = StatusErrorCodeWidth;

  // ---- address decode ---------------------------------------------------------------------
  typedef enum logic [2:0] {SelNone, SelId, SelVersion, SelCtrl, SelStatus, SelCfg, SelCnt} sel_e;
  typedef struct packed {
    sel_e               sel;
    logic [IdxBits-1:0] idx;  // configuration word or counter
    logic               hi;   // counter: the HI word
  } dec_t;

  // SelNone (SLVERR) for a misaligned or unmapped address. The generator keeps every offset
  // distinct, so the singles and the two blocks never overlap.
  function automatic dec_t decode(input reg_addr_t a);
    dec_t d;
    reg_addr_t cfg_off, cnt_off;
    cfg_off = a - CfgBase;
    cnt_off = a - CntBase;
    d = '{sel: SelNone, idx: '0, hi: 1'b0};
    unique case (a)
      AddrId:      d.sel = SelId;
      AddrVersion: d.sel = SelVersion;
      AddrCtrl:    d.sel = SelCtrl;
      AddrStatus:  d.sel = SelStatus;
      default: begin
        if (a[1:0] != 2'b00) begin
          d.sel = SelNone;
        end else if (a >= CfgBase && cfg_off < RegAddrBits'(4 * NumCfgWords)) begin
          d = '{sel: SelCfg, idx: IdxBits'(cfg_off >> 2), hi: 1'b0};
        end else if (a >= CntBase && cnt_off < RegAddrBits'(8 * NumCounters)) begin
          d = '{sel: SelCnt, idx: IdxBits'(cnt_off >> 3), hi: cnt_off[2]};
        end
      end
    endcase
    return d;
  endfunction

  // ---- state ------------------------------------------------------------------------------
  // The write side with CTRL and STATUS, and the read side: each one struct, so that reset and
  // update are written once. The configuration and the counters stay arrays of their own (the
  // harness preloads cnt_q by name).
  typedef struct packed {
    logic        aw_held, w_held, bvalid;
    logic [1:0]  bresp;
    logic        irq_en, busy, done, error, start, soft_reset;
    error_code_e error_code;
  } ctl_t;
  typedef struct packed {
    logic        rvalid;
    logic [1:0]  rresp;
    reg_data_t   rdata;
  } rd_t;
  // All clear (RespOkay and ErrNone are 0) but IRQ_EN, which takes CTRL's reset value.
  localparam ctl_t CtlReset = '{irq_en: CtrlReset[CtrlIrqEnLsb], error_code: ErrNone, default: '0};

  ctl_t                         ctl_q, ctl_d;
  rd_t                          rd_q, rd_d;
  reg_addr_t                    aw_addr_q;  // not reset: read only while ctl_q.aw_held
  reg_data_t                    w_data_q;   // not reset: read only while ctl_q.w_held
  logic [StrbBits-1:0]          w_strb_q;   // not reset: read only while ctl_q.w_held
  logic [NumCfgWords-1:0][31:0] cfg_q, cfg_d;
  logic [NumCounters-1:0][63:0] cnt_q, cnt_d;
  logic [NumCounters-1:0][31:0] cnt_hi_q, cnt_hi_d;  // HI halves latched by LO reads

  logic aw_hs, w_hs, ar_hs, do_write, cnt_clear;
  error_code_e start_code;
  dec_t wdec, rdec;
  reg_data_t wmask, wset;
  cfg_t cfg;
  logic [NumCounters-1:0][CntIncWidth-1:0] cnt_inc;

  assign axi_awready_o = !ctl_q.aw_held && !ctl_q.bvalid;
  assign axi_wready_o  = !ctl_q.w_held && !ctl_q.bvalid;
  assign axi_arready_o = !rd_q.rvalid;
  assign aw_hs    = axi_awvalid_i && axi_awready_o;
  assign w_hs     = axi_wvalid_i && axi_wready_o;
  assign ar_hs    = axi_arvalid_i && axi_arready_o;
  assign do_write = ctl_q.aw_held && ctl_q.w_held;
  assign wdec     = decode(aw_addr_q);
  assign rdec     = decode(axi_araddr_i);
  assign cfg      = cfg_from_words(cfg_q);
  assign cnt_inc  = cnt_increments(ctl_q.busy, cnt_inc_i);

  // The first failing start check of docs/registers.md, in the order of the error codes.
  always_comb begin
    start_code = ErrNone;
    if (cfg.frame_width == '0 || cfg.frame_height == '0) begin
      start_code = ErrBadFrameSize;
    end else if (cfg.scene_nodes == '0 || cfg.scene_triangles == '0) begin
      start_code = ErrEmptyScene;
    end else if ((cfg.node_base & (64'(NodeBaseAlign) - 64'd1)) != '0 ||
                 (cfg.tri_index_base & (64'(TriIndexBaseAlign) - 64'd1)) != '0 ||
                 (cfg.vertex_base & (64'(VertexBaseAlign) - 64'd1)) != '0 ||
                 (cfg.result_base & (64'(ResultBaseAlign) - 64'd1)) != '0) begin
      start_code = ErrMisalignedBase;
    end
  end

  // The bits a write reaches (its strobed bytes) and those it sets to 1.
  always_comb begin
    for (int b = 0; b < int'(StrbBits); b++) begin
      wmask[8*b +: 8] = {8{w_strb_q[b]}};
    end
    wset = w_data_q & wmask;
  end

  // ---- write channel, CTRL, STATUS, configuration ----------------------------------------
  // An AW or W beat is held until the write is made (a handshake and the write are never in
  // the same cycle: the channel is not ready while its beat is held).
  always_comb begin
    ctl_d            = ctl_q;
    ctl_d.aw_held    = (ctl_q.aw_held || aw_hs) && !do_write;
    ctl_d.w_held     = (ctl_q.w_held || w_hs) && !do_write;
    ctl_d.bvalid     = (ctl_q.bvalid && !axi_bready_i) || do_write;
    ctl_d.start      = 1'b0;
    ctl_d.soft_reset = 1'b0;
    cnt_clear        = 1'b0;
    cfg_d            = cfg_q;

    if (do_write) begin
      ctl_d.bresp = RespOkay;
      unique case (wdec.sel)
        SelCtrl: begin
          if (wmask[CtrlIrqEnLsb]) begin
            ctl_d.irq_en = w_data_q[CtrlIrqEnLsb];
          end
          if (wset[CtrlSoftResetLsb]) begin
            ctl_d.soft_reset = 1'b1;
          end else if (wset[CtrlStartLsb] && !ctl_q.busy) begin
            // DONE and ERROR clear; a failing start check sets ERROR with its code instead
            ctl_d.done       = 1'b0;
            ctl_d.error      = start_code != ErrNone;
            ctl_d.error_code = start_code;
            ctl_d.start      = start_code == ErrNone;
            ctl_d.busy       = start_code == ErrNone;
            cnt_clear        = start_code == ErrNone;
          end
        end
        SelStatus: begin
          if (wset[StatusDoneLsb]) begin
            ctl_d.done = 1'b0;
          end
          if (wset[StatusErrorLsb]) begin
            ctl_d.error      = 1'b0;
            ctl_d.error_code = ErrNone;
          end
        end
        SelCfg: begin
          if (ctl_q.busy) begin
            ctl_d.bresp = RespSlverr;  // the running frame's configuration is frozen
          end else begin
            cfg_d[wdec.idx] = ((cfg_q[wdec.idx] & ~wmask) | wset) & CfgWordMask[wdec.idx];
          end
        end
        default: begin  // ID, VERSION, counters (read only), misaligned, unmapped
          ctl_d.bresp = RespSlverr;
        end
      endcase
    end

    // The unit's events win over a W1C of the same flag at the same edge; they count only
    // while a frame runs. A soft reset wins over everything.
    if (ctl_q.busy && (done_i || error_i)) begin
      ctl_d.busy = 1'b0;
      ctl_d.done = ctl_d.done || done_i;
      if (error_i) begin
        ctl_d.error      = 1'b1;
        ctl_d.error_code = error_code_i;
      end
    end
    if (ctl_d.soft_reset) begin
      {ctl_d.busy, ctl_d.done, ctl_d.error} = '0;
      ctl_d.error_code = ErrNone;
      cnt_clear        = 1'b1;
    end
  end

  // ---- read channel and counters ----------------------------------------------------------
  always_comb begin
    rd_d        = rd_q;
    rd_d.rvalid = (rd_q.rvalid && !axi_rready_i) || ar_hs;
    cnt_hi_d     = cnt_clear ? '0 : cnt_hi_q;
    for (int i = 0; i < int'(NumCounters); i++) begin
      cnt_d[i] = cnt_clear ? 64'd0 : cnt_q[i] + 64'(cnt_inc[i]);
    end

    if (ar_hs) begin
      rd_d.rresp = RespOkay;
      rd_d.rdata = '0;
      unique case (rdec.sel)
        SelId:      rd_d.rdata = IdReset;
        SelVersion: rd_d.rdata = VersionReset;
        SelCtrl:    rd_d.rdata[CtrlIrqEnLsb] = ctl_q.irq_en;
        SelStatus: begin
          rd_d.rdata[StatusBusyLsb]  = ctl_q.busy;
          rd_d.rdata[StatusDoneLsb]  = ctl_q.done;
          rd_d.rdata[StatusErrorLsb] = ctl_q.error;
          rd_d.rdata[StatusErrorCodeLsb +: CodeBits] = ctl_q.error_code;
        end
        // decode gives SelCfg and SelCnt only with idx inside its block
        SelCfg:     rd_d.rdata = cfg_q[rdec.idx];
        SelCnt: begin
          if (rdec.hi) begin
            rd_d.rdata = cnt_hi_q[rdec.idx];
          end else begin
            rd_d.rdata         = cnt_q[rdec.idx][31:0];
            cnt_hi_d[rdec.idx] = cnt_q[rdec.idx][63:32];  // wins over a clear: the pair stays consistent
          end
        end
        default: rd_d.rresp = RespSlverr;  // misaligned or unmapped
      endcase
    end
  end

  // ---- registers --------------------------------------------------------------------------
  always_ff @(posedge clk_i) begin
    if (!rst_ni) begin
      ctl_q    <= CtlReset;
      rd_q     <= '0;
      cfg_q    <= '0;
      cnt_q    <= '0;
      cnt_hi_q <= '0;
    end else begin
      ctl_q    <= ctl_d;
      rd_q     <= rd_d;
      cfg_q    <= cfg_d;
      cnt_q    <= cnt_d;
      cnt_hi_q <= cnt_hi_d;
    end
  end

  always_ff @(posedge clk_i) begin
    if (aw_hs) begin
      aw_addr_q <= axi_awaddr_i;
    end
    if (w_hs) begin
      w_data_q <= axi_wdata_i;
      w_strb_q <= axi_wstrb_i;
    end
  end

  assign axi_bvalid_o = ctl_q.bvalid;
  assign axi_bresp_o  = ctl_q.bvalid ? ctl_q.bresp : RespOkay;
  assign axi_rvalid_o = rd_q.rvalid;
  assign axi_rresp_o  = rd_q.rvalid ? rd_q.rresp : RespOkay;
  assign axi_rdata_o  = rd_q.rvalid ? rd_q.rdata : '0;
  assign cfg_o        = cfg;
  assign start_o      = ctl_q.start;
  assign soft_reset_o = ctl_q.soft_reset;
  assign irq_o        = ctl_q.irq_en && (ctl_q.done || ctl_q.error);

  // AXI4-Lite protection is not used: every access is allowed. A write needs no HI flag.
  logic unused_prot, unused_wdec_hi;
  assign unused_prot    = ^{axi_awprot_i, axi_arprot_i};
  assign unused_wdec_hi = wdec.hi;

`ifndef SYNTHESIS
  // The AXI handshake rules on both sides, and the unit's side of the interface. The handshake
  // checks need the previous cycle out of reset too: its $past values are then the protocol's.
  logic was_out_of_reset_q;
  always_ff @(posedge clk_i) begin
    was_out_of_reset_q <= rst_ni;
  end

  // Each channel (master: AW, W, AR; slave: B, R): valid held until ready, payload stable
  // meanwhile. Payloads are zero-extended to the widest (W: data and strobes).
  localparam int unsigned NumChan  = 5;
  localparam int unsigned HoldBits = RegDataBits + StrbBits;
  localparam string HoldMsg [NumChan] = '{
    "AWVALID dropped or AW payload changed before AWREADY",
    "WVALID dropped or W payload changed before WREADY",
    "ARVALID dropped or AR payload changed before ARREADY",
    "BVALID dropped or BRESP changed before BREADY",
    "RVALID dropped or R payload changed before RREADY"};
  logic [NumChan-1:0] chan_valid, chan_ready;
  logic [NumChan-1:0][HoldBits-1:0] chan_payload;
  assign chan_valid = {axi_rvalid_o, axi_bvalid_o, axi_arvalid_i, axi_wvalid_i, axi_awvalid_i};
  assign chan_ready = {axi_rready_i, axi_bready_i, axi_arready_o, axi_wready_o, axi_awready_o};
  assign chan_payload = {HoldBits'({axi_rdata_o, axi_rresp_o}), HoldBits'(axi_bresp_o),
                         HoldBits'({axi_araddr_i, axi_arprot_i}), HoldBits'({axi_wdata_i, axi_wstrb_i}),
                         HoldBits'({axi_awaddr_i, axi_awprot_i})};
  for (genvar c = 0; c < NumChan; c++) begin : gen_hold_chk
    always_ff @(posedge clk_i) begin
      if (rst_ni && was_out_of_reset_q && $past(chan_valid[c] && !chan_ready[c])) begin
        assert (chan_valid[c] && chan_payload[c] == $past(chan_payload[c]))
          else $error("trisect_ctrl_regs: %s", HoldMsg[c]);
      end
    end
  end

  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      assert (!$isunknown({axi_awready_o, axi_wready_o, axi_bvalid_o, axi_bresp_o, axi_arready_o,
                           axi_rvalid_o, axi_rresp_o, axi_rdata_o, cfg_o, start_o, soft_reset_o, irq_o}))
        else $error("trisect_ctrl_regs: an output is X after reset");
      // the unit: done and error only during a frame (or as it is being reset), with a cause
      assert (!(done_i || error_i) || ctl_q.busy || ctl_q.soft_reset)
        else $error("trisect_ctrl_regs: done_i or error_i while no frame runs");
      assert (!error_i || error_code_i != ErrNone)
        else $error("trisect_ctrl_regs: error_i with error code NONE");
      // a frame starts with ERROR clear and ends with its first error: one code per frame
      assert (!(ctl_q.busy && ctl_q.error)) else $error("trisect_ctrl_regs: ERROR set while busy");
    end
  end
`endif

endmodule
