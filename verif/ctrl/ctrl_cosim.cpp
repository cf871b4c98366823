// Co-simulation of rtl/trisect_ctrl_regs.sv (the AXI4-Lite control slave) against a C++
// reference model of the register file written from docs/registers.md and the generated map
// (generated/trisect_regs.hpp). The model steps one clock edge at a time; every cycle, every
// output of the RTL (the five channels' valid/ready, responses and read data, cfg_o,
// start_o, soft_reset_o, irq_o) is compared with the model's. On top, each B and R handshake
// is scored as a transaction (response code, read data).
//
//   ctrl_cosim [--seed S] [--random N] [--xrand SEED] [--json PATH] [--inject-bug KIND]
//              [--violate-protocol]
//
// Stimulus: N random transactions (writes and reads on independent streams) with random
// AW/W delays (either order or together), random BREADY/RREADY patterns, random WSTRB,
// addresses of every register, misaligned and unmapped ones; a unit agent that answers each
// start_o with done_i or error_i after a random time and drives random counter increments;
// counters preloaded now and then (a backdoor write into the RTL's counter state, mirrored in
// the model) close to the 32- and 64-bit carries so LO/HI reads meet a carry; random resets in
// the middle of transactions. Then directed resets: with only AW held, only W held, B pending,
// R pending, and a frame running. --inject-bug KIND breaks the model (wstrb: strobes ignored
// on configuration writes; hi_latch: HI reads the live counter; w1c: DONE ignores W1C;
// slverr: writes to read-only words answer OKAY) so that the run must fail.
// --violate-protocol makes the master drop AWVALID before AWREADY once (the RTL's assertion
// must stop the run). --json PATH writes the result (schema "trisect.cosim/1", docs/rtl.md).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../cosim_util.hpp"
#include "../harness.hpp"
#include "Vtrisect_ctrl_regs.h"
#include "Vtrisect_ctrl_regs___024root.h"
#include "trisect_regs.hpp"
#include "verilated.h"

namespace R = trisect::regs;
namespace verif = trisect::verif;

namespace {

constexpr std::uint32_t kOkay = 0, kSlverr = 2;
// Cycles from the cycle of a handshake to the first cycle its response is valid
// (docs/registers.md): the write is made the cycle after AW and W are both held.
constexpr long kWriteLatency = 2, kReadLatency = 1;
constexpr unsigned kNumCfgWords = R::kNumCfgWords, kNumCounters = R::kNumCounters;

enum class Bug { kNone, kWstrb, kHiLatch, kW1c, kSlverr };

std::uint32_t strb_mask(unsigned strb) {
  std::uint32_t m = 0;
  for (unsigned b = 0; b < 4; ++b)
    if (strb >> b & 1u) m |= 0xffu << (8 * b);
  return m;
}

// ---- the reference model -------------------------------------------------------------------
// Inputs of one cycle, as the RTL samples them at the edge that ends it.
struct In {
  bool rst = false;
  bool awvalid = false, wvalid = false, bready = false, arvalid = false, rready = false;
  std::uint32_t awaddr = 0, wdata = 0, wstrb = 0, araddr = 0;
  bool done = false, error = false;
  std::uint32_t code = 0;
  std::uint32_t inc[R::kNumCntInputs] = {};
};

struct Model {
  // What the run exercised; kept across resets.
  struct Stats {
    std::uint64_t start_refused = 0, start_ignored = 0, config_locked = 0, soft_resets = 0;
    // same-edge corners of docs/registers.md: a W1C meeting the unit's done/error, an LO read
    // meeting a counter clear
    std::uint64_t w1c_meets_event = 0, lo_read_meets_clear = 0;
  };
  Bug bug = Bug::kNone;
  Stats stats;
  bool aw_held = false, w_held = false, bvalid = false, rvalid = false;
  std::uint32_t aw_addr = 0, w_data = 0, w_strb = 0, bresp = 0, rresp = 0, rdata = 0;
  bool irq_en = false, busy = false, done = false, error = false, start = false, soft_reset = false;
  std::uint32_t code = 0;
  std::uint32_t cfg[kNumCfgWords] = {};
  std::uint64_t cnt[kNumCounters] = {};
  std::uint32_t cnt_hi[kNumCounters] = {};

  void reset() {
    const Bug b = bug;
    const Stats st = stats;
    *this = Model{};
    bug = b;
    stats = st;
  }
  bool awready() const { return !aw_held && !bvalid; }
  bool wready() const { return !w_held && !bvalid; }
  bool arready() const { return !rvalid; }
  bool irq() const { return irq_en && (done || error); }

  // What an address names, looked up in the generated tables (not computed as the RTL does).
  enum class Sel { kNone, kId, kVersion, kCtrl, kStatus, kCfg, kCntLo, kCntHi };
  struct Dec {
    Sel sel = Sel::kNone;
    unsigned idx = 0;
  };
  static Dec decode(std::uint32_t a) {
    if (a % 4) return {};
    if (a == R::kId) return {Sel::kId, 0};
    if (a == R::kVersion) return {Sel::kVersion, 0};
    if (a == R::kCtrl) return {Sel::kCtrl, 0};
    if (a == R::kStatus) return {Sel::kStatus, 0};
    for (unsigned i = 0; i < kNumCfgWords; ++i)
      if (a == R::kCfgWords[i].offset) return {Sel::kCfg, i};
    for (unsigned i = 0; i < kNumCounters; ++i) {
      if (a == R::kCntBase + 8 * i) return {Sel::kCntLo, i};
      if (a == R::kCntBase + 8 * i + 4) return {Sel::kCntHi, i};
    }
    return {};
  }

  // The value of configuration register f as cfg_o carries it.
  std::uint64_t field(const R::CfgField& f) const {
    std::uint64_t v = cfg[f.word];
    if (f.width == 64) v |= std::uint64_t(cfg[f.word + 1]) << 32;
    return f.width == 64 ? v : v & ((1ull << f.width) - 1);
  }
  std::uint32_t start_check() const {
    using E = R::ErrorCode;
    if (!field(R::kCfgFields[R::kFieldFrameWidth]) || !field(R::kCfgFields[R::kFieldFrameHeight]))
      return std::uint32_t(E::kBadFrameSize);
    if (!field(R::kCfgFields[R::kFieldSceneNodes]) || !field(R::kCfgFields[R::kFieldSceneTriangles]))
      return std::uint32_t(E::kEmptyScene);
    for (const auto& f : R::kCfgFields)
      if (f.align > 1 && field(f) % f.align) return std::uint32_t(E::kMisalignedBase);
    return std::uint32_t(E::kNone);
  }

  // One clock edge: the state after it.
  void edge(const In& in) {
    if (in.rst) {
      reset();
      return;
    }
    Model n = *this;  // next state; everything below reads the current one
    n.start = n.soft_reset = false;
    n.bvalid = bvalid && !in.bready;
    n.rvalid = rvalid && !in.rready;
    const bool aw_hs = in.awvalid && awready(), w_hs = in.wvalid && wready(), ar_hs = in.arvalid && arready();
    if (aw_hs) {
      n.aw_held = true;
      n.aw_addr = in.awaddr;
    }
    if (w_hs) {
      n.w_held = true;
      n.w_data = in.wdata;
      n.w_strb = in.wstrb;
    }
    bool clear = false;
    if (aw_held && w_held) {
      n.aw_held = n.w_held = false;
      n.bvalid = true;
      n.bresp = kOkay;
      const std::uint32_t m = strb_mask(w_strb), set = w_data & m;
      const Dec d = decode(aw_addr);
      switch (d.sel) {
        case Sel::kCtrl:
          if (m >> R::kCtrlIrqEnLsb & 1u) n.irq_en = w_data >> R::kCtrlIrqEnLsb & 1u;
          if (set & R::kCtrlSoftResetMask) {
            n.soft_reset = true;
            ++n.stats.soft_resets;
          } else if ((set & R::kCtrlStartMask) && busy) {
            ++n.stats.start_ignored;
          } else if (set & R::kCtrlStartMask) {
            n.done = n.error = false;
            n.code = start_check();
            if (n.code) {
              n.error = true;
              ++n.stats.start_refused;
            } else {
              n.start = n.busy = true;
              clear = true;
            }
          }
          break;
        case Sel::kStatus:
          if ((set & (R::kStatusDoneMask | R::kStatusErrorMask)) && busy && (in.done || in.error))
            ++n.stats.w1c_meets_event;
          if ((set & R::kStatusDoneMask) && bug != Bug::kW1c) n.done = false;
          if (set & R::kStatusErrorMask) {
            n.error = false;
            n.code = 0;
          }
          break;
        case Sel::kCfg:
          if (busy) {
            n.bresp = kSlverr;
            ++n.stats.config_locked;
          } else {
            const std::uint32_t wm = bug == Bug::kWstrb ? ~0u : m;
            n.cfg[d.idx] = ((cfg[d.idx] & ~wm) | (w_data & wm)) & R::kCfgWords[d.idx].mask;
          }
          break;
        case Sel::kId:
        case Sel::kVersion:
        case Sel::kCntLo:
        case Sel::kCntHi:
          n.bresp = bug == Bug::kSlverr ? kOkay : kSlverr;
          break;
        case Sel::kNone:
          n.bresp = kSlverr;
          break;
      }
    }
    if (in.done && busy) {
      n.done = true;
      n.busy = false;
    }
    if (in.error && busy) {
      n.code = in.code;
      n.error = true;
      n.busy = false;
    }
    if (n.soft_reset) {
      n.busy = n.done = n.error = false;
      n.code = 0;
      clear = true;
    }
    for (unsigned i = 0; i < kNumCounters; ++i) {
      const R::Counter& c = R::kCounters[i];
      const std::uint64_t inc = c.source == R::CntSource::kCycle ? 1
                                : c.source == R::CntSource::kBusy ? std::uint64_t(busy)
                                                                   : in.inc[c.input];
      n.cnt[i] = clear ? 0 : cnt[i] + inc;
      if (clear) n.cnt_hi[i] = 0;
    }
    if (ar_hs) {
      n.rvalid = true;
      n.rresp = kOkay;
      n.rdata = 0;
      const Dec d = decode(in.araddr);
      switch (d.sel) {
        case Sel::kId: n.rdata = R::kIdReset; break;
        case Sel::kVersion: n.rdata = R::kVersionReset; break;
        case Sel::kCtrl: n.rdata = std::uint32_t(irq_en) << R::kCtrlIrqEnLsb; break;
        case Sel::kStatus:
          n.rdata = std::uint32_t(busy) << R::kStatusBusyLsb | std::uint32_t(done) << R::kStatusDoneLsb |
                    std::uint32_t(error) << R::kStatusErrorLsb | code << R::kStatusErrorCodeLsb;
          break;
        case Sel::kCfg: n.rdata = cfg[d.idx]; break;
        case Sel::kCntLo:
          if (clear) ++n.stats.lo_read_meets_clear;
          n.rdata = static_cast<std::uint32_t>(cnt[d.idx]);
          n.cnt_hi[d.idx] = static_cast<std::uint32_t>(cnt[d.idx] >> 32);
          break;
        case Sel::kCntHi:
          n.rdata = bug == Bug::kHiLatch ? static_cast<std::uint32_t>(cnt[d.idx] >> 32) : cnt_hi[d.idx];
          break;
        case Sel::kNone: n.rresp = kSlverr; break;
      }
    }
    *this = n;
  }
};

// ---- stimulus --------------------------------------------------------------------------------
struct Txn {
  std::uint32_t addr = 0, data = 0, strb = 0;
  unsigned aw_delay = 0, w_delay = 0;  // cycles from the start of the transaction
  unsigned ready_pct = 100;            // chance of BREADY / RREADY per cycle
};

struct Gen : verif::Rand {
  unsigned pct() { return static_cast<unsigned>(u64() % 100); }
  unsigned below(unsigned n) { return static_cast<unsigned>(u64() % n); }

  std::uint32_t unmapped() {
    for (;;) {
      const std::uint32_t a = below(1u << R::kAddrBits) & ~3u;
      if (Model::decode(a).sel == Model::Sel::kNone) return a;
    }
  }
  std::uint32_t counter_word(bool hi) { return R::kCntBase + 8 * below(kNumCounters) + (hi ? 4 : 0); }

  // A plausible value for configuration word i most of the time (so that frames start), raw
  // bits otherwise.
  std::uint32_t cfg_value(unsigned i) {
    if (pct() < 15) return static_cast<std::uint32_t>(u64());
    for (const auto& fd : R::kCfgFields) {
      if (i < fd.word || i >= fd.word + (fd.width == 64 ? 2 : 1)) continue;
      if (fd.width == 64 && i == fd.word + 1) return pct() < 70 ? 0 : static_cast<std::uint32_t>(u64());
      if (fd.align > 1) return static_cast<std::uint32_t>(u64()) & ~(fd.align - 1);
      if (fd.is_float) return b(f(-4, 4));
      return 1 + below(pct() < 50 ? 64 : 4096);
    }
    return static_cast<std::uint32_t>(u64());
  }

  Txn write() {
    Txn t;
    const unsigned c = pct();
    if (c < 40) {
      const unsigned i = below(kNumCfgWords);
      t.addr = R::kCfgWords[i].offset;
      t.data = cfg_value(i);
    } else if (c < 55) {
      t.addr = R::kCtrl;
      t.data = (pct() < 60 ? R::kCtrlStartMask : 0) | (pct() < 4 ? R::kCtrlSoftResetMask : 0) |
               (pct() < 50 ? R::kCtrlIrqEnMask : 0) | (pct() < 10 ? static_cast<std::uint32_t>(u64()) : 0);
    } else if (c < 67) {
      t.addr = R::kStatus;
      t.data = pct() < 20 ? static_cast<std::uint32_t>(u64()) : (R::kStatusDoneMask | R::kStatusErrorMask);
    } else if (c < 75) {
      t.addr = counter_word(pct() < 50);
      t.data = static_cast<std::uint32_t>(u64());
    } else if (c < 79) {
      t.addr = pct() < 50 ? R::kId : R::kVersion;
      t.data = static_cast<std::uint32_t>(u64());
    } else if (c < 89) {
      t.addr = (R::kCfgWords[below(kNumCfgWords)].offset + 1 + below(3)) % (1u << R::kAddrBits);
      t.data = static_cast<std::uint32_t>(u64());
    } else {
      t.addr = unmapped();
      t.data = static_cast<std::uint32_t>(u64());
    }
    const unsigned s = pct();
    t.strb = s < 55 ? 0xfu : s < 60 ? 0u : below(16);
    // AW first, W first or together, with waits of up to a few cycles
    const unsigned o = pct();
    t.aw_delay = o < 30 ? 0 : below(5);
    t.w_delay = o < 30 ? 0 : below(5);
    t.ready_pct = (pct() < 40) ? 100 : 10 + below(80);
    return t;
  }

  Txn read() {
    Txn t;
    const unsigned c = pct();
    if (c < 25) t.addr = R::kCfgWords[below(kNumCfgWords)].offset;
    else if (c < 60) t.addr = counter_word(false);  // an LO word; the stream follows it with its HI
    else if (c < 70) t.addr = counter_word(true);
    else if (c < 80) t.addr = R::kStatus;
    else if (c < 84) t.addr = R::kCtrl;
    else if (c < 88) t.addr = pct() < 50 ? R::kId : R::kVersion;
    else if (c < 94) t.addr = (R::kCfgWords[below(kNumCfgWords)].offset + 1 + below(3)) % (1u << R::kAddrBits);
    else t.addr = unmapped();
    t.aw_delay = pct() < 40 ? 0 : below(4);
    t.ready_pct = (pct() < 40) ? 100 : 10 + below(80);
    return t;
  }
};

// The master's side of each direction: one transaction in its address (and data) phase and
// the one before it waiting for its response, so that a new AW, W or AR meets a slave that is
// not ready and has to wait. A read uses neither aw_done nor w_done.
struct Master {
  struct Slot {
    bool active = false, aw_done = false, w_done = false, seen_valid = false;
    unsigned age = 0;
    std::uint64_t hs_cycle = 0;
    Txn t;
  } issue, resp;
};

class Bench : public verif::Failures {
 public:
  Bench(std::string replay, std::uint64_t xrand, Bug bug, std::uint64_t seed)
      : replay_(std::move(replay)), gen_{{trisect::fp::SplitMix64{seed ^ 0xc7a1ull}}} {
    verif::randomize_unreset_state(xrand);
    top_ = new Vtrisect_ctrl_regs;
    model_.bug = bug;
    for (int i = 0; i < 3; ++i) step(true);
  }
  ~Bench() { delete top_; }

  // counts
  std::uint64_t cycles = 0, writes = 0, reads = 0, write_mm = 0, read_mm = 0, cycle_mm = 0;
  std::uint64_t slverr_writes = 0, slverr_reads = 0, starts = 0, frames_done = 0, frames_error = 0,
                aw_waits = 0, w_waits = 0, ar_waits = 0, preloads = 0, resets = 0, hi_carry_pairs = 0;
  std::uint64_t reset_checks = 0, reset_mm = 0;
  long write_latency = -1, read_latency = -1;
  bool violate = false;
  const Model::Stats& stats() const { return model_.stats; }

  // Random run: n transactions over both streams.
  void random(std::uint64_t n) {
    std::uint64_t issued = 0;
    while (writes + reads < n) {
      if (!wm_.issue.active && issued < n && gen_.pct() < 70) {
        new_write(gen_.write());
        ++issued;
      }
      if (!rm_.issue.active && issued < n && gen_.pct() < 70) {
        Txn t = gen_.read();
        // a counter's HI right after its LO: the pair the latch makes consistent
        if (last_lo_ >= 0 && gen_.pct() < 80) t.addr = static_cast<std::uint32_t>(last_lo_) + 4;
        const Model::Dec d = Model::decode(t.addr);
        last_lo_ = d.sel == Model::Sel::kCntLo ? static_cast<long>(t.addr) : -1;
        new_read(t);
        ++issued;
      }
      if (gen_.u64() % 3000 == 0) preload();
      if (gen_.u64() % 20000 == 0) {
        random_reset();
        issued = writes + reads;  // abandoned transactions are not counted
      }
      step(false);
    }
    drain();
  }

  // Directed resets in the middle of a transaction and of a frame; each is followed by a write
  // and a read of the same register, which must behave as after a power-on reset.
  void directed_resets() {
    const std::uint64_t before = mismatches;
    for (int kind = 0; kind < 5; ++kind) {
      drain();
      const std::uint32_t reg = R::kCfgWords[kind % kNumCfgWords].offset;
      Txn w;
      w.addr = reg;
      w.data = 0x5a5a0000u + static_cast<std::uint32_t>(kind);
      w.strb = 0xf;
      w.ready_pct = 0;  // B waits
      Txn r;
      r.addr = reg;
      r.ready_pct = 0;  // R waits
      switch (kind) {
        case 0:  // AW held, W never came
          w.w_delay = 1000;
          new_write(w);
          wait_for([&] { return wm_.issue.aw_done; });
          break;
        case 1:  // W held, AW never came
          w.aw_delay = 1000;
          new_write(w);
          wait_for([&] { return wm_.issue.w_done; });
          break;
        case 2:  // B pending
          new_write(w);
          wait_for([&] { return top_->axi_bvalid_o != 0; });
          break;
        case 3:  // R pending
          new_read(r);
          wait_for([&] { return top_->axi_rvalid_o != 0; });
          break;
        default:  // a frame running, counters counting
          program_valid_frame();
          w.addr = R::kCtrl;
          w.data = R::kCtrlStartMask | R::kCtrlIrqEnMask;
          w.ready_pct = 100;
          new_write(w);
          wait_for([&] { return top_->start_o != 0; });
          for (int i = 0; i < 20; ++i) step(false);
          break;
      }
      for (int i = 0; i < 2; ++i) step(false);
      random_reset();
      for (int i = 0; i < 2; ++i) step(false);
      w.addr = reg;  // a fresh write and its read-back
      w.aw_delay = w.w_delay = 0;
      w.ready_pct = 100;
      new_write(w);
      r.ready_pct = 100;
      drain();
      new_read(r);
      drain();
      ++reset_checks;
    }
    reset_mm = mismatches - before;
  }

 private:
  template <class Cond>
  void wait_for(Cond cond) {
    for (int i = 0; i < 10000 && !cond(); ++i) step(false);
    if (!cond()) protocol_error("directed reset: the transaction or frame never got there");
  }
  static void issue(Master& m, const Txn& t) {
    m.issue = Master::Slot{};
    m.issue.active = true;
    m.issue.t = t;
  }
  void new_write(const Txn& t) { issue(wm_, t); }
  void new_read(const Txn& t) { issue(rm_, t); }
  void drain() {
    for (int i = 0; i < 10000 && (wm_.issue.active || wm_.resp.active || rm_.issue.active || rm_.resp.active); ++i)
      step(false);
    if (wm_.issue.active || wm_.resp.active || rm_.issue.active || rm_.resp.active)
      protocol_error("a transaction never completed");
  }

  void program_valid_frame() {
    for (unsigned i = 0; i < kNumCfgWords; ++i) {
      Txn w;
      w.addr = R::kCfgWords[i].offset;
      w.data = 64;  // nonzero sizes and counts, aligned LO bases
      w.strb = 0xf;
      new_write(w);
      drain();
    }
  }

  void random_reset() {
    wm_ = Master{};
    rm_ = Master{};
    last_lo_ = -1;
    running_ = false;
    const unsigned n = 1 + gen_.below(3);
    for (unsigned i = 0; i < n; ++i) step(true);
    ++resets;
  }

  // Counters close to a carry of the LO half or of the whole counter, in the RTL and the model.
  void preload() {
    auto* root = top_->rootp;
    for (unsigned i = 0; i < kNumCounters; ++i) {
      const unsigned c = gen_.pct();
      const std::uint64_t v = c < 40   ? 0xffffff00ull + gen_.below(256) + (std::uint64_t(gen_.below(8)) << 32)
                              : c < 55 ? 0xffffffffffffff00ull + gen_.below(256)
                              : c < 70 ? gen_.u64()
                                       : model_.cnt[i];
      model_.cnt[i] = v;
      root->trisect_ctrl_regs__DOT__cnt_q[2 * i] = static_cast<std::uint32_t>(v);
      root->trisect_ctrl_regs__DOT__cnt_q[2 * i + 1] = static_cast<std::uint32_t>(v >> 32);
    }
    ++preloads;
  }

  // The unit: runs from start_o until it answers with done_i or error_i after a while, or
  // until soft_reset_o (in whose cycle it may still answer: the slave must ignore that). It
  // follows the RTL's outputs, not the model, as the real unit would.
  void drive_unit(In& in) {
    bool answer = false;
    if (top_->start_o) {
      running_ = true;
      unit_timer_ = 1 + gen_.below(gen_.pct() < 50 ? 8 : 300);
    }
    if (top_->soft_reset_o && running_) {
      running_ = false;
      answer = gen_.pct() < 30;
    } else if (running_ && --unit_timer_ == 0) {
      running_ = false;
      answer = true;
    }
    if (answer) {
      if (gen_.pct() < 75) {
        in.done = true;
      } else {
        in.error = true;
        in.code = gen_.pct() < 70 ? std::uint32_t(gen_.pct() < 50 ? R::ErrorCode::kStackOverflow
                                                                  : R::ErrorCode::kAxiError)
                                  : 1 + gen_.below(15);
      }
    }
    for (unsigned i = 0; i < R::kNumCntInputs; ++i) {
      const unsigned c = gen_.pct();
      in.inc[i] = c < 70 ? 0 : c < 90 ? 1 : c < 98 ? gen_.below(1u << R::kCntIncWidth) : (1u << R::kCntIncWidth) - 1;
    }
  }

  // Valid never depends on ready (AXI): each channel's valid rises after its delay and stays
  // until its handshake.
  void drive_masters(In& in) {
    auto& w = wm_.issue;
    if (w.active) {
      if (!w.aw_done && w.age >= w.t.aw_delay) {
        in.awvalid = true;
        in.awaddr = w.t.addr;
      }
      if (!w.w_done && w.age >= w.t.w_delay) {
        in.wvalid = true;
        in.wdata = w.t.data;
        in.wstrb = w.t.strb;
      }
    }
    if (wm_.resp.active) in.bready = gen_.pct() < wm_.resp.t.ready_pct;
    auto& r = rm_.issue;
    if (r.active && r.age >= r.t.aw_delay) {
      in.arvalid = true;
      in.araddr = r.t.addr;
    }
    if (rm_.resp.active) in.rready = gen_.pct() < rm_.resp.t.ready_pct;
    if (violate && in.awvalid && aw_waited_) {
      in.awvalid = false;  // against the rules: AWVALID dropped before AWREADY
      violate = false;
    }
  }

  void apply(const In& in) {
    top_->rst_ni = !in.rst;
    top_->axi_awvalid_i = in.awvalid;
    top_->axi_wvalid_i = in.wvalid;
    top_->axi_bready_i = in.bready;
    top_->axi_arvalid_i = in.arvalid;
    top_->axi_rready_i = in.rready;
    // A payload is unconstrained while its valid is low: noise there.
    const auto noise_addr = [&] { return static_cast<std::uint16_t>(gen_.below(1u << R::kAddrBits)); };
    top_->axi_awaddr_i = in.awvalid ? static_cast<std::uint16_t>(in.awaddr) : noise_addr();
    top_->axi_awprot_i = in.awvalid ? 0 : static_cast<std::uint8_t>(gen_.below(8));
    top_->axi_wdata_i = in.wvalid ? in.wdata : static_cast<std::uint32_t>(gen_.u64());
    top_->axi_wstrb_i = in.wvalid ? in.wstrb : gen_.below(16);
    top_->axi_araddr_i = in.arvalid ? static_cast<std::uint16_t>(in.araddr) : noise_addr();
    top_->axi_arprot_i = in.arvalid ? 0 : static_cast<std::uint8_t>(gen_.below(8));
    top_->done_i = in.done;
    top_->error_i = in.error;
    top_->error_code_i = in.code;
    static_assert(32 % R::kCntIncWidth == 0 && R::kNumCntInputs * R::kCntIncWidth % 32 == 0,
                  "cnt_inc_i packs whole increments into 32-bit words");
    constexpr unsigned kPerWord = 32 / R::kCntIncWidth;
    for (unsigned wd = 0; wd < R::kNumCntInputs / kPerWord; ++wd) {
      std::uint32_t v = 0;
      for (unsigned k = 0; k < kPerWord; ++k) v |= in.inc[wd * kPerWord + k] << (k * R::kCntIncWidth);
      top_->cnt_inc_i[wd] = v;
    }
  }

  std::uint32_t cfg_bits(unsigned lsb, unsigned width) const {
    std::uint32_t v = 0;
    for (unsigned k = 0; k < width; ++k) {
      const unsigned b = lsb + k;
      v |= (top_->cfg_o[b / 32] >> (b % 32) & 1u) << k;
    }
    return v;
  }

  // Every output against the model, before the edge (all outputs are functions of state).
  void compare() {
    const Model& m = model_;
    std::string bad;
    auto chk = [&](const char* name, std::uint64_t rtl, std::uint64_t exp) {
      if (rtl == exp) return;
      char buf[128];
      std::snprintf(buf, sizeof buf, " %s rtl=%llx model=%llx", name, static_cast<unsigned long long>(rtl),
                    static_cast<unsigned long long>(exp));
      bad += buf;
    };
    chk("awready", top_->axi_awready_o, m.awready());
    chk("wready", top_->axi_wready_o, m.wready());
    chk("arready", top_->axi_arready_o, m.arready());
    chk("bvalid", top_->axi_bvalid_o, m.bvalid);
    chk("bresp", top_->axi_bresp_o, m.bvalid ? m.bresp : 0);
    chk("rvalid", top_->axi_rvalid_o, m.rvalid);
    chk("rresp", top_->axi_rresp_o, m.rvalid ? m.rresp : 0);
    chk("rdata", top_->axi_rdata_o, m.rvalid ? m.rdata : 0);
    chk("start_o", top_->start_o, m.start);
    chk("soft_reset_o", top_->soft_reset_o, m.soft_reset);
    chk("irq_o", top_->irq_o, m.irq());
    for (const auto& f : R::kCfgFields) {
      const std::uint64_t rtl = f.width == 64
                                    ? (std::uint64_t(cfg_bits(f.lsb + 32, 32)) << 32 | cfg_bits(f.lsb, 32))
                                    : cfg_bits(f.lsb, f.width);
      chk(f.name, rtl, m.field(f));
    }
    if (bad.empty()) return;
    ++cycle_mm;
    mismatch("cycle", "cycle " + std::to_string(cycles) + ":" + bad, replay_);
  }

  // One clock cycle: drive, compare, score the handshakes, the edge (model and RTL).
  void step(bool rst) {
    In in;
    in.rst = rst;
    if (!rst) {
      drive_masters(in);
      drive_unit(in);
    }
    apply(in);
    top_->clk_i = 0;
    top_->eval();
    if (checked_) compare();
    if (!rst) score(in);
    if (top_->start_o && checked_) ++starts;
    model_.edge(in);
    top_->clk_i = 1;
    top_->eval();
    ++cycles;
    if (rst) checked_ = true;  // from the first reset edge on, every state bit is defined
  }

  // Transactions: handshakes as the RTL gives them (its readies were compared above).
  void score(const In& in) {
    auto& w = wm_.issue;
    aw_waited_ = in.awvalid && !top_->axi_awready_o;
    if (w.active) {
      if (in.awvalid && !top_->axi_awready_o) ++aw_waits;
      if (in.wvalid && !top_->axi_wready_o) ++w_waits;
      if (in.awvalid && top_->axi_awready_o) w.aw_done = true;
      if (in.wvalid && top_->axi_wready_o) w.w_done = true;
      ++w.age;
    }
    auto& b = wm_.resp;
    if (response(b, top_->axi_bvalid_o, in.bready, write_latency, "B", "write")) {
      ++writes;
      if (top_->axi_bresp_o == kSlverr) ++slverr_writes;
      if (top_->axi_bresp_o != model_.bresp) {
        ++write_mm;
        char buf[160];
        std::snprintf(buf, sizeof buf, "write %03x data %08x strb %x: rtl bresp %u, model %u", b.t.addr, b.t.data,
                      b.t.strb, unsigned(top_->axi_bresp_o), model_.bresp);
        mismatch("write", buf, replay_);
      }
    }
    if (w.active && w.aw_done && w.w_done) to_response(wm_, "B", "write");  // address and data phase over

    auto& r = rm_.issue;
    if (r.active) {
      if (in.arvalid && !top_->axi_arready_o) ++ar_waits;
      ++r.age;
    }
    auto& q = rm_.resp;
    if (response(q, top_->axi_rvalid_o, in.rready, read_latency, "R", "read")) {
      ++reads;
      if (top_->axi_rresp_o == kSlverr) ++slverr_reads;
      const Model::Dec d = Model::decode(q.t.addr);
      if (d.sel == Model::Sel::kCntHi && prev_lo_near_carry_) ++hi_carry_pairs;
      prev_lo_near_carry_ = d.sel == Model::Sel::kCntLo && top_->axi_rdata_o >= 0xffffff00u;
      if (top_->axi_rdata_o != model_.rdata || top_->axi_rresp_o != model_.rresp) {
        ++read_mm;
        char buf[160];
        std::snprintf(buf, sizeof buf, "read %03x: rtl %08x resp %u, model %08x resp %u", q.t.addr,
                      unsigned(top_->axi_rdata_o), unsigned(top_->axi_rresp_o), model_.rdata, model_.rresp);
        mismatch("read", buf, replay_);
      }
    }
    if (r.active && in.arvalid && top_->axi_arready_o) to_response(rm_, "R", "read");
    if (in.done) ++frames_done;
    if (in.error) ++frames_error;
  }

  // A response channel (B or R) in this cycle: the latency of its first valid, and true at the
  // handshake that ends the transaction (then scored by the caller); valid with no transaction
  // outstanding is a protocol error.
  bool response(Master::Slot& s, bool valid, bool ready, long& latency, const char* ch, const char* what) {
    if (s.active && valid) {
      if (!s.seen_valid) note_latency(latency, cycles - s.hs_cycle, ch);
      s.seen_valid = true;
      if (ready) s.active = false;
      return ready;
    }
    if (!s.active && valid && checked_)
      protocol_error(std::string(ch) + "VALID with no " + what + " outstanding (cycle " + std::to_string(cycles) + ")");
    return false;
  }

  // The address (and data) phase of m's transaction is over: it waits for its response.
  void to_response(Master& m, const char* ch, const char* what) {
    if (m.resp.active) protocol_error(std::string("a second ") + what + " accepted before the first one's " + ch);
    m.resp = m.issue;
    m.resp.hs_cycle = cycles;
    m.issue.active = false;
  }

  // The handshake-to-valid latency must be the same for every transaction.
  void note_latency(long& lat, std::uint64_t measured, const char* ch) {
    const long m = static_cast<long>(measured);
    if (lat < 0) lat = m;
    else if (lat != m)
      protocol_error(std::string(ch) + " latency " + std::to_string(m) + " after " + std::to_string(lat));
  }

  std::string replay_;
  Gen gen_;
  Vtrisect_ctrl_regs* top_;
  Model model_;
  Master wm_, rm_;
  bool checked_ = false, prev_lo_near_carry_ = false, aw_waited_ = false, running_ = false;
  long last_lo_ = -1;
  unsigned unit_timer_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  std::uint64_t xrand = 12345;
  std::string bug_name = "none";
  bool violate = false;
  const verif::RunArgs args = verif::parse_args(argc, argv, [&](verif::ArgWalk& a) {
    if (a.is("--xrand")) xrand = a.u64();
    else if (a.is("--inject-bug")) bug_name = a.value();
    else if (a.is("--violate-protocol")) violate = true;
    else return false;
    return true;
  });
  const std::uint64_t seed = args.seed, random_n = args.random;
  Bug bug = Bug::kNone;
  if (bug_name == "wstrb") bug = Bug::kWstrb;
  else if (bug_name == "hi_latch") bug = Bug::kHiLatch;
  else if (bug_name == "w1c") bug = Bug::kW1c;
  else if (bug_name == "slverr") bug = Bug::kSlverr;
  else if (bug_name != "none") {
    std::fprintf(stderr, "--inject-bug: one of none, wstrb, hi_latch, w1c, slverr\n");
    return 2;
  }
  std::printf("ctrl_cosim: seed %llu random %llu xrand %llu%s%s\n", static_cast<unsigned long long>(seed),
              static_cast<unsigned long long>(random_n), static_cast<unsigned long long>(xrand),
              bug == Bug::kNone ? "" : ", model bug injected: ", bug == Bug::kNone ? "" : bug_name.c_str());
  std::string replay = verif::replay_command(argv[0], args) + " --xrand " + std::to_string(xrand);
  if (bug != Bug::kNone) replay += " --inject-bug " + bug_name;

  Bench bench(replay, xrand, bug, seed);
  bench.violate = violate;
  bench.random(random_n);
  bench.directed_resets();

  const Model::Stats& st = bench.stats();
  std::printf("transactions: %llu writes (%llu SLVERR, %llu to the locked configuration), %llu reads (%llu SLVERR); "
              "waits: AW %llu, W %llu, AR %llu cycles\n",
              static_cast<unsigned long long>(bench.writes), static_cast<unsigned long long>(bench.slverr_writes),
              static_cast<unsigned long long>(st.config_locked), static_cast<unsigned long long>(bench.reads),
              static_cast<unsigned long long>(bench.slverr_reads), static_cast<unsigned long long>(bench.aw_waits),
              static_cast<unsigned long long>(bench.w_waits), static_cast<unsigned long long>(bench.ar_waits));
  std::printf("frames: %llu started, %llu refused by a start check, %llu starts ignored while busy, %llu done, "
              "%llu error, %llu soft resets; %llu counter preloads, %llu LO/HI pairs near a carry; "
              "%llu random resets, %llu directed resets; same edge: %llu W1C with done/error, "
              "%llu LO reads with a clear\n",
              static_cast<unsigned long long>(bench.starts), static_cast<unsigned long long>(st.start_refused),
              static_cast<unsigned long long>(st.start_ignored), static_cast<unsigned long long>(bench.frames_done),
              static_cast<unsigned long long>(bench.frames_error), static_cast<unsigned long long>(st.soft_resets),
              static_cast<unsigned long long>(bench.preloads), static_cast<unsigned long long>(bench.hi_carry_pairs),
              static_cast<unsigned long long>(bench.resets - bench.reset_checks),
              static_cast<unsigned long long>(bench.reset_checks),
              static_cast<unsigned long long>(st.w1c_meets_event), static_cast<unsigned long long>(st.lo_read_meets_clear));
  std::printf("latency: BVALID %ld cycles after the later of the AW/W handshakes, RVALID %ld after AR; "
              "cycles %llu; mismatches %llu\n",
              bench.write_latency, bench.read_latency, static_cast<unsigned long long>(bench.cycles),
              static_cast<unsigned long long>(bench.mismatches));
  const bool pass = bench.mismatches == 0 && bench.writes + bench.reads >= random_n &&
                    bench.write_latency == kWriteLatency && bench.read_latency == kReadLatency;
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    verif::JsonObject params, options, ops, units, u;
    params.u64("AddrBits", R::kAddrBits).u64("DataBits", R::kDataBits).u64("NumCfgWords", kNumCfgWords)
        .u64("NumCounters", kNumCounters).u64("NumCntInputs", R::kNumCntInputs);
    options.u64("random", random_n).str("inject_bug", bug_name).boolean("violate_protocol", violate);
    ops.obj("write", verif::op_result(bench.writes, bench.write_mm))
        .obj("read", verif::op_result(bench.reads, bench.read_mm))
        .obj("cycle", verif::op_result(bench.cycles, bench.cycle_mm))
        .obj("reset", verif::op_result(bench.reset_checks, bench.reset_mm));
    u.obj("latency", verif::measured(bench.write_latency, kWriteLatency))
        .obj("read_latency", verif::measured(bench.read_latency, kReadLatency))
        .null("cycles_per_request");
    units.obj("ctrl_regs", u);
    verif::JsonObject out = verif::result_head("ctrl_cosim", "trisect_ctrl_regs", argc, argv, seed, xrand, params,
                                               options, ops);
    verif::result_failures(out, bench, bench.writes + bench.reads, &units);
    out.u64("cycles", bench.cycles).u64("slverr_writes", bench.slverr_writes).u64("slverr_reads", bench.slverr_reads)
        .u64("config_locked", st.config_locked).u64("starts", bench.starts).u64("start_refused", st.start_refused)
        .u64("start_ignored", st.start_ignored).u64("soft_resets", st.soft_resets)
        .u64("w1c_meets_event", st.w1c_meets_event).u64("lo_read_meets_clear", st.lo_read_meets_clear)
        .u64("aw_waits", bench.aw_waits).u64("w_waits", bench.w_waits).u64("ar_waits", bench.ar_waits)
        .u64("frames_done", bench.frames_done).u64("frames_error", bench.frames_error)
        .u64("preloads", bench.preloads).u64("hi_carry_pairs", bench.hi_carry_pairs)
        .u64("resets", bench.resets).boolean("pass", pass);
    if (!verif::write_json(args.json, out)) return 2;
  }
  return pass ? 0 : 1;
}
