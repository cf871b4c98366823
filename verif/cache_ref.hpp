// What the harnesses of trisect_cache share (verif/cache: one cache alone; verif/mem: three
// behind the memory port): the request status codes (req_status_o) and the reference
// trisect::sim::Cache's outcome as one of them, the random request stream of a working set,
// the responses a cache owes and their check against its outputs, cycle by cycle, and the
// counters of a reference Cache against the RTL's outcomes.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <string>

#include "cosim_util.hpp"
#include "sim/cache.hpp"
#include "wide.hpp"

namespace trisect::verif {

// req_status_o of trisect_cache (5: memory port busy, never expected).
inline constexpr unsigned kStHit = 0, kStMiss = 1, kStMerge = 2, kStFill = 3, kStMshr = 4, kStMemBusy = 5;
inline const char* const kStName[] = {"hit", "miss", "merge", "fill_conflict", "mshr_full", "mem_busy", "?", "?"};

// The reference's outcome as a req_status_o code.
inline unsigned model_status(const sim::Cache::Access& a) {
  switch (a.outcome) {
    case sim::Cache::Outcome::kHit: return kStHit;
    case sim::Cache::Outcome::kMiss: return kStMiss;
    case sim::Cache::Outcome::kMerged: return kStMerge;
    case sim::Cache::Outcome::kBankConflict: return kStFill;
    case sim::Cache::Outcome::kMshrFull: return kStMshr;
  }
  return 7;
}

// The request addresses of one cache: 85 % in a working set of `span` lines from `base`, 10 %
// in the 64 cache sizes above it, 5 % in any of `far_lines` lines; one request in 1000 moves
// the working set. Byte addresses wrap at `top`.
struct WorkingSet {
  std::uint64_t line_bytes, lines, span, far_lines, top, base;
  // lines: the cache's lines; the first base is drawn from `r` here.
  WorkingSet(Rand& r, std::uint64_t line_bytes_, std::uint64_t lines_, std::uint64_t span_, std::uint64_t far_lines_,
             std::uint64_t top_)
      : line_bytes(line_bytes_), lines(lines_), span(span_), far_lines(far_lines_), top(top_),
        base((r.u64() % 4096) * lines_) {}
  std::uint64_t next(Rand& r) {
    std::uint64_t line;
    const unsigned q = unsigned(r.u64() % 100);
    if (q < 85) line = base + r.u64() % span;
    else if (q < 95) line = base + span + r.u64() % (64 * lines);
    else line = r.u64() % far_lines;
    if (r.u64() % 1000 == 0) base = (r.u64() % 4096) * lines;
    return (line * line_bytes + r.u64() % line_bytes) % top;
  }
};

// A response a cache owes: the cycle it is due, its line, the request's ID.
struct Waiter {
  std::uint64_t ready, line;
  unsigned id = 0;
};

// How a harness reports what OwedResponses::check finds: `who` follows the cycle number in
// every message (" node" in verif/mem, "" for the lone cache), `hit_op` names the op of a hit
// response in the wrong cycle, mism(op, detail) records a mismatch, image(line) is a line's
// expected words; a wrong response ID is a protocol error of `fail`.
struct ResponseReport {
  std::string who;
  const char* hit_op;
  std::function<void(const std::string& op, const std::string& detail)> mism;
  std::function<Words32(std::uint64_t line)> image;
  Failures* fail;
};

// The responses one trisect_cache owes for its accepted requests: hit responses in request
// order, fill pulses by fill entry.
struct OwedResponses {
  std::deque<Waiter> hit;
  std::map<unsigned, std::deque<Waiter>> fill;

  bool empty() const { return hit.empty() && fill.empty(); }
  // An accepted request (req_ready_o) of status `st` in fill entry `entry`.
  void expect(unsigned st, unsigned entry, const Waiter& w) {
    if (st == kStHit) hit.push_back(w);
    else fill[entry].push_back(w);
  }

  // The outputs of cycle `now`: a hit response (rsp_valid, rsp_data(), its rsp_id unless
  // that is negative) exactly when the oldest owed one is due, a fill pulse on entry e (bit e
  // of fill_valid, fill_data(e)) exactly when one of its owed fills is due, and their line
  // data. Returns the lines whose data were compared.
  template <class RspData, class FillData>
  std::uint64_t check(std::uint64_t now, unsigned entries, bool rsp_valid, int rsp_id, RspData&& rsp_data,
                      std::uint64_t fill_valid, FillData&& fill_data, const ResponseReport& rep) {
    auto at = [&] { return "cycle " + std::to_string(now) + rep.who; };
    std::uint64_t checked = 0;
    const bool hit_due = !hit.empty() && hit.front().ready == now;
    if (rsp_valid != hit_due) rep.mism(rep.hit_op, at() + (rsp_valid ? ": unexpected hit response" : ": hit response missing"));
    if (rsp_valid && hit_due) {
      if (rsp_id >= 0 && unsigned(rsp_id) != hit.front().id) rep.fail->protocol_error("hit response with a wrong id");
      ++checked;
      if (rsp_data() != rep.image(hit.front().line)) rep.mism("data", at() + " hit data differs");
    }
    if (hit_due) hit.pop_front();
    if (fill_valid == 0 && fill.empty()) return checked;
    for (unsigned e = 0; e < entries; ++e) {
      const bool v = (fill_valid >> e) & 1;
      auto it = fill.find(e);
      bool due = false;
      if (it != fill.end())
        for (const Waiter& w : it->second) due |= w.ready == now;
      if (v != due) {
        char d[160];
        std::snprintf(d, sizeof d, "cycle %llu%s fill entry %u: %s", (unsigned long long)now, rep.who.c_str(), e,
                      v ? "fill pulse with no request due" : "fill pulse missing (ready cycle differs)");
        rep.mism("ready", d);
      }
      if (it == fill.end()) continue;
      auto& q = it->second;
      for (auto w = q.begin(); w != q.end();) {
        if (w->ready > now) {
          ++w;
          continue;
        }
        if (v) {
          ++checked;
          if (fill_data(e) != rep.image(w->line))
            rep.mism("data", at() + " fill data of line 0x" + hex_words({std::uint32_t(w->line)}) + " differs");
        }
        w = q.erase(w);
      }
      if (q.empty()) fill.erase(it);
    }
    return checked;
  }
};

// The counters every cache harness compares, as count(prefix + name, reference, RTL): the
// reference's accesses, hits, misses, merges, fill (bank) conflicts, MSHR stalls and fill
// bytes against the RTL's outcomes (st: its requests by req_status_o) and the bytes it read.
template <class Count>
void cache_counters(const std::string& prefix, const sim::Cache& c, const std::uint64_t* st,
                    std::uint64_t rtl_fill_bytes, Count&& count) {
  count(prefix + "accesses", c.accesses, st[kStHit] + st[kStMiss] + st[kStMerge]);
  count(prefix + "hits", c.hits, st[kStHit]);
  count(prefix + "misses", c.misses, st[kStMiss]);
  count(prefix + "merged", c.merged, st[kStMerge]);
  count(prefix + "bank_conflicts", c.bank_conflicts, st[kStFill]);
  count(prefix + "mshr_stalls", c.mshr_stalls, st[kStMshr]);
  count(prefix + "fill_bytes", c.fill_bytes, rtl_fill_bytes);
}

}  // namespace trisect::verif
