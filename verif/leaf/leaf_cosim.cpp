// trisect_leaf_fetch co-simulation (docs/storage.md "Leaf fetch and triangle buffer"). The
// top (verif/leaf/trisect_leaf_cosim_top.sv): the block, an index and a vertex trisect_cache,
// trisect_mem_port (readers 2 and 3); behind its AXI4 master a C++ slave holding a memory
// image made here: a random vertex array (any bit patterns) and a triangle-index array
// (indices near a drifting cursor, anywhere, or repeating the previous triangle's: shared
// vertices, vertices across line boundaries), at random 4-byte-aligned bases; a few
// triangles have an index >= the vertex count. Read timing: trisect::sim::Dram and the R
// channel (one beat per cycle), as verif/mem/mem_cosim.cpp.
//
// Stimulus: up to --concurrency threads with a leaf in flight (of the top's Threads ids),
// leaves of 1..MaxLeaf triangles (sequential or anywhere), random gaps; each leaf's triangles
// are read back through the buffer port (one read per cycle, from the leaf's done cycle on,
// in random order) and compared bit for bit with the image. Reference: LeafFetchRef
// (leaf_ref.hpp) on two trisect::sim::Cache whose misses read a reference bus in the RTL's
// timing. Compared every cycle: leaf_ready_o, each cache request (valid, address, id) and its
// outcome (req_status_o, req_ready_o), done_valid_o / thread / err, error_o; at the end the
// caches' counters. --reset-every K: a reset of the whole top about every K cycles (the
// reference and the memory start again). --bug: the reference forgets the dedup of the vertex
// list (must fail).
#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "Vtrisect_leaf_cosim_top.h"
#include "cosim_util.hpp"
#include "cache_ref.hpp"
#include "harness.hpp"
#include "sim/leaf_ref.hpp"
#include "sim/cache.hpp"
#include "sim/config.hpp"
#include "sim/dram.hpp"
#include "verilated.h"
#include "wide.hpp"

#ifndef LEAF_THREADS
#define LEAF_THREADS 8
#endif
#ifndef LEAF_MAXLEAF
#define LEAF_MAXLEAF 6
#endif
#ifndef LEAF_SLOTS
#define LEAF_SLOTS 4
#endif
#ifndef LEAF_DATAW
#define LEAF_DATAW 256
#endif
// Cache geometries: line, size, ways, banks, hit latency, MSHRs, replacement (default: the
// configured index and vertex caches).
#ifndef LEAF_ICACHE
#define LEAF_ICACHE 32, 1024, 4, 1, 1, 8, 0
#endif
#ifndef LEAF_VCACHE
#define LEAF_VCACHE 32, 1024, 4, 2, 1, 8, 0
#endif

using namespace trisect;
using namespace trisect::verif;

namespace {
constexpr unsigned kThreads = LEAF_THREADS, kMaxLeaf = LEAF_MAXLEAF, kSlots = LEAF_SLOTS;
constexpr unsigned kBeatBytes = LEAF_DATAW / 8, kBeatWords = LEAF_DATAW / 32;
constexpr unsigned kTriBits = kMaxLeaf > 1 ? std::bit_width(kMaxLeaf - 1) : 1;

cfg::CacheParams geometry(unsigned line, unsigned size, unsigned ways, unsigned banks, unsigned hit, unsigned mshrs,
                          unsigned repl) {
  cfg::CacheParams p = cfg::kCacheIndex;
  p.line_bytes = line;
  p.size_bytes = size;
  p.ways = ways;
  p.banks = banks;
  p.hit_latency = hit;
  p.mshrs = mshrs;
  p.replacement = cfg::Replacement(repl);
  return p;
}
const cfg::CacheParams kGeo[2] = {geometry(LEAF_ICACHE), geometry(LEAF_VCACHE)};
const char* kName[2] = {"index", "vertex"};

// A Dram whose next read(now, bytes) returns exactly `ready` (verif/mem/mem_cosim.cpp).
sim::Dram dram_answering(std::uint64_t now, std::uint32_t bytes, std::uint64_t ready, std::uint64_t cap) {
  const std::uint64_t span = (std::uint64_t(bytes) * 1000 - 1) / cap + 1;
  return sim::Dram(std::uint32_t(ready - now - span), cap);
}

// The memory as the RTL sees it: the Dram, then the R channel, one beat per cycle, bursts in
// AR order (verif/mem/mem_cosim.cpp, docs/memory.md rule 2).
struct Bus {
  sim::Dram dram;
  std::uint64_t latency, r_free = 0;
  static std::uint64_t beat_time(std::uint64_t d, std::uint64_t a, std::uint64_t lat, unsigned beats, unsigned j) {
    return std::max(d + j, a + lat + j + beats) - beats;
  }
  std::uint64_t read(std::uint64_t a, unsigned bytes) {
    const std::uint64_t d = dram.read(a, bytes);
    const unsigned beats = bytes / kBeatBytes;
    std::uint64_t s = 0;
    for (unsigned j = 0; j < beats; ++j) s = std::max(beat_time(d, a, latency, beats, j), j ? s + 1 : r_free);
    r_free = s + 1;
    return s + 1;
  }
};

// The two reference caches on the reference bus: a miss reads the bus at its AR cycle
// max(now, previous AR + 1) (index before vertex in one cycle: the port's reader order).
struct RefCaches {
  Bus bus;
  std::uint64_t cap, last_ar = 0;
  bool any_ar = false;
  std::vector<sim::Dram> slot;
  std::vector<std::unique_ptr<sim::Cache>> cache;
  RefCaches(std::uint64_t latency, std::uint64_t cap_mb)
      : bus{sim::Dram(std::uint32_t(latency), cap_mb), latency, 0}, cap(cap_mb), slot(2, sim::Dram(1, cap_mb)) {
    for (unsigned k = 0; k < 2; ++k) cache.push_back(std::make_unique<sim::Cache>(kGeo[k], slot[k]));
  }
  sim::Cache::Access access(unsigned k, std::uint64_t now, std::uint64_t addr) {
    const Bus saved = bus;
    const std::uint64_t saved_last = last_ar;
    const bool saved_any = any_ar;
    const std::uint64_t a = any_ar ? std::max(now, last_ar + 1) : now;
    last_ar = a;
    any_ar = true;
    const std::uint32_t lb = kGeo[k].line_bytes;
    const std::uint64_t ready = bus.read(a, lb);
    slot[k] = dram_answering(now, lb, ready, cap);
    const sim::Cache::Access acc = cache[k]->access(now, addr);
    if (acc.outcome != sim::Cache::Outcome::kMiss) {
      bus = saved;
      last_ar = saved_last;
      any_ar = saved_any;
    }
    return acc;
  }
};

struct RLine {
  unsigned id, beats, sent = 0;
  std::uint64_t addr, ready, ar;
};

// The memory image: the two arrays at their bases, a hash elsewhere.
struct Image {
  std::uint64_t ibase, vbase;
  std::vector<std::uint32_t> idx, vtx;  // 3 words per triangle / vertex
  std::uint32_t word(std::uint64_t addr) const {
    if (addr >= ibase && addr < ibase + 4 * idx.size()) return idx[(addr - ibase) / 4];
    if (addr >= vbase && addr < vbase + 4 * vtx.size()) return vtx[(addr - vbase) / 4];
    fp::SplitMix64 h{(addr / 4) * 0x9E3779B97F4A7C15ull + 777};
    return std::uint32_t(h.next());
  }
  Words32 triangle(std::uint64_t t) const {
    Words32 w(9);
    for (unsigned k = 0; k < 3; ++k)
      for (unsigned d = 0; d < 3; ++d) w[3 * k + d] = vtx[3 * std::size_t(idx[3 * t + k]) + d];
    return w;
  }
};

enum class Th { kIdle, kWait, kRead };
struct ThreadState {
  Th st = Th::kIdle;
  std::uint64_t first = 0, until = 0;
  unsigned count = 0;
};
}  // namespace

int main(int argc, char** argv) {
  const sim::SimConfig defaults = sim::SimConfig::defaults();
  std::uint64_t latency = defaults.dram_latency_cycles(), cap = 0, gap_pct = 30, conc = 3, nverts = 1 << 14,
                ntris = 1 << 15, bad_ppm = 2000, reset_every = 0, locality = 70;
  bool bug = false;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--dram-latency")) latency = a.u64();
    else if (a.is("--dram-cap")) cap = a.u64();
    else if (a.is("--gap-pct")) gap_pct = a.u64();
    else if (a.is("--concurrency")) conc = a.u64();
    else if (a.is("--vertices")) nverts = a.u64();
    else if (a.is("--triangles")) ntris = a.u64();
    else if (a.is("--bad-ppm")) bad_ppm = a.u64();
    else if (a.is("--reset-every")) reset_every = a.u64();
    else if (a.is("--locality")) locality = a.u64();
    else if (a.is("--bug")) bug = true;
    else return false;
    return true;
  });
  const std::uint64_t seed = args.seed, n = args.random;  // n: triangles to compare
  if (cap == 0) cap = defaults.dram_millibytes_per_cycle();
  auto bad = [](const char* m) {
    std::fprintf(stderr, "leaf_cosim: %s\n", m);
    return 2;
  };
  if (latency < 1) return bad("--dram-latency must be >= 1");
  if (conc < 1 || conc > kThreads) return bad("--concurrency must be 1..Threads");
  if (gap_pct > 99) return bad("--gap-pct must be 0..99");
  if (nverts < 4 || nverts > (1u << 24)) return bad("--vertices must be 4..2^24");
  if (ntris < kMaxLeaf || ntris > (1u << 24)) return bad("--triangles must be MaxLeaf..2^24");
  if (locality > 100) return bad("--locality must be 0..100");
  std::printf("leaf_cosim: Threads %u, MaxLeaf %u, Slots %u, %u-bit memory; index cache %u B lines %u B %u ways %u banks hit %u mshrs %u repl %u; vertex cache %u B lines %u B %u ways %u banks hit %u mshrs %u repl %u; dram %llu cycles, %llu mB/cycle; concurrency %llu, gaps %llu%%, %llu vertices, %llu triangles, bad %llu ppm, reset every %llu; seed %llu, %llu triangles%s\n",
              kThreads, kMaxLeaf, kSlots, LEAF_DATAW, kGeo[0].size_bytes, kGeo[0].line_bytes, kGeo[0].ways,
              kGeo[0].banks, kGeo[0].hit_latency, kGeo[0].mshrs, unsigned(kGeo[0].replacement), kGeo[1].size_bytes,
              kGeo[1].line_bytes, kGeo[1].ways, kGeo[1].banks, kGeo[1].hit_latency, kGeo[1].mshrs,
              unsigned(kGeo[1].replacement), (unsigned long long)latency, (unsigned long long)cap,
              (unsigned long long)conc, (unsigned long long)gap_pct, (unsigned long long)nverts,
              (unsigned long long)ntris, (unsigned long long)bad_ppm, (unsigned long long)reset_every,
              (unsigned long long)seed, (unsigned long long)n, bug ? " (model bug injected)" : "");
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t xrand = seed * 31 + 17;
  const auto sim = make_top<Vtrisect_leaf_cosim_top>(argc, argv, xrand);
  const auto& top = sim.top;
  Rand r{fp::SplitMix64(seed)};
  Failures fail;
  std::map<std::string, std::uint64_t> op_vec, op_mm;
  const std::string replay = replay_command(argv[0], args) + " --dram-latency " + std::to_string(latency) +
                             " --dram-cap " + std::to_string(cap) + " --gap-pct " + std::to_string(gap_pct) +
                             " --concurrency " + std::to_string(conc) + " --vertices " + std::to_string(nverts) +
                             " --triangles " + std::to_string(ntris) + " --bad-ppm " + std::to_string(bad_ppm) +
                             " --locality " + std::to_string(locality) +
                             " --reset-every " + std::to_string(reset_every) + (bug ? " --bug" : "");
  auto mism = [&](const std::string& op, const std::string& d) {
    ++op_mm[op];
    fail.mismatch(op, d, replay);
  };

  // ---- the image ----
  Image img;
  img.vtx.resize(3 * nverts);
  for (auto& w : img.vtx) w = std::uint32_t(r.u64());
  img.idx.resize(3 * ntris);
  {
    std::uint64_t cursor = r.u64() % nverts;
    std::uint64_t bad_tris = 0;
    for (std::uint64_t t = 0; t < ntris; ++t) {
      if (r.u64() % 64 == 0) cursor = r.u64() % nverts;
      cursor = (cursor + r.u64() % 3) % nverts;
      for (unsigned k = 0; k < 3; ++k) {
        const unsigned q = unsigned(r.u64() % 100);
        std::uint32_t v;
        if (t > 0 && q < 20) v = img.idx[3 * (t - 1) + r.u64() % 3];               // shared with the previous
        else if (q < 20 + locality * 80 / 100) v = std::uint32_t((cursor + r.u64() % 12) % nverts);  // nearby
        else v = std::uint32_t(r.u64() % nverts);                                    // anywhere
        img.idx[3 * t + k] = v;
      }
      if (r.u64() % 1000000 < bad_ppm) {
        img.idx[3 * t + r.u64() % 3] = r.u64() % 2 ? std::uint32_t(nverts + r.u64() % 1000) : 0xffffffffu;
        ++bad_tris;
      }
    }
    (void)bad_tris;
  }
  // Bases: 4-byte aligned, anywhere below 2^31, the arrays apart.
  img.ibase = (0x01000000ull + (r.u64() % (1u << 24)) * 4) & 0x7ffffffcull;
  img.vbase = (0x40000000ull + (r.u64() % (1u << 24)) * 4) & 0x7ffffffcull;

  leaf::LeafParams lp;
  lp.threads = kThreads;
  lp.max_leaf = kMaxLeaf;
  lp.slots = kSlots;
  lp.index_line = kGeo[0].line_bytes;
  lp.vertex_line = kGeo[1].line_bytes;
  lp.index_base = img.ibase;
  lp.vertex_base = img.vbase;
  lp.vertex_count = std::uint32_t(nverts);
  lp.dedup = !bug;  // --bug: the vertex list keeps duplicates (the cache sees other accesses)

  std::unique_ptr<RefCaches> refc;
  std::unique_ptr<leaf::LeafFetchRef> ref;
  // Counters of the reference caches of earlier reset segments.
  std::uint64_t prev[2][7] = {};
  auto ref_counts = [&](unsigned k, std::uint64_t* out) {
    const sim::Cache& c = *refc->cache[k];
    const std::uint64_t v[7] = {c.accesses, c.hits, c.misses, c.merged, c.bank_conflicts, c.mshr_stalls, c.fill_bytes};
    for (unsigned i = 0; i < 7; ++i) out[i] = v[i];
  };
  auto make_ref = [&]() {
    if (refc) {
      for (unsigned k = 0; k < 2; ++k) {
        std::uint64_t v[7];
        ref_counts(k, v);
        for (unsigned i = 0; i < 7; ++i) prev[k][i] += v[i];
      }
    }
    refc = std::make_unique<RefCaches>(latency, cap);
    RefCaches* rc = refc.get();
    ref = std::make_unique<leaf::LeafFetchRef>(
        lp, [rc](unsigned k, std::uint64_t now, std::uint64_t addr) { return rc->access(k, now, addr); },
        [&img](std::uint64_t t, unsigned k) { return img.idx[3 * t + k]; });
  };
  make_ref();

  // ---- slave ----
  std::deque<RLine> r_q;
  Bus slave_bus{sim::Dram(std::uint32_t(latency), cap), latency, 0};
  std::uint64_t slave_lines = 0;

  // ---- stimulus state ----
  std::vector<ThreadState> th(kThreads);
  bool hold = false;
  unsigned h_thread = 0, h_count = 0;
  std::uint64_t h_first = 0, seq_cursor = 0;
  struct Rd {
    unsigned thread, tri;
    std::uint64_t first;
  };
  std::deque<Rd> rd_q;
  std::vector<unsigned> reads_left(kThreads, 0);
  std::uint64_t tris_checked = 0, leaves_done = 0, leaves_err = 0, idx_reqs = 0, vtx_reqs = 0, resets = 0,
                st_count[2][8] = {}, rtl_fill_bytes[2] = {};
  bool exp_error = false;
  std::uint64_t next_reset = reset_every ? reset_every / 2 + r.u64() % reset_every : ~0ull;

  auto no_inputs = [&]() {
    top->leaf_valid_i = 0;
    top->rd_req_i = 0;
    top->axi_rvalid_i = 0;
    top->axi_rlast_i = 0;
    top->axi_arready_i = 1;
  };
  no_inputs();
  top->index_base_i = std::uint32_t(img.ibase);
  top->vertex_base_i = std::uint32_t(img.vbase);
  top->vertex_count_i = std::uint32_t(nverts);
  reset_and_start(top.get(), 4);

  std::uint64_t now = 0, seg_start = 0;
  const std::uint64_t limit = n * 400 + 100000;
  auto busy = [&]() {
    bool b = hold || !rd_q.empty() || !ref->idle();
    for (const auto& t : th) b |= t.st != Th::kIdle;
    return b;
  };

  while ((tris_checked < n || busy()) && now < limit) {
    // ---- reset in the middle ----
    if (now >= next_reset && tris_checked < n) {
      next_reset = now + reset_every / 2 + r.u64() % reset_every;
      ++resets;
      no_inputs();
      reset(top.get(), 3);
      top->clk_i = 0;
      top->eval();
      make_ref();
      r_q.clear();
      slave_bus = Bus{sim::Dram(std::uint32_t(latency), cap), latency, 0};
      for (auto& t : th) t = ThreadState{};
      rd_q.clear();
      std::fill(reads_left.begin(), reads_left.end(), 0u);
      hold = false;
      exp_error = false;
      now += 3;
      seg_start = now;
    }
    // ---- inputs of cycle now ----
    if (!hold && tris_checked < n && r.u64() % 100 >= gap_pct) {
      unsigned busy_threads = 0;
      std::vector<unsigned> idle;
      for (unsigned t = 0; t < kThreads; ++t) {
        if (th[t].st != Th::kIdle) ++busy_threads;
        else if (th[t].until <= now) idle.push_back(t);
      }
      if (busy_threads < conc && !idle.empty()) {
        h_thread = idle[r.u64() % idle.size()];
        h_count = unsigned(r.u64() % 4 == 0 ? kMaxLeaf : 1 + r.u64() % kMaxLeaf);
        if (r.u64() % 100 < 60) {
          h_first = seq_cursor;
          seq_cursor += h_count;
        } else {
          h_first = r.u64() % ntris;
        }
        if (h_first + h_count > ntris) h_first = seq_cursor = 0;
        hold = true;
        th[h_thread].st = Th::kWait;
        th[h_thread].first = h_first;
        th[h_thread].count = h_count;
      }
    }
    const bool exp_ready = ref->ready();
    ref->step(now, hold, h_thread, std::uint32_t(h_first), h_count);
    top->leaf_valid_i = hold;
    top->leaf_thread_i = h_thread;
    top->leaf_first_i = std::uint32_t(h_first);
    top->leaf_count_i = h_count;
    // Reads: from the reference's done cycle on (a read in that cycle sees the last write).
    if (ref->done_valid && !ref->done.err) {
      const unsigned t = ref->done.thread;
      std::vector<unsigned> order(th[t].count);
      for (unsigned i = 0; i < order.size(); ++i) order[i] = i;
      for (unsigned i = unsigned(order.size()); i > 1; --i) std::swap(order[i - 1], order[r.u64() % i]);
      if (r.u64() % 2) std::swap(*std::max_element(order.begin(), order.end()), order[0]);  // the last written first
      for (unsigned i : order) rd_q.push_back({t, i, th[t].first});
      reads_left[t] = unsigned(order.size());
    }
    bool rd_now = false;
    Rd rd{};
    if (!rd_q.empty() && r.u64() % 100 >= 10) {
      rd = rd_q.front();
      rd_q.pop_front();
      rd_now = true;
    }
    top->rd_req_i = rd_now;
    top->rd_thread_i = rd.thread;
    top->rd_tri_i = rd.tri;
    // slave R channel: the oldest burst's next beat when due
    const bool r_go = !r_q.empty() && Bus::beat_time(r_q.front().ready, r_q.front().ar, latency, r_q.front().beats,
                                                      r_q.front().sent) <= now;
    if (r_go) {
      RLine& l = r_q.front();
      Words32 beat(kBeatWords);
      for (unsigned i = 0; i < kBeatWords; ++i) beat[i] = img.word(l.addr + std::uint64_t(l.sent) * kBeatBytes + 4 * i);
      top->axi_rvalid_i = 1;
      top->axi_rid_i = l.id;
      set_wide(top->axi_rdata_i, beat);
      top->axi_rlast_i = l.sent + 1 == l.beats;
      top->axi_rresp_i = 0;
    } else {
      top->axi_rvalid_i = 0;
      top->axi_rlast_i = 0;
      set_wide(top->axi_rdata_i, Words32(kBeatWords, 0xdeadbeef));
    }
    top->axi_arready_i = 1;
    top->eval();

    // ---- outputs of cycle now against the reference ----
    auto at = [&] { return "cycle " + std::to_string(now); };
    ++op_vec["ready"];
    if (bool(top->leaf_ready_o) != exp_ready)
      mism("ready", at() + ": leaf_ready_o " + std::to_string(top->leaf_ready_o) + ", reference " + std::to_string(exp_ready));
    if (hold && exp_ready) hold = false;
    for (unsigned k = 0; k < 2; ++k) {
      const leaf::PortReq& e = k == 0 ? ref->ireq : ref->vreq;
      const bool v = k == 0 ? top->ic_req_valid_o : top->vc_req_valid_o;
      const std::uint64_t addr = k == 0 ? top->ic_req_addr_o : top->vc_req_addr_o;
      const unsigned id = k == 0 ? top->ic_req_id_o : top->vc_req_id_o;
      const unsigned st = k == 0 ? top->ic_req_status_o : top->vc_req_status_o;
      const bool rdy = k == 0 ? top->ic_req_ready_o : top->vc_req_ready_o;
      if (!v && !e.valid) continue;
      ++op_vec["request"];
      if (v) ++st_count[k][st & 7];
      if (v) (k == 0 ? idx_reqs : vtx_reqs)++;
      if (v != e.valid || addr != e.addr || id != e.id || st != model_status(e.acc) || rdy != e.acc.accepted()) {
        char d[300];
        std::snprintf(d, sizeof d, "%s %s cache: RTL valid %d addr 0x%08llx id 0x%x %s; reference valid %d addr 0x%08llx id 0x%x %s",
                      at().c_str(), kName[k], int(v), (unsigned long long)addr, id, kStName[st & 7], int(e.valid),
                      (unsigned long long)e.addr, e.id, e.valid ? kStName[model_status(e.acc)] : "-");
        mism("request", d);
      }
    }
    const unsigned fire = top->rd_req_fire_o;
    for (unsigned k = 0; k < 2; ++k)
      if ((fire >> (k + 2)) & 1) rtl_fill_bytes[k] += kGeo[k].line_bytes;
    ++op_vec["error"];
    if (bool(top->error_o) != exp_error) mism("error", at() + ": error_o differs from the sticky rule");
    ++op_vec["done"];
    {
      const bool dv = top->done_valid_o;
      if (dv != ref->done_valid ||
          (dv && (top->done_thread_o != ref->done.thread || bool(top->done_err_o) != ref->done.err))) {
        char d[200];
        std::snprintf(d, sizeof d, "%s: RTL done %d thread %u err %d; reference done %d thread %u err %d", at().c_str(),
                      int(dv), unsigned(top->done_thread_o), int(top->done_err_o), int(ref->done_valid),
                      ref->done.thread, int(ref->done.err));
        mism("done", d);
      }
      if (ref->done_valid) {
        ++leaves_done;
        ThreadState& t = th[ref->done.thread];
        if (ref->done.err) {
          ++leaves_err;
          exp_error = true;
          t.st = Th::kIdle;
          t.until = now + 1 + r.u64() % 4;
        } else {
          t.st = Th::kRead;
        }
      }
    }
    if (top->mem_error_o) fail.protocol_error("memory port error_o");
    // AR
    if (top->axi_arvalid_o) {
      const unsigned id = top->axi_arid_o;
      const std::uint64_t addr = top->axi_araddr_o;
      const unsigned beats = top->axi_arlen_o + 1;
      if ((id != 2 && id != 3) || beats * kBeatBytes != kGeo[id - 2].line_bytes || addr % kGeo[id - 2].line_bytes)
        fail.protocol_error("AR with a wrong ID, length or alignment");
      r_q.push_back({id, beats, 0, addr, slave_bus.dram.read(now, beats * kBeatBytes), now});
      ++slave_lines;
    }
    if (r_go) {
      if (++r_q.front().sent == r_q.front().beats) r_q.pop_front();
    }

    // ---- clock edge ----
    clock_edge(top.get());
    ++now;

    // the data of this cycle's read, valid in the next cycle
    if (rd_now) {
      ++op_vec["triangle"];
      ++tris_checked;
      const Words32 want = img.triangle(rd.first + rd.tri), got = get_wide(top->rd_data_o, 288);
      if (got != want)
        mism("triangle", "cycle " + std::to_string(now) + ": thread " + std::to_string(rd.thread) + " triangle " +
                             std::to_string(rd.tri) + " differs from the image (RTL " + hex_words(got) + ", image " +
                             hex_words(want) + ")");
      if (--reads_left[rd.thread] == 0) {
        th[rd.thread].st = Th::kIdle;
        th[rd.thread].until = now + r.u64() % 3;
      }
    }
  }
  if (now >= limit) fail.protocol_error("run did not finish (hang?)");
  for (int i = 0; i < 4; ++i) {
    no_inputs();
    top->eval();
    clock_edge(top.get());
  }
  top->eval();
  if (!top->idle_o || !top->mem_idle_o) fail.protocol_error("block or memory port not idle after the run");
  top->final();
  (void)seg_start;

  CounterTable counters;
  auto count = [&](const std::string& name, std::uint64_t model, std::uint64_t rtl) {
    ++op_vec["counters"];
    counters.add(name, model, rtl, mism);
  };
  const char* cn[7] = {"accesses", "hits", "misses", "merged", "bank_conflicts", "mshr_stalls", "fill_bytes"};
  for (unsigned k = 0; k < 2; ++k) {
    std::uint64_t v[7];
    ref_counts(k, v);
    const std::uint64_t* st = st_count[k];
    const std::uint64_t rtl[7] = {st[kStHit] + st[kStMiss] + st[kStMerge], st[kStHit], st[kStMiss], st[kStMerge],
                                  st[kStFill], st[kStMshr], rtl_fill_bytes[k]};
    for (unsigned i = 0; i < 7; ++i) count(std::string(kName[k]) + "." + cn[i], prev[k][i] + v[i], rtl[i]);
    count(std::string(kName[k]) + ".mem_busy", 0, st[kStMemBusy]);
  }

  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool pass = fail.mismatches == 0 && fail.protocol_errors == 0;
  std::printf("leaf_cosim: %llu triangles compared, %llu leaves done (%llu with a bad index), %llu index and %llu vertex cache requests, %llu lines read, %llu resets, %llu cycles: %llu mismatches, %llu protocol errors, %.1f s: %s\n",
              (unsigned long long)tris_checked, (unsigned long long)leaves_done, (unsigned long long)leaves_err,
              (unsigned long long)idx_reqs, (unsigned long long)vtx_reqs, (unsigned long long)slave_lines,
              (unsigned long long)resets, (unsigned long long)now, (unsigned long long)fail.mismatches,
              (unsigned long long)fail.protocol_errors, secs, pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject params, opts, ops;
    params.u64("Threads", kThreads).u64("MaxLeaf", kMaxLeaf).u64("Slots", kSlots).u64("DataWidth", LEAF_DATAW);
    for (unsigned k = 0; k < 2; ++k) {
      const std::string p = k == 0 ? "I" : "V";
      params.u64(p + "Line", kGeo[k].line_bytes).u64(p + "Size", kGeo[k].size_bytes).u64(p + "Ways", kGeo[k].ways)
          .u64(p + "Banks", kGeo[k].banks).u64(p + "Hit", kGeo[k].hit_latency).u64(p + "Mshrs", kGeo[k].mshrs)
          .u64(p + "Repl", unsigned(kGeo[k].replacement));
    }
    opts.u64("random", n).u64("dram_latency", latency).u64("dram_cap_millibytes", cap).u64("gap_pct", gap_pct)
        .u64("concurrency", conc).u64("vertices", nverts).u64("triangles", ntris).u64("bad_ppm", bad_ppm)
        .u64("locality", locality).u64("reset_every", reset_every).boolean("bug", bug);
    std::uint64_t vectors = 0;
    for (const auto& [k, v] : op_vec) {
      ops.obj(k, op_result(v, op_mm[k]));
      vectors += v;
    }
    for (const auto& [k, v] : op_mm)
      if (!op_vec.count(k)) ops.obj(k, op_result(0, v));
    JsonObject o = result_head("leaf_cosim", "trisect_leaf_cosim_top", argc, argv, seed, xrand, params, opts, ops);
    result_failures(o, fail, vectors);
    o.obj("counters", counters.json).u64("triangles_checked", tris_checked).u64("leaves", leaves_done)
        .u64("leaves_bad_index", leaves_err).u64("index_requests", idx_reqs).u64("vertex_requests", vtx_reqs)
        .u64("lines_read", slave_lines).u64("resets", resets).u64("cycles", now).num("seconds", secs)
        .boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  return pass ? 0 : 1;
}
