// trisect_stack co-simulation (docs/storage.md "Traversal stack"): the stack in front of
// trisect_mem_port (verif/stack/trisect_stack_cosim_top.sv), a C++ AXI4 slave behind it with
// random read latency, random B latency and (--backpressure P) random AR/AW/W ready stalls and
// R/B gaps. Random requests (push / pop / clear from a scheduler-like driver: a thread waits
// for its pop's response, now and then it does not, and the request waits; stacks grow and
// shrink so that they spill, refill and overflow) with random gaps and random tags.
//
// Checks, every cycle: every output of the stack (request ready, response, the reader and
// writer client requests, spill beats and strobes, error, idle) against the cycle reference
// cpp/sim/stack_ref.hpp fed with the inputs the stack saw (the requests and the memory
// port's client-side outputs). Every pop's result against a plain per-thread LIFO (golden),
// the sticky overflow error against the golden rule. Memory: writes become visible at their B
// (so a refill read ahead of a spill's B reads stale bytes), an AR that overlaps a write not yet
// acknowledged is a hazard error; at the end every spilled level's bytes in memory equal the
// golden entry, and no byte outside an entry's used bytes was ever written. --resets K: K
// resets in the middle of the run (stack, port and slave). --bug: the reference issues a
// refill without waiting for the thread's spill acknowledgements (must fail).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "Vtrisect_stack_cosim_top.h"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "sim/stack_ref.hpp"
#include "verilated.h"
#include "wide.hpp"

#ifndef STACK_THREADS
#define STACK_THREADS 8
#endif
#ifndef STACK_P
#define STACK_P 4
#endif
#ifndef STACK_ONCHIP
#define STACK_ONCHIP 4
#endif
#ifndef STACK_DEPTH
#define STACK_DEPTH 64
#endif
#ifndef STACK_DATAW
#define STACK_DATAW 256
#endif
#ifndef STACK_SQ
#define STACK_SQ 2
#endif
#ifndef STACK_SO
#define STACK_SO 8
#endif
#ifndef STACK_RO
#define STACK_RO 4
#endif

using namespace trisect;
using namespace trisect::verif;
namespace sr = trisect::verif::stack;

namespace {
constexpr unsigned kTagBits = 4;

std::uint8_t image_byte(std::uint64_t a) {  // memory never written: a hash of the address
  fp::SplitMix64 h{a * 0x9E3779B97F4A7C15ull + 12345};
  return std::uint8_t(h.next());
}

struct ReadBurst {
  std::uint64_t addr, due;
  unsigned beats, sent = 0;
};
struct WriteBurst {
  std::uint64_t addr;
  unsigned len, got = 0;
  std::vector<std::pair<std::uint64_t, std::uint8_t>> bytes;  // strobed bytes
  std::uint64_t due = 0;
};
struct WBeat {
  std::vector<std::uint8_t> data;
  std::vector<std::uint32_t> strb;
  bool last;
};
struct Expect {
  unsigned tag;
  bool empty;
  sr::Bytes entry;
};
}  // namespace

int main(int argc, char** argv) {
  std::uint64_t gap_pct = 30, bp_pct = 0, lat_min = 4, lat_max = 30, b_min = 2, b_max = 40, resets = 0;
  bool bug = false;
  std::uint64_t trace_from = 0;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--gap-pct")) gap_pct = a.u64();
    else if (a.is("--backpressure")) bp_pct = a.u64();
    else if (a.is("--lat-min")) lat_min = a.u64();
    else if (a.is("--lat-max")) lat_max = a.u64();
    else if (a.is("--b-min")) b_min = a.u64();
    else if (a.is("--b-max")) b_max = a.u64();
    else if (a.is("--resets")) resets = a.u64();
    else if (a.is("--bug")) bug = true;
    else if (a.is("--trace")) trace_from = a.u64();  // print 40 cycles from this one
    else return false;
    return true;
  });
  if (gap_pct > 95 || bp_pct > 90 || lat_min < 1 || lat_max < lat_min || b_max < b_min || b_min < 1) {
    std::fprintf(stderr, "stack_cosim: --gap-pct <= 95, --backpressure <= 90, 1 <= --lat-min <= --lat-max, 1 <= --b-min <= --b-max\n");
    return 2;
  }
  sr::Geometry g;
  g.threads = STACK_THREADS;
  g.p = STACK_P;
  g.on_chip = STACK_ONCHIP;
  g.depth = STACK_DEPTH;
  g.data_width = STACK_DATAW;
  g.tag_bits = kTagBits;
  g.spill_queue = STACK_SQ;
  g.spills_out = STACK_SO;
  g.refills_out = STACK_RO;
  try {
    g.check();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const std::uint64_t seed = args.seed, n = args.random;
  const unsigned bb = g.beat_bytes(), eb = g.entry_bytes(), ub = g.used_bytes(), ebits = g.entry_bits();
  const unsigned rb = g.refill_bytes();
  const bool hazard_exact = g.depth % g.refill_entries() == 0;  // a refill block inside its thread's region
  std::printf("stack_cosim: Threads %u P %u OnChip %u Depth %u DataWidth %u: entry %u bits, %u B used, %u B in memory, refill %u entries = %u B (%u beats), spill %u beat(s); gap %llu%% backpressure %llu%% read latency %llu..%llu B latency %llu..%llu resets %llu; seed %llu, %llu requests%s\n",
              g.threads, g.p, g.on_chip, g.depth, g.data_width, ebits, ub, eb, g.refill_entries(), rb, g.refill_beats(),
              g.spill_beats(), (unsigned long long)gap_pct, (unsigned long long)bp_pct, (unsigned long long)lat_min,
              (unsigned long long)lat_max, (unsigned long long)b_min, (unsigned long long)b_max,
              (unsigned long long)resets, (unsigned long long)seed, (unsigned long long)n, bug ? " (model bug injected)" : "");
  const auto t0 = std::chrono::steady_clock::now();

  const std::uint64_t xrand = seed * 29 + 5;
  const auto sim = make_top<Vtrisect_stack_cosim_top>(argc, argv, xrand);
  const auto& top = sim.top;
  Rand r{fp::SplitMix64(seed)};
  Failures fail;
  std::map<std::string, std::uint64_t> op_vec, op_mm;
  const std::string replay = replay_command(argv[0], args) + " --gap-pct " + std::to_string(gap_pct) +
                             " --backpressure " + std::to_string(bp_pct) + " --lat-min " + std::to_string(lat_min) +
                             " --lat-max " + std::to_string(lat_max) + " --b-min " + std::to_string(b_min) +
                             " --b-max " + std::to_string(b_max) + " --resets " + std::to_string(resets) +
                             (bug ? " --bug" : "");
  auto mism = [&](const std::string& op, const std::string& d) {
    ++op_mm[op];
    fail.mismatch(op, d, replay);
  };

  // The stack's region: aligned to the refill burst and to 4 KB, somewhere in the lower 2 GB.
  const std::uint64_t region = std::uint64_t(g.threads) * g.depth * eb;
  const std::uint64_t align = std::max<std::uint64_t>(rb, 4096);
  const std::uint64_t base = ((r.u64() % 0x40000000ull) / align) * align + 0x10000000ull;

  sr::StackRef ref(g);
  ref.bug_ignore_hazard = bug;
  // golden: per-thread LIFO, the sticky error, the responses each thread is owed
  std::vector<std::vector<sr::Bytes>> gold(g.threads);
  std::vector<std::deque<Expect>> owed(g.threads);
  bool gold_err = false;
  // the slave
  std::deque<ReadBurst> rq;
  std::deque<WriteBurst> aw_q;   // AW taken, beats still coming
  std::deque<WriteBurst> b_q;    // complete, B not yet sent
  std::deque<WBeat> w_q;         // W beats not yet matched with their AW
  std::unordered_map<std::uint64_t, std::uint8_t> mem;
  std::unordered_set<std::uint64_t> written;
  // the driver
  bool have = false;
  unsigned h_op = 0, h_tid = 0, h_tag = 0;
  sr::Bytes h_entry;
  std::vector<int> grow(g.threads, 1);
  // counts
  std::uint64_t accepted = 0, responses = 0, spills = 0, refills = 0, overflows = 0, empties = 0, clears = 0;
  std::uint64_t refused = 0, busy_tries = 0, hazard_overlaps = 0, resets_done = 0, cycles_compared = 0;
  std::uint64_t max_depth_seen = 0, mem_checked = 0;
  std::vector<std::uint64_t> reset_at;
  for (std::uint64_t k = 1; k <= resets; ++k) reset_at.push_back(n * k / (resets + 1));
  std::size_t next_reset = 0;

  auto read_mem = [&](std::uint64_t a) {
    auto it = mem.find(a);
    return it == mem.end() ? image_byte(a) : it->second;
  };
  auto idle_inputs = [&]() {
    top->req_valid_i = 0;
    top->error_clr_i = 0;
    top->axi_rvalid_i = 0;
    top->axi_bvalid_i = 0;
    top->axi_arready_i = 1;
    top->axi_awready_i = 1;
    top->axi_wready_i = 1;
    top->stack_base_i = std::uint32_t(base);
  };
  auto do_reset = [&](int cycles) {
    idle_inputs();
    reset_and_start(top.get(), cycles);
    ref.reset();
    for (auto& s : gold) s.clear();
    for (auto& o : owed) o.clear();
    gold_err = false;
    rq.clear();
    aw_q.clear();
    b_q.clear();
    w_q.clear();
    have = false;
  };
  do_reset(4);

  auto stall = [&]() { return bp_pct && r.u64() % 100 < bp_pct; };
  auto entry_str = [&](const sr::Bytes& b) { return hex_words(sr::bytes_to_words(b, ebits)); };
  auto mask_entry = [&](sr::Bytes b) {
    b.resize(ub, 0);
    if (ebits % 8) b[ebits / 8] &= std::uint8_t((1u << (ebits % 8)) - 1);
    return b;
  };

  std::uint64_t now = 0;
  const std::uint64_t limit = n * 200 + 100000;
  auto outstanding = [&]() {
    bool b = !rq.empty() || !aw_q.empty() || !b_q.empty() || !w_q.empty();
    for (const auto& o : owed) b |= !o.empty();
    return b;
  };
  unsigned drain_idle = 0;
  while ((accepted < n || outstanding() || drain_idle < 4) && now < limit) {
    if (next_reset < reset_at.size() && accepted >= reset_at[next_reset]) {
      ++next_reset;
      ++resets_done;
      do_reset(3);
      continue;
    }
    // ================= inputs of cycle `now` =================
    if (!have && accepted < n && r.u64() % 100 >= gap_pct) {
      // A thread with no response owed (the scheduler's rule); now and then any thread.
      std::vector<unsigned> free_t;
      for (unsigned t = 0; t < g.threads; ++t)
        if (owed[t].empty()) free_t.push_back(t);
      const bool any = r.u64() % 100 < 2;
      if (any || !free_t.empty()) {
        have = true;
        h_tid = any ? unsigned(r.u64() % g.threads) : free_t[r.u64() % free_t.size()];
        if (!owed[h_tid].empty()) ++busy_tries;
        h_tag = unsigned(r.u64() % (1u << kTagBits));
        const std::size_t sz = gold[h_tid].size();
        if (r.u64() % 64 == 0) grow[h_tid] ^= 1;
        const unsigned x = unsigned(r.u64() % 1000);
        if (x < 3) h_op = sr::kClear;
        else if (sz >= g.depth && x % 8 != 0) h_op = sr::kPop;  // a full stack overflows now and then
        else if (x < 3 + (grow[h_tid] ? 750 : 300) || (sz == 0 && x % 4 != 0)) h_op = sr::kPush;
        else h_op = sr::kPop;
        h_entry.assign(ub, 0);
        for (auto& b : h_entry) b = std::uint8_t(r.u64());
        h_entry = mask_entry(h_entry);
      }
    }
    top->req_valid_i = have;
    top->req_op_i = h_op;
    top->req_tid_i = h_tid;
    top->req_tag_i = h_tag;
    const sr::Words entry_w = sr::bytes_to_words(have ? h_entry : sr::Bytes(ub, 0), ebits);
    set_wide(top->req_entry_i, entry_w);
    const bool clr = r.u64() % 400 == 0;
    top->error_clr_i = clr;
    top->stack_base_i = std::uint32_t(base);
    top->axi_arready_i = !stall();
    top->axi_awready_i = !stall();
    top->axi_wready_i = !stall();
    const bool r_beat = !rq.empty() && rq.front().due <= now && !stall();
    if (r_beat) {
      const ReadBurst& rd = rq.front();
      sr::Bytes beat(bb);
      for (unsigned j = 0; j < bb; ++j) beat[j] = read_mem(rd.addr + std::uint64_t(rd.sent) * bb + j);
      top->axi_rvalid_i = 1;
      top->axi_rid_i = 0;
      set_wide(top->axi_rdata_i, sr::bytes_to_words(beat, g.data_width));
      top->axi_rlast_i = rd.sent + 1 == rd.beats;
      top->axi_rresp_i = 0;
    } else {
      top->axi_rvalid_i = 0;
      top->axi_rlast_i = 0;
      set_wide(top->axi_rdata_i, sr::Words(g.data_width / 32, 0xdeadbeef));
    }
    const bool b_send = !b_q.empty() && b_q.front().due <= now && !stall();
    top->axi_bvalid_i = b_send;
    top->axi_bid_i = 0;
    top->axi_bresp_i = 0;
    top->eval();

    // ================= outputs of cycle `now` =================
    sr::In in;
    in.req_valid = have;
    in.op = h_op;
    in.tid = h_tid;
    in.tag = h_tag;
    in.entry = entry_w;
    in.rd_req_ready = top->c_rd_req_ready_o;
    in.rd_valid = top->c_rd_valid_o;
    in.rd_done = top->c_rd_done_o;
    in.rd_data = get_wide(top->c_rd_data_o, g.data_width);
    in.wr_req_ready = top->c_wr_req_ready_o;
    in.wr_data_ready = top->c_wr_data_ready_o;
    in.wr_done = top->c_wr_done_o;
    in.error_clr = clr;
    in.base = base;
    const sr::Out mo = ref.outputs(in);
    if (trace_from && now >= trace_from && now < trace_from + 40)
      std::printf("t%llu req v%d op%u tid%u rdy%d/%d | rsp v%d/%d tid%u | rdreq v%d/%d rdy%d | beat%d done%d | wreq v%d/%d rdy%d wd v%d rdy%d wdone%d\n",
                  (unsigned long long)now, int(have), h_op, h_tid, int(top->req_ready_o), int(mo.req_ready), int(top->rsp_valid_o),
                  int(mo.rsp_valid), unsigned(top->rsp_tid_o), int(top->c_rd_req_valid_o), int(mo.rd_req_valid), int(in.rd_req_ready),
                  int(in.rd_valid), int(in.rd_done), int(top->c_wr_req_valid_o), int(mo.wr_req_valid), int(in.wr_req_ready),
                  int(top->c_wr_data_valid_o), int(in.wr_data_ready), int(in.wr_done));
    ++cycles_compared;
    ++op_vec["cycle"];
    {
      const sr::Words rsp_entry = get_wide(top->rsp_entry_o, ebits);
      const sr::Words wdata = get_wide(top->c_wr_data_o, g.data_width);
      const sr::Words wstrb = get_wide(top->c_wr_strb_o, bb);
      std::string d;
      auto cmp = [&](const char* what, std::uint64_t rtl, std::uint64_t model) {
        if (rtl != model) d += std::string(" ") + what + " RTL " + std::to_string(rtl) + " ref " + std::to_string(model) + ";";
      };
      cmp("req_ready", top->req_ready_o, mo.req_ready);
      cmp("rsp_valid", top->rsp_valid_o, mo.rsp_valid);
      cmp("rsp_tid", top->rsp_tid_o, mo.rsp_tid);
      cmp("rsp_tag", top->rsp_tag_o, mo.rsp_tag);
      cmp("rsp_empty", top->rsp_empty_o, mo.rsp_empty);
      if (rsp_entry != mo.rsp_entry) d += " rsp_entry RTL " + hex_words(rsp_entry) + " ref " + hex_words(mo.rsp_entry) + ";";
      cmp("rd_req_valid", top->c_rd_req_valid_o, mo.rd_req_valid);
      cmp("rd_req_addr", top->c_rd_req_addr_o, mo.rd_req_addr);
      cmp("wr_req_valid", top->c_wr_req_valid_o, mo.wr_req_valid);
      cmp("wr_req_addr", top->c_wr_req_addr_o, mo.wr_req_addr);
      cmp("wr_req_len", top->c_wr_req_len_o, mo.wr_req_len);
      cmp("wr_data_valid", top->c_wr_data_valid_o, mo.wr_data_valid);
      if (wdata != mo.wr_data) d += " wr_data RTL " + hex_words(wdata) + " ref " + hex_words(mo.wr_data) + ";";
      if (wstrb != mo.wr_strb) d += " wr_strb RTL " + hex_words(wstrb) + " ref " + hex_words(mo.wr_strb) + ";";
      cmp("error", top->error_o, mo.error);
      cmp("idle", top->idle_o, mo.idle);
      if (!d.empty()) mism("cycle", "cycle " + std::to_string(now) + ":" + d);
    }
    if (top->port_error_o) fail.protocol_error("memory port error_o set");

    // -- the request: golden
    bool ovf_now = false;
    if (have && top->req_ready_o) {
      ++accepted;
      ++op_vec["request"];
      auto& s = gold[h_tid];
      switch (h_op) {
        case sr::kPush:
          if (s.size() == g.depth) {
            ovf_now = true;
            ++overflows;
          } else {
            s.push_back(h_entry);
            max_depth_seen = std::max<std::uint64_t>(max_depth_seen, s.size());
          }
          break;
        case sr::kPop:
          if (s.empty()) {
            owed[h_tid].push_back({h_tag, true, {}});
            ++empties;
          } else {
            owed[h_tid].push_back({h_tag, false, s.back()});
            s.pop_back();
          }
          break;
        default:
          s.clear();
          ++clears;
          break;
      }
      have = false;
    } else if (have) {
      ++refused;
    }
    // -- responses: golden
    if (top->rsp_valid_o) {
      ++responses;
      ++op_vec["response"];
      const unsigned t = top->rsp_tid_o;
      if (t >= g.threads || owed[t].empty()) {
        fail.protocol_error("response of thread " + std::to_string(t) + " that is owed none");
      } else {
        const Expect e = owed[t].front();
        owed[t].pop_front();
        const sr::Bytes got = sr::words_to_bytes(get_wide(top->rsp_entry_o, ebits), ub);
        if (top->rsp_tag_o != e.tag || bool(top->rsp_empty_o) != e.empty || (!e.empty && got != mask_entry(e.entry)))
          mism("response", "cycle " + std::to_string(now) + " thread " + std::to_string(t) + ": RTL tag " +
                               std::to_string(top->rsp_tag_o) + (top->rsp_empty_o ? " empty" : " entry " + entry_str(got)) +
                               ", golden tag " + std::to_string(e.tag) + (e.empty ? " empty" : " entry " + entry_str(e.entry)));
      }
    }
    // -- the slave
    if (top->axi_arvalid_o && top->axi_arready_i) {
      const std::uint64_t a = top->axi_araddr_o;
      const unsigned beats = top->axi_arlen_o + 1u;
      if (top->axi_arid_o != 0 || beats * bb != rb || a % rb) fail.protocol_error("AR not a refill burst");
      if (a < base || a + rb > base + region + (hazard_exact ? 0 : rb)) fail.protocol_error("refill outside the stack region");
      // Hazard: no write to these bytes may be unacknowledged.
      auto overlaps = [&](const WriteBurst& w) {
        return w.addr < a + rb && a < w.addr + std::uint64_t(w.len + 1) * bb;
      };
      unsigned ov = 0;
      for (const auto& w : aw_q) ov += overlaps(w);
      for (const auto& w : b_q) ov += overlaps(w);
      if (ov && hazard_exact) {
        ++hazard_overlaps;
        fail.protocol_error("cycle " + std::to_string(now) + ": refill read of 0x" + hex_words({std::uint32_t(a)}) +
                            " before the B of a spill write to it");
      }
      // The thread's levels in this block are all spilled (its on-chip part was empty): memory
      // holds the golden entries below its top, and the popped top (the response owed).
      if (hazard_exact && a >= base && a < base + region) {
        const unsigned t = unsigned((a - base) / eb / g.depth), k0 = unsigned((a - base) / eb % g.depth);
        for (unsigned k = k0; k < k0 + g.refill_entries() && k <= gold[t].size(); ++k) {
          const sr::Bytes* want = k < gold[t].size() ? &gold[t][k] : (owed[t].empty() ? nullptr : &owed[t].back().entry);
          if (!want) break;
          sr::Bytes m(ub);
          for (unsigned j = 0; j < ub; ++j) m[j] = read_mem(g.entry_addr(base, t, k) + j);
          ++mem_checked;
          ++op_vec["memory"];
          if (mask_entry(m) != mask_entry(*want))
            mism("memory", "cycle " + std::to_string(now) + " refill of thread " + std::to_string(t) + " level " +
                               std::to_string(k) + ": memory " + entry_str(m) + ", golden " + entry_str(*want));
        }
      }
      rq.push_back({a, now + lat_min + r.u64() % (lat_max - lat_min + 1), beats});
      ++refills;
      ++op_vec["refill"];
    }
    if (r_beat) {
      if (++rq.front().sent == rq.front().beats) rq.pop_front();
    }
    if (top->axi_awvalid_o && top->axi_awready_i) {
      const std::uint64_t a = top->axi_awaddr_o;
      if (top->axi_awid_o != 0 || top->axi_awlen_o + 1u != g.spill_beats() || a % bb)
        fail.protocol_error("AW not a spill burst");
      aw_q.push_back({a, unsigned(top->axi_awlen_o), 0, {}, 0});
    }
    // W beats may come before their AW (the port takes them once it has the command).
    if (top->axi_wvalid_o && top->axi_wready_i)
      w_q.push_back({sr::words_to_bytes(get_wide(top->axi_wdata_o, g.data_width), bb),
                     get_wide(top->axi_wstrb_o, bb), bool(top->axi_wlast_o)});
    while (!aw_q.empty() && w_q.size() > aw_q.front().len) {
      WriteBurst w = aw_q.front();
      aw_q.pop_front();
      for (unsigned i = 0; i <= w.len; ++i) {
        const WBeat& b = w_q.front();
        for (unsigned j = 0; j < bb; ++j)
          if ((b.strb[j / 32] >> (j % 32)) & 1) w.bytes.push_back({w.addr + std::uint64_t(i) * bb + j, b.data[j]});
        if (b.last != (i == w.len)) fail.protocol_error("WLAST not on the spill's last beat");
        w_q.pop_front();
      }
      w.due = now + b_min + r.u64() % (b_max - b_min + 1);
      b_q.push_back(w);
    }
    if (b_send) {
      // The write becomes visible with its B.
      for (const auto& [a, v] : b_q.front().bytes) {
        mem[a] = v;
        written.insert(a);
      }
      b_q.pop_front();
      ++spills;
      ++op_vec["spill"];
    }
    // sticky overflow error: set by an overflowing push, cleared by error_clr_i (set wins)
    gold_err = ovf_now ? true : (clr ? false : gold_err);

    // ================= clock edge =================
    try {
      ref.clock(in);
    } catch (const std::exception& e) {
      fail.protocol_error(std::string("reference: ") + e.what());
      break;
    }
    clock_edge(top.get());
    ++now;
    if (bool(top->error_o) != gold_err) mism("error", "cycle " + std::to_string(now) + ": error_o differs from the golden sticky rule");
    ++op_vec["error"];
    if (accepted >= n && !outstanding() && !have) ++drain_idle;
    else drain_idle = 0;
  }
  if (now >= limit) fail.protocol_error("run did not finish (stack or port stuck?)");

  // Drain checks: both blocks idle, nothing left in the slave.
  idle_inputs();
  top->eval();
  if (!top->idle_o || !top->port_idle_o) fail.protocol_error("stack or port not idle after the run");
  top->final();

  // Memory: every spilled level equals the golden entry; only used bytes ever written.
  std::uint64_t stray = 0;
  for (unsigned t = 0; t < g.threads; ++t) {
    if (ref.sp(t) != gold[t].size()) {
      mism("memory", "thread " + std::to_string(t) + ": reference depth " + std::to_string(ref.sp(t)) + ", golden " +
                         std::to_string(gold[t].size()));
      continue;
    }
    const unsigned spilled = ref.sp(t) - ref.on_chip(t);
    for (unsigned k = 0; k < spilled; ++k) {
      sr::Bytes m(ub);
      const std::uint64_t a = g.entry_addr(base, t, k);
      for (unsigned j = 0; j < ub; ++j) m[j] = read_mem(a + j);
      ++mem_checked;
      ++op_vec["memory"];
      if (mask_entry(m) != mask_entry(gold[t][k]))
        mism("memory", "thread " + std::to_string(t) + " level " + std::to_string(k) + ": memory " + entry_str(m) +
                           ", golden " + entry_str(gold[t][k]));
    }
  }
  for (const std::uint64_t a : written) {
    if (a < base || a >= base + region || (a - base) % eb >= ub) ++stray;
  }
  if (stray) fail.protocol_error(std::to_string(stray) + " bytes written outside the entries' used bytes");

  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool pass = fail.mismatches == 0;
  std::printf("stack_cosim: %llu requests (%llu refused cycles, %llu to busy threads), %llu responses (%llu empty), %llu spills, %llu refills, %llu overflows, %llu clears, %llu resets, deepest %llu; %llu memory entries checked; %llu cycles compared: %llu mismatches, %.1f s: %s\n",
              (unsigned long long)accepted, (unsigned long long)refused, (unsigned long long)busy_tries,
              (unsigned long long)responses, (unsigned long long)empties, (unsigned long long)spills,
              (unsigned long long)refills, (unsigned long long)overflows, (unsigned long long)clears,
              (unsigned long long)resets_done, (unsigned long long)max_depth_seen, (unsigned long long)mem_checked,
              (unsigned long long)cycles_compared, (unsigned long long)fail.mismatches, secs, pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject params, opts, ops;
    params.u64("Threads", g.threads).u64("P", g.p).u64("OnChip", g.on_chip).u64("Depth", g.depth)
        .u64("DataWidth", g.data_width).u64("TagBits", kTagBits).u64("SpillQueue", g.spill_queue)
        .u64("SpillsOut", g.spills_out).u64("RefillsOut", g.refills_out).u64("EntryBytes", eb)
        .u64("RefillBytes", rb);
    opts.u64("random", n).u64("gap_pct", gap_pct).u64("backpressure_pct", bp_pct).u64("lat_min", lat_min)
        .u64("lat_max", lat_max).u64("b_min", b_min).u64("b_max", b_max).u64("resets", resets).boolean("bug", bug);
    std::uint64_t vectors = 0;
    for (const auto& [k, v] : op_vec) {
      ops.obj(k, op_result(v, op_mm[k]));
      if (k != "cycle" && k != "error") vectors += v;  // per-cycle checks are counted as cycles
    }
    for (const auto& [k, v] : op_mm)
      if (!op_vec.count(k)) ops.obj(k, op_result(0, v));
    JsonObject o = result_head("stack_cosim", "trisect_stack_cosim_top", argc, argv, seed, xrand, params, opts, ops);
    result_failures(o, fail, vectors);
    o.u64("requests", accepted).u64("responses", responses).u64("empty_pops", empties).u64("spills", spills)
        .u64("refills", refills).u64("overflows", overflows).u64("clears", clears).u64("resets", resets_done)
        .u64("refused_cycles", refused).u64("busy_requests", busy_tries).u64("hazard_overlaps", hazard_overlaps)
        .u64("deepest", max_depth_seen).u64("memory_checked", mem_checked).u64("cycles", now)
        .num("seconds", secs).boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  return pass ? 0 : 1;
}
