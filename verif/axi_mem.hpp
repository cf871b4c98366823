// A C++ AXI4 slave memory for the Verilator harnesses (docs/memory.md, docs/unit.md "Frame in
// Verilator"): a sparse byte-addressed memory (4 KB pages, unwritten bytes read 0) behind the
// simulator's DRAM timing, optionally with seeded random extra latency and backpressure.
//
// Read timing (the rule verif/mem/mem_cosim.cpp checks the port against, docs/memory.md
// "Timing against the simulator's Dram"): an AR taken in cycle a reads a trisect::sim::Dram
// (fixed latency L, one bus of `cap` millibytes per cycle, in AR order), which makes the burst
// ready at D; beat j of a B-beat burst can be on R from max(D - B + j, a + L + j), one beat per
// cycle, bursts in AR order (the last beat in the cycle the Dram moves its last byte). Writes:
// a burst is stored when its AW and all its W beats are in, and answered on B L cycles later;
// writes are not on the read bus (the port keeps them apart, docs/memory.md).
//
// Jitter (seeded, off by default): ready stalls on AR, AW and W, valid gaps on R and B, up to
// `extra_latency` random extra cycles per burst (read and write), and R beats of different IDs
// interleaved / B of different IDs reordered (AXI4 allows both; each ID stays in order). The
// data never changes; only the cycles do.
//
// Use, every cycle: rsp = mem.drive(now) -> the slave's inputs of the top, eval, then
// mem.observe(now, req) with the master's outputs of that cycle (the handshakes happen at the
// clock edge that follows). reset() drops everything in flight (an AXI reset), keeping the
// memory contents.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <cstdio>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "model/fp32_verify.hpp"  // fp::SplitMix64
#include "sim/dram.hpp"
#include "wide.hpp"

namespace trisect::verif {

// Sparse byte memory: 4 KB pages made on first write; an unwritten byte reads 0.
class SparseMem {
 public:
  static constexpr std::uint64_t kPage = 4096;
  void write(std::uint64_t addr, const std::uint8_t* src, std::size_t n) {
    while (n) {
      const std::size_t off = addr % kPage, k = std::min<std::size_t>(n, kPage - off);
      std::memcpy(page(addr / kPage)->data() + off, src, k);
      addr += k, src += k, n -= k;
    }
  }
  void fill(std::uint64_t addr, std::uint8_t v, std::size_t n) {
    while (n) {
      const std::size_t off = addr % kPage, k = std::min<std::size_t>(n, kPage - off);
      std::memset(page(addr / kPage)->data() + off, v, k);
      addr += k, n -= k;
    }
  }
  void read(std::uint64_t addr, std::uint8_t* dst, std::size_t n) const {
    while (n) {
      const std::size_t off = addr % kPage, k = std::min<std::size_t>(n, kPage - off);
      auto it = pages_.find(addr / kPage);
      if (it == pages_.end()) std::memset(dst, 0, k);
      else std::memcpy(dst, it->second->data() + off, k);
      addr += k, dst += k, n -= k;
    }
  }
  std::uint8_t byte(std::uint64_t addr) const {
    std::uint8_t b;
    read(addr, &b, 1);
    return b;
  }
  bool mapped(std::uint64_t addr) const { return pages_.count(addr / kPage) != 0; }
  std::size_t pages() const { return pages_.size(); }

 private:
  using Page = std::array<std::uint8_t, kPage>;
  Page* page(std::uint64_t p) {
    auto& slot = pages_[p];
    if (!slot) {
      slot = std::make_unique<Page>();
      slot->fill(0);
    }
    return slot.get();
  }
  std::unordered_map<std::uint64_t, std::unique_ptr<Page>> pages_;
};

struct AxiTiming {
  std::uint64_t latency = 6;       // cycles, >= 1
  std::uint64_t cap_mb = 64000;    // millibytes per cycle on the read bus
};

struct AxiJitter {
  std::uint64_t seed = 0;
  unsigned stall_pct = 0;          // % of cycles each ready is low / each R or B valid is held back
  unsigned extra_latency = 0;      // up to this many extra cycles per burst, uniform
  bool on() const { return stall_pct || extra_latency; }
};

// The master's outputs of one cycle (what the slave sees).
struct AxiReq {
  bool arvalid = false;
  unsigned arid = 0, arlen = 0, arsize = 0, arburst = 0;
  std::uint64_t araddr = 0;
  bool awvalid = false;
  unsigned awid = 0, awlen = 0, awsize = 0, awburst = 0;
  std::uint64_t awaddr = 0;
  bool wvalid = false, wlast = false;
  Words32 wdata, wstrb;
  bool rready = true, bready = true;
};

// The slave's outputs of one cycle.
struct AxiRsp {
  bool arready = true, awready = true, wready = true;
  bool rvalid = false, rlast = false;
  unsigned rid = 0, rresp = 0;
  Words32 rdata;
  bool bvalid = false;
  unsigned bid = 0, bresp = 0;
};

class AxiMem {
 public:
  // An address range the master may write (results, stack spills); other writes are errors.
  struct Region {
    std::string name;
    std::uint64_t base, bytes;
  };
  struct Stats {
    std::uint64_t ars = 0, read_beats = 0, read_bytes = 0, aws = 0, write_beats = 0, write_bytes = 0, bs = 0;
    std::uint64_t ar_stalls = 0, aw_stalls = 0, w_stalls = 0, r_gaps = 0, b_gaps = 0, extra_cycles = 0;
    std::uint64_t max_reads_outstanding = 0, max_writes_outstanding = 0, stray_write_bytes = 0, unmapped_read_beats = 0;
    std::uint64_t last_activity = 0;  // cycle of the last handshake on any channel
  };

  AxiMem(unsigned data_bits, unsigned id_bits, AxiTiming t, AxiJitter j)
      : beat_bytes_(data_bits / 8), ids_(1u << id_bits), t_(t), j_(j), rng_{j.seed * 0x9E3779B97F4A7C15ull + 3},
        dram_(std::make_unique<sim::Dram>(std::uint32_t(t.latency), t.cap_mb)), r_q_(ids_), b_q_(ids_) {}

  SparseMem& memory() { return mem_; }
  const SparseMem& memory() const { return mem_; }
  const Stats& stats() const { return st_; }
  const std::vector<std::string>& errors() const { return errors_; }
  std::uint64_t error_count() const { return n_errors_; }
  void allow_writes(const Region& r) { writable_.push_back(r); }
  // Called for every byte range a committed write burst stores (after the store).
  template <class F>
  void on_write(F f) {
    on_write_ = f;
  }
  unsigned beat_bytes() const { return beat_bytes_; }
  std::uint64_t reads_outstanding() const { return reads_out_; }
  std::uint64_t writes_outstanding() const { return aw_q_.size() + b_pending_; }

  // AXI reset (the RTL's rst_ni): everything in flight is dropped; the memory keeps its
  // contents and the read bus starts idle again.
  void reset() {
    for (auto& q : r_q_) q.clear();
    for (auto& q : b_q_) q.clear();
    aw_q_.clear();
    w_q_.clear();
    reads_out_ = b_pending_ = 0;
    dram_ = std::make_unique<sim::Dram>(std::uint32_t(t_.latency), t_.cap_mb);
    cur_ = AxiRsp{};
  }

  // The slave's outputs in cycle `now` (before the top's eval).
  const AxiRsp& drive(std::uint64_t now) {
    AxiRsp& o = cur_;
    o.arready = !stall();
    o.awready = !stall();
    o.wready = !stall();
    // R: exact mode the oldest burst only (bursts in AR order); with jitter any ID whose next
    // beat is due (IDs interleave beat by beat).
    r_pick_ = -1;
    int oldest = -1;
    std::uint64_t oldest_seq = ~0ull;
    cand_.clear();
    for (unsigned id = 0; id < ids_; ++id) {
      if (r_q_[id].empty()) continue;
      const RBurst& b = r_q_[id].front();
      if (b.seq < oldest_seq) oldest_seq = b.seq, oldest = int(id);
      if (beat_time(b, b.sent) <= now) cand_.push_back(id);
    }
    if (!j_.on()) {
      if (oldest >= 0 && std::find(cand_.begin(), cand_.end(), unsigned(oldest)) != cand_.end()) r_pick_ = oldest;
    } else if (!cand_.empty()) {
      if (stall()) ++st_.r_gaps;
      else r_pick_ = int(cand_[rng_.next() % cand_.size()]);
    }
    o.rdata.assign(beat_bytes_ / 4, 0);
    if (r_pick_ >= 0) {
      const RBurst& b = r_q_[r_pick_].front();
      o.rvalid = true;
      o.rid = unsigned(r_pick_);
      o.rlast = b.sent + 1 == b.beats;
      o.rresp = 0;
      mem_.read(b.addr + std::uint64_t(b.sent) * beat_bytes_, reinterpret_cast<std::uint8_t*>(o.rdata.data()), beat_bytes_);
    } else {
      o.rvalid = o.rlast = false;
      o.rid = o.rresp = 0;
    }
    // B: the oldest due (exact), any due ID (jitter).
    b_pick_ = -1;
    cand_.clear();
    std::uint64_t bseq = ~0ull;
    for (unsigned id = 0; id < ids_; ++id) {
      if (b_q_[id].empty() || b_q_[id].front().due > now) continue;
      cand_.push_back(id);
      if (b_q_[id].front().seq < bseq) bseq = b_q_[id].front().seq, b_pick_ = int(id);
    }
    if (j_.on() && !cand_.empty()) {
      if (stall()) {
        ++st_.b_gaps;
        b_pick_ = -1;
      } else {
        b_pick_ = int(cand_[rng_.next() % cand_.size()]);
      }
    }
    o.bvalid = b_pick_ >= 0;
    o.bid = b_pick_ >= 0 ? unsigned(b_pick_) : 0;
    o.bresp = 0;
    return o;
  }

  // The master's outputs of cycle `now` (after eval): the handshakes of the edge that follows.
  void observe(std::uint64_t now, const AxiReq& m) {
    const AxiRsp& o = cur_;
    // handshake rules seen from outside: valid held until ready, payload stable
    if (ar_wait_ && (!m.arvalid || m.arid != ar_prev_.arid || m.araddr != ar_prev_.araddr || m.arlen != ar_prev_.arlen))
      error("ARVALID dropped or AR payload changed before ARREADY (cycle " + std::to_string(now) + ")");
    if (aw_wait_ && (!m.awvalid || m.awid != aw_prev_.awid || m.awaddr != aw_prev_.awaddr || m.awlen != aw_prev_.awlen))
      error("AWVALID dropped or AW payload changed before AWREADY (cycle " + std::to_string(now) + ")");
    if (w_wait_ && (!m.wvalid || m.wdata != w_prev_.wdata || m.wstrb != w_prev_.wstrb || m.wlast != w_prev_.wlast))
      error("WVALID dropped or W payload changed before WREADY (cycle " + std::to_string(now) + ")");
    ar_wait_ = m.arvalid && !o.arready;
    aw_wait_ = m.awvalid && !o.awready;
    w_wait_ = m.wvalid && !o.wready;
    if (ar_wait_) ar_prev_ = m;
    if (aw_wait_) aw_prev_ = m;
    if (w_wait_) w_prev_ = m;
    if (m.arvalid && !o.arready) ++st_.ar_stalls;
    if (m.awvalid && !o.awready) ++st_.aw_stalls;
    if (m.wvalid && !o.wready) ++st_.w_stalls;

    if (m.arvalid && o.arready) {
      st_.last_activity = now;
      const unsigned beats = m.arlen + 1;
      if (m.arid >= ids_ || m.arburst != 1 || (1u << m.arsize) != beat_bytes_ || m.araddr % beat_bytes_ ||
          (m.araddr % 4096) + std::uint64_t(beats) * beat_bytes_ > 4096) {
        error("AR with a bad ID, burst type, size, alignment or a 4 KB crossing (cycle " + std::to_string(now) + ", addr 0x" +
              hex(m.araddr) + ", len " + std::to_string(m.arlen) + ")");
      } else {
        const std::uint64_t bytes = std::uint64_t(beats) * beat_bytes_;
        std::uint64_t ready = dram_->read(now, std::uint32_t(bytes));
        if (j_.extra_latency) {
          const std::uint64_t x = rng_.next() % (j_.extra_latency + 1);
          ready += x;
          st_.extra_cycles += x;
        }
        if (!mem_.mapped(m.araddr)) st_.unmapped_read_beats += beats;
        r_q_[m.arid].push_back({m.araddr, ready, now, seq_++, beats, 0});
        ++st_.ars;
        st_.max_reads_outstanding = std::max(st_.max_reads_outstanding, ++reads_out_);
      }
    }
    if (o.rvalid && m.rready) {
      st_.last_activity = now;
      RBurst& b = r_q_[o.rid].front();
      ++st_.read_beats;
      st_.read_bytes += beat_bytes_;
      if (++b.sent == b.beats) {
        r_q_[o.rid].pop_front();
        --reads_out_;
      }
    }
    if (m.awvalid && o.awready) {
      st_.last_activity = now;
      if (m.awid >= ids_ || m.awburst != 1 || (1u << m.awsize) != beat_bytes_ || m.awaddr % beat_bytes_ ||
          (m.awaddr % 4096) + (m.awlen + 1ull) * beat_bytes_ > 4096)
        error("AW with a bad ID, burst type, size, alignment or a 4 KB crossing (cycle " + std::to_string(now) + ", addr 0x" +
              hex(m.awaddr) + ")");
      aw_q_.push_back({m.awaddr, m.awid, m.awlen});
      ++st_.aws;
      st_.max_writes_outstanding = std::max<std::uint64_t>(st_.max_writes_outstanding, writes_outstanding());
    }
    if (m.wvalid && o.wready) {
      st_.last_activity = now;
      w_q_.push_back({m.wdata, m.wstrb, m.wlast});
      ++st_.write_beats;
    }
    while (!aw_q_.empty() && w_q_.size() > aw_q_.front().len) commit(now);
    if (o.bvalid && m.bready) {
      st_.last_activity = now;
      b_q_[o.bid].pop_front();
      --b_pending_;
      ++st_.bs;
    }
  }

 private:
  struct RBurst {
    std::uint64_t addr, ready, ar, seq;
    unsigned beats, sent;
  };
  struct AwRec {
    std::uint64_t addr;
    unsigned id, len;
  };
  struct WBeat {
    Words32 data, strb;
    bool last;
  };
  struct BRec {
    std::uint64_t due, seq;
  };

  bool stall() { return j_.stall_pct && rng_.next() % 100 < j_.stall_pct; }
  // First cycle beat j of burst b may be on R (docs/memory.md rule (2), without the
  // one-beat-per-cycle term, which the one pick per cycle gives).
  std::uint64_t beat_time(const RBurst& b, unsigned j) const {
    return std::max(b.ready + j, b.ar + t_.latency + j + b.beats) - b.beats;
  }
  static std::string hex(std::uint64_t v) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "%llx", (unsigned long long)v);
    return buf;
  }
  void error(const std::string& msg) {
    if (n_errors_++ < 20) errors_.push_back(msg);
  }
  bool writable(std::uint64_t a) const {
    for (const Region& r : writable_)
      if (a >= r.base && a < r.base + r.bytes) return true;
    return writable_.empty();
  }
  void commit(std::uint64_t now) {
    const AwRec aw = aw_q_.front();
    aw_q_.pop_front();
    for (unsigned i = 0; i <= aw.len; ++i) {
      const WBeat& b = w_q_.front();
      if (b.last != (i == aw.len)) error("WLAST not on the last beat of its burst (cycle " + std::to_string(now) + ")");
      const std::uint64_t base = aw.addr + std::uint64_t(i) * beat_bytes_;
      const std::uint8_t* d = reinterpret_cast<const std::uint8_t*>(b.data.data());
      for (unsigned k = 0; k < beat_bytes_;) {  // runs of strobed bytes
        if (!((b.strb[k / 32] >> (k % 32)) & 1)) {
          ++k;
          continue;
        }
        unsigned e = k;
        while (e < beat_bytes_ && ((b.strb[e / 32] >> (e % 32)) & 1)) ++e;
        bool ok = true;
        for (unsigned q = k; q < e; ++q) ok &= writable(base + q);
        if (!ok) {
          st_.stray_write_bytes += e - k;
          error("write of " + std::to_string(e - k) + " bytes at 0x" + hex(base + k) +
                " outside the result buffer and the stack area (cycle " + std::to_string(now) + ")");
        } else {
          mem_.write(base + k, d + k, e - k);
          st_.write_bytes += e - k;
          if (on_write_) on_write_(base + k, e - k);
        }
        k = e;
      }
      w_q_.pop_front();
    }
    std::uint64_t due = now + t_.latency;
    if (j_.extra_latency) {
      const std::uint64_t x = rng_.next() % (j_.extra_latency + 1);
      due += x;
      st_.extra_cycles += x;
    }
    b_q_[aw.id].push_back({due, seq_++});
    ++b_pending_;
  }

  unsigned beat_bytes_, ids_;
  AxiTiming t_;
  AxiJitter j_;
  fp::SplitMix64 rng_;
  std::unique_ptr<sim::Dram> dram_;
  SparseMem mem_;
  std::vector<std::deque<RBurst>> r_q_;
  std::vector<std::deque<BRec>> b_q_;
  std::deque<AwRec> aw_q_;
  std::deque<WBeat> w_q_;
  std::vector<Region> writable_;
  std::function<void(std::uint64_t, std::uint64_t)> on_write_;
  std::uint64_t seq_ = 0, reads_out_ = 0, b_pending_ = 0, n_errors_ = 0;
  AxiRsp cur_;
  int r_pick_ = -1, b_pick_ = -1;
  std::vector<unsigned> cand_;
  bool ar_wait_ = false, aw_wait_ = false, w_wait_ = false;
  AxiReq ar_prev_, aw_prev_, w_prev_;
  Stats st_;
  std::vector<std::string> errors_;
};

}  // namespace trisect::verif
