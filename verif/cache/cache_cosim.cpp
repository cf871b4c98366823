// trisect_cache co-simulation (docs/storage.md): the RTL and trisect::sim::Cache
// (cpp/sim/cache.cpp) on the same request stream, compared cycle by cycle: the outcome of
// every request (hit, miss, merge, fill conflict, MSHR full), the ready cycle of every
// accepted one (hit response or fill pulse), the line data against a memory image, and at
// the end the model's counters. Memory: a trisect::sim::Dram of its own serves the RTL's
// line reads (fixed latency + bandwidth cap): the beats go out one per cycle as soon as
// possible, mem_rdone_i is raised in cycle ready - 1. Geometry from -DCACHE_* (the build's -G
// values, taken by the test from the kCache* constants of generated/trisect_config.hpp).
#include <bit>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <string>

#include "Vtrisect_cache.h"
#include "cache_ref.hpp"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "sim/cache.hpp"
#include "sim/config.hpp"
#include "sim/dram.hpp"
#include "verilated.h"
#include "wide.hpp"

#ifndef CACHE_LINE
#define CACHE_LINE 64
#endif
#ifndef CACHE_SIZE
#define CACHE_SIZE 4096
#endif
#ifndef CACHE_WAYS
#define CACHE_WAYS 8
#endif
#ifndef CACHE_BANKS
#define CACHE_BANKS 1
#endif
#ifndef CACHE_HIT
#define CACHE_HIT 1
#endif
#ifndef CACHE_MSHRS
#define CACHE_MSHRS 8
#endif
#ifndef CACHE_REPL
#define CACHE_REPL 0
#endif
#ifndef CACHE_MEMW
#define CACHE_MEMW (CACHE_LINE * 8)
#endif

using namespace trisect;
using namespace trisect::verif;

namespace {
constexpr unsigned kLineBits = CACHE_LINE * 8, kBeats = kLineBits / CACHE_MEMW, kEntries = 1u << std::bit_width(2u * CACHE_MSHRS - 1u);

// The memory image: every line's words are a hash of the line address.
Words32 line_data(std::uint64_t line) {
  Words32 w(kLineBits / 32);
  fp::SplitMix64 h{line * 0x9E3779B97F4A7C15ull + 12345};
  for (auto& x : w) x = std::uint32_t(h.next());
  return w;
}
}  // namespace

int main(int argc, char** argv) {
  const sim::SimConfig defaults = sim::SimConfig::defaults();
  std::uint64_t latency = defaults.dram_latency_cycles(), cap = defaults.dram_millibytes_per_cycle(), gap_pct = 30,
                span_lines = 0;
  bool bug = false;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--dram-latency")) latency = a.u64();
    else if (a.is("--dram-cap")) cap = a.u64();  // millibytes per cycle
    else if (a.is("--gap-pct")) gap_pct = a.u64();
    else if (a.is("--span")) span_lines = a.u64();  // lines of the address working set
    else if (a.is("--bug")) bug = true;  // model with hit latency + 1: must fail
    else return false;
    return true;
  });
  const std::uint64_t seed = args.seed, n = args.random;  // n: accesses (accepted requests)
  if (latency < 1) {
    std::fprintf(stderr, "--dram-latency must be >= 1 (the harness answers no earlier than the next cycle)\n");
    return 2;
  }
  const cfg::CacheParams geo{CACHE_SIZE, CACHE_LINE, CACHE_WAYS, CACHE_BANKS, cfg::Replacement(CACHE_REPL),
                             CACHE_HIT, CACHE_MSHRS};
  cfg::CacheParams ref_geo = geo;
  if (bug) ref_geo.hit_latency += 1;
  const std::uint64_t lines = CACHE_SIZE / CACHE_LINE;
  if (span_lines == 0) span_lines = 3 * lines;
  std::printf("cache_cosim: %u B, %u B lines, %u ways, %u banks, %s, hit %u, %u MSHRs, %u-bit beats; dram %llu cycles, %llu mB/cycle; seed %llu, %llu accesses%s\n",
              CACHE_SIZE, CACHE_LINE, CACHE_WAYS, CACHE_BANKS, cfg::kReplacementNames[CACHE_REPL], CACHE_HIT,
              CACHE_MSHRS, CACHE_MEMW, (unsigned long long)latency, (unsigned long long)cap,
              (unsigned long long)seed, (unsigned long long)n, bug ? " (model bug injected)" : "");
  const auto t0 = std::chrono::steady_clock::now();

  sim::Dram ref_dram(std::uint32_t(latency), cap), rtl_dram(std::uint32_t(latency), cap);
  sim::Cache ref(ref_geo, ref_dram);

  const std::uint64_t xrand = seed * 31 + 7;
  const auto sim = make_top<Vtrisect_cache>(argc, argv, xrand);
  const auto& top = sim.top;
  Rand r{fp::SplitMix64(seed)};
  Failures fail;
  const std::string replay = replay_command(argv[0], args) + " --dram-latency " + std::to_string(latency) +
                             " --dram-cap " + std::to_string(cap) + " --gap-pct " + std::to_string(gap_pct) +
                             " --span " + std::to_string(span_lines) + (bug ? " --bug" : "");

  top->req_valid_i = 0;
  top->mem_req_ready_i = 1;
  top->mem_rvalid_i = 0;
  top->mem_rdone_i = 0;
  reset_and_start(top.get(), 4);

  std::uint64_t now = 0, accepted = 0, requests = 0;
  std::uint64_t st_count[8] = {};
  std::uint64_t rtl_fill_bytes = 0, late_data = 0, checked_data = 0;
  OwedResponses owed;                                      // hit responses and fills due
  const ResponseReport report{"", "hit", [&](const std::string& op, const std::string& d) { fail.mismatch(op, d, replay); },
                              line_data, &fail};
  std::deque<std::uint64_t> beat_lines;                    // lines whose beats are still to send
  unsigned beat_i = 0;
  std::map<std::uint64_t, unsigned> rdone_at;              // cycle -> lines done
  std::deque<std::pair<std::uint64_t, std::uint64_t>> issued;  // (line, rdone cycle), beat check
  bool have_req = false;
  std::uint64_t req_addr = 0;
  unsigned req_id = 0, next_id = 0;
  WorkingSet ws(r, CACHE_LINE, lines, span_lines, 1ull << 26, 1ull << 32);
  const std::uint64_t limit = n * 50 + 100000;  // cycles: a stuck cache ends the run

  while ((accepted < n || !owed.empty()) && now < limit) {
    // ---- inputs of cycle `now` ----
    if (!have_req && accepted < n && r.u64() % 100 >= gap_pct) {
      have_req = true;
      req_addr = ws.next(r);
      req_id = next_id++ & 0x3f;
    }
    top->req_valid_i = have_req;
    top->req_addr_i = std::uint32_t(req_addr);
    top->req_id_i = req_id;
    if (!beat_lines.empty()) {
      const Words32 d = line_data(beat_lines.front());
      Words32 beat(CACHE_MEMW / 32);
      for (unsigned i = 0; i < beat.size(); ++i) beat[i] = d[beat_i * beat.size() + i];
      top->mem_rvalid_i = 1;
      set_wide(top->mem_rdata_i, beat);
    } else {
      top->mem_rvalid_i = 0;
    }
    {
      auto it = rdone_at.find(now);
      top->mem_rdone_i = it == rdone_at.end() ? 0 : it->second;
      if (it != rdone_at.end()) rdone_at.erase(it);
    }
    top->eval();

    // ---- outcome of this cycle's request: RTL vs model ----
    if (have_req) {
      ++requests;
      const unsigned st = top->req_status_o;
      const sim::Cache::Access a = ref.access(now, req_addr);
      const unsigned want = model_status(a);
      ++st_count[st & 7];
      if (st != want || bool(top->req_ready_o) != a.accepted()) {
        char d[200];
        std::snprintf(d, sizeof d, "cycle %llu addr 0x%08llx: RTL %s (ready %d), model %s", (unsigned long long)now,
                      (unsigned long long)req_addr, kStName[st & 7], int(top->req_ready_o), kStName[want]);
        fail.mismatch("outcome", d, replay);
      }
      const std::uint64_t line = req_addr / CACHE_LINE;
      if (top->mem_req_valid_o && top->mem_req_ready_i) {
        if (top->mem_req_addr_o != line) fail.protocol_error("mem_req_addr_o is not the request's line");
        const std::uint64_t ready = rtl_dram.read(now, CACHE_LINE);
        rdone_at[ready - 1] += 1;
        beat_lines.push_back(line);
        issued.push_back({line, ready - 1});
        rtl_fill_bytes += CACHE_LINE;
      }
      if (top->req_ready_o) owed.expect(st, top->req_entry_o, {a.accepted() ? a.ready : now + CACHE_HIT, line, req_id});
      if (a.accepted()) ++accepted;
      if (top->req_ready_o) have_req = false;  // else retry next cycle (as the model's requester)
      else if (a.accepted()) have_req = false;  // keep the two in step after a mismatch
    } else if (top->mem_req_valid_o) {
      fail.protocol_error("mem_req_valid_o without a request");
    }
    // Beat bookkeeping: the beat of this cycle was taken.
    if (top->mem_rvalid_i) {
      if (++beat_i == kBeats) {
        beat_i = 0;
        beat_lines.pop_front();
        issued.pop_front();
      }
    }
    if (!issued.empty() && issued.front().second <= now && top->mem_rdone_i) {
      // a line reported done this cycle whose beats are not all sent: memory port too narrow
      ++late_data;
    }

    // ---- clock edge ----
    clock_edge(top.get());
    ++now;

    // ---- outputs of cycle `now` ----
    checked_data += owed.check(
        now, kEntries, top->rsp_valid_o, int(top->rsp_id_o), [&] { return get_wide(top->rsp_data_o, kLineBits); },
        top->fill_valid_o,
        [&](unsigned e) {
          Words32 got(kLineBits / 32);
          for (unsigned i = 0; i < got.size(); ++i) got[i] = top->fill_data_o[e * (kLineBits / 32) + i];
          return got;
        },
        report);
  }
  if (now >= limit) fail.protocol_error("run did not finish (cache stuck?)");
  top->final();
  if (late_data) fail.protocol_error("memory port too narrow: a line's beats arrived after its ready cycle", late_data);

  // Counters: the model's against the RTL's outcomes.
  CounterTable counters;
  auto count = [&](const std::string& name, std::uint64_t model, std::uint64_t rtl) {
    counters.add(name, model, rtl, report.mism);
  };
  cache_counters("", ref, st_count, rtl_fill_bytes, count);
  count("fill_conflicts", ref.fill_conflicts, st_count[kStFill]);
  const std::uint64_t counter_mm = counters.differ;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool pass = fail.mismatches == 0;
  std::printf("cache_cosim: %llu requests, %llu accesses (%llu hits, %llu misses, %llu merged), %llu fill conflicts, %llu MSHR stalls, %llu fills checked, %llu cycles: %llu mismatches, %.1f s: %s\n",
              (unsigned long long)requests, (unsigned long long)ref.accesses, (unsigned long long)ref.hits,
              (unsigned long long)ref.misses, (unsigned long long)ref.merged, (unsigned long long)ref.fill_conflicts,
              (unsigned long long)ref.mshr_stalls, (unsigned long long)checked_data, (unsigned long long)now,
              (unsigned long long)fail.mismatches, secs, pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject params, opts, ops;
    params.u64("LineBytes", CACHE_LINE).u64("SizeBytes", CACHE_SIZE).u64("Ways", CACHE_WAYS)
        .u64("Banks", CACHE_BANKS).u64("HitLatency", CACHE_HIT).u64("Mshrs", CACHE_MSHRS)
        .u64("Replacement", CACHE_REPL).u64("MemWidth", CACHE_MEMW);
    opts.u64("random", n).u64("dram_latency", latency).u64("dram_cap_millibytes", cap).u64("gap_pct", gap_pct)
        .u64("span_lines", span_lines).boolean("bug", bug);
    ops.obj("request", op_result(requests, fail.mismatches - fail.protocol_errors - counter_mm))
        .obj("counters", op_result(8, counter_mm));
    JsonObject o = result_head("cache_cosim", "trisect_cache", argc, argv, seed, xrand, params, opts, ops);
    result_failures(o, fail, requests + 8);
    o.obj("counters", counters.json).u64("accesses", ref.accesses).u64("fills_checked", checked_data)
        .u64("cycles", now).num("seconds", secs).boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  return pass ? 0 : 1;
}
