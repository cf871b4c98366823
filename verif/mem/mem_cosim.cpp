// trisect_mem_port co-simulation (docs/memory.md). Behind the port's AXI4 master: a C++ AXI4
// slave with a byte-addressed memory image whose read timing is a trisect::sim::Dram (fixed
// latency, one bus of `cap` millibytes per cycle, served in AR arrival order): a line's last
// R beat goes out in the cycle the Dram moves its last byte (ready - 1), the beats before it
// in the cycles before. Writes are stored and answered on B after the Dram latency.
//
// Port mode (MEM_CACHES = 0): random line reads from the four readers (0 stack refill, 1 node,
// 2 index, 3 vertex; random addresses, gaps, same-cycle requests) and random write bursts
// from the two writers. Checks: every line's bytes at the right reader, in its request order;
// the AR sequence is the reference order (request cycle, then reader index); without extra
// backpressure every AR's cycle and every line's usable cycle equal the reference: AR cycle
// a = max(request cycle, previous AR cycle + 1) (one AR per cycle, the RTL's rule) and usable
// at Dram::read(a, bytes); with --backpressure P (random AR/AW/W ready stalls, R/B valid
// gaps, R beats of different IDs interleaved, B of different IDs reordered) the data and
// counts still; written bytes land in the image, byte and burst counts equal the model's.
//
// Cache mode (MEM_CACHES = 1): readers 1..3 are trisect_cache instances with the geometries
// kCacheNode/Index/Vertex of generated/trisect_config.hpp (the build passes the same values
// as -G). Reference: three trisect::sim::Cache, compared request by request (outcome, ready
// cycle, line data, counters) as verif/cache does, in "RTL timing": each line read of the
// cycle (stack refill first, then node, index, vertex caches) reaches the shared Dram at its
// AR cycle max(request cycle, previous AR cycle + 1). Beside it, the simulator's own timing
// (three Caches on one Dram, every read at its request cycle) is run on the same requests, and
// the accesses whose outcome or ready cycle differ are counted (`model_timing_differences`):
// the effect of the one-AR-per-cycle rule, together with `delayed_ars`.
//
// --bug: the reference forgets the one-AR-per-cycle rule (every read at its request cycle,
// the simulator's Dram timing); must fail whenever same-cycle requests occur.
#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "Vtrisect_mem_cosim_top.h"
#include "cache_ref.hpp"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "sim/cache.hpp"
#include "sim/config.hpp"
#include "sim/dram.hpp"
#include "verilated.h"
#include "wide.hpp"

#ifndef MEM_CACHES
#define MEM_CACHES 0
#endif
#ifndef MEM_DATAW
#define MEM_DATAW 256
#endif
#ifndef MEM_REFILL
#define MEM_REFILL 64
#endif
#ifndef MEM_QDEPTH
#define MEM_QDEPTH 32
#endif

using namespace trisect;
using namespace trisect::verif;

namespace {
constexpr unsigned kBeatBytes = MEM_DATAW / 8, kBeatWords = MEM_DATAW / 32, kReaders = 4, kWriters = 2;
static_assert(MEM_DATAW >= 32 && MEM_DATAW <= 512, "harness: 32- to 512-bit data");
const cfg::CacheParams kGeo[3] = {cfg::kCacheNode, cfg::kCacheIndex, cfg::kCacheVertex};
const unsigned kRdBytes[kReaders] = {MEM_REFILL, kGeo[0].line_bytes, kGeo[1].line_bytes, kGeo[2].line_bytes};
const char* kReaderName[kReaders] = {"refill", "node", "index", "vertex"};
constexpr std::uint64_t kReadTop = 0x80000000ull;  // reads below, writes above (never overlap)
constexpr std::uint64_t kWriteBase[kWriters] = {0x80000000ull, 0xa0000000ull};
constexpr std::uint64_t kWriteSpan = 1 << 16;  // bytes per writer: addresses are rewritten
constexpr std::size_t kRawOutstanding = 8;

// The memory image of the read region: every 32-bit word is a hash of its address.
std::uint32_t image_word(std::uint64_t word) {
  fp::SplitMix64 h{word * 0x9E3779B97F4A7C15ull + 777};
  return std::uint32_t(h.next());
}
Words32 image(std::uint64_t addr, unsigned bytes) {
  Words32 w(bytes / 4);
  for (unsigned i = 0; i < w.size(); ++i) w[i] = image_word(addr / 4 + i);
  return w;
}

// A Dram whose next read(now, bytes) returns exactly `ready` (a fresh bus with the matching
// latency): the reference Caches call it, so that their lines are ready when the shared bus,
// read at the RTL's AR cycle, says.
sim::Dram dram_answering(std::uint64_t now, std::uint32_t bytes, std::uint64_t ready, std::uint64_t cap) {
  const std::uint64_t span = (std::uint64_t(bytes) * 1000 - 1) / cap + 1;  // cycles from a fresh start
  return sim::Dram(std::uint32_t(ready - now - span), cap);
}

// The memory as the RTL sees it: the Dram, then the R channel. Beat j of a B-beat burst read
// at AR cycle a, which the Dram makes ready at D, can be on R from cycle
// max(D - B + j, a + latency + j) (the last one in the cycle the Dram moves its last byte, none
// before the data flows), one beat per cycle, bursts in AR order; the line is usable the cycle
// after its last beat. With a bus of at most one beat per cycle this is D itself.
struct Bus {
  sim::Dram dram;
  std::uint64_t latency, r_free = 0;
  bool r_channel;  // false: the Dram alone (the simulator's timing)
  static std::uint64_t beat_time(std::uint64_t d, std::uint64_t a, std::uint64_t lat, unsigned beats, unsigned j) {
    return std::max(d + j, a + lat + j + beats) - beats;
  }
  std::uint64_t read(std::uint64_t a, unsigned bytes) {
    const std::uint64_t d = dram.read(a, bytes);
    if (!r_channel) return d;
    const unsigned beats = bytes / kBeatBytes;
    std::uint64_t s = 0;
    for (unsigned j = 0; j < beats; ++j) s = std::max(beat_time(d, a, latency, beats, j), j ? s + 1 : r_free);
    r_free = s + 1;
    return s + 1;
  }
};

// Three reference Caches (node, index, vertex) on one Bus: each miss reads the bus at the AR
// cycle the caller gives; the Cache itself sees a Dram that answers with that ready cycle.
struct RefSet {
  Bus bus;
  std::uint64_t cap;
  std::vector<sim::Dram> slot;
  std::vector<std::unique_ptr<sim::Cache>> cache;
  RefSet(std::uint64_t latency, std::uint64_t cap_mb) : bus{sim::Dram(std::uint32_t(latency), cap_mb), latency, 0, true},
                                                        cap(cap_mb), slot(3, sim::Dram(1, cap_mb)) {
    for (unsigned k = 0; k < 3; ++k) cache.push_back(std::make_unique<sim::Cache>(kGeo[k], slot[k]));
  }
  // Access of cache k at `now`; a miss reads the bus at cycle `a`; *bus_ready = its ready.
  sim::Cache::Access access(unsigned k, std::uint64_t now, std::uint64_t addr, std::uint64_t a, std::uint64_t* bus_ready) {
    const Bus saved = bus;
    const std::uint32_t lb = kGeo[k].line_bytes;
    *bus_ready = bus.read(a, lb);
    slot[k] = dram_answering(now, lb, *bus_ready, cap);
    const sim::Cache::Access acc = cache[k]->access(now, addr);
    if (acc.outcome != sim::Cache::Outcome::kMiss) bus = saved;  // no read: undo
    return acc;
  }
};

struct ExpLine {
  std::uint64_t addr, ar_cycle, ready;
};
struct ExpAr {
  unsigned id;
  std::uint64_t addr, cycle;
};
struct RLine {  // slave: a read burst
  unsigned id, beats, sent = 0;
  std::uint64_t addr, ready, ar, seq;  // ready: the Dram's; ar: the AR cycle
  bool err;
};
struct AwRec {
  unsigned id, len;
  std::uint64_t addr;
};
struct WBeat {
  Words32 data, strb;
  bool last;
};
struct BRsp {
  unsigned id;
  std::uint64_t due, seq;
  bool err;
};
struct WrBurst {  // a writer's burst
  std::uint64_t addr;
  unsigned len;
  std::vector<Words32> data, strb;
};

// Packed [N][W] ports as words: element i at bits i*W.
void put_elem(Words32& all, unsigned i, unsigned width, const Words32& v) {
  for (unsigned k = 0; k < width / 32; ++k) all[i * width / 32 + k] = k < v.size() ? v[k] : 0;
}

// No client request, no data, no R or B beat, no error clear (before reset, and to drain).
void no_inputs(Vtrisect_mem_cosim_top& top) {
  top.rd_req_valid_i = 0;
  top.n_req_valid_i = top.i_req_valid_i = top.v_req_valid_i = 0;
  top.wr_req_valid_i = 0;
  top.wr_data_valid_i = 0;
  top.error_clr_i = 0;
  top.axi_rvalid_i = 0;
  top.axi_bvalid_i = 0;
}
}  // namespace

int main(int argc, char** argv) {
  const sim::SimConfig defaults = sim::SimConfig::defaults();
  std::uint64_t latency = defaults.dram_latency_cycles(), cap = 0, gap_pct = 40, bp_pct = 0, span_lines = 0;
  bool bug = false, slverr = false, writes = true;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--dram-latency")) latency = a.u64();
    else if (a.is("--dram-cap")) cap = a.u64();  // millibytes per cycle
    else if (a.is("--gap-pct")) gap_pct = a.u64();
    else if (a.is("--backpressure")) bp_pct = a.u64();  // % of stalled ready / missing valid
    else if (a.is("--span")) span_lines = a.u64();
    else if (a.is("--slverr")) slverr = true;  // some R / B responses SLVERR: error_o checked
    else if (a.is("--no-writes")) writes = false;
    else if (a.is("--bug")) bug = true;
    else return false;
    return true;
  });
  const std::uint64_t seed = args.seed, n = args.random;  // n: read requests (port mode) / cache accesses
  if (cap == 0) cap = defaults.dram_millibytes_per_cycle();
  if (latency < 1) {
    std::fprintf(stderr, "--dram-latency must be >= 1 (the slave answers no earlier than the next cycle)\n");
    return 2;
  }
  if (MEM_CACHES && bp_pct) {
    std::fprintf(stderr, "--backpressure is for the port mode (the cache mode compares cycle by cycle)\n");
    return 2;
  }
  const bool exact = bp_pct == 0;
  const std::string mode = MEM_CACHES ? "caches" : "port";
  std::printf("mem_cosim: %s mode, %u-bit data, readers %u/%u/%u/%u B, AR queue %u; dram %llu cycles, %llu mB/cycle; backpressure %llu%%; seed %llu, %llu %s%s\n",
              mode.c_str(), MEM_DATAW, kRdBytes[0], kRdBytes[1], kRdBytes[2], kRdBytes[3], MEM_QDEPTH,
              (unsigned long long)latency, (unsigned long long)cap, (unsigned long long)bp_pct,
              (unsigned long long)seed, (unsigned long long)n, MEM_CACHES ? "accesses" : "reads",
              bug ? " (model bug injected)" : "");
  const auto t0 = std::chrono::steady_clock::now();

  const std::uint64_t xrand = seed * 31 + 11;
  const auto sim = make_top<Vtrisect_mem_cosim_top>(argc, argv, xrand);
  const auto& top = sim.top;
  Rand r{fp::SplitMix64(seed)};
  Failures fail;
  std::map<std::string, std::uint64_t> op_vec, op_mm;
  const std::string replay = replay_command(argv[0], args) + " --dram-latency " + std::to_string(latency) +
                             " --dram-cap " + std::to_string(cap) + " --gap-pct " + std::to_string(gap_pct) + " --backpressure " +
                             std::to_string(bp_pct) + (span_lines ? " --span " + std::to_string(span_lines) : "") +
                             (slverr ? " --slverr" : "") + (writes ? "" : " --no-writes") + (bug ? " --bug" : "");
  auto mism = [&](const std::string& op, const std::string& d) {
    ++op_mm[op];
    fail.mismatch(op, d, replay);
  };

  // ---- references ----
  // ref: the RTL's timing (one AR per cycle, the R channel); norule: the same without the
  // one-AR rule (every read at its request cycle); model: the simulator's own use, three Caches
  // on one Dram, every read at its request cycle.
  RefSet ref(latency, cap), norule(latency, cap);
  sim::Dram model_dram(std::uint32_t(latency), cap);
  Bus slave_bus{sim::Dram(std::uint32_t(latency), cap), latency, 0, true};  // the slave's Dram
  std::vector<std::unique_ptr<sim::Cache>> model;
  for (unsigned k = 0; k < 3; ++k) model.push_back(std::make_unique<sim::Cache>(kGeo[k], model_dram));
  std::uint64_t last_ar = 0;
  bool any_ar = false;
  // AR cycle of the next line read of cycle `now` under the one-AR-per-cycle rule (`rule`),
  // and the cycle the reference's bus sees it: the same, or with --bug the request cycle.
  struct ArCycle {
    std::uint64_t rule, ref;
  };
  auto next_ar = [&](std::uint64_t now) {
    const std::uint64_t a = any_ar ? std::max(now, last_ar + 1) : now;
    last_ar = a;
    any_ar = true;
    return ArCycle{a, bug ? now : a};
  };

  std::deque<ExpLine> exp_line[kReaders];
  std::deque<ExpAr> exp_ar;
  std::uint64_t delayed_ars = 0, delay_cycles = 0, model_diffs = 0, rule_diffs = 0, ref_read_bytes = 0;

  // ---- slave state ----
  std::deque<RLine> r_q[16];
  std::uint64_t r_seq = 0, b_seq = 0, slave_lines = 0, slave_read_bytes = 0;
  std::deque<AwRec> aw_q;
  std::deque<WBeat> w_q;
  std::deque<BRsp> b_q[16];
  std::unordered_map<std::uint64_t, std::uint8_t> slave_mem, ref_mem;
  std::uint64_t slave_aw = 0, slave_wbeats = 0, slave_wbytes = 0;

  // ---- client state ----
  bool rd_have[kReaders] = {};
  std::uint64_t rd_addr[kReaders] = {};  // line address
  Words32 rd_acc[kReaders];                // beats of the line being received
  std::uint64_t reads_issued = 0, lines_checked = 0;
  bool wr_have[kWriters] = {};
  WrBurst wr_cmd[kWriters];
  std::deque<WrBurst> wr_data_q[kWriters];
  unsigned wr_beat[kWriters] = {};
  bool wr_dvalid[kWriters] = {};
  std::uint64_t wr_cmds[kWriters] = {}, wr_beats = 0, wr_bytes = 0, wr_bdone[kWriters] = {};
  const std::uint64_t n_writes = writes ? n / 8 : 0;  // bursts in all
  // cache mode
  bool c_have[3] = {};
  std::uint64_t c_addr[3] = {};
  std::uint64_t accepted = 0, requests = 0, st_count[3][8] = {}, fills_checked = 0, rtl_fill_bytes[3] = {};
  OwedResponses owed[3];
  std::vector<WorkingSet> ws;
  std::vector<ResponseReport> report;
  for (unsigned k = 0; k < 3; ++k) {
    const std::uint64_t lb = kGeo[k].line_bytes, lines = kGeo[k].size_bytes / lb;
    ws.emplace_back(r, lb, lines, span_lines ? span_lines : 3 * lines, kReadTop / lb, kReadTop);
    report.push_back({std::string(" ") + kReaderName[k + 1], "ready", mism,
                      [lb](std::uint64_t line) { return image(line * lb, unsigned(lb)); }, &fail});
  }
  // error_o model
  bool exp_err = false;
  std::uint64_t err_events = 0, err_clears = 0;

  // previous-cycle channel state (handshake rules seen from outside)
  bool ar_wait = false, aw_wait = false, w_wait = false;
  std::uint64_t ar_prev[3] = {}, aw_prev[3] = {};
  Words32 w_prev;

  no_inputs(*top);
  top->axi_arready_i = 1;
  top->axi_awready_i = 1;
  top->axi_wready_i = 1;
  reset_and_start(top.get(), 4);

  std::uint64_t now = 0;
  const std::uint64_t limit = n * 60 + 200000;
  auto reads_left = [&]() { return MEM_CACHES ? accepted < n : reads_issued < n; };
  auto busy = [&]() {
    bool b = false;
    for (unsigned c = 0; c < kReaders; ++c) b |= !exp_line[c].empty();
    for (unsigned k = 0; k < 3; ++k) b |= !owed[k].empty();
    for (unsigned w = 0; w < kWriters; ++w) b |= wr_have[w] || !wr_data_q[w].empty() || wr_bdone[w] < wr_cmds[w];
    return b;
  };
  std::uint64_t writes_started = 0;

  while ((reads_left() || writes_started < n_writes || busy()) && now < limit) {
    // ================= inputs of cycle `now` =================
    // -- readers driven by the harness (all in port mode, the refill reader in both)
    const unsigned raw_readers = MEM_CACHES ? 1 : kReaders;
    Words32 addr_words(kReaders, 0);
    unsigned rv = 0;
    for (unsigned c = 0; c < raw_readers; ++c) {
      // At most kRawOutstanding lines in flight per reader (a cache has its MSHRs).
      if (!rd_have[c] && reads_left() && exp_line[c].size() < kRawOutstanding &&
          r.u64() % 100 >= (MEM_CACHES ? 97 : gap_pct)) {
        rd_have[c] = true;
        // Random lines below kReadTop; a small set now and then, so that bursts repeat.
        const std::uint64_t lines = kReadTop / kRdBytes[c];
        rd_addr[c] = (r.u64() % 4 == 0) ? r.u64() % 64 : r.u64() % lines;
      }
      if (rd_have[c]) rv |= 1u << c;
      addr_words[c] = std::uint32_t(rd_addr[c]);
    }
    top->rd_req_valid_i = rv;
    set_wide(top->rd_req_addr_i, addr_words);
    // -- caches' requests
    if (MEM_CACHES) {
      for (unsigned k = 0; k < 3; ++k) {
        if (!c_have[k] && accepted < n && r.u64() % 100 >= gap_pct) {
          c_have[k] = true;
          c_addr[k] = ws[k].next(r);
        }
      }
      top->n_req_valid_i = c_have[0];
      top->n_req_addr_i = std::uint32_t(c_addr[0]);
      top->i_req_valid_i = c_have[1];
      top->i_req_addr_i = std::uint32_t(c_addr[1]);
      top->v_req_valid_i = c_have[2];
      top->v_req_addr_i = std::uint32_t(c_addr[2]);
    }
    // -- writers
    {
      Words32 waddr(kWriters, 0), wdata(kWriters * kBeatWords, 0), wstrb((kWriters * kBeatBytes + 31) / 32, 0);
      unsigned wlen = 0, wreq = 0, wdv = 0;
      for (unsigned w = 0; w < kWriters; ++w) {
        if (!wr_have[w] && writes_started < n_writes && r.u64() % 100 >= 70) {
          wr_have[w] = true;
          ++writes_started;
          WrBurst& b = wr_cmd[w];
          b.len = unsigned(r.u64() % 8);
          const std::uint64_t bytes = std::uint64_t(b.len + 1) * kBeatBytes;
          std::uint64_t off = (r.u64() % (kWriteSpan / kBeatBytes)) * kBeatBytes;
          if ((off & 4095) + bytes > 4096) off = (off & ~4095ull) + 4096 - bytes;  // no 4 KB crossing
          b.addr = kWriteBase[w] + off;
          b.data.assign(b.len + 1, Words32(kBeatWords));
          b.strb.assign(b.len + 1, Words32((kBeatBytes + 31) / 32));
          for (unsigned i = 0; i <= b.len; ++i) {
            for (auto& x : b.data[i]) x = std::uint32_t(r.u64());
            const unsigned kind = unsigned(r.u64() % 4);
            for (unsigned j = 0; j < kBeatBytes; ++j) {
              const bool on = kind != 0 || (r.u64() & 1);  // mostly full beats, some partial
              if (on) b.strb[i][j / 32] |= 1u << (j % 32);
            }
          }
        }
        if (wr_have[w]) {
          wreq |= 1u << w;
          waddr[w] = std::uint32_t(wr_cmd[w].addr);
          wlen |= wr_cmd[w].len << (8 * w);
        }
        // Data of the oldest accepted burst; a beat offered stays until taken.
        if (!wr_data_q[w].empty()) {
          if (!wr_dvalid[w]) wr_dvalid[w] = r.u64() % 100 >= 25;
          if (wr_dvalid[w]) {
            wdv |= 1u << w;
            const WrBurst& b = wr_data_q[w].front();
            put_elem(wdata, w, MEM_DATAW, b.data[wr_beat[w]]);
            for (unsigned j = 0; j < kBeatBytes; ++j) {
              const unsigned bit = w * kBeatBytes + j;
              if ((b.strb[wr_beat[w]][j / 32] >> (j % 32)) & 1) wstrb[bit / 32] |= 1u << (bit % 32);
            }
          }
        }
      }
      top->wr_req_valid_i = wreq;
      set_wide(top->wr_req_addr_i, waddr);
      top->wr_req_len_i = wlen;
      top->wr_data_valid_i = wdv;
      set_wide(top->wr_data_i, wdata);
      set_wide(top->wr_strb_i, wstrb);
    }
    const bool clr = r.u64() % 100 == 0;
    top->error_clr_i = clr;
    // -- slave: ready stalls, R and B
    auto stall = [&]() { return bp_pct && r.u64() % 100 < bp_pct; };
    top->axi_arready_i = !stall();
    top->axi_awready_i = !stall();
    top->axi_wready_i = !stall();
    int r_pick = -1;
    {
      // Exact: the oldest burst only (bursts in AR order); else any ID's burst whose next
      // beat is due (IDs interleave beat by beat).
      std::vector<unsigned> ok;
      int oldest = -1;
      for (unsigned id = 0; id < 16; ++id) {
        if (r_q[id].empty()) continue;
        const RLine& l = r_q[id].front();
        if (oldest < 0 || l.seq < r_q[oldest].front().seq) oldest = int(id);
        if (Bus::beat_time(l.ready, l.ar, latency, l.beats, l.sent) <= now) ok.push_back(id);
      }
      if (exact) ok.assign(std::find(ok.begin(), ok.end(), unsigned(oldest)) != ok.end() ? 1 : 0, unsigned(oldest));
      if (!ok.empty() && !stall()) r_pick = int(ok[r.u64() % ok.size()]);
    }
    if (r_pick >= 0) {
      const RLine& l = r_q[r_pick].front();
      const Words32 d = image(l.addr, l.beats * kBeatBytes);
      top->axi_rvalid_i = 1;
      top->axi_rid_i = unsigned(r_pick);
      set_wide(top->axi_rdata_i, Words32(d.begin() + l.sent * kBeatWords, d.begin() + (l.sent + 1) * kBeatWords));
      top->axi_rlast_i = l.sent + 1 == l.beats;
      top->axi_rresp_i = (l.err && l.sent + 1 == l.beats) ? 2 : 0;
    } else {
      top->axi_rvalid_i = 0;
      top->axi_rid_i = 0;
      top->axi_rlast_i = 0;
      top->axi_rresp_i = 0;
      set_wide(top->axi_rdata_i, Words32(kBeatWords, 0xdeadbeef));
    }
    int b_pick = -1;
    {
      std::vector<unsigned> ok;
      for (unsigned id = 0; id < 16; ++id)
        if (!b_q[id].empty() && b_q[id].front().due <= now) ok.push_back(id);
      if (!ok.empty() && !stall()) {
        b_pick = exact ? int(*std::min_element(ok.begin(), ok.end(), [&](unsigned a, unsigned b) {
                   return b_q[a].front().seq < b_q[b].front().seq;
                 }))
                       : int(ok[r.u64() % ok.size()]);
      }
    }
    top->axi_bvalid_i = b_pick >= 0;
    top->axi_bid_i = b_pick >= 0 ? unsigned(b_pick) : 0;
    top->axi_bresp_i = (b_pick >= 0 && b_q[b_pick].front().err) ? 2 : 0;
    top->eval();

    // ================= outputs of cycle `now` =================
    // -- handshake rules, seen from outside
    const std::uint64_t ar_now[3] = {top->axi_arid_o, top->axi_araddr_o, top->axi_arlen_o};
    const std::uint64_t aw_now[3] = {top->axi_awid_o, top->axi_awaddr_o, top->axi_awlen_o};
    const Words32 w_now = [&] {
      Words32 v = get_wide(top->axi_wdata_o, MEM_DATAW);
      const Words32 s = get_wide(top->axi_wstrb_o, kBeatBytes);
      v.insert(v.end(), s.begin(), s.end());
      v.push_back(top->axi_wlast_o);
      return v;
    }();
    if (ar_wait && (!top->axi_arvalid_o || !std::equal(ar_now, ar_now + 3, ar_prev)))
      fail.protocol_error("ARVALID dropped or AR payload changed before ARREADY");
    if (aw_wait && (!top->axi_awvalid_o || !std::equal(aw_now, aw_now + 3, aw_prev)))
      fail.protocol_error("AWVALID dropped or AW payload changed before AWREADY");
    if (w_wait && (!top->axi_wvalid_o || w_now != w_prev))
      fail.protocol_error("WVALID dropped or W payload changed before WREADY");
    if (!top->axi_rready_o || !top->axi_bready_o) fail.protocol_error("RREADY / BREADY low (documented always high)");
    ar_wait = top->axi_arvalid_o && !top->axi_arready_i;
    aw_wait = top->axi_awvalid_o && !top->axi_awready_i;
    w_wait = top->axi_wvalid_o && !top->axi_wready_i;
    std::copy(ar_now, ar_now + 3, ar_prev);
    std::copy(aw_now, aw_now + 3, aw_prev);
    w_prev = w_now;

    // -- the reference sees this cycle's line reads in the RTL's order: refill reader, then
    //    node, index, vertex (the simulator's order within a cycle)
    const unsigned fire = top->rd_req_fire_o;
    const unsigned rready = top->rd_req_ready_o;
    for (unsigned c = 0; c < raw_readers; ++c) {
      if (!rd_have[c] || !((rready >> c) & 1)) continue;
      if (!((fire >> c) & 1)) fail.protocol_error("reader request ready but not taken");
      const std::uint64_t addr = rd_addr[c] * kRdBytes[c];
      const ArCycle ac = next_ar(now);
      const std::uint64_t a = ac.ref;
      if (ac.rule > now) ++delayed_ars, delay_cycles += ac.rule - now;
      const std::uint64_t ready = ref.bus.read(a, kRdBytes[c]);
      rule_diffs += norule.bus.read(now, kRdBytes[c]) != ready;
      model_diffs += model_dram.read(now, kRdBytes[c]) != ready;
      ref_read_bytes += kRdBytes[c];
      exp_line[c].push_back({addr, a, ready});
      exp_ar.push_back({c, addr, a});
      rd_have[c] = false;
      ++reads_issued;
    }
    if (MEM_CACHES) {
      const unsigned status[3] = {top->n_req_status_o, top->i_req_status_o, top->v_req_status_o};
      const bool rdy[3] = {bool(top->n_req_ready_o), bool(top->i_req_ready_o), bool(top->v_req_ready_o)};
      const unsigned entry[3] = {top->n_req_entry_o, top->i_req_entry_o, top->v_req_entry_o};
      for (unsigned k = 0; k < 3; ++k) {
        if (!c_have[k]) {
          if ((fire >> (k + 1)) & 1) fail.protocol_error(std::string(kReaderName[k + 1]) + ": line read without a request");
          continue;
        }
        ++requests;
        const unsigned c = k + 1, lb = kGeo[k].line_bytes;
        // Reference: the read (if this access misses) at the next AR cycle of the bus.
        const std::uint64_t saved_last = last_ar;
        const bool saved_any = any_ar;
        const ArCycle ac = next_ar(now);
        const std::uint64_t a = ac.ref;
        std::uint64_t bus_ready = 0, unused = 0;
        const sim::Cache::Access acc = ref.access(k, now, c_addr[k], a, &bus_ready);
        const sim::Cache::Access nac = norule.access(k, now, c_addr[k], now, &unused);
        const sim::Cache::Access mac = model[k]->access(now, c_addr[k]);
        if (acc.outcome != sim::Cache::Outcome::kMiss) {  // no read: the AR slot stays free
          last_ar = saved_last;
          any_ar = saved_any;
        } else {
          if (ac.rule > now) ++delayed_ars, delay_cycles += ac.rule - now;
          ref_read_bytes += lb;
          exp_line[c].push_back({(c_addr[k] / lb) * lb, a, bus_ready});  // the port's part: the bus
          exp_ar.push_back({c, (c_addr[k] / lb) * lb, a});
        }
        if (mac.outcome != acc.outcome || (acc.accepted() && mac.ready != acc.ready)) ++model_diffs;
        if (nac.outcome != acc.outcome || (acc.accepted() && nac.ready != acc.ready)) ++rule_diffs;
        const unsigned want = model_status(acc);
        ++st_count[k][status[k] & 7];
        ++op_vec["request"];
        if (status[k] != want || rdy[k] != acc.accepted()) {
          char d[200];
          std::snprintf(d, sizeof d, "cycle %llu %s cache addr 0x%08llx: RTL %s (ready %d), reference %s",
                        (unsigned long long)now, kReaderName[c], (unsigned long long)c_addr[k], kStName[status[k] & 7],
                        int(rdy[k]), kStName[want]);
          mism("request", d);
        }
        const bool rtl_read = (fire >> c) & 1;
        if (rtl_read != (status[k] == kStMiss)) fail.protocol_error("cache line read and miss disagree");
        if (rtl_read) rtl_fill_bytes[k] += lb;
        const std::uint64_t line = c_addr[k] / lb;
        if (rdy[k]) owed[k].expect(status[k], entry[k], {acc.accepted() ? acc.ready : now + kGeo[k].hit_latency, line});
        if (acc.accepted()) ++accepted;
        if (rdy[k] || acc.accepted()) c_have[k] = false;  // else retry next cycle
      }
    }

    // -- AR handshake: the reference's order and (exact) cycle
    if (top->axi_arvalid_o && top->axi_arready_i) {
      const unsigned id = top->axi_arid_o;
      const std::uint64_t addr = top->axi_araddr_o;
      const unsigned beats = top->axi_arlen_o + 1;
      ++op_vec["ar"];
      if (id >= kReaders || beats * kBeatBytes != kRdBytes[id] || top->axi_arsize_o != unsigned(std::countr_zero(kBeatBytes)) ||
          top->axi_arburst_o != 1 || addr % kRdBytes[id]) {
        fail.protocol_error("AR with a wrong ID, length, size, burst or alignment");
      } else if (exp_ar.empty()) {
        fail.protocol_error("AR with no request");
      } else {
        const ExpAr e = exp_ar.front();
        exp_ar.pop_front();
        if (e.id != id || e.addr != addr || (exact && e.cycle != now)) {
          char d[200];
          std::snprintf(d, sizeof d, "cycle %llu: AR id %u addr 0x%08llx, reference id %u addr 0x%08llx cycle %llu",
                        (unsigned long long)now, id, (unsigned long long)addr, e.id, (unsigned long long)e.addr,
                        (unsigned long long)e.cycle);
          mism("ar", d);
        }
        const std::uint64_t ready = slave_bus.dram.read(now, beats * kBeatBytes);
        r_q[id].push_back({id, beats, 0, addr, ready, now, r_seq++, slverr && r.u64() % 500 == 0});
        ++slave_lines;
        slave_read_bytes += beats * kBeatBytes;
      }
    }
    // -- R beat delivered (RREADY is high): the port's reader outputs
    bool resp_err = false;
    {
      const unsigned rvo = top->rd_valid_o, rdo = top->rd_done_o;
      for (unsigned c = 0; c < kReaders; ++c) {
        const bool mine = r_pick == int(c);
        if (bool((rvo >> c) & 1) != mine) fail.protocol_error(std::string("R beat routed wrong: reader ") + kReaderName[c]);
      }
      if (r_pick >= 0) {
        RLine& l = r_q[r_pick].front();
        const unsigned c = unsigned(r_pick);
        const Words32 beat = get_wide(top->rd_data_o, MEM_DATAW);
        rd_acc[c].insert(rd_acc[c].end(), beat.begin(), beat.end());
        const bool last = ++l.sent == l.beats;
        if (bool((rdo >> c) & 1) != last) fail.protocol_error(std::string("rd_done_o not with the last beat: ") + kReaderName[c]);
        if (last) {
          if (l.err) resp_err = true;
          ++op_vec["read"];
          if (exp_line[c].empty()) {
            fail.protocol_error(std::string("line delivered with no request: ") + kReaderName[c]);
          } else {
            const ExpLine e = exp_line[c].front();
            exp_line[c].pop_front();
            ++lines_checked;
            if (rd_acc[c] != image(e.addr, kRdBytes[c])) {
              mism("read", "cycle " + std::to_string(now) + " " + kReaderName[c] + " line 0x" +
                               hex_words({std::uint32_t(e.addr)}) + ": data differs from the image");
            } else if (exact && now + 1 != e.ready) {
              mism("read", "cycle " + std::to_string(now) + " " + kReaderName[c] + " line 0x" +
                               hex_words({std::uint32_t(e.addr)}) + ": usable at " + std::to_string(now + 1) +
                               ", reference " + std::to_string(e.ready) + " (AR cycle " + std::to_string(e.ar_cycle) + ")");
            }
          }
          rd_acc[c].clear();
          r_q[r_pick].pop_front();
        }
      } else if (rdo) {
        fail.protocol_error("rd_done_o without a beat");
      }
    }
    // -- writers: command and data handshakes, reference image
    {
      const unsigned cr = top->wr_req_ready_o, dr = top->wr_data_ready_o;
      for (unsigned w = 0; w < kWriters; ++w) {
        if (wr_have[w] && ((cr >> w) & 1)) {
          wr_data_q[w].push_back(wr_cmd[w]);
          wr_have[w] = false;
          ++wr_cmds[w];
        } else if (!wr_have[w] && ((cr >> w) & 1)) {
          fail.protocol_error("wr_req_ready_o without a request");
        }
        if (wr_dvalid[w] && ((dr >> w) & 1)) {
          const WrBurst& b = wr_data_q[w].front();
          for (unsigned j = 0; j < kBeatBytes; ++j) {
            if (!((b.strb[wr_beat[w]][j / 32] >> (j % 32)) & 1)) continue;
            ref_mem[b.addr + std::uint64_t(wr_beat[w]) * kBeatBytes + j] = std::uint8_t(b.data[wr_beat[w]][j / 4] >> (8 * (j % 4)));
            ++wr_bytes;
          }
          ++wr_beats;
          wr_dvalid[w] = false;
          if (wr_beat[w]++ == b.len) {
            wr_beat[w] = 0;
            wr_data_q[w].pop_front();
          }
        }
      }
    }
    // -- slave: AW, W, commit, B
    if (top->axi_awvalid_o && top->axi_awready_i) {
      const std::uint64_t addr = top->axi_awaddr_o;
      if (top->axi_awid_o >= kWriters || top->axi_awsize_o != unsigned(std::countr_zero(kBeatBytes)) ||
          top->axi_awburst_o != 1 || addr % kBeatBytes || (addr & 4095) + (top->axi_awlen_o + 1ull) * kBeatBytes > 4096)
        fail.protocol_error("AW with a wrong ID, size, burst, alignment or a 4 KB crossing");
      aw_q.push_back({unsigned(top->axi_awid_o), unsigned(top->axi_awlen_o), addr});
      ++slave_aw;
    }
    if (top->axi_wvalid_o && top->axi_wready_i) {
      w_q.push_back({get_wide(top->axi_wdata_o, MEM_DATAW), get_wide(top->axi_wstrb_o, kBeatBytes),
                     bool(top->axi_wlast_o)});
      ++slave_wbeats;
    }
    while (!aw_q.empty() && w_q.size() > aw_q.front().len) {
      const AwRec aw = aw_q.front();
      aw_q.pop_front();
      for (unsigned i = 0; i <= aw.len; ++i) {
        const WBeat& b = w_q.front();
        if (b.last != (i == aw.len)) fail.protocol_error("WLAST not at the end of the AW burst");
        for (unsigned j = 0; j < kBeatBytes; ++j) {
          if (!((b.strb[j / 32] >> (j % 32)) & 1)) continue;
          slave_mem[aw.addr + std::uint64_t(i) * kBeatBytes + j] = std::uint8_t(b.data[j / 4] >> (8 * (j % 4)));
          ++slave_wbytes;
        }
        w_q.pop_front();
      }
      b_q[aw.id].push_back({aw.id, now + latency + (bp_pct ? r.u64() % 8 : 0), b_seq++, slverr && r.u64() % 300 == 0});
    }
    {
      const unsigned wd = top->wr_done_o;
      for (unsigned w = 0; w < kWriters; ++w) {
        if (bool((wd >> w) & 1) != (b_pick == int(w))) fail.protocol_error("wr_done_o does not follow B");
        if ((wd >> w) & 1) ++wr_bdone[w];
      }
      if (b_pick >= 0) {
        if (b_q[b_pick].front().err) resp_err = true;
        b_q[b_pick].pop_front();
        ++op_vec["write"];
      }
    }
    if (resp_err) ++err_events;
    if (clr && exp_err && !resp_err) ++err_clears;
    const bool err_next = resp_err ? true : (clr ? false : exp_err);

    // ================= clock edge =================
    clock_edge(top.get());
    ++now;

    if (bool(top->error_o) != err_next) fail.protocol_error("error_o differs from the sticky error rule");
    exp_err = err_next;

    // -- cache responses of cycle `now` (as verif/cache checks them)
    if (MEM_CACHES) {
      const bool rsp[3] = {bool(top->n_rsp_valid_o), bool(top->i_rsp_valid_o), bool(top->v_rsp_valid_o)};
      const std::uint64_t fv[3] = {top->n_fill_valid_o, top->i_fill_valid_o, top->v_fill_valid_o};
      for (unsigned k = 0; k < 3; ++k) {
        const unsigned lb = kGeo[k].line_bytes, ents = 1u << std::bit_width(2u * kGeo[k].mshrs - 1u);
        Words32 all;  // all fill entries, read at the first fill of the cycle
        bool have_all = false;
        const std::uint64_t checked = owed[k].check(
            now, ents, rsp[k], -1,
            [&] {
              return k == 0 ? get_wide(top->n_rsp_data_o, lb * 8) : k == 1 ? get_wide(top->i_rsp_data_o, lb * 8)
                                                                           : get_wide(top->v_rsp_data_o, lb * 8);
            },
            fv[k],
            [&](unsigned e) {
              if (!have_all) {
                all = k == 0 ? get_wide(top->n_fill_data_o, ents * lb * 8)
                             : k == 1 ? get_wide(top->i_fill_data_o, ents * lb * 8) : get_wide(top->v_fill_data_o, ents * lb * 8);
                have_all = true;
              }
              return Words32(all.begin() + e * lb / 4, all.begin() + (e + 1) * lb / 4);
            },
            report[k]);
        if (checked) {
          fills_checked += checked;
          op_vec["data"] += checked;
        }
      }
    }
  }
  if (now >= limit) fail.protocol_error("run did not finish (port stuck?)");
  // Drain: a few idle cycles, then the port must be idle and the slave empty.
  for (int i = 0; i < 4; ++i) {
    no_inputs(*top);
    top->eval();
    if (top->axi_arvalid_o || top->axi_awvalid_o || top->axi_wvalid_o) fail.protocol_error("AXI valid after the run");
    clock_edge(top.get());
  }
  top->eval();
  if (!top->idle_o) fail.protocol_error("idle_o low after the run");
  top->final();
  for (unsigned id = 0; id < 16; ++id)
    if (!r_q[id].empty() || !b_q[id].empty()) fail.protocol_error("responses left in the slave");
  if (!exp_ar.empty()) fail.protocol_error("requests never sent on AR", exp_ar.size());
  if (!aw_q.empty() || !w_q.empty()) fail.protocol_error("write bursts left incomplete");

  // ---- counts: the RTL's against the model's ----
  CounterTable counters;
  auto count = [&](const std::string& name, std::uint64_t model, std::uint64_t rtl) {
    ++op_vec["counters"];
    counters.add(name, model, rtl, mism);
  };
  count("read_bytes", ref.bus.dram.bytes(), slave_read_bytes);
  count("read_bytes_slave_dram", ref_read_bytes, slave_bus.dram.bytes());
  count("read_lines", reads_issued + (MEM_CACHES ? ref.cache[0]->misses + ref.cache[1]->misses + ref.cache[2]->misses : 0),
        slave_lines);
  std::uint64_t cmds = 0, bdone = 0;
  for (unsigned w = 0; w < kWriters; ++w) cmds += wr_cmds[w], bdone += wr_bdone[w];
  count("write_bursts", cmds, slave_aw);
  count("write_b_responses", cmds, bdone);
  count("write_beats", wr_beats, slave_wbeats);
  count("write_bytes", wr_bytes, slave_wbytes);
  std::uint64_t mem_diff = 0;
  if (ref_mem.size() != slave_mem.size()) ++mem_diff;
  for (const auto& [a, v] : ref_mem) {
    auto it = slave_mem.find(a);
    if (it == slave_mem.end() || it->second != v) ++mem_diff;
  }
  count("written_image_differences", 0, mem_diff);
  count("written_bytes_distinct", ref_mem.size(), slave_mem.size());
  if (MEM_CACHES) {
    for (unsigned k = 0; k < 3; ++k) {
      const std::string p = std::string(kReaderName[k + 1]) + ".";
      cache_counters(p, *ref.cache[k], st_count[k], rtl_fill_bytes[k], count);
      count(p + "mem_busy", 0, st_count[k][kStMemBusy]);
    }
  }
  if (slverr && err_events == 0) fail.protocol_error("--slverr run without an error response");

  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool pass = fail.mismatches == 0;
  std::uint64_t total_lines = slave_lines;
  std::printf("mem_cosim: %s: %llu lines read (%llu checked), %llu ARs delayed by the one-AR rule (%llu cycles), %s differing without the rule: %llu, under the simulator's timing: %llu; %llu write bursts (%llu bytes), %llu error responses, %llu cycles: %llu mismatches, %.1f s: %s\n",
              mode.c_str(), (unsigned long long)total_lines, (unsigned long long)lines_checked,
              (unsigned long long)delayed_ars, (unsigned long long)delay_cycles, MEM_CACHES ? "accesses" : "lines",
              (unsigned long long)rule_diffs, (unsigned long long)model_diffs,
              (unsigned long long)cmds, (unsigned long long)wr_bytes, (unsigned long long)err_events,
              (unsigned long long)now, (unsigned long long)fail.mismatches, secs, pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject o, params, opts, ops;
    params.u64("Caches", MEM_CACHES).u64("DataWidth", MEM_DATAW).u64("QueueDepth", MEM_QDEPTH)
        .u64("RefillBytes", MEM_REFILL).u64("NodeLine", kRdBytes[1]).u64("IndexLine", kRdBytes[2])
        .u64("VertexLine", kRdBytes[3]);
    opts.u64("random", n).u64("dram_latency", latency).u64("dram_cap_millibytes", cap).u64("gap_pct", gap_pct)
        .u64("backpressure_pct", bp_pct).u64("span_lines", span_lines).boolean("slverr", slverr)
        .boolean("writes", writes).boolean("bug", bug);
    std::uint64_t vectors = 0;
    for (const auto& [k, v] : op_vec) {
      ops.obj(k, op_result(v, op_mm[k]));
      vectors += v;
    }
    for (const auto& [k, v] : op_mm)
      if (!op_vec.count(k)) ops.obj(k, op_result(0, v));
    o.str("schema", kSchema).str("harness", "mem_cosim").str("top", "trisect_mem_cosim_top")
        .raw("argv", argv_json(argc, argv)).u64("seed", seed).u64("xrand", xrand).str("mode", mode)
        .obj("parameters", params).obj("options", opts).obj("ops", ops)
        .u64("protocol_errors", fail.protocol_errors).u64("vectors", vectors).u64("mismatches", fail.mismatches);
    fail.first.to_json(o);
    o.obj("counters", counters.json).u64("lines", total_lines).u64("lines_checked", lines_checked)
        .u64("requests", MEM_CACHES ? requests : reads_issued).u64("accesses", accepted)
        .u64("fills_checked", fills_checked).u64("write_bursts", cmds).u64("delayed_ars", delayed_ars)
        .u64("delay_cycles", delay_cycles).u64("ar_rule_differences", rule_diffs)
        .u64("model_timing_differences", model_diffs)
        .u64("error_responses", err_events).u64("error_clears", err_clears)
        .u64("cycles", now).num("seconds", secs).boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  return pass ? 0 : 1;
}
