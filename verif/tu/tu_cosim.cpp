// Co-simulation of rtl/trisect_tu_step.sv (one traversal node step, both children) against
// bvh::setup_ray / bvh::slab_test / the near-child rule of bvh::node_step on the integer
// reference arithmetic (cpp/bvh/traverse.hpp). Every output bit of every step is compared:
// visit (2 bits), tnear of each child that is not skipped, near1; valid_o must follow valid_i
// by exactly traversal.latency cycles (config/trisect.toml), with random input gaps.
//
//   tu_cosim [--seed S] [--random N] [--gap PCT] [--xrand SEED] [--json PATH]
//   tu_cosim --replay W0,...,W22   (ray o, d, tmin, tmax; tbest; box 0 lo, hi; box 1 lo, hi;
//                                   skip mask - hex words)
//
// The first quarter of the random steps goes back to back (one per cycle, which measures the
// throughput), the rest with random gaps. --json PATH writes the result in the schema of
// docs/rtl.md ("trisect.cosim/1"); stdout is for people only.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <string>
#include <vector>

#include "../cosim_util.hpp"
#include "Vtrisect_tu_step.h"
#include "bvh/traverse.hpp"
#include "model/fp32.hpp"
#include "model/fp32_verify.hpp"
#include "trisect_config.hpp"
#include "verilated.h"

namespace fp = trisect::fp;
namespace bvh = trisect::bvh;
namespace model = trisect::model;
namespace cfg = trisect::cfg;
namespace verif = trisect::verif;
using fp::bits;
using Arith = fp::RefArith;

namespace {

constexpr int kWords = 23;  // o[3] d[3] tmin tmax tbest box0[6] box1[6] skip
constexpr unsigned kTags = cfg::kIuTags;

struct Step {
  std::vector<bits> w;
  std::uint64_t cycle = 0;
};

struct Expect {
  unsigned visit;
  bits tnear[2];
  bool near1;
};

Expect expected(const Step& s) {
  const model::Ray ray{{s.w[0], s.w[1], s.w[2]}, {s.w[3], s.w[4], s.w[5]}, s.w[6], s.w[7]};
  const auto rs = bvh::setup_ray<Arith>(ray);
  Expect e{0, {0, 0}, false};
  const unsigned skip = s.w[22] & 3u;
  for (int c = 0; c < 2; ++c) {
    if (skip >> c & 1u) continue;
    bits tn = 0;
    if (bvh::slab_test<Arith>(rs, &s.w[9 + 6 * c], s.w[8], tn)) e.visit |= 1u << c;
    e.tnear[c] = tn;
  }
  e.near1 = e.visit == 3u && fp::lt(e.tnear[1], e.tnear[0]);
  return e;
}

// ---- stimulus -------------------------------------------------------------------------
struct Gen : verif::Rand {
  // Mostly tame, sometimes huge/tiny/special/raw bits.
  bits value(double scale) {
    const unsigned c = u64() % 100;
    if (c < 85) return b(f(-scale, scale));
    if (c < 91) return b(std::ldexp(f(-1, 1), static_cast<int>(u64() % 121) - 60));
    if (c < 96) return special();
    return static_cast<bits>(u64());
  }
  // Direction component: ordinary, zero (par axis), tiny (free axis), special.
  bits dir() {
    const unsigned c = u64() % 100;
    if (c < 80) return b(f(-1, 1));
    if (c < 86) return (u64() & 1) ? 0x80000000u : 0u;
    if (c < 90) return b(std::ldexp(f(-1, 1), -70 - static_cast<int>(u64() % 50)));  // free
    if (c < 93) return static_cast<bits>(u64() & 0x807fffffu);                       // subnormal
    if (c < 97) return special();
    return static_cast<bits>(u64());
  }

  Step step() {
    Step s;
    s.w.assign(kWords, 0);
    const double scale = std::ldexp(1.0, static_cast<int>(u64() % 11) - 5);
    for (int i = 0; i < 3; ++i) s.w[i] = value(4 * scale);
    for (int i = 0; i < 3; ++i) s.w[3 + i] = dir();
    s.w[6] = (u64() % 4) ? 0u : value(scale);
    s.w[7] = (u64() % 3) ? fp::kPosInf : value(8 * scale);
    s.w[8] = (u64() % 2) ? s.w[7] : ((u64() % 4) ? b(f(0, 8 * scale)) : value(8 * scale));
    // Boxes: around a point on the ray (so that many are entered), or anywhere, with
    // inverted, flat and special corners now and then.
    for (int c = 0; c < 2; ++c) {
      bits* box = &s.w[9 + 6 * c];
      const double t = f(-2 * scale, 8 * scale);
      for (int i = 0; i < 3; ++i) {
        const float o = fp::to_float(s.w[i]), d = fp::to_float(s.w[3 + i]);
        const float p = std::isfinite(o) && std::isfinite(d) ? o + static_cast<float>(t) * d : f(-scale, scale);
        const float h = f(0, scale);
        box[i] = b(p - h);
        box[3 + i] = b(p + h);
        const unsigned k = u64() % 100;
        if (k < 4) std::swap(box[i], box[3 + i]);
        else if (k < 7) box[3 + i] = box[i];
        else if (k < 10) box[i] = value(4 * scale);
        else if (k < 13) box[3 + i] = value(4 * scale);
      }
      if (u64() % 20 == 0) {  // an empty child's box (lo = +inf, hi = -inf)
        for (int i = 0; i < 3; ++i) {
          box[i] = fp::kPosInf;
          box[3 + i] = fp::kPosInf | fp::kSignMask;
        }
      }
    }
    s.w[22] = (u64() % 10 == 0) ? static_cast<bits>(1 + u64() % 3) : 0u;
    return s;
  }
};

class Bench : public verif::Failures {
 public:
  Bench(const char* argv0, std::uint64_t xrand) : argv0_(argv0), xrand_(xrand) {
    verif::randomize_unreset_state(xrand);
    top_ = new Vtrisect_tu_step;
    top_->valid_i = 0;
    verif::reset(top_, 3);
  }
  ~Bench() { delete top_; }

  std::uint64_t cycle_ = 0, sent = 0, compared = 0, visits = 0, near1 = 0;
  long latency = -1;
  // Output cycles of the steps sent back to back (the first `back_to_back` ones).
  std::uint64_t back_to_back = 0, b2b_first = 0, b2b_last = 0, b2b_n = 0;

  void cycle(const Step* s) {
    top_->valid_i = s != nullptr;
    if (s) drive(*s);
    top_->clk_i = 0;
    top_->eval();
    check_output();
    if (s) {
      Step q = *s;
      q.cycle = cycle_;
      queue_.push_back(q);
      ++sent;
    }
    top_->clk_i = 1;
    top_->eval();
    ++cycle_;
  }

  void drain() {
    for (int i = 0; i < 64; ++i) cycle(nullptr);
    if (!queue_.empty()) protocol_error(std::to_string(queue_.size()) + " steps never left the pipeline",
                                        queue_.size());
  }

  // Measured cycles per step of the back-to-back part; -1 with fewer than two.
  double cycles_per_step() const {
    return b2b_n > 1 ? double(b2b_last - b2b_first) / double(b2b_n - 1) : -1.0;
  }

 private:
  void drive(const Step& s) {
    const model::Ray ray{{s.w[0], s.w[1], s.w[2]}, {s.w[3], s.w[4], s.w[5]}, s.w[6], s.w[7]};
    const auto rs = bvh::setup_ray<Arith>(ray);  // the thread's per-ray constants
    unsigned par = 0, fr = 0;
    for (int i = 0; i < 3; ++i) {
      top_->ray_o_i[i] = rs.o[i];
      top_->ray_inv_i[i] = rs.inv[i];
      par |= unsigned(rs.par[i]) << i;
      fr |= unsigned(rs.free[i]) << i;
    }
    top_->ray_par_i = par;
    top_->ray_free_i = fr;
    top_->ray_tmin_i = rs.tmin;
    top_->tbest_i = s.w[8];
    for (int c = 0; c < 2; ++c)
      for (int k = 0; k < 6; ++k) top_->box_i[6 * c + k] = s.w[9 + 6 * c + k];
    top_->skip_i = s.w[22] & 3u;
    top_->tag_i = static_cast<unsigned>(sent % kTags);
  }

  void check_output() {
    if (!top_->valid_o) return;
    if (queue_.empty()) {
      protocol_error("valid_o with no step in flight (cycle " + std::to_string(cycle_) + ")");
      return;
    }
    const Step s = queue_.front();
    queue_.pop_front();
    const long lat = static_cast<long>(cycle_ - s.cycle);
    if (latency < 0) latency = lat;
    const unsigned tag = static_cast<unsigned>(compared % kTags);
    if (compared < back_to_back) {
      if (b2b_n++ == 0) b2b_first = cycle_;
      b2b_last = cycle_;
    }
    ++compared;
    const Expect e = expected(s);
    visits += __builtin_popcount(e.visit);
    near1 += e.near1;
    const unsigned skip = s.w[22] & 3u;
    bool ok = lat == static_cast<long>(cfg::kTraversalLatency) && top_->visit_o == e.visit &&
              top_->near1_o == e.near1 && top_->tag_o == tag;
    const bits tn[2] = {static_cast<bits>(top_->tnear_o), static_cast<bits>(top_->tnear_o >> 32)};
    for (int c = 0; c < 2; ++c)
      if (!(skip >> c & 1u)) ok = ok && tn[c] == e.tnear[c];
    if (ok) return;
    char detail[320];
    std::snprintf(detail, sizeof detail,
                  "step %llu (latency %ld, expected %u): rtl visit=%u tnear=%08x,%08x near1=%d tag=%u; "
                  "model visit=%u tnear=%08x,%08x near1=%d tag=%u (skip %u)",
                  static_cast<unsigned long long>(compared - 1), lat, cfg::kTraversalLatency,
                  unsigned(top_->visit_o), tn[0], tn[1], top_->near1_o, unsigned(top_->tag_o),
                  e.visit, e.tnear[0], e.tnear[1], e.near1, tag, skip);
    const std::string replay = std::string(argv0_) + " --xrand " + std::to_string(xrand_) +
                               " --replay " + verif::words_hex(s.w);
    mismatch("step", detail, replay);
  }

  const char* argv0_;
  std::uint64_t xrand_;
  Vtrisect_tu_step* top_;
  std::deque<Step> queue_;
};

}  // namespace

bool write_result(const std::string& path, int argc, char** argv, const Bench& bench,
                  std::uint64_t seed, std::uint64_t xrand, const verif::JsonObject& options,
                  bool pass) {
  const verif::StageParams st;
  verif::JsonObject out, params, ops, units, tu;
  params.u64("AddStages", st.add).u64("MulStages", st.mul).u64("TagBits", cfg::kIuTagBits);
  ops.obj("step", verif::JsonObject().u64("vectors", bench.compared)
                      .u64("mismatches", bench.mismatches - bench.protocol_errors));
  tu.obj("latency", verif::measured(bench.latency, cfg::kTraversalLatency))
      .obj("cycles_per_request", verif::measured(bench.cycles_per_step(), 1));
  units.obj("tu_step", tu);
  out.str("schema", verif::kSchema).str("harness", "tu_cosim").str("top", "trisect_tu_step")
      .raw("argv", verif::argv_json(argc, argv)).u64("seed", seed).u64("xrand", xrand)
      .obj("parameters", params).obj("options", options).obj("ops", ops)
      .u64("protocol_errors", bench.protocol_errors).obj("units", units)
      .u64("vectors", bench.compared).u64("mismatches", bench.mismatches);
  bench.first.to_json(out);
  out.u64("cycles", bench.cycle_).u64("children_visited", bench.visits)
      .u64("near_child_1_first", bench.near1).boolean("pass", pass);
  return verif::write_json(path, out);
}

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  std::uint64_t seed = 1, random_n = 0, xrand = 12345;
  unsigned gap = 25;
  std::string json_path, replay_words;
  for (verif::ArgWalk a(argc, argv); a.more(); a.step()) {
    if (a.is("--seed")) seed = a.u64();
    else if (a.is("--random")) random_n = a.u64();
    else if (a.is("--gap")) gap = a.u32();
    else if (a.is("--xrand")) xrand = a.u64();
    else if (a.is("--json")) json_path = a.value();
    else if (a.is("--replay")) replay_words = a.value();
    else if (!a.verilator_arg()) a.unknown();
  }
  verif::JsonObject options;
  Bench bench(argv[0], xrand);
  if (!replay_words.empty()) {
    Step s;
    s.w = verif::parse_words(replay_words.c_str());
    if (s.w.size() != kWords) {
      std::fprintf(stderr, "--replay needs %d hex words\n", kWords);
      return 2;
    }
    options.boolean("replay", true);
    bench.cycle(&s);
    bench.drain();
    std::printf("replay: compared %llu mismatches %llu\n", static_cast<unsigned long long>(bench.compared),
                static_cast<unsigned long long>(bench.mismatches));
  } else {
    std::printf("tu_cosim: seed %llu gap %u%% xrand %llu; traversal.latency %u\n",
                static_cast<unsigned long long>(seed), gap, static_cast<unsigned long long>(xrand),
                cfg::kTraversalLatency);
    options.u64("random", random_n).u64("gap_pct", gap);
    Gen gen{{fp::SplitMix64{seed ^ 0x7a5eedull}}};
    fp::SplitMix64 gaps{seed};
    bench.back_to_back = random_n / 4;
    for (std::uint64_t n = 0; n < random_n; ++n) {
      const Step s = gen.step();
      while (n >= bench.back_to_back && gap && gaps.next() % 100 < gap) bench.cycle(nullptr);
      bench.cycle(&s);
    }
    bench.drain();
    std::printf("latency: %ld cycles from valid_i to valid_o (traversal.latency %u)\n", bench.latency,
                cfg::kTraversalLatency);
    std::printf("throughput: %.4f cycles per step back to back\n", bench.cycles_per_step());
    std::printf("steps %llu (children visited %llu, near child 1 first %llu) compared %llu mismatches %llu cycles %llu\n",
                static_cast<unsigned long long>(bench.sent), static_cast<unsigned long long>(bench.visits),
                static_cast<unsigned long long>(bench.near1), static_cast<unsigned long long>(bench.compared),
                static_cast<unsigned long long>(bench.mismatches), static_cast<unsigned long long>(bench.cycle_));
  }
  const double cps = bench.cycles_per_step();
  const bool pass = bench.mismatches == 0 && bench.compared == bench.sent && bench.compared > 0 &&
                    (cps < 0 || cps == 1.0);
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  if (!json_path.empty() && !write_result(json_path, argc, argv, bench, seed, xrand, options, pass)) return 2;
  return pass ? 0 : 1;
}
