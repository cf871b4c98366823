// trisect_result_wr co-simulation (docs/memory.md "Result writer"): the result writer as
// writer 1 of trisect_mem_port (verif/result/trisect_result_cosim_top.sv), behind it a C++
// AXI4 slave with a byte-addressed memory (random AW / W ready stalls and B delays with
// --backpressure), against the cycle models of cpp/sim/result_ref.hpp.
//
// Stimulus: frames of random size (odd widths included) at random 16-byte aligned bases,
// each record a random hit or a miss (t = +inf, prim = 0xffffffff), offered in the order rays
// finish: random pixel order, or packets of 1x1, 2x2, 4x4 rays in 8x8 tiles (the simulator's
// make_packets order) of which 1 to 16 are in flight and finish in random order, a packet's
// rays one after the other; random gaps between records (--gap-pct). Every sixth frame
// starts at a misaligned base (error_o, no write, records dropped); some are disrupted in the
// middle by a reset of the RTL and the slave's queues, or by clear_i, and then restarted
// with the same records in a new order.
//
// Checks, every cycle: every output of the writer (rec_ready, the client command and data
// with strobes, busy / done / error / idle, the four counters and their increments) against
// WriterRef fed with the port's ready and done signals (exact under any backpressure);
// without backpressure and spills, rec_ready_o, wr_done and done_o against ResultPath (the
// writer behind the port model and a memory answering B `latency` cycles after the W
// beat), i.e. the timing the simulator must follow; the port's error_o against the sticky
// rule (SLVERR with --slverr); AW / W valid held and payload stable; single-beat aligned
// bursts. At each frame's done_o: the memory image byte for byte (the records at
// base + 16 * pixel, every other byte untouched), bytes written by the slave (each record
// once), the counters against the frame.
//
// --bug: ResultPath with one cycle more of B latency (must fail the timing comparison).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "Vtrisect_result_cosim_top.h"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "sim/result_ref.hpp"
#include "sim/config.hpp"
#include "verilated.h"
#include "wide.hpp"

#ifndef RES_DATAW
#define RES_DATAW 256
#endif
#ifndef RES_MAXB
#define RES_MAXB 8
#endif
#ifndef RES_QDEPTH
#define RES_QDEPTH 4
#endif

using namespace trisect;
using namespace trisect::verif;

namespace {
constexpr unsigned kBeatBytes = RES_DATAW / 8, kBeatWords = RES_DATAW / 32, kStrbWords = (kBeatBytes + 31) / 32;
constexpr unsigned kPixelBits = 28;
constexpr std::uint64_t kArena = 0x40000000ull;   // result frames inside [kArena, + arena bytes)
constexpr std::uint64_t kSpill = 0x10000000ull;   // writer 0 below (not checked)
constexpr std::uint64_t kSpillSpan = 1 << 16;
constexpr unsigned kInfBits = 0x7f800000u;

std::uint8_t background(std::uint64_t a) {
  std::uint64_t x = a * 0x9E3779B97F4A7C15ull;
  x ^= x >> 29;
  return std::uint8_t(x >> 24);
}

struct AwRec {
  unsigned id, len;
  std::uint64_t addr;
};
struct WBeat {
  Words32 data, strb;
  bool last;
};
struct BRsp {
  std::uint64_t due, seq;
  bool err;
};
struct SpBurst {
  std::uint64_t addr;
  unsigned len, sent = 0;
};

// The order in which a frame's rays finish: packets of pw x pw rays in tile x tile blocks
// (scanline inside), `threads` packets in flight, the next to finish chosen at random.
std::vector<std::uint32_t> packet_order(unsigned w, unsigned h, unsigned pw, unsigned tile, unsigned threads, Rand& r) {
  std::vector<std::vector<std::uint32_t>> packets;
  for (unsigned ty = 0; ty < h; ty += tile)
    for (unsigned tx = 0; tx < w; tx += tile)
      for (unsigned py = ty; py < std::min(ty + tile, h); py += pw)
        for (unsigned px = tx; px < std::min(tx + tile, w); px += pw) {
          std::vector<std::uint32_t> p;
          for (unsigned y = py; y < std::min(py + pw, h); ++y)
            for (unsigned x = px; x < std::min(px + pw, w); ++x) p.push_back(y * w + x);
          packets.push_back(p);
        }
  std::vector<std::uint32_t> out;
  std::vector<std::size_t> fly;
  std::size_t next = 0;
  while (next < packets.size() || !fly.empty()) {
    while (fly.size() < threads && next < packets.size()) fly.push_back(next++);
    const std::size_t k = r.u64() % fly.size();
    for (std::uint32_t p : packets[fly[k]]) out.push_back(p);
    fly.erase(fly.begin() + std::ptrdiff_t(k));
  }
  return out;
}

const char* kOrderName[] = {"random", "p1", "p2", "p4"};
}  // namespace

int main(int argc, char** argv) {
  const sim::SimConfig defaults = sim::SimConfig::defaults();
  std::uint64_t latency = defaults.dram_latency_cycles(), bp_pct = 0, gap_pct = 30, disrupt_pct = 10,
                spill_pct = 0, max_w = 160, max_h = 96;
  int order = -1;  // -1: mixed
  bool slverr = false, bug = false;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--dram-latency")) latency = a.u64();
    else if (a.is("--backpressure")) bp_pct = a.u64();
    else if (a.is("--gap-pct")) gap_pct = a.u64();
    else if (a.is("--disrupt-pct")) disrupt_pct = a.u64();
    else if (a.is("--spills")) spill_pct = a.u64();
    else if (a.is("--max-width")) max_w = a.u64();
    else if (a.is("--max-height")) max_h = a.u64();
    else if (a.is("--order")) {
      const std::string v = a.value();
      order = -2;
      for (int k = 0; k < 4; ++k)
        if (v == kOrderName[k]) order = k;
      if (v == "mixed") order = -1;
      if (order == -2) {
        std::fprintf(stderr, "--order: one of random, p1, p2, p4, mixed (got %s)\n", v.c_str());
        std::exit(2);
      }
    } else if (a.is("--slverr")) slverr = true;
    else if (a.is("--bug")) bug = true;
    else return false;
    return true;
  });
  auto bad = [](const char* msg) {
    std::fprintf(stderr, "result_cosim: %s\n", msg);
    std::exit(2);
  };
  if (bp_pct > 95) bad("--backpressure must be at most 95 (percent)");
  if (gap_pct > 95) bad("--gap-pct must be at most 95 (percent)");
  if (disrupt_pct > 100) bad("--disrupt-pct must be at most 100 (percent)");
  if (spill_pct > 90) bad("--spills must be at most 90 (percent)");
  if (max_w < 1 || max_w > 4096 || max_h < 1 || max_h > 4096) bad("--max-width / --max-height: 1 to 4096");
  if (latency > 100000) bad("--dram-latency: at most 100000 cycles");
  const std::uint64_t seed = args.seed, n = args.random;  // n: records (frames until reached)
  const std::uint64_t xrand = seed * 0x2545F4914F6CDD1Dull + 7;
  std::printf("result_cosim: seed %llu, %llu records, DataWidth %u, MaxBursts %u, QueueDepth %u, latency %llu, "
              "backpressure %llu %%, gaps %llu %%, disrupted frames %llu %%, spills %llu %%%s\n",
              (unsigned long long)seed, (unsigned long long)n, RES_DATAW, RES_MAXB, RES_QDEPTH,
              (unsigned long long)latency, (unsigned long long)bp_pct, (unsigned long long)gap_pct,
              (unsigned long long)disrupt_pct, (unsigned long long)spill_pct, slverr ? ", SLVERR" : "");
  const auto t0 = std::chrono::steady_clock::now();

  auto vt = make_top<Vtrisect_result_cosim_top>(argc, argv, xrand);
  auto* top = vt.top.get();
  Rand r{fp::SplitMix64{seed}};
  Failures fail;
  const std::string replay = replay_command(argv[0], args);
  std::map<std::string, std::uint64_t> op_vec, op_mm;
  auto mism = [&](const std::string& op, const std::string& d) {
    ++op_mm[op];
    fail.mismatch(op, d, replay);
  };

  result::Params prm;
  prm.data_width = RES_DATAW;
  prm.max_bursts = RES_MAXB;
  prm.queue_depth = RES_QDEPTH;
  result::WriterRef ref(prm);
  result::ResultPath path(prm, latency + (bug ? 1 : 0));
  const bool exact = bp_pct == 0 && spill_pct == 0;

  // slave
  const std::uint64_t arena_bytes = max_w * max_h * 16 + 8192;
  std::vector<std::uint8_t> mem(arena_bytes), bg(arena_bytes);
  for (std::uint64_t i = 0; i < arena_bytes; ++i) bg[i] = mem[i] = background(kArena + i);
  std::deque<AwRec> aw_q;
  std::deque<WBeat> w_q;
  std::deque<BRsp> b_q[2];
  std::uint64_t b_seq = 0, slave_bytes_frame = 0, slave_beats_frame = 0, err_events = 0, err_clears = 0;
  bool exp_err = false;
  bool aw_wait = false, w_wait = false;
  std::uint64_t aw_prev[3] = {};
  Words32 w_prev;
  // writer 0 (spills)
  std::deque<SpBurst> sp_cmds;  // accepted, data owed
  bool sp_have = false;
  SpBurst sp_cmd{};
  std::uint64_t sp_bursts = 0, sp_done = 0;

  // frame state
  enum class St { kIdle, kStart, kRun, kWaitDone, kWaitIdle, kBadRun };
  St st = St::kIdle;
  unsigned fw = 0, fh = 0;
  std::uint64_t fbase = 0, frecs = 0;
  std::vector<result::Record> recs;  // by pixel
  std::vector<std::uint32_t> ord;
  std::size_t next = 0;              // next record of `ord` to offer
  bool offering = false;
  int disrupt = 0;                   // 0 none, 1 reset, 2 clear
  std::size_t disrupt_at = 0;
  bool restarted = false;
  std::uint64_t idle_wait = 0, bad_wait = 0;
  std::uint64_t frames = 0, bad_frames = 0, resets = 0, clears = 0, records_checked = 0, bytes_checked = 0,
                records_taken = 0, hits_total = 0, frame_hits = 0, beats_total = 0;
  std::uint64_t order_count[4] = {};

  auto new_order = [&](int kind) {
    if (kind == 0) {
      ord.resize(frecs);
      std::iota(ord.begin(), ord.end(), 0u);
      for (std::size_t i = ord.size(); i > 1; --i) std::swap(ord[i - 1], ord[r.u64() % i]);
    } else {
      const unsigned pw = kind == 1 ? 1 : kind == 2 ? 2 : 4;
      ord = packet_order(fw, fh, pw, 8, 1 + unsigned(r.u64() % 16), r);
    }
  };
  int frame_kind = 0;
  bool bad_frame = false;
  std::uint64_t frames_started = 0;
  auto new_frame = [&]() {
    const bool misaligned = frames_started++ % 6 == 1;  // every sixth frame, from the second
    fw = 1 + unsigned(r.u64() % max_w);
    if (r.u64() % 2 && fw > 1) fw |= 1;  // odd widths often
    fh = 1 + unsigned(r.u64() % max_h);
    if (r.u64() % 8 == 0) fh = 1;
    frecs = std::uint64_t(fw) * fh;
    if (misaligned) frecs = std::min<std::uint64_t>(frecs, 200);
    const std::uint64_t room = arena_bytes - 16 * frecs - 4096;
    fbase = kArena + 2048 + ((r.u64() % room) & ~15ull);
    if (misaligned) fbase |= 1 + r.u64() % 15;
    recs.assign(frecs, {});
    frame_hits = 0;
    for (std::uint32_t p = 0; p < frecs; ++p) {
      result::Record& q = recs[p];
      q.pixel = p;
      if (r.u64() % 10 < 3) {
        q.t = kInfBits;
        q.u = std::uint32_t(r.u64());
        q.v = std::uint32_t(r.u64());
        q.prim = result::kNoPrim;
      } else {
        q.t = std::uint32_t(r.u64());
        q.u = std::uint32_t(r.u64());
        q.v = std::uint32_t(r.u64());
        q.prim = std::uint32_t(r.u64() % 3000000);
        ++frame_hits;
      }
    }
    frame_kind = order >= 0 ? order : int(r.u64() % 4);
    if (misaligned) frame_kind = 0;
    ++order_count[frame_kind];
    new_order(frame_kind);
    next = 0;
    offering = false;
    restarted = false;
    disrupt = 0;
    if (!misaligned && frecs > 4 && r.u64() % 100 < disrupt_pct) {
      disrupt = 1 + int(r.u64() % 2);
      disrupt_at = 1 + r.u64() % (frecs - 1);
    }
    slave_bytes_frame = slave_beats_frame = 0;
    bad_frame = misaligned;
    bad_wait = 0;
    st = St::kStart;
    if (misaligned) ++bad_frames;
  };

  auto check_image = [&]() {
    std::uint64_t diff = 0;
    const std::uint64_t lo = fbase - kArena, hi = lo + 16 * frecs;
    for (std::uint64_t i = 0; i < arena_bytes; ++i) {
      std::uint8_t want = bg[i];
      if (i >= lo && i < hi) {
        const result::Record& q = recs[(i - lo) / 16];
        const unsigned k = unsigned(i - lo) % 16;
        const std::uint32_t word = k < 4 ? q.t : k < 8 ? q.u : k < 12 ? q.v : q.prim;
        want = std::uint8_t(word >> (8 * (k % 4)));
      }
      if (mem[i] != want) {
        if (++diff <= 3) {
          char d[200];
          std::snprintf(d, sizeof d, "frame %llu (%ux%u, base 0x%08llx): byte 0x%08llx is 0x%02x, expected 0x%02x (%s)",
                        (unsigned long long)frames, fw, fh, (unsigned long long)fbase,
                        (unsigned long long)(kArena + i), mem[i], want, i >= lo && i < hi ? "record" : "untouched");
          mism("image", d);
        }
      }
    }
    op_mm["image"] += diff > 3 ? diff - 3 : 0;
    fail.mismatches += diff > 3 ? diff - 3 : 0;
    op_vec["image"] += arena_bytes;
    bytes_checked += arena_bytes;
    std::copy(bg.begin() + std::ptrdiff_t(lo), bg.begin() + std::ptrdiff_t(hi), mem.begin() + std::ptrdiff_t(lo));
  };

  auto clear_slave = [&]() {
    aw_q.clear();
    w_q.clear();
    b_q[0].clear();
    b_q[1].clear();
    sp_cmds.clear();
    sp_have = false;
    aw_wait = w_wait = false;
    exp_err = false;
  };

  auto set_idle_inputs = [&]() {
    top->start_i = 0;
    top->clear_i = 0;
    top->rec_valid_i = 0;
    top->sp_req_valid_i = 0;
    top->sp_data_valid_i = 0;
    top->port_error_clr_i = 0;
    top->axi_awready_i = 1;
    top->axi_wready_i = 1;
    top->axi_bvalid_i = 0;
  };
  set_idle_inputs();
  reset_and_start(top, 4);

  std::uint64_t now = 0, records_total = 0;
  const std::uint64_t limit = n * 40 + 1000000;
  new_frame();
  while (now < limit) {
    if (st == St::kIdle) {
      if (records_total >= n) break;
      new_frame();
    }
    // ---- a reset in the middle of the frame: RTL, references and the slave's queues
    if (st == St::kRun && disrupt == 1 && next >= disrupt_at && !offering) {
      set_idle_inputs();
      reset(top, 3);
      top->clk_i = 0;
      top->eval();
      ref.reset();
      path.reset();
      clear_slave();
      ++resets;
      disrupt = 0;
      restarted = true;
      new_order(frame_kind);
      next = 0;
      slave_bytes_frame = slave_beats_frame = 0;
      st = St::kStart;
    }

    // ================= inputs of cycle `now` =================
    result::ResultPath::In pin;
    bool start = false, clear = false;
    if (st == St::kStart) start = true;
    if (st == St::kRun && disrupt == 2 && next >= disrupt_at && !offering) {
      clear = true;
    }
    // the record offered: held until taken
    const bool records_phase = (st == St::kRun || st == St::kBadRun) && !start && !clear;
    if (records_phase && !offering && next < ord.size() && r.u64() % 100 >= gap_pct) offering = true;
    const result::Record rec = offering ? recs[ord[next]] : result::Record{};
    top->start_i = start;
    top->clear_i = clear;
    top->result_base_i = std::uint32_t(fbase);
    top->frame_records_i = std::uint32_t(frecs);
    top->rec_valid_i = offering;
    top->rec_pixel_i = rec.pixel;
    top->rec_t_i = rec.t;
    top->rec_u_i = rec.u;
    top->rec_v_i = rec.v;
    top->rec_prim_i = rec.prim;
    pin.start = start;
    pin.clear = clear;
    pin.base = fbase;
    pin.frame_records = frecs;
    pin.rec_valid = offering;
    pin.rec = rec;
    // writer 0: random bursts into the spill region
    {
      if (!sp_have && spill_pct && r.u64() % 100 < spill_pct) {
        sp_have = true;
        sp_cmd.len = unsigned(r.u64() % 4);
        std::uint64_t off = (r.u64() % (kSpillSpan / kBeatBytes)) * kBeatBytes;
        const std::uint64_t bytes = std::uint64_t(sp_cmd.len + 1) * kBeatBytes;
        if ((off & 4095) + bytes > 4096) off = (off & ~4095ull) + 4096 - bytes;
        sp_cmd.addr = kSpill + off;
        sp_cmd.sent = 0;
      }
      top->sp_req_valid_i = sp_have;
      top->sp_req_addr_i = std::uint32_t(sp_have ? sp_cmd.addr : 0);
      top->sp_req_len_i = sp_have ? sp_cmd.len : 0;
      top->sp_data_valid_i = !sp_cmds.empty() && r.u64() % 100 >= 20;
      Words32 d(kBeatWords);
      for (auto& x : d) x = std::uint32_t(r.u64());
      set_wide(top->sp_data_i, d);
      set_wide(top->sp_strb_i, Words32(kStrbWords, ~0u));
    }
    const bool clr = r.u64() % 200 == 0;
    top->port_error_clr_i = clr;
    auto stall = [&]() { return bp_pct && r.u64() % 100 < bp_pct; };
    top->axi_awready_i = !stall();
    top->axi_wready_i = !stall();
    int b_pick = -1;
    {
      std::vector<unsigned> ok;
      for (unsigned id = 0; id < 2; ++id)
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
    // -- the writer against WriterRef (fed with the port's signals)
    {
      const result::WriterRef::Out o = ref.outputs();
      const result::WriterRef::Inc inc = ref.inc(top->wr_data_ready_o);
      const Words32 data = get_wide(top->wr_data_o, RES_DATAW), strb = get_wide(top->wr_strb_o, kBeatBytes);
      const Words32 want_data = o.data_valid ? o.data->data : Words32(kBeatWords, 0);
      const Words32 want_strb = o.data_valid ? ref.strobes(*o.data) : Words32(kStrbWords, 0);
      ++op_vec["cycle"];
      std::string what;
      auto cmp = [&](const char* name, std::uint64_t rtl, std::uint64_t model) {
        if (rtl != model) what += std::string(" ") + name + " RTL " + std::to_string(rtl) + " model " + std::to_string(model);
      };
      cmp("rec_ready", top->rec_ready_o, o.rec_ready);
      cmp("wr_req_valid", top->wr_req_valid_o, o.req_valid);
      cmp("wr_req_addr", top->wr_req_addr_o, o.req_valid ? o.req_addr : 0);
      cmp("wr_req_len", top->wr_req_len_o, 0);
      cmp("wr_data_valid", top->wr_data_valid_o, o.data_valid);
      if (data != want_data) what += " wr_data " + hex_words(data) + " model " + hex_words(want_data);
      if (strb != want_strb) what += " wr_strb " + hex_words(strb) + " model " + hex_words(want_strb);
      cmp("busy", top->busy_o, o.busy);
      cmp("done", top->done_o, o.done);
      cmp("error", top->error_o, o.error);
      cmp("idle", top->idle_o, o.idle);
      cmp("cnt_records", top->cnt_records_o, o.records);
      cmp("cnt_hits", top->cnt_hits_o, o.hits);
      cmp("cnt_beats", top->cnt_beats_o, o.beats);
      cmp("cnt_bytes", top->cnt_bytes_o, o.bytes);
      cmp("inc_records", top->inc_records_o, inc.records);
      cmp("inc_hits", top->inc_hits_o, inc.hits);
      cmp("inc_bytes", top->inc_bytes_o, inc.bytes);
      if (!what.empty()) mism("cycle", "cycle " + std::to_string(now) + ":" + what);
    }
    // -- the timing the simulator follows: ResultPath, without backpressure
    if (exact) {
      const result::ResultPath::Out po = path.outputs();
      ++op_vec["timing"];
      std::string what;
      if (bool(top->rec_ready_o) != po.w.rec_ready) what += " rec_ready";
      if (bool(top->wr_done_o) != po.wr_done) what += " wr_done";
      if (bool(top->done_o) != po.w.done) what += " done";
      if (bool(top->wr_req_valid_o) != po.w.req_valid) what += " wr_req_valid";
      if (!what.empty())
        mism("timing", "cycle " + std::to_string(now) + ": RTL and ResultPath differ in" + what +
                           " (RTL rec_ready " + std::to_string(top->rec_ready_o) + " wr_done " +
                           std::to_string(top->wr_done_o) + " done " + std::to_string(top->done_o) + ")");
    }
    if (top->axi_arvalid_o) fail.protocol_error("ARVALID with no reader");
    // -- handshake rules seen from outside
    {
      const std::uint64_t aw_now[3] = {top->axi_awid_o, top->axi_awaddr_o, top->axi_awlen_o};
      Words32 w_now = get_wide(top->axi_wdata_o, RES_DATAW);
      const Words32 s = get_wide(top->axi_wstrb_o, kBeatBytes);
      w_now.insert(w_now.end(), s.begin(), s.end());
      w_now.push_back(top->axi_wlast_o);
      if (aw_wait && (!top->axi_awvalid_o || !std::equal(aw_now, aw_now + 3, aw_prev)))
        fail.protocol_error("AWVALID dropped or AW payload changed before AWREADY");
      if (w_wait && (!top->axi_wvalid_o || w_now != w_prev))
        fail.protocol_error("WVALID dropped or W payload changed before WREADY");
      if (!top->axi_bready_o) fail.protocol_error("BREADY low");
      aw_wait = top->axi_awvalid_o && !top->axi_awready_i;
      w_wait = top->axi_wvalid_o && !top->axi_wready_i;
      std::copy(aw_now, aw_now + 3, aw_prev);
      w_prev = w_now;
    }

    // -- handshakes of this cycle
    const bool rec_fire = offering && top->rec_ready_o;
    {
      result::WriterRef::In wi;
      wi.start = start;
      wi.clear = clear;
      wi.base = fbase;
      wi.frame_records = frecs;
      wi.rec_valid = offering;
      wi.rec = rec;
      wi.req_ready = top->wr_req_ready_o;
      wi.data_ready = top->wr_data_ready_o;
      wi.done = top->wr_done_o;
      if (top->wr_req_ready_o && !top->wr_req_valid_o) fail.protocol_error("wr_req_ready without a command");
      ref.step(wi);
      path.step(pin);
    }
    // -- writer 0
    if (sp_have && top->sp_req_ready_o) {
      sp_cmds.push_back(sp_cmd);
      sp_have = false;
      ++sp_bursts;
    }
    if (top->sp_data_valid_i && top->sp_data_ready_o) {
      if (++sp_cmds.front().sent > sp_cmds.front().len) sp_cmds.pop_front();
    }
    if (top->sp_done_o) ++sp_done;
    // -- slave: AW, W, commit, B
    if (top->axi_awvalid_o && top->axi_awready_i) {
      const std::uint64_t addr = top->axi_awaddr_o;
      const unsigned id = top->axi_awid_o;
      if (id > 1 || top->axi_awsize_o != unsigned(__builtin_ctz(kBeatBytes)) || top->axi_awburst_o != 1 ||
          addr % kBeatBytes || (addr & 4095) + (top->axi_awlen_o + 1ull) * kBeatBytes > 4096 ||
          top->axi_awcache_o != 3 || top->axi_awprot_o != 2)
        fail.protocol_error("AW with a wrong ID, size, burst, cache, prot, alignment or a 4 KB crossing");
      if (id == 1 && (top->axi_awlen_o != 0 || addr < kArena || addr + kBeatBytes > kArena + arena_bytes))
        fail.protocol_error("result burst not one beat inside the result arena");
      if (id == 1 && (st == St::kBadRun)) fail.protocol_error("a write during a frame with a misaligned base");
      aw_q.push_back({id, unsigned(top->axi_awlen_o), addr});
    }
    if (top->axi_wvalid_o && top->axi_wready_i) {
      w_q.push_back({get_wide(top->axi_wdata_o, RES_DATAW), get_wide(top->axi_wstrb_o, kBeatBytes),
                     bool(top->axi_wlast_o)});
    }
    while (!aw_q.empty() && w_q.size() > aw_q.front().len) {
      const AwRec aw = aw_q.front();
      aw_q.pop_front();
      for (unsigned i = 0; i <= aw.len; ++i) {
        const WBeat& b = w_q.front();
        if (b.last != (i == aw.len)) fail.protocol_error("WLAST not at the end of the AW burst");
        if (aw.id == 1) {
          ++slave_beats_frame;
          for (unsigned j = 0; j < kBeatBytes; ++j) {
            if (!((b.strb[j / 32] >> (j % 32)) & 1)) continue;
            const std::uint64_t a = aw.addr + j - kArena;
            if (a < arena_bytes) mem[a] = std::uint8_t(b.data[j / 4] >> (8 * (j % 4)));
            ++slave_bytes_frame;
          }
        }
        w_q.pop_front();
      }
      b_q[aw.id].push_back({now + latency + (bp_pct ? r.u64() % 8 : 0), b_seq++, slverr && r.u64() % 40 == 0});
    }
    bool resp_err = false;
    {
      if (bool(top->wr_done_o) != (b_pick == 1)) fail.protocol_error("wr_done_o does not follow B of writer 1");
      if (bool(top->sp_done_o) != (b_pick == 0)) fail.protocol_error("writer 0 done does not follow its B");
      if (b_pick >= 0) {
        if (b_q[b_pick].front().err) resp_err = true;
        b_q[b_pick].pop_front();
        ++op_vec["b"];
      }
    }
    if (resp_err) ++err_events;
    if (clr && exp_err && !resp_err) ++err_clears;
    const bool err_next = resp_err ? true : (clr ? false : exp_err);

    // -- the frame's progress
    if (rec_fire) {
      offering = false;
      ++next;
      ++records_taken;
    }
    const bool done_now = top->done_o;
    switch (st) {
      case St::kStart:
        st = bad_frame ? St::kBadRun : St::kRun;
        break;
      case St::kRun:
        if (clear) {
          ++clears;
          disrupt = 0;
          restarted = true;
          st = St::kWaitIdle;
          idle_wait = 0;
        } else if (next == ord.size()) {
          st = St::kWaitDone;
          idle_wait = 0;
        }
        break;
      case St::kWaitIdle:  // after clear_i: the commanded beats finish, then a restart
        if (top->idle_o && !top->busy_o) {
          new_order(frame_kind);
          next = 0;
          slave_bytes_frame = slave_beats_frame = 0;
          st = St::kStart;
        } else if (++idle_wait > 100000) {
          fail.protocol_error("writer not idle after clear_i");
          st = St::kIdle;
        }
        break;
      case St::kBadRun:
        // error_o from the cycle after start_i (checked against the model); records dropped
        if (next == ord.size() && ++bad_wait > 3 * latency + 20) {
          if (!top->error_o || top->done_o || top->busy_o) fail.protocol_error("misaligned base: error_o low or done_o / busy_o high");
          if (slave_bytes_frame) fail.protocol_error("misaligned base: bytes written");
          bad_wait = 0;
          records_total += frecs;
          st = St::kIdle;
        }
        break;
      default:
        break;
    }
    if (st == St::kWaitDone && done_now) {
      ++frames;
      check_image();
      records_checked += frecs;
      records_total += frecs;
      hits_total += frame_hits;
      op_vec["record"] += frecs;
      ++op_vec["frame"];
      auto cnt = [&](const char* name, std::uint64_t rtl, std::uint64_t want) {
        ++op_vec["counters"];
        if (rtl != want)
          mism("counters", std::string("frame ") + std::to_string(frames) + " " + name + ": RTL " + std::to_string(rtl) +
                               ", expected " + std::to_string(want));
      };
      cnt("records", top->cnt_records_o, frecs);
      cnt("hits", top->cnt_hits_o, frame_hits);
      cnt("bytes", top->cnt_bytes_o, 16 * frecs);
      cnt("beats", top->cnt_beats_o, slave_beats_frame);
      beats_total += top->cnt_beats_o;
      if (!restarted) cnt("slave bytes (each record once)", slave_bytes_frame, 16 * frecs);
      if (!top->idle_o) fail.protocol_error("done_o while not idle");
      const bool aw1 = std::any_of(aw_q.begin(), aw_q.end(), [](const AwRec& a) { return a.id == 1; });
      if (aw1 || !b_q[1].empty()) fail.protocol_error("done_o with writes of the frame still in the slave");
      st = St::kIdle;
    } else if (st == St::kWaitDone && ++idle_wait > 200000) {
      fail.protocol_error("frame never done");
      st = St::kIdle;
    }

    // ================= clock edge =================
    clock_edge(top);
    ++now;
    if (bool(top->port_error_o) != err_next) fail.protocol_error("port error_o differs from the sticky error rule");
    exp_err = err_next;
  }
  if (now >= limit) fail.protocol_error("run did not finish (writer stuck?)");
  top->final();
  if (slverr && err_events == 0) fail.protocol_error("--slverr run without an error response");
  if (records_checked == 0) fail.protocol_error("no frame completed");

  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool pass = fail.mismatches == 0;
  std::printf("result_cosim: %llu frames (%llu records, %llu hits; orders random %llu, p1 %llu, p2 %llu, p4 %llu), "
              "%llu misaligned, %llu resets, %llu clears, %llu image bytes compared, %llu B responses (%llu errors), "
              "%llu spill bursts, %llu cycles (%.2f cycles/record): %llu mismatches, %.1f s: %s\n",
              (unsigned long long)frames, (unsigned long long)records_checked, (unsigned long long)hits_total,
              (unsigned long long)order_count[0], (unsigned long long)order_count[1], (unsigned long long)order_count[2],
              (unsigned long long)order_count[3], (unsigned long long)bad_frames, (unsigned long long)resets,
              (unsigned long long)clears, (unsigned long long)bytes_checked, (unsigned long long)op_vec["b"],
              (unsigned long long)err_events, (unsigned long long)sp_bursts, (unsigned long long)now,
              records_taken ? double(now) / double(records_taken) : 0.0, (unsigned long long)fail.mismatches, secs,
              pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject params, opts, ops;
    params.u64("DataWidth", RES_DATAW).u64("MaxBursts", RES_MAXB).u64("QueueDepth", RES_QDEPTH)
        .u64("PixelBits", kPixelBits).u64("AddrWidth", 32);
    opts.u64("random", n).u64("dram_latency", latency).u64("backpressure_pct", bp_pct).u64("gap_pct", gap_pct)
        .u64("disrupt_pct", disrupt_pct).u64("spill_pct", spill_pct).u64("max_width", max_w)
        .u64("max_height", max_h).str("order", order < 0 ? "mixed" : kOrderName[order]).boolean("slverr", slverr)
        .boolean("bug", bug).boolean("exact_timing", exact);
    for (const auto& [k, v] : op_vec) ops.obj(k, op_result(v, op_mm[k]));
    for (const auto& [k, v] : op_mm)
      if (!op_vec.count(k)) ops.obj(k, op_result(0, v));
    JsonObject o = result_head("result_cosim", "trisect_result_cosim_top", argc, argv, seed, xrand, params, opts, ops);
    result_failures(o, fail, records_checked);
    o.u64("frames", frames).u64("records", records_checked).u64("hits", hits_total).u64("beats", beats_total)
        .u64("misaligned_frames", bad_frames).u64("resets", resets).u64("clears", clears)
        .u64("image_bytes", bytes_checked).u64("b_responses", op_vec["b"]).u64("error_responses", err_events)
        .u64("error_clears", err_clears).u64("spill_bursts", sp_bursts).u64("spill_b", sp_done)
        .u64("records_taken", records_taken).u64("cycles", now).num("seconds", secs).boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  return pass ? 0 : 1;
}
