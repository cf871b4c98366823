// Cycle model of rtl/trisect_leaf_fetch.sv (docs/storage.md "Leaf fetch and triangle
// buffer"), built on trisect::sim::Cache: header-only, so that cpp/sim can run its leaf visits
// through it (Simulator: a kIndexFetched thread calls request(), its kVertexFetched wake-up
// is the cycle of its Done). The harness verif/leaf/leaf_cosim.cpp compares the RTL with it
// cycle by cycle: request ready, every cache request (address, id, outcome), every Done.
//
// Per cycle `now`, in this order (the RTL's decisions of one cycle, from its registers):
//   1. copier: the copy queue head writes triangle ci (one per cycle); with its last triangle
//      (or at once for a bad index) Done{thread, err} and the slot is free from now + 1;
//   2. leaf request: taken if a slot is free (lowest free slot), enters the index queue;
//   3. index port: the index queue head requests its next line (line j of the range
//      [index_base + 12 first, + 12 count)); accepted -> arrives at Access::ready; the
//      last one accepted -> the slot leaves the queue (the next head requests from now + 1);
//   4. vertex port: the issuer's slot requests its next list line (the add_lines list of
//      its 3 count vertices); the last one accepted, or the issuer idle: the vertex queue head
//      is loaded (its list built; a vertex index >= vertex_count: straight to the copy queue
//      with err, no request) and requests from now + 1;
//   5. a slot whose lines have all arrived (arrival cycle <= now, list all accepted) moves
//      from the index stage to the vertex queue / from the vertex stage to the copy queue;
//      slots entering one queue in the same cycle enter in slot order.
// A queue entry made in cycle now is served from now + 1.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <vector>

#include "sim/cache.hpp"

namespace trisect::verif::leaf {

struct LeafParams {
  std::uint32_t threads = 8, max_leaf = 6, slots = 4, index_line = 32, vertex_line = 32, addr_bits = 32;
  std::uint64_t index_base = 0, vertex_base = 0;
  std::uint32_t vertex_count = 0;
  bool dedup = true;  // test hook (the harness's --bug): false keeps duplicate lines in the vertex list
};

// One access of cache `which` (0 index, 1 vertex) in cycle now at byte address addr (the
// simulator: its Caches' access; the harness adds its memory bus timing).
using CachePort = std::function<sim::Cache::Access(unsigned which, std::uint64_t now, std::uint64_t addr)>;
// Vertex index k (0..2) of triangle tri, as the index array in memory holds it.
using IndexOf = std::function<std::uint32_t(std::uint64_t tri, unsigned k)>;

struct Done {
  std::uint32_t thread;
  bool err;
};
// A request of one cache port in this cycle (for the harness's comparison).
struct PortReq {
  bool valid = false;
  std::uint64_t addr = 0;
  std::uint32_t id = 0;
  sim::Cache::Access acc{sim::Cache::Outcome::kMshrFull, 0};
};
// A triangle-buffer write in this cycle.
struct BufWrite {
  bool valid = false;
  std::uint32_t thread = 0, tri = 0;
};

class LeafFetchRef {
 public:
  LeafFetchRef(const LeafParams& p, CachePort port, IndexOf index_of)
      : p_(p), port_(std::move(port)), index_of_(std::move(index_of)), slot_(p.slots) {
    if (p.slots == 0 || p.max_leaf == 0 || p.max_leaf > 15 || p.index_line < 16 || p.vertex_line < 16)
      throw std::invalid_argument("leaf_ref: slots >= 1, max_leaf 1..15, line bytes >= 16");
    mask_ = p.addr_bits >= 64 ? ~0ull : (1ull << p.addr_bits) - 1;
    jbits_ = 0;
    while ((1u << jbits_) < 6 * p.max_leaf) ++jbits_;
  }

  // leaf_ready_o of this cycle (before step).
  bool ready() const {
    for (const Slot& s : slot_)
      if (s.st == St::kFree) return true;
    return false;
  }
  bool idle() const {
    for (const Slot& s : slot_)
      if (s.st != St::kFree) return false;
    return true;
  }

  // Cycle now; `req`: a leaf request is presented (taken iff ready()). Outputs of the cycle:
  // done (at most one), the two ports' requests, the buffer write.
  void step(std::uint64_t now, bool req, std::uint32_t thread, std::uint32_t first, std::uint32_t count) {
    done_valid = false;
    ireq = PortReq{};
    vreq = PortReq{};
    bwrite = BufWrite{};
    std::vector<std::uint32_t> to_cq;  // slots entering the copy queue this cycle
    // 1. copier
    int freed = -1;
    if (!cq_.empty()) {
      Slot& s = slot_[cq_.front()];
      const bool last = s.err || ci_ + 1 == s.count;
      if (!s.err) bwrite = {true, s.thread, ci_};
      if (last) {
        done_valid = true;
        done = {s.thread, s.err};
        freed = int(cq_.front());
        cq_.erase(cq_.begin());
        ci_ = 0;
      } else {
        ++ci_;
      }
    }
    // 2. leaf request
    int taken = -1;
    if (req) {
      for (std::uint32_t k = 0; k < p_.slots; ++k)
        if (slot_[k].st == St::kFree) {
          taken = int(k);
          break;
        }
    }
    // 3. index port
    bool idx_pop = false;
    if (!iq_.empty()) {
      const std::uint32_t h = iq_.front();
      Slot& s = slot_[h];
      const std::uint64_t line = (s.a0 >> lg(p_.index_line)) + ij_;
      ireq.valid = true;
      ireq.addr = (line << lg(p_.index_line)) & mask_;
      ireq.id = (h << jbits_) | ij_;
      ireq.acc = port_(0, now, ireq.addr);
      if (ireq.acc.accepted()) {
        s.ready = std::max(s.ready, ireq.acc.ready);
        if (++ij_ == index_lines(s)) {
          s.st = St::kIdxWait;
          idx_pop = true;
          ij_ = 0;
        }
      }
    }
    // 4. vertex port and the issuer's load
    bool vc_last = false;
    if (cur_ >= 0) {
      Slot& s = slot_[cur_];
      vreq.valid = true;
      vreq.addr = s.list[vj_];
      vreq.id = (std::uint32_t(cur_) << jbits_) | vj_;
      vreq.acc = port_(1, now, vreq.addr);
      if (vreq.acc.accepted()) {
        s.ready = std::max(s.ready, vreq.acc.ready);
        if (++vj_ == s.list.size()) {
          s.st = St::kVtxWait;
          vc_last = true;
        }
      }
    }
    int loaded = -1;
    if (!vq_.empty() && (cur_ < 0 || vc_last)) {
      const std::uint32_t h = vq_.front();
      vq_.erase(vq_.begin());
      Slot& s = slot_[h];
      build_list(s);
      if (s.err) {
        to_cq.push_back(h);
        cur_ = -1;
      } else {
        loaded = int(h);
        cur_ = int(h);
        vj_ = 0;
      }
    } else if (vc_last) {
      cur_ = -1;
    }
    // 5. completions (state at the start of the cycle), in slot order
    std::vector<std::uint32_t> to_vq;
    for (std::uint32_t k = 0; k < p_.slots; ++k) {
      Slot& s = slot_[k];
      if (s.st_start == St::kIdxWait && s.ready <= now) to_vq.push_back(k);
      if (s.st_start == St::kVtxWait && s.ready <= now) to_cq.push_back(k);
    }
    std::sort(to_cq.begin(), to_cq.end());
    // ---- end of the cycle ----
    if (idx_pop) iq_.erase(iq_.begin());
    if (taken >= 0) {
      Slot& s = slot_[taken];
      s = Slot{};
      s.st = St::kIdx;
      s.thread = thread;
      s.first = first;
      s.count = count;
      s.a0 = (p_.index_base + 12ull * first) & mask_;
      iq_.push_back(std::uint32_t(taken));
    }
    for (std::uint32_t k : to_vq) {
      slot_[k].st = St::kVtxQ;
      slot_[k].ready = 0;
      vq_.push_back(k);
    }
    if (loaded >= 0) slot_[loaded].st = St::kVtxIss;
    for (std::uint32_t k : to_cq) {
      slot_[k].st = St::kCopyQ;
      cq_.push_back(k);
    }
    if (freed >= 0) slot_[freed].st = St::kFree;
    for (Slot& s : slot_) s.st_start = s.st;
    if (taken >= 0) ++leaves_taken_;
  }

  // Outputs of the last step.
  bool done_valid = false;
  Done done{};
  PortReq ireq, vreq;
  BufWrite bwrite;

  std::uint64_t leaves_taken() const { return leaves_taken_; }
  std::uint32_t slot_count(std::uint32_t slot) const { return slot_[slot].count; }
  // The vertex list of the last loaded leaf of a slot (byte addresses of lines, in order).
  const std::vector<std::uint64_t>& slot_list(std::uint32_t slot) const { return slot_[slot].list; }

 private:
  enum class St { kFree, kIdx, kIdxWait, kVtxQ, kVtxIss, kVtxWait, kCopyQ };
  struct Slot {
    St st = St::kFree, st_start = St::kFree;
    std::uint32_t thread = 0, first = 0, count = 0;
    std::uint64_t a0 = 0, ready = 0;  // ready: latest arrival of the stage's lines
    bool err = false;
    std::vector<std::uint64_t> list;
  };
  static unsigned lg(std::uint32_t x) {
    unsigned k = 0;
    while ((1u << k) < x) ++k;
    return k;
  }
  std::uint32_t index_lines(const Slot& s) const {
    const std::uint64_t lb = p_.index_line;
    return std::uint32_t(((s.a0 & (lb - 1)) + 12ull * s.count - 1) / lb + 1);
  }
  // The simulator's add_lines list of the leaf's vertices, or err.
  void build_list(Slot& s) {
    s.list.clear();
    s.err = false;
    s.ready = 0;
    const std::uint64_t lb = p_.vertex_line;
    for (std::uint32_t t = 0; t < s.count; ++t)
      for (unsigned k = 0; k < 3; ++k) {
        const std::uint32_t v = index_of_(std::uint64_t(s.first) + t, k);
        if (v >= p_.vertex_count) s.err = true;
        const std::uint64_t va = (p_.vertex_base + 12ull * v) & mask_;
        for (std::uint64_t a = va & ~(lb - 1); a < va + 12; a += lb) {
          const std::uint64_t la = a & mask_;
          if (!p_.dedup || std::find(s.list.begin(), s.list.end(), la) == s.list.end()) s.list.push_back(la);
        }
      }
    if (s.err) s.list.clear();
  }

  LeafParams p_;
  CachePort port_;
  IndexOf index_of_;
  std::vector<Slot> slot_;
  std::vector<std::uint32_t> iq_, vq_, cq_;
  std::uint32_t ij_ = 0, vj_ = 0, ci_ = 0;
  int cur_ = -1;
  std::uint64_t mask_ = 0;
  unsigned jbits_ = 0;
  std::uint64_t leaves_taken_ = 0;
};

}  // namespace trisect::verif::leaf
