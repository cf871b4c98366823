// Cycle reference of rtl/trisect_stack.sv (docs/storage.md "Traversal stack"), header-only,
// so that the simulator (cpp/sim) can take over the RTL's timing: each cycle `outputs(in)`
// gives what the block drives in that cycle for the inputs of that cycle, `clock(in)` is the
// rising edge. The inputs are the request port and the block's side of trisect_mem_port's
// reader 0 (refill) and writer 0 (spill) client interfaces, so a user supplies the memory port's
// behaviour (or a model of it, docs/memory.md "Timing against the simulator's Dram").
//
// Data is modelled per thread and on-chip slot (level mod OnChip); the RTL's banks, its push
// write register and the SRAM's write-first forwarding are invisible from outside and so are
// not modelled: a push is stored at its acceptance (the RTL writes it one cycle later and
// forwards it to a read of that cycle).
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

namespace trisect::verif::stack {

enum Op : unsigned { kPush = 0, kPop = 1, kClear = 2 };

inline unsigned pow2_ceil(unsigned x) {
  unsigned p = 1;
  while (p < x) p *= 2;
  return p;
}

// The block's parameters and the sizes derived from them (trisect_stack_pkg).
struct Geometry {
  unsigned threads = 8, p = 4, on_chip = 4, depth = 64, data_width = 256, tag_bits = 4;
  unsigned spill_queue = 2, spills_out = 8, refills_out = 4;

  unsigned entry_bits() const { return 32 + 33 * p; }
  unsigned used_bytes() const { return 4 + 4 * p + (p + 7) / 8; }   // UB
  unsigned entry_bytes() const { return pow2_ceil(used_bytes()); }  // EB, in memory
  unsigned beat_bytes() const { return data_width / 8; }            // BB
  unsigned entries_per_beat() const { return entry_bytes() < beat_bytes() ? beat_bytes() / entry_bytes() : 1; }
  unsigned beats_per_entry() const { return entry_bytes() > beat_bytes() ? entry_bytes() / beat_bytes() : 1; }
  unsigned refill_entries() const {  // RE: OnChip, >= one beat, <= 4 KB and 256 beats
    const unsigned bb = beat_bytes(), eb = entry_bytes(), max_bytes = std::min(256 * bb, 4096u);
    unsigned re = on_chip;
    if (eb < bb && bb / eb > re) re = bb / eb;
    if (re * eb > max_bytes) re = max_bytes / eb;
    return re;
  }
  unsigned refill_bytes() const { return refill_entries() * entry_bytes(); }
  unsigned refill_beats() const { return refill_bytes() / beat_bytes(); }
  unsigned spill_beats() const { return beats_per_entry(); }
  // Entries a refill of a thread with s entries spilled brings: min(OnChip, s, entries of the
  // aligned block up to the top one).
  unsigned refill_count(unsigned tid, unsigned s) const {
    const std::uint64_t g_top = std::uint64_t(tid) * depth + s - 1;
    const unsigned hi = unsigned(g_top % refill_entries()) + 1;
    return std::min({on_chip, s, hi});
  }
  std::uint64_t entry_addr(std::uint64_t base, unsigned tid, unsigned level) const {
    return base + (std::uint64_t(tid) * depth + level) * entry_bytes();
  }
  void check() const {
    auto bad = [](const std::string& m) { throw std::invalid_argument("stack geometry: " + m); };
    if (threads < 1 || p < 1 || p > 64) bad("Threads >= 1, P in 1..64");
    if (on_chip < 1 || on_chip > depth || (on_chip & (on_chip - 1))) bad("OnChip a power of two <= Depth");
    if (data_width < 32 || data_width > 1024 || (data_width & (data_width - 1))) bad("DataWidth a power of two, 32..1024");
    if (spill_beats() > 256 || refill_beats() > 256 || refill_bytes() > 4096) bad("burst longer than 256 beats or 4 KB");
  }
};

using Bytes = std::vector<std::uint8_t>;
using Words = std::vector<std::uint32_t>;

inline Bytes words_to_bytes(const Words& w, unsigned nbytes) {
  Bytes b(nbytes, 0);
  for (unsigned k = 0; k < nbytes && k / 4 < w.size(); ++k) b[k] = std::uint8_t(w[k / 4] >> (8 * (k % 4)));
  return b;
}
inline Words bytes_to_words(const Bytes& b, unsigned bits) {
  Words w((bits + 31) / 32, 0);
  for (unsigned k = 0; k < b.size() && k * 8 < bits; ++k) w[k / 4] |= std::uint32_t(b[k]) << (8 * (k % 4));
  if (bits % 32) w.back() &= (1u << (bits % 32)) - 1;
  return w;
}

// Inputs of one cycle: the request port, the memory port's side of the two clients, status.
struct In {
  bool req_valid = false;
  unsigned op = 0, tid = 0, tag = 0;
  Words entry;  // push: {mask, tnear[P-1..0], ref}, entry_bits() bits
  bool rd_req_ready = false, rd_valid = false, rd_done = false;
  Words rd_data;  // the beat, data_width bits
  bool wr_req_ready = false, wr_data_ready = false, wr_done = false;
  bool error_clr = false;
  std::uint64_t base = 0;  // stack_base_i
};

// What the block drives in that cycle.
struct Out {
  bool req_ready = false;
  bool rsp_valid = false, rsp_empty = false;
  unsigned rsp_tid = 0, rsp_tag = 0;
  Words rsp_entry;
  bool rd_req_valid = false;
  std::uint64_t rd_req_addr = 0;  // line address
  bool wr_req_valid = false;
  std::uint64_t wr_req_addr = 0;
  unsigned wr_req_len = 0;
  bool wr_data_valid = false;
  Words wr_data, wr_strb;
  bool error = false, idle = true;
};

class StackRef {
 public:
  explicit StackRef(const Geometry& g) : g_(g) {
    g_.check();
    slot_.assign(std::size_t(g_.threads) * g_.on_chip, Bytes(g_.used_bytes(), 0));
    reset();
  }

  const Geometry& geometry() const { return g_; }

  // Harness mutant (--bug): refills issued without waiting for the spills' B.
  bool bug_ignore_hazard = false;

  void reset() {
    th_.assign(g_.threads, Thread{});
    b1_ = b2_ = Beat{};
    rsp_ = Rsp{};
    rf_.clear();
    rf_beat_ = 0;
    sq_.clear();
    pend_valid_ = false;
    sq_cmd_ = sq_beat_ = 0;
    bf_.clear();
    error_ = false;
  }

  // Counters of a thread (for checks): entries on the stack, of which on chip.
  unsigned sp(unsigned t) const { return th_[t].sp; }
  unsigned on_chip(unsigned t) const { return th_[t].oc; }
  bool busy(unsigned t) const { return th_[t].busy; }

  Out outputs(const In& in) const {
    const Comb c = comb(in);
    Out o;
    o.req_ready = c.ready;
    o.rsp_valid = rsp_.valid;
    o.rsp_empty = rsp_.valid && rsp_.empty;
    o.rsp_tid = rsp_.valid ? rsp_.tid : 0;
    o.rsp_tag = rsp_.valid ? rsp_.tag : 0;
    o.rsp_entry = (rsp_.valid && !rsp_.empty) ? bytes_to_words(rsp_.entry, g_.entry_bits()) : Words((g_.entry_bits() + 31) / 32, 0);
    o.rd_req_valid = c.iss_valid;
    o.rd_req_addr = c.iss_valid ? ((in.base >> log2(g_.refill_bytes())) + (c.iss_g >> log2(g_.refill_entries()))) & 0xffffffffull : 0;
    o.wr_req_valid = sq_cmd_ < sq_.size() && bf_.size() < g_.spills_out;
    o.wr_req_addr = o.wr_req_valid ? sq_[sq_cmd_].addr & ~std::uint64_t(g_.beat_bytes() - 1) : 0;
    o.wr_req_len = g_.spill_beats() - 1;
    o.wr_data_valid = sq_cmd_ > 0;
    const unsigned bb = g_.beat_bytes();
    o.wr_data.assign(bb / 4, 0);
    o.wr_strb.assign((bb + 31) / 32, 0);
    if (o.wr_data_valid) {
      const Spill& h = sq_.front();
      const unsigned off = g_.entry_bytes() < bb ? unsigned(h.addr % bb) : 0;
      for (unsigned j = 0; j < bb; ++j) {
        // byte j of this beat is byte k of the entry
        const long k = long(sq_beat_) * bb + j - off;
        if (k < 0 || k >= long(g_.used_bytes())) continue;
        o.wr_data[j / 4] |= std::uint32_t(h.data[k]) << (8 * (j % 4));
        o.wr_strb[j / 32] |= 1u << (j % 32);
      }
    }
    o.error = error_;
    bool any_busy = false;
    for (const Thread& t : th_) any_busy |= t.busy;
    o.idle = !any_busy && rf_.empty() && !b1_.valid && !b2_.valid && sq_.empty() && !pend_valid_ && bf_.empty();
    return o;
  }

  void clock(const In& in) {
    const Comb c = comb(in);
    const Out o = outputs(in);
    const unsigned oc = g_.on_chip;
    const bool accept = in.req_valid && c.ready && c.tid_ok;
    Rsp rsp_next;

    // Refill beat in stage 2: written now; the refill's top is read after it.
    if (b2_.valid) write_beat(b2_);
    if (c.int_read) {
      Thread& t = th_[b2_.tid];
      rsp_next = Rsp{true, false, b2_.tid, t.tag, slot(b2_.tid, b2_.top % oc)};
      t.busy = false;
    }
    // The request.
    bool pend_next = false;
    Spill pend_new;
    if (accept) {
      Thread& t = th_[in.tid];
      switch (in.op) {
        case kPush:
          if (c.push_over) break;
          if (c.push_spill) {
            const unsigned bottom = t.sp - oc;
            pend_next = true;
            pend_new = Spill{g_.entry_addr(in.base, in.tid, bottom) & 0xffffffffull, in.tid, slot(in.tid, bottom % oc)};
            ++t.spc;
          } else {
            ++t.oc;
          }
          slot(in.tid, t.sp % oc) = words_to_bytes(in.entry, g_.used_bytes());
          mask_pad(slot(in.tid, t.sp % oc));
          ++t.sp;
          break;
        case kPop:
          if (t.sp == 0) {
            rsp_next = Rsp{true, true, in.tid, in.tag, Bytes(g_.used_bytes(), 0)};
          } else if (t.oc > 0) {
            rsp_next = Rsp{true, false, in.tid, in.tag, slot(in.tid, (t.sp - 1) % oc)};
            --t.sp;
            --t.oc;
          } else {
            const unsigned n = g_.refill_count(in.tid, t.sp);
            --t.sp;
            t.oc = n - 1;
            t.busy = t.want = true;
            t.tag = in.tag;
          }
          break;
        case kClear:
          t.sp = t.oc = 0;
          break;
        default:
          break;
      }
    }
    if (accept && c.push_over) error_ = true;
    else if (in.error_clr) error_ = false;
    // B of a spill: its thread's count (the oldest commanded spill).
    if (in.wr_done && !bf_.empty()) {
      --th_[bf_.front()].spc;
      bf_.pop_front();
    }
    // Refill issue.
    if (o.rd_req_valid && in.rd_req_ready) {
      th_[c.iss_tid].want = false;
      rf_.push_back(Refill{c.iss_tid, c.iss_top, c.iss_lo, c.iss_hi});
    }
    // Refill beats: stage 1, then stage 2.
    Beat b1_next;
    if (in.rd_valid) {
      if (rf_.empty()) throw std::logic_error("stack ref: refill beat with no refill in flight");
      const Refill& r = rf_.front();
      b1_next = Beat{true, in.rd_done, rf_beat_, r.tid, r.top, r.lo, r.hi,
                     words_to_bytes(in.rd_data, g_.beat_bytes())};
      if (in.rd_done) {
        rf_.pop_front();
        rf_beat_ = 0;
      } else {
        ++rf_beat_;
      }
    }
    b2_ = b1_;
    b1_ = b1_next;
    // Spill queue and writer.
    const bool cmd_take = o.wr_req_valid && in.wr_req_ready;
    const unsigned cmd_tid = cmd_take ? sq_[sq_cmd_].tid : 0;
    const bool data_take = o.wr_data_valid && in.wr_data_ready;
    const bool data_last = data_take && sq_beat_ + 1 == g_.spill_beats();
    if (cmd_take) {
      bf_.push_back(cmd_tid);
      ++sq_cmd_;
    }
    if (data_take) ++sq_beat_;
    if (data_last) {
      sq_.pop_front();
      --sq_cmd_;
      sq_beat_ = 0;
    }
    if (pend_valid_) sq_.push_back(pend_);
    pend_valid_ = pend_next;
    pend_ = pend_new;
    rsp_ = rsp_next;
  }

 private:
  struct Thread {
    unsigned sp = 0, oc = 0, spc = 0, tag = 0;
    bool busy = false, want = false;
  };
  struct Beat {
    bool valid = false, last = false;
    unsigned idx = 0, tid = 0, top = 0, lo = 0, hi = 0;
    Bytes data;
  };
  struct Rsp {
    bool valid = false, empty = false;
    unsigned tid = 0, tag = 0;
    Bytes entry;
  };
  struct Refill {
    unsigned tid, top, lo, hi;  // block entries [lo, hi) of the burst, hi - 1 = level top
  };
  struct Spill {
    std::uint64_t addr = 0;
    unsigned tid = 0;
    Bytes data;
  };
  struct Comb {
    bool tid_ok = false, push_over = false, push_spill = false, int_read = false, ready = false;
    bool iss_valid = false;
    unsigned iss_tid = 0, iss_top = 0, iss_lo = 0, iss_hi = 0;
    std::uint64_t iss_g = 0;
  };

  static unsigned log2(unsigned x) {
    unsigned l = 0;
    while ((1u << l) < x) ++l;
    return l;
  }
  Bytes& slot(unsigned t, unsigned s) { return slot_[std::size_t(t) * g_.on_chip + s]; }
  // The bits above entry_bits() of the last byte are not stored (the RTL's word is wider).
  void mask_pad(Bytes& b) const {
    const unsigned bits = g_.entry_bits();
    if (bits % 8) b[bits / 8] &= std::uint8_t((1u << (bits % 8)) - 1);
    for (unsigned k = (bits + 7) / 8; k < b.size(); ++k) b[k] = 0;
  }

  Comb comb(const In& in) const {
    Comb c;
    c.tid_ok = in.tid < g_.threads;
    const Thread none;
    const Thread& t = c.tid_ok ? th_[in.tid] : none;
    const bool is_push = in.op == kPush, is_pop = in.op == kPop;
    c.push_over = is_push && t.sp == g_.depth;
    c.push_spill = is_push && !c.push_over && t.oc == g_.on_chip;
    const bool push_wr = is_push && !c.push_over;
    c.int_read = b2_.valid && b2_.last;
    const bool sq_full = sq_.size() + (pend_valid_ ? 1 : 0) >= g_.spill_queue;
    c.ready = !(c.tid_ok && t.busy) && !(push_wr && b1_.valid) && !((is_pop || c.push_spill) && c.int_read) &&
              !(c.push_spill && sq_full);
    for (unsigned k = g_.threads; k-- > 0;) {
      if (th_[k].want && (th_[k].spc == 0 || bug_ignore_hazard)) {
        c.iss_valid = true;
        c.iss_tid = k;
      }
    }
    if (c.iss_valid) {
      const Thread& w = th_[c.iss_tid];
      c.iss_top = w.sp;
      c.iss_g = std::uint64_t(c.iss_tid) * g_.depth + w.sp;
      c.iss_hi = unsigned(c.iss_g % g_.refill_entries()) + 1;
      c.iss_lo = c.iss_hi - (w.oc + 1);
      c.iss_valid = rf_.size() < g_.refills_out;
    }
    return c;
  }

  // A refill beat: the entries of the burst it carries (or its part of one entry) that the
  // thread asked for go to their slots.
  void write_beat(const Beat& b) {
    const unsigned epb = g_.entries_per_beat(), bpe = g_.beats_per_entry(), bb = g_.beat_bytes();
    const unsigned eb = g_.entry_bytes(), ub = g_.used_bytes();
    const unsigned part = b.idx % bpe;
    if (part * bb >= ub) return;
    for (unsigned e = 0; e < epb; ++e) {
      const unsigned i = (b.idx / bpe) * epb + e;
      if (i < b.lo || i >= b.hi) continue;
      const unsigned level = b.top + 1 + i - b.hi;
      Bytes& s = slot(b.tid, level % g_.on_chip);
      for (unsigned k = 0; k < ub; ++k) {
        const long src = long(e) * eb + k - long(part) * bb;
        if (src >= 0 && src < long(bb)) s[k] = b.data[src];
      }
      mask_pad(s);
    }
  }

  Geometry g_;
  std::vector<Thread> th_;
  std::vector<Bytes> slot_;
  Beat b1_, b2_;
  Rsp rsp_;
  std::deque<Refill> rf_;
  unsigned rf_beat_ = 0;
  std::deque<Spill> sq_;
  bool pend_valid_ = false;
  Spill pend_;
  unsigned sq_cmd_ = 0, sq_beat_ = 0;
  std::deque<unsigned> bf_;
  bool error_ = false;
};

}  // namespace trisect::verif::stack
