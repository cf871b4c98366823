// A whole frame through the ray tracing unit trisect_rtu (docs/unit.md "Frame in Verilator").
//
// Behind the unit's AXI4 memory master: verif/axi_mem.hpp, a sparse memory with the
// simulator's DRAM timing (trisect::sim::Dram latency and bandwidth cap, then the R channel
// rule of docs/memory.md) and optional seeded random extra latency and backpressure on every
// channel. In front of its AXI4-Lite slave: a master that programs the registers by name
// (generated/trisect_regs.hpp), sets IRQ_EN, writes CTRL.START, waits for irq_o, reads STATUS
// and every counter (LO then HI), and the harness reads the result buffer out of the memory.
//
// Input: --frame FILE (written by src/trisect/hw/frame.py), one item per line:
//   reg NAME VALUE           a configuration word (e.g. FRAME_WIDTH 32, NODE_BASE_LO 0x10000)
//   load ADDR FILE           the bytes of FILE at ADDR (the memory image: nodes, tri_indices,
//                            vertices; docs/bvh.md "Memory image")
//   result ADDR WIDTH HEIGHT the result buffer: 16 B per pixel, row-major (docs/unit.md)
//   stack ADDR BYTES         the stack spill area (the unit may write there)
// Output: --records FILE (width * height records of 16 bytes as the unit left them in memory;
// a record never written keeps the fill pattern 0xa5...), --json FILE (schema
// trisect.cosim/1: status, error code, cycles, every counter, memory traffic, wall time,
// simulated cycles per second).
//
// The harness does not trace rays itself: the records are compared pixel by pixel with
// `trisect render` by the Python runner. It checks what only it can see: the AXI rules on both
// ports (valid held, payload stable, bursts aligned and inside 4 KB, WLAST), writes only into
// the result buffer and the stack area, every record of a finished frame written, the
// counters' LO/HI reads consistent, and the end of the frame (done or error, never a hang:
// --max-cycles).
//
// --reset-at C: rst_ni low for 4 cycles C cycles after START (the memory drops what is in
// flight and refills the result buffer with the fill pattern), then the registers are
// programmed again and the frame restarted; the records and counters reported are the
// restarted frame's (the runner compares them with an uninterrupted run).
// --wave FROM:TO (a build with FRAME_TRACE=1, Verilator --trace-fst): an FST of the cycles
// FROM..TO (cycles counted from the first reset) into --wave-file (default frame.fst).
// Progress: "progress CYCLES PIXELS TOTAL" lines on stderr about every 0.2 s. SIGINT or
// SIGTERM stop the run at the next cycle: the JSON says "interrupted", exit code 130.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "Vtrisect_rtu.h"
#include "axi_mem.hpp"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "sim/config.hpp"
#include "trisect_regs.hpp"
#include "verilated.h"
#include "wide.hpp"

#ifndef FRAME_TRACE
#define FRAME_TRACE 0
#endif
#if FRAME_TRACE == 2  // a text VCD instead (for debugging without an FST reader)
#include "verilated_vcd_c.h"
using WaveFile = VerilatedVcdC;
#elif FRAME_TRACE
#include "verilated_fst_c.h"
using WaveFile = VerilatedFstC;
#endif
#ifndef FRAME_DATAW
#define FRAME_DATAW 256
#endif
#ifndef FRAME_IDW
#define FRAME_IDW 4
#endif

using namespace trisect;
using namespace trisect::verif;

namespace {
constexpr unsigned kBeatBytes = FRAME_DATAW / 8;
constexpr std::uint8_t kFill = 0xa5;  // result buffer before the frame: a record never written shows
constexpr std::uint64_t kRecordBytes = 16;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct FrameSpec {
  std::vector<std::pair<std::string, std::uint64_t>> regs;  // in file order
  struct Load {
    std::uint64_t addr;
    std::string file;
  };
  std::vector<Load> loads;
  std::uint64_t result_base = 0, width = 0, height = 0, stack_base = 0, stack_bytes = 0;
  bool have_result = false;
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "frame_cosim: %s\n", msg.c_str());
  std::exit(2);
}

std::uint64_t parse_u64(const std::string& s, const std::string& where) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 0);
  if (s.empty() || *end) usage_error(where + ": not a number: '" + s + "'");
  return v;
}

FrameSpec read_frame(const std::string& path) {
  std::ifstream f(path);
  if (!f) usage_error("cannot read --frame " + path);
  FrameSpec s;
  std::string line;
  for (int n = 1; std::getline(f, line); ++n) {
    std::istringstream in(line);
    std::string kind;
    if (!(in >> kind) || kind[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(n);
    std::string a, b, c;
    if (kind == "reg" && in >> a >> b) {
      s.regs.emplace_back(a, parse_u64(b, where));
    } else if (kind == "load" && in >> a >> b) {
      s.loads.push_back({parse_u64(a, where), b});
    } else if (kind == "result" && in >> a >> b >> c) {
      s.result_base = parse_u64(a, where), s.width = parse_u64(b, where), s.height = parse_u64(c, where);
      s.have_result = true;
    } else if (kind == "stack" && in >> a >> b) {
      s.stack_base = parse_u64(a, where), s.stack_bytes = parse_u64(b, where);
    } else {
      usage_error(where + ": expected 'reg NAME VALUE', 'load ADDR FILE', 'result ADDR W H' or 'stack ADDR BYTES'");
    }
  }
  if (!s.have_result) usage_error(path + ": no 'result ADDR WIDTH HEIGHT' line");
  if (s.width * s.height == 0 || s.width > 65535 || s.height > 65535) usage_error(path + ": frame size out of range");
  return s;
}

const regs::CfgWord* cfg_word(const std::string& name) {
  for (const auto& w : regs::kCfgWords)
    if (name == w.name) return &w;
  return nullptr;
}

// The clock, the AXI4 memory behind the master, the AXI4-Lite master in front of the slave.
class Bench {
 public:
  Bench(VerilatedTop<Vtrisect_rtu>& sim, AxiMem& mem, std::uint64_t lite_seed, unsigned lite_stall_pct)
      : top_(sim.top.get()), ctx_(sim.ctx.get()), mem_(mem), rng_{lite_seed}, lite_stall_(lite_stall_pct) {}

  std::uint64_t now = 0;  // cycles since the harness began (reset included)
  std::uint64_t lite_errors = 0;
  std::vector<std::string> lite_msgs;

#if FRAME_TRACE
  std::unique_ptr<WaveFile> fst;
  std::uint64_t wave_from = 0, wave_to = 0;
  std::string wave_file;
  bool wave_done = false;
#endif

  // One clock cycle: the memory's and the Lite master's inputs, eval, the handshakes, the edge.
  void step() {
    // While rst_ni is low nothing is handshaken: the memory and the Lite master sit idle, and
    // the unit's handshake outputs must be low (checked below).
    const bool in_reset = !top_->rst_ni;
    AxiRsp idle;
    idle.arready = idle.awready = idle.wready = false;
    idle.rdata.assign(kBeatBytes / 4, 0);
    const AxiRsp& r = in_reset ? idle : mem_.drive(now);
    top_->m_axi_arready_i = r.arready;
    top_->m_axi_awready_i = r.awready;
    top_->m_axi_wready_i = r.wready;
    top_->m_axi_rvalid_i = r.rvalid;
    top_->m_axi_rid_i = r.rid;
    set_wide(top_->m_axi_rdata_i, r.rdata);
    top_->m_axi_rlast_i = r.rlast;
    top_->m_axi_rresp_i = r.rresp;
    top_->m_axi_bvalid_i = r.bvalid;
    top_->m_axi_bid_i = r.bid;
    top_->m_axi_bresp_i = r.bresp;
    lite_drive();
    top_->eval();
    dump(0);
    AxiReq q;
    q.arvalid = top_->m_axi_arvalid_o;
    q.arid = top_->m_axi_arid_o;
    q.araddr = top_->m_axi_araddr_o;
    q.arlen = top_->m_axi_arlen_o;
    q.arsize = top_->m_axi_arsize_o;
    q.arburst = top_->m_axi_arburst_o;
    q.awvalid = top_->m_axi_awvalid_o;
    q.awid = top_->m_axi_awid_o;
    q.awaddr = top_->m_axi_awaddr_o;
    q.awlen = top_->m_axi_awlen_o;
    q.awsize = top_->m_axi_awsize_o;
    q.awburst = top_->m_axi_awburst_o;
    q.wvalid = top_->m_axi_wvalid_o;
    q.wlast = top_->m_axi_wlast_o;
    if (q.wvalid) {
      q.wdata = get_wide(top_->m_axi_wdata_o, FRAME_DATAW);
      q.wstrb = get_wide(top_->m_axi_wstrb_o, kBeatBytes);
    }
    q.rready = top_->m_axi_rready_o;
    q.bready = top_->m_axi_bready_o;
    if (!in_reset) {
      mem_.observe(now, q);
      lite_observe();
    } else if (q.arvalid || q.awvalid || q.wvalid || q.rready || q.bready || top_->s_axil_awready_o ||
               top_->s_axil_wready_o || top_->s_axil_bvalid_o || top_->s_axil_arready_o ||
               top_->s_axil_rvalid_o) {
      lite_error("a handshake output is high while rst_ni is low (cycle " + std::to_string(now) + ")");
    }
    ctx_->time(2 * now + 1);  // an assertion's [time] is 2 x cycle + 1 (the rising edge)
    top_->clk_i = 1;
    top_->eval();
    dump(1);
    top_->clk_i = 0;
    ++now;
    ctx_->time(2 * now);
  }

  // Closes the waveform (also after a failed RTL assertion, so that it can be read).
  void close_wave() {
#if FRAME_TRACE
    if (fst) {
      fst->close();
      fst.reset();
    }
#endif
  }
  // An RTL assertion ($error) failed: the first message's cycle.
  bool rtl_error() const { return ctx_->gotError(); }

  void reset(int cycles) {
    top_->rst_ni = 0;
    lite_ = Lite{};
    mem_.reset();
    for (int i = 0; i < cycles; ++i) step();
    top_->rst_ni = 1;
  }

  // AXI4-Lite transactions, one at a time; each clocks the design until its response.
  unsigned write(std::uint32_t addr, std::uint32_t data, std::uint32_t strb = 0xf) {
    lite_ = Lite{};
    lite_.op = kWrite;
    lite_.addr = addr, lite_.data = data, lite_.strb = strb;
    lite_.aw_pending = lite_.w_pending = true;
    lite_.aw_delay = delay(), lite_.w_delay = delay();
    run_lite();
    return lite_.resp;
  }
  std::uint32_t read(std::uint32_t addr, unsigned* resp = nullptr) {
    lite_ = Lite{};
    lite_.op = kRead;
    lite_.addr = addr;
    lite_.ar_pending = true;
    lite_.ar_delay = delay();
    run_lite();
    if (resp) *resp = lite_.resp;
    return lite_.rdata;
  }
  // A 64-bit counter: LO (latches HI), then HI.
  std::uint64_t read64(std::uint32_t lo) {
    const std::uint64_t l = read(lo);
    return l | (std::uint64_t(read(lo + 4)) << 32);
  }
  bool irq() const { return top_->irq_o; }
  bool timed_out = false;
  std::uint64_t lite_limit = 100000;  // cycles a single Lite transaction may take

 private:
  enum Op { kNone, kWrite, kRead };
  struct Lite {
    Op op = kNone;
    std::uint32_t addr = 0, data = 0, strb = 0, rdata = 0;
    unsigned resp = 0, aw_delay = 0, w_delay = 0, ar_delay = 0;
    bool aw_pending = false, w_pending = false, ar_pending = false, done = false;
    bool bready = false, rready = false;
  };
  unsigned delay() { return lite_stall_ && rng_.next() % 100 < lite_stall_ ? unsigned(rng_.next() % 4) : 0; }
  bool lite_ready_roll() { return !(lite_stall_ && rng_.next() % 100 < lite_stall_); }
  void lite_drive() {
    Lite& l = lite_;
    const bool awv = l.aw_pending && l.aw_delay == 0, wv = l.w_pending && l.w_delay == 0,
               arv = l.ar_pending && l.ar_delay == 0;
    top_->s_axil_awvalid_i = awv;
    top_->s_axil_awaddr_i = awv ? l.addr : 0;
    top_->s_axil_awprot_i = 0;
    top_->s_axil_wvalid_i = wv;
    top_->s_axil_wdata_i = wv ? l.data : 0;
    top_->s_axil_wstrb_i = wv ? l.strb : 0;
    top_->s_axil_arvalid_i = arv;
    top_->s_axil_araddr_i = arv ? l.addr : 0;
    top_->s_axil_arprot_i = 0;
    l.bready = l.op == kWrite && lite_ready_roll();
    l.rready = l.op == kRead && lite_ready_roll();
    top_->s_axil_bready_i = l.bready;
    top_->s_axil_rready_i = l.rready;
  }
  void lite_observe() {
    Lite& l = lite_;
    if (l.op == kNone) return;
    if (l.aw_pending) {
      if (l.aw_delay) --l.aw_delay;
      else if (top_->s_axil_awready_o) l.aw_pending = false;
    }
    if (l.w_pending) {
      if (l.w_delay) --l.w_delay;
      else if (top_->s_axil_wready_o) l.w_pending = false;
    }
    if (l.ar_pending) {
      if (l.ar_delay) --l.ar_delay;
      else if (top_->s_axil_arready_o) l.ar_pending = false;
    }
    if (l.op == kWrite && top_->s_axil_bvalid_o && l.bready) {
      if (l.aw_pending || l.w_pending) lite_error("B response before the write's AW and W handshakes");
      l.resp = top_->s_axil_bresp_o;
      l.done = true;
    }
    if (l.op == kRead && top_->s_axil_rvalid_o && l.rready) {
      if (l.ar_pending) lite_error("R response before the read's AR handshake");
      l.resp = top_->s_axil_rresp_o;
      l.rdata = top_->s_axil_rdata_o;
      l.done = true;
    }
  }
  void run_lite() {
    const std::uint64_t t0 = now;
    while (!lite_.done) {
      step();
      if (now - t0 > lite_limit) {
        lite_error("AXI4-Lite transaction at 0x" + std::to_string(lite_.addr) + " got no response");
        timed_out = true;
        break;
      }
    }
    lite_.op = kNone;
    lite_drive();  // valids low between transactions
  }
  void lite_error(const std::string& m) {
    if (lite_errors++ < 10) lite_msgs.push_back(m);
  }
  void dump(int half) {
#if FRAME_TRACE
    if (wave_file.empty() || wave_done) return;
    if (!fst && now >= wave_from) {
      fst = std::make_unique<WaveFile>();
      top_->trace(fst.get(), 99);
      fst->open(wave_file.c_str());
    }
    if (fst) {
      fst->dump(2 * now + half);
      if (half && now >= wave_to) {
        fst->close();
        fst.reset();
        wave_done = true;
      }
    }
#else
    (void)half;
#endif
  }

  Vtrisect_rtu* top_;
  VerilatedContext* ctx_;
  AxiMem& mem_;
  fp::SplitMix64 rng_;
  unsigned lite_stall_;
  Lite lite_;
};

std::string error_name(unsigned code) {
  // For the printed line only; the runner names codes from the generated map (trisect._regs).
  static const char* names[] = {"NONE", "BAD_FRAME_SIZE", "EMPTY_SCENE", "MISALIGNED_BASE", "STACK_OVERFLOW", "AXI_ERROR", "SCENE_INDEX"};
  return code < sizeof names / sizeof *names ? names[code] : "CODE_" + std::to_string(code);
}
}  // namespace

int main(int argc, char** argv) {
  const sim::SimConfig defaults = sim::SimConfig::defaults();
  std::string frame_path, records_path, wave_file = "frame.fst";
  long long expect_error = -1;  // an error code the frame must end with (error tests)
  AxiTiming timing{defaults.dram_latency_cycles(), defaults.dram_millibytes_per_cycle()};
  AxiJitter jitter;
  std::uint64_t reset_at = 0, max_cycles = 0, wave_from = 0, wave_to = 0;
  bool want_wave = false;
  double progress_s = 0.2;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (a.is("--frame")) frame_path = a.value();
    else if (a.is("--records")) records_path = a.value();
    else if (a.is("--dram-latency")) timing.latency = a.u64();
    else if (a.is("--dram-cap")) timing.cap_mb = a.u64();  // millibytes per cycle
    else if (a.is("--jitter-seed")) jitter.seed = a.u64();
    else if (a.is("--backpressure")) jitter.stall_pct = a.u32();  // % ready stalls / valid gaps
    else if (a.is("--extra-latency")) jitter.extra_latency = a.u32();  // up to N extra cycles per burst
    else if (a.is("--reset-at")) reset_at = a.u64();
    else if (a.is("--max-cycles")) max_cycles = a.u64();
    else if (a.is("--expect-error")) expect_error = (long long)a.u64();
    else if (a.is("--progress-seconds")) progress_s = std::strtod(a.value(), nullptr);
    else if (a.is("--wave-file")) wave_file = a.value();
    else if (a.is("--wave")) {
      const std::string v = a.value();
      const auto colon = v.find(':');
      if (colon == std::string::npos) usage_error("--wave expects FROM:TO (cycles), got '" + v + "'");
      wave_from = parse_u64(v.substr(0, colon), "--wave"), wave_to = parse_u64(v.substr(colon + 1), "--wave");
      if (wave_to < wave_from) usage_error("--wave FROM:TO needs FROM <= TO");
      want_wave = true;
    } else return false;
    return true;
  });
  if (frame_path.empty()) usage_error("--frame FILE is required (written by trisect.hw.frame)");
  if (timing.latency < 1) usage_error("--dram-latency must be >= 1");
  if (timing.cap_mb < 1) usage_error("--dram-cap must be >= 1 millibyte per cycle");
  if (jitter.stall_pct > 90) usage_error("--backpressure must be <= 90 (percent)");
  if (want_wave && !FRAME_TRACE)
    usage_error("this build has no waveform support: build it with FRAME_TRACE=1 and --trace-fst (trisect rtl frame --wave does)");
  if (jitter.on() && jitter.seed == 0) jitter.seed = args.seed;
  const FrameSpec spec = read_frame(frame_path);
  const std::uint64_t pixels = spec.width * spec.height;
  if (max_cycles == 0) max_cycles = 20000 * pixels + 2000000;
  for (const auto& [name, v] : spec.regs) {
    if (!cfg_word(name)) usage_error("register " + name + " is not a configuration register of generated/trisect_regs.hpp");
    if (v > 0xffffffffull) usage_error("register " + name + ": value does not fit 32 bits");
  }

  std::printf("frame_cosim: %llux%llu, %u-bit memory, dram %llu cycles %llu mB/cycle; jitter seed %llu, backpressure %u%%, extra latency %u; reset at %llu; max %llu cycles\n",
              (unsigned long long)spec.width, (unsigned long long)spec.height, FRAME_DATAW,
              (unsigned long long)timing.latency, (unsigned long long)timing.cap_mb, (unsigned long long)jitter.seed,
              jitter.stall_pct, jitter.extra_latency, (unsigned long long)reset_at, (unsigned long long)max_cycles);
  std::fflush(stdout);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // ---- memory: the image, the result buffer filled, the writable regions ----
  AxiMem mem(FRAME_DATAW, FRAME_IDW, timing, jitter);
  std::uint64_t image_bytes = 0;
  for (const auto& l : spec.loads) {
    std::ifstream f(l.file, std::ios::binary);
    if (!f) usage_error("cannot read " + l.file);
    const std::vector<char> data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    mem.memory().write(l.addr, reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
    image_bytes += data.size();
  }
  const std::uint64_t result_bytes = pixels * kRecordBytes;
  mem.allow_writes({"results", spec.result_base, result_bytes});
  if (spec.stack_bytes) mem.allow_writes({"stack", spec.stack_base, spec.stack_bytes});
  std::vector<std::uint8_t> written(pixels, 0);
  std::uint64_t records_written = 0, record_rewrites = 0;
  mem.on_write([&](std::uint64_t a, std::uint64_t n) {
    if (a < spec.result_base || a >= spec.result_base + result_bytes) return;
    for (std::uint64_t p = (a - spec.result_base) / kRecordBytes; p <= (a + n - 1 - spec.result_base) / kRecordBytes && p < pixels; ++p) {
      if (written[p]) ++record_rewrites;
      else ++records_written;
      written[p] = 1;
    }
  });
  auto fill_results = [&] {
    mem.memory().fill(spec.result_base, kFill, result_bytes);
    std::fill(written.begin(), written.end(), 0);
    records_written = record_rewrites = 0;
  };
  fill_results();

  const std::uint64_t xrand = args.seed * 31 + 7;
  auto sim = make_top<Vtrisect_rtu>(argc, argv, xrand);
  // A failed RTL assertion ends the run as a failure with the JSON written (and the waveform
  // closed), not as an abort.
  sim.ctx->fatalOnError(false);
#if FRAME_TRACE
  if (want_wave) Verilated::traceEverOn(true);
#endif
  Bench b(sim, mem, jitter.seed * 7 + 1, jitter.stall_pct);
#if FRAME_TRACE
  b.wave_file = want_wave ? wave_file : "";
  b.wave_from = wave_from, b.wave_to = wave_to;
#endif
  Failures fail;
  const auto t0 = std::chrono::steady_clock::now();
  auto secs = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  // ---- program and start ----
  std::vector<std::string> notes;
  auto program_and_start = [&] {
    const std::uint32_t id = b.read(regs::kId);
    if (id != regs::kIdReset) {
      char d[96];
      std::snprintf(d, sizeof d, "ID reads 0x%08x, expected 0x%08x", id, regs::kIdReset);
      fail.protocol_error(d);
    }
    for (const auto& [name, v] : spec.regs) {
      const unsigned resp = b.write(cfg_word(name)->offset, std::uint32_t(v));
      if (resp != 0) fail.protocol_error("write of " + name + " answered SLVERR");
      const std::uint32_t back = b.read(cfg_word(name)->offset);
      if (back != (std::uint32_t(v) & cfg_word(name)->mask)) fail.protocol_error("register " + name + " reads back a different value");
    }
    b.write(regs::kCtrl, regs::kCtrlIrqEnMask);
    b.write(regs::kCtrl, regs::kCtrlIrqEnMask | regs::kCtrlStartMask);
  };
  b.reset(4);
  program_and_start();
  AxiMem::Stats at_start = mem.stats();  // the frame's traffic: from here to the end
  std::uint64_t frame_start = b.now;
  bool did_reset = false;
  std::uint64_t reset_cycle = 0, records_before_reset = 0;

  // ---- run until irq_o (done or error) ----
  std::string status = "running";
  double next_progress = progress_s;
  while (true) {
    if (b.irq()) {
      status = "ended";
      break;
    }
    if (g_stop) {
      status = "interrupted";
      break;
    }
    if (b.rtl_error()) {
      status = "assertion";
      break;
    }
    if (b.now - frame_start >= max_cycles) {
      status = "timeout";
      break;
    }
    if (reset_at && !did_reset && b.now - frame_start >= reset_at) {
      did_reset = true;
      reset_cycle = b.now - frame_start;
      records_before_reset = records_written;
      b.reset(4);
      fill_results();
      program_and_start();
      at_start = mem.stats();
      frame_start = b.now;
      continue;
    }
    b.step();
    if ((b.now & 4095) == 0 && secs() >= next_progress) {
      next_progress = secs() + progress_s;
      std::fprintf(stderr, "progress %llu %llu %llu\n", (unsigned long long)(b.now - frame_start),
                   (unsigned long long)records_written, (unsigned long long)pixels);
      std::fflush(stderr);
    }
  }
  const std::uint64_t frame_cycles = b.now - frame_start;
  const double run_secs = secs();

  // ---- status, counters ----
  std::uint32_t st = 0;
  unsigned code = 0;
  std::string end = status;
  JsonObject counters;
  std::map<std::string, std::uint64_t> cnt;
  if (status == "ended") {
    st = b.read(regs::kStatus);
    code = (st & regs::kStatusErrorCodeMask) >> regs::kStatusErrorCodeLsb;
    if (st & regs::kStatusBusyMask) fail.protocol_error("irq_o with STATUS.BUSY set");
    if (st & regs::kStatusErrorMask) end = "error";
    else if (st & regs::kStatusDoneMask) end = "done";
    else fail.protocol_error("irq_o with neither DONE nor ERROR");
    for (unsigned i = 0; i < regs::kNumCounters; ++i) {
      const std::uint64_t v = b.read64(regs::kCntBase + 8 * i);
      cnt[regs::kCounters[i].name] = v;
    }
    // The frame is over: the counters must not move any more (read each one again).
    for (unsigned i = 0; i < regs::kNumCounters; ++i) {
      if (regs::kCounters[i].source == regs::CntSource::kCycle) continue;
      if (b.read64(regs::kCntBase + 8 * i) != cnt[regs::kCounters[i].name])
        fail.protocol_error(std::string("counter ") + regs::kCounters[i].name + " changed after the frame ended");
    }
    // The traffic counters against what the memory saw during the frame.
    const AxiMem::Stats& now_st = mem.stats();
    const std::pair<const char*, std::uint64_t> traffic[] = {
        {"DRAM_READ_BYTES", now_st.read_bytes - at_start.read_bytes},
        {"DRAM_WRITE_BYTES", now_st.write_bytes - at_start.write_bytes}};
    for (const auto& [name, seen] : traffic) {
      if (cnt.count(name) && cnt[name] != seen)
        fail.protocol_error(std::string("counter ") + name + " = " + std::to_string(cnt[name]) + ", the memory saw " +
                            std::to_string(seen) + " bytes");
    }
    b.write(regs::kStatus, regs::kStatusDoneMask | regs::kStatusErrorMask);  // W1C
    if (b.irq()) fail.protocol_error("irq_o still set after DONE and ERROR were cleared");
    // Nothing may be left in flight on the memory port.
    for (int i = 0; i < 64; ++i) b.step();
    if (mem.reads_outstanding() || mem.writes_outstanding())
      fail.protocol_error("bursts outstanding on the memory port after the frame ended");
  } else if (status == "assertion") {
    fail.protocol_error("an RTL assertion failed at cycle " + std::to_string(b.now) + " (" +
                        std::to_string(b.now - frame_start) + " cycles into the frame): see the harness log");
  } else if (status == "timeout") {
    char d[300];
    std::snprintf(d, sizeof d,
                  "no done or error within --max-cycles %llu: the unit hangs (%llu of %llu records written; last AXI handshake at cycle %llu; %llu reads, %llu writes outstanding)",
                  (unsigned long long)max_cycles, (unsigned long long)records_written, (unsigned long long)pixels,
                  (unsigned long long)mem.stats().last_activity, (unsigned long long)mem.reads_outstanding(),
                  (unsigned long long)mem.writes_outstanding());
    fail.protocol_error(d);
  }
  for (const auto& [k, v] : cnt) counters.u64(k, v);
  for (const auto& e : mem.errors()) fail.protocol_error("memory port: " + e);
  if (mem.error_count() > mem.errors().size()) fail.protocol_error("memory port: more errors", mem.error_count() - mem.errors().size());
  for (const auto& e : b.lite_msgs) fail.protocol_error("control port: " + e);
  if (end == "done" && records_written != pixels) {
    fail.protocol_error("frame done with " + std::to_string(pixels - records_written) + " of " + std::to_string(pixels) +
                        " records never written");
  }
  const bool expected_end = expect_error < 0 ? end == "done" : (end == "error" && code == (unsigned long long)expect_error);
  if (!expected_end && status == "ended") {
    fail.protocol_error("frame ended with " + (end == "error" ? "error " + error_name(code) : end) + ", expected " +
                        (expect_error < 0 ? std::string("done") : "error " + error_name(unsigned(expect_error))));
  }

  // ---- records ----
  if (!records_path.empty() && status != "interrupted") {
    std::vector<std::uint8_t> rec(result_bytes);
    mem.memory().read(spec.result_base, rec.data(), rec.size());
    const std::string tmp = records_path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f || std::fwrite(rec.data(), 1, rec.size(), f) != rec.size() || std::fclose(f) != 0 ||
        std::rename(tmp.c_str(), records_path.c_str()) != 0) {
      std::perror(records_path.c_str());
      return 2;
    }
  }
  b.close_wave();
  sim.top->final();

  const double total_secs = secs();
  const double cps = run_secs > 0 ? double(b.now) / run_secs : 0;
  const bool pass = fail.mismatches == 0 && expected_end && status == "ended";
  const AxiMem::Stats& ms = mem.stats();
  std::printf("frame_cosim: %s%s after %llu cycles (%llu harness cycles), %llu/%llu records written, %llu protocol errors; %.1f s, %.0f cycles/s: %s\n",
              end.c_str(), end == "error" ? (" " + error_name(code)).c_str() : "", (unsigned long long)frame_cycles,
              (unsigned long long)b.now, (unsigned long long)records_written, (unsigned long long)pixels,
              (unsigned long long)fail.protocol_errors, total_secs, cps, pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject params, opts, ops, axi, reset;
    params.u64("MemDataWidth", FRAME_DATAW).u64("MemIdWidth", FRAME_IDW).boolean("trace", FRAME_TRACE);
    opts.str("frame", frame_path).u64("dram_latency", timing.latency).u64("dram_cap_millibytes", timing.cap_mb)
        .u64("jitter_seed", jitter.seed).u64("backpressure_pct", jitter.stall_pct).u64("extra_latency", jitter.extra_latency)
        .u64("reset_at", reset_at).u64("max_cycles", max_cycles).i64("expect_error", expect_error);
    if (want_wave) opts.str("wave", std::to_string(wave_from) + ":" + std::to_string(wave_to)).str("wave_file", wave_file);
    ops.obj("records", op_result(records_written, end == "done" ? pixels - records_written : 0));
    axi.u64("ars", ms.ars).u64("read_beats", ms.read_beats).u64("read_bytes", ms.read_bytes).u64("aws", ms.aws)
        .u64("write_beats", ms.write_beats).u64("write_bytes", ms.write_bytes).u64("b_responses", ms.bs)
        .u64("ar_stalls", ms.ar_stalls).u64("aw_stalls", ms.aw_stalls).u64("w_stalls", ms.w_stalls)
        .u64("r_gaps", ms.r_gaps).u64("b_gaps", ms.b_gaps).u64("extra_latency_cycles", ms.extra_cycles)
        .u64("max_reads_outstanding", ms.max_reads_outstanding).u64("max_writes_outstanding", ms.max_writes_outstanding)
        .u64("stray_write_bytes", ms.stray_write_bytes).u64("unmapped_read_beats", ms.unmapped_read_beats)
        .u64("record_rewrites", record_rewrites).u64("image_bytes", image_bytes).u64("pages", mem.memory().pages());
    reset.boolean("done", did_reset).u64("cycle", reset_cycle).u64("records_before", records_before_reset);
    JsonObject o = result_head("frame_cosim", "trisect_rtu", argc, argv, args.seed, xrand, params, opts, ops);
    result_failures(o, fail, records_written);
    o.str("status", end).u64("status_word", st).u64("error_code", code).str("error", error_name(code))
        .u64("width", spec.width).u64("height", spec.height).u64("pixels", pixels).u64("records_written", records_written)
        .u64("cycles", frame_cycles).u64("harness_cycles", b.now).obj("counters", counters).obj("axi", axi)
        .obj("reset", reset).num("seconds", total_secs).num("sim_seconds", run_secs).num("cycles_per_second", cps)
        .str("records", records_path).boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  if (status == "interrupted") return 130;
  return pass ? 0 : 1;
}
