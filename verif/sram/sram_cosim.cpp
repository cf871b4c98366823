// trisect_sram co-simulation (docs/storage.md): both implementations (behavioural array and
// tiled OpenRAM macro models) side by side against a C++ model of the wrapper's rules:
// random reads and writes on both ports, byte masks, same-word port-b reads during port-a
// writes (write-first in the written bytes). Geometry: -DSRAM_WORDS/WIDTH/PORTS/MASK, the
// same values as the build's -G parameters.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "Vtrisect_sram_cosim_top.h"
#include "cosim_util.hpp"
#include "harness.hpp"
#include "verilated.h"
#include "wide.hpp"

#ifndef SRAM_WORDS
#define SRAM_WORDS 512
#endif
#ifndef SRAM_WIDTH
#define SRAM_WIDTH 32
#endif
#ifndef SRAM_PORTS
#define SRAM_PORTS 1
#endif
#ifndef SRAM_MASK
#define SRAM_MASK 0
#endif

using namespace trisect::verif;

namespace {
constexpr unsigned kWords = SRAM_WORDS, kWidth = SRAM_WIDTH, kPorts = SRAM_PORTS;
constexpr bool kMask = SRAM_MASK;
constexpr unsigned kW32 = (kWidth + 31) / 32;

Words32 rand_word(Rand& r) {
  Words32 w(kW32);
  for (auto& x : w) x = std::uint32_t(r.u64());
  if (kWidth % 32) w.back() &= (1u << (kWidth % 32)) - 1;
  return w;
}
}  // namespace

int main(int argc, char** argv) {
  bool bug = false;
  const RunArgs args = parse_args(argc, argv, [&](ArgWalk& a) {
    if (!a.is("--bug")) return false;
    bug = true;  // the model answers a read-during-write with old data
    return true;
  });
  const std::uint64_t seed = args.seed, n = args.random;
  const std::string replay = replay_command(argv[0], args);
  std::printf("sram_cosim: %u x %u bits, %s%s, seed %llu, %llu cycles\n", kWords, kWidth,
              kPorts == 2 ? "1rw1r" : "1rw", kMask ? ", byte mask" : "", (unsigned long long)seed,
              (unsigned long long)n);
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t xrand = seed * 7 + 1;
  const auto sim = make_top<Vtrisect_sram_cosim_top>(argc, argv, xrand);
  const auto& top = sim.top;
  Rand r{trisect::fp::SplitMix64(seed)};

  std::vector<Words32> mem(kWords, Words32(kW32, 0));
  std::vector<bool> known(kWords, false);  // words never written read as whatever is stored
  Failures fail;
  std::uint64_t n_write = 0, n_a = 0, n_b = 0, n_rdw = 0, mm_a = 0, mm_b = 0;
  // Expected data for the next cycle (valid when the port read a written word).
  bool exp_a = false, exp_b = false;
  Words32 want_a, want_b;
  top->clk_i = 0;
  top->eval();
  std::vector<unsigned> hot(8);
  for (auto& h : hot) h = unsigned(r.u64() % kWords);
  auto pick = [&]() -> unsigned { return (r.u64() % 2) ? hot[r.u64() % hot.size()] : unsigned(r.u64() % kWords); };
  // Write every word once first so that every later read has a defined value.
  const std::uint64_t init = kWords;
  for (std::uint64_t c = 0; c < init + n; ++c) {
    const bool initing = c < init;
    const bool a_req = initing || r.u64() % 100 < 75;
    const bool a_we = initing || r.u64() % 2;
    const unsigned a_addr = initing ? unsigned(c) : pick();
    const Words32 wdata = rand_word(r);
    const std::uint64_t wmask = (initing || !kMask) ? ~0ull : r.u64();
    const bool b_req = kPorts == 2 && !initing && r.u64() % 100 < 60;
    const unsigned b_addr = (b_req && r.u64() % 4 == 0) ? a_addr : pick();
    top->a_req_i = a_req;
    top->a_we_i = a_we;
    top->a_addr_i = a_addr;
    set_wide(top->a_wdata_i, wdata);
    top->a_wmask_i = kMask ? (wmask & ((kWidth / 8 >= 64) ? ~0ull : ((1ull << (kWidth / 8)) - 1))) : 1;
    top->b_req_i = b_req;
    top->b_addr_i = b_addr;
    // Model: the new word for a write.
    Words32 neww;
    if (a_req && a_we) {
      neww = mem[a_addr];
      for (unsigned bit = 0; bit < kWidth; ++bit) {
        const bool sel = !kMask || ((wmask >> (bit / 8)) & 1);
        if (sel) neww[bit / 32] = (neww[bit / 32] & ~(1u << (bit % 32))) | (wdata[bit / 32] & (1u << (bit % 32)));
      }
    }
    const bool next_a = a_req && !a_we, next_b = b_req;
    Words32 next_want_a, next_want_b;
    if (next_a) next_want_a = mem[a_addr];
    if (next_b) {
      const bool rdw = a_req && a_we && a_addr == b_addr;
      n_rdw += rdw;
      next_want_b = (rdw && !bug) ? neww : mem[b_addr];
    }
    if (a_req && a_we) {
      mem[a_addr] = neww;
      known[a_addr] = true;
      ++n_write;
    }
    clock_edge(top.get());
    exp_a = next_a;
    exp_b = next_b;
    want_a = next_want_a;
    want_b = next_want_b;
    // Data of the reads of cycle c, valid now (cycle c+1), before the next inputs.
    auto check = [&](const char* what, const Words32& got, const Words32& want, std::uint64_t& mm) {
      if (got == want) return;
      ++mm;
      char d[64];
      std::snprintf(d, sizeof d, "cycle %llu %s", (unsigned long long)c, what);
      fail.mismatch(what, std::string(d) + " got " + hex_words(got) + " want " + hex_words(want), replay);
    };
    if (exp_a) {
      ++n_a;
      check("a behav", get_wide(top->beh_a_rdata_o, kWidth), want_a, mm_a);
      check("a macros", get_wide(top->mac_a_rdata_o, kWidth), want_a, mm_a);
    }
    if (exp_b) {
      ++n_b;
      check("b behav", get_wide(top->beh_b_rdata_o, kWidth), want_b, mm_b);
      check("b macros", get_wide(top->mac_b_rdata_o, kWidth), want_b, mm_b);
    }
  }
  top->final();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool pass = fail.mismatches == 0;
  std::printf("sram_cosim: %llu writes, %llu port-a reads, %llu port-b reads (%llu during a write of the same word): %llu mismatches, %.1f s: %s\n",
              (unsigned long long)n_write, (unsigned long long)n_a, (unsigned long long)n_b,
              (unsigned long long)n_rdw, (unsigned long long)fail.mismatches, secs, pass ? "PASS" : "FAIL");
  if (!args.json.empty()) {
    JsonObject params, opts, ops;
    params.u64("Words", kWords).u64("Width", kWidth).u64("Ports", kPorts).u64("ByteMask", kMask);
    opts.u64("random", n).boolean("bug", bug);
    ops.obj("write", op_result(n_write, 0)).obj("read_a", op_result(n_a, mm_a))
        .obj("read_b", op_result(n_b, mm_b).u64("read_during_write", n_rdw));
    JsonObject o = result_head("sram_cosim", "trisect_sram_cosim_top", argc, argv, seed, xrand, params, opts, ops);
    result_failures(o, fail, n_write + n_a + n_b);
    o.u64("cycles", init + n).num("seconds", secs).boolean("pass", pass);
    if (!write_json(args.json, o)) return 2;
  }
  return pass ? 0 : 1;
}
