// Co-simulation of rtl/trisect_iu.sv against model::intersect_ref / intersect_folded_ref / cull_ref
// (cpp/model/intersect.hpp). Every output bit of every result is compared; a scoreboard keyed
// by tag checks that no result is lost, duplicated or altered under random input gaps and
// random output backpressure; throughput and latency are measured.
//
//   iu_cosim [--seed S] [--random N] [--cull-frac PCT] [--gap PCT] [--stall PCT]
//            [--stream FILE ...] [--perf N] [--xrand SEED] [--json PATH]
//   iu_cosim --replay tri W0,W1,...,W17   (ray o,d,tmin,tmax; v0,v1,v2; id - hex words)
//   iu_cosim --replay cull W0,...,W21     (4 planes n0,n1,n2,d; lo; hi - hex words)
//
// Built once per configuration with -GFold=F -GCull=C and -DIU_FOLD=F -DIU_CULL=C (and the
// -G<Unit>Stages of a depth variant, src/trisect/hw/cosim.py). --json PATH writes the result
// in the schema of docs/rtl.md ("trisect.cosim/1"); stdout is for people only.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <string>
#include <vector>

#include "../cosim_util.hpp"
#include "Vtrisect_iu.h"
#include "model/fp32.hpp"
#include "model/fp32_verify.hpp"
#include "model/intersect.hpp"
#include "trisect_config.hpp"
#include "verilated.h"

#ifndef IU_FOLD
#error "IU_FOLD must be defined (1 or 2) to match the -GFold of the build"
#endif
#ifndef IU_CULL
#error "IU_CULL must be defined (0 or 1) to match the -GCull of the build"
#endif
namespace fp = trisect::fp;
namespace model = trisect::model;
namespace verif = trisect::verif;
namespace cfg = trisect::cfg;
using fp::bits;

namespace {

constexpr unsigned kTags = cfg::kIuTags;
const verif::StageParams kStages;
// Cycles from acceptance to out_valid_o with an empty output FIFO.
const unsigned kLatency =
    cfg::iu_pipeline_latency(IU_FOLD, kStages.add, kStages.mul, kStages.rec, kStages.cmp) + 1;

// Where a request comes from: the random triangles, the random culls, the scene streams.
enum Origin { kTri, kCull, kStream, kOrigins };
const char* const kOriginName[kOrigins] = {"tri", "cull", "stream"};

// One request in the harness's own flat form: 18 words (triangle) or 22 words (cull).
struct Req {
  bool cull = false;
  Origin origin = kTri;
  std::vector<bits> w;
  unsigned tag = 0;
  std::uint64_t accept_cycle = 0;
};

struct Expect {
  bool hit, outside;
  bits t, u, v, id;
};

model::Ray ray_of(const Req& r) {
  return {{r.w[0], r.w[1], r.w[2]}, {r.w[3], r.w[4], r.w[5]}, r.w[6], r.w[7]};
}
model::Tri tri_of(const Req& r) {
  return {{r.w[8], r.w[9], r.w[10]}, {r.w[11], r.w[12], r.w[13]}, {r.w[14], r.w[15], r.w[16]}};
}

Expect expected(const Req& r) {
  if (r.cull) {
    model::Frustum f;
    for (int k = 0; k < 4; ++k) f.planes[k] = {{r.w[4 * k], r.w[4 * k + 1], r.w[4 * k + 2]}, r.w[4 * k + 3]};
    const model::Box b{{r.w[16], r.w[17], r.w[18]}, {r.w[19], r.w[20], r.w[21]}};
    const auto c = model::cull_ref(f, b);
    return {false, c.outside, 0, 0, 0, 0};
  }
  const auto m = IU_FOLD == 2 ? model::intersect_folded_ref(ray_of(r), tri_of(r))
                              : model::intersect_ref(ray_of(r), tri_of(r));
  return {m.hit, false, m.t, m.u, m.v, r.w[17]};
}

// ---- stimulus -------------------------------------------------------------------------
struct Gen : verif::Rand {
  // A value of a random class: mostly tame, sometimes huge/tiny/special/raw bits.
  bits coord(double scale) {
    const unsigned c = u64() % 100;
    if (c < 80) return b(f(-scale, scale));
    if (c < 88) return b(std::ldexp(f(-1, 1), static_cast<int>(u64() % 121) - 60));
    if (c < 94) return special();
    return static_cast<bits>(u64());
  }

  Req triangle() {
    Req r;
    r.w.assign(18, 0);
    const unsigned kind = u64() % 100;
    const double scale = std::ldexp(1.0, static_cast<int>(u64() % 9) - 4);
    float v[3][3], o[3], d[3];
    for (auto& vi : v)
      for (auto& c : vi) c = f(-scale, scale);
    for (auto& c : o) c = f(-4 * scale, 4 * scale);
    // target point in barycentric coordinates: inside, on an edge, at a vertex, outside
    double bu = uni(), bv = uni();
    if (bu + bv > 1 && (u64() & 1)) { bu = 1 - bu; bv = 1 - bv; }
    const unsigned where = u64() % 10;
    if (where == 0) bu = 0;
    else if (where == 1) bv = 0;
    else if (where == 2) bv = 1 - bu;
    else if (where == 3) { bu = (u64() & 1) ? 1.0 : 0.0; bv = 0; }
    for (int i = 0; i < 3; ++i) {
      const double p = v[0][i] + bu * (v[1][i] - v[0][i]) + bv * (v[2][i] - v[0][i]);
      d[i] = static_cast<float>(p - o[i]);
    }
    if (kind < 8) {           // degenerate: repeated vertex or collinear vertices
      for (int i = 0; i < 3; ++i) v[2][i] = (u64() & 1) ? v[0][i] : 0.5f * (v[0][i] + v[1][i]);
    } else if (kind < 14) {   // ray parallel to the triangle plane: d along an edge
      for (int i = 0; i < 3; ++i) d[i] = v[1][i] - v[0][i];
    } else if (kind < 16) {   // zero direction
      d[0] = d[1] = d[2] = 0.0f;
    }
    for (int i = 0; i < 3; ++i) {
      r.w[i] = b(o[i]);
      r.w[3 + i] = b(d[i]);
      r.w[8 + i] = b(v[0][i]);
      r.w[11 + i] = b(v[1][i]);
      r.w[14 + i] = b(v[2][i]);
    }
    r.w[6] = b(0.0f);
    r.w[7] = fp::kPosInf;
    const unsigned tk = u64() % 10;
    if (tk == 0) r.w[6] = b(f(0, 2));
    if (tk == 1) r.w[7] = b(f(0, 2));
    if (kind >= 16 && kind < 24) {  // huge / tiny coordinates: scale everything by 2^k
      const int k = static_cast<int>(u64() % 200) - 100;
      for (int i : {0, 1, 2, 8, 9, 10, 11, 12, 13, 14, 15, 16})
        r.w[i] = b(static_cast<float>(std::ldexp(static_cast<double>(fp::to_float(r.w[i])), k)));
    } else if (kind >= 24 && kind < 30) {  // special values sprinkled in
      for (int n = 1 + u64() % 3; n > 0; --n) r.w[u64() % 17] = special();
    } else if (kind >= 30 && kind < 34) {  // uniform bit patterns everywhere
      for (int i = 0; i < 17; ++i) r.w[i] = static_cast<bits>(u64());
    } else if (kind >= 34 && kind < 44) {  // t exactly at the bounds: tmin = t or tmax = t
      const auto m = model::intersect_ref(ray_of(r), tri_of(r));
      if (u64() & 1) r.w[6] = m.t; else r.w[7] = m.t;
    }
    r.w[17] = static_cast<bits>(u64());
    return r;
  }

  Req cull() {
    Req r;
    r.cull = true;
    r.origin = kCull;
    r.w.assign(22, 0);
    const unsigned kind = u64() % 10;
    for (int k = 0; k < 4; ++k) {
      for (int i = 0; i < 3; ++i) r.w[4 * k + i] = b(f(-1, 1));
      r.w[4 * k + 3] = b(f(-4, 4));
    }
    for (int i = 0; i < 3; ++i) {
      float lo = f(-4, 4), hi = f(-4, 4);
      if (lo > hi) std::swap(lo, hi);
      r.w[16 + i] = b(lo);
      r.w[19 + i] = b(hi);
    }
    if (kind == 0) for (auto& x : r.w) x = coord(4.0);
    if (kind == 1) for (int n = 1 + u64() % 3; n > 0; --n) r.w[u64() % 22] = special();
    if (kind == 2) {  // a plane through a box corner: s = 0 exactly is "inside"
      const int k = u64() % 4;
      r.w[4 * k + 3] = 0;
      for (int i = 0; i < 3; ++i) r.w[16 + i] = r.w[19 + i] = 0;
    }
    return r;
  }
};

// ---- the bench ----------------------------------------------------------------------------
class Bench : public verif::Failures {
 public:
  Bench(const char* argv0, std::uint64_t xrand) : argv0_(argv0), xrand_(xrand) {
    verif::randomize_unreset_state(xrand);
    top_ = new Vtrisect_iu;
    top_->in_valid_i = 0;
    top_->out_ready_i = 0;
    verif::reset(top_, 3);
    tag_q_.resize(kTags);
  }
  ~Bench() { delete top_; }

  std::uint64_t cycle_ = 0, accepted = 0, compared = 0, tri_n = 0, cull_n = 0, hits = 0,
                outside_n = 0;
  std::uint64_t op_vectors[kOrigins] = {}, op_mismatches[kOrigins] = {};
  long first_latency = -1;
  std::vector<std::uint64_t> accept_cycles;
  bool record_accepts = false;

  // One cycle: `req` offered (nullptr: in_valid low), out_ready as given. Returns true if the
  // request was accepted in this cycle.
  bool cycle(Req* req, bool out_ready) {
    top_->in_valid_i = req != nullptr;
    if (req) drive(*req);
    top_->out_ready_i = out_ready;
    top_->clk_i = 0;
    top_->eval();
    const bool acc = req && top_->in_ready_o;
    check_output(out_ready);
    if (acc) {
      req->accept_cycle = cycle_;
      tag_q_[req->tag].push_back(*req);
      order_.push_back(req->tag);
      ++accepted;
      (req->cull ? cull_n : tri_n)++;
      if (record_accepts) accept_cycles.push_back(cycle_);
    }
    top_->clk_i = 1;
    top_->eval();
    ++cycle_;
    return acc;
  }

  void drain() {
    for (int i = 0; i < 200; ++i) cycle(nullptr, true);
    std::size_t lost = 0;
    for (auto& q : tag_q_) lost += q.size();
    if (lost) protocol_error(std::to_string(lost) + " results lost", lost);
  }

  bool idle() const { return order_.empty(); }

 private:
  void drive(const Req& r) {
    top_->in_tag_i = r.tag;
    top_->in_cull_i = r.cull;
    if (!r.cull) {
      for (int i = 0; i < 3; ++i) {
        top_->ray_o_i[i] = r.w[i];
        top_->ray_d_i[i] = r.w[3 + i];
        top_->tri_v0_i[i] = r.w[8 + i];
        top_->tri_v1_i[i] = r.w[11 + i];
        top_->tri_v2_i[i] = r.w[14 + i];
      }
      top_->ray_tmin_i = r.w[6];
      top_->ray_tmax_i = r.w[7];
      top_->tri_id_i = r.w[17];
    } else {
      for (int k = 0; k < 16; ++k) top_->cull_plane_i[k] = r.w[k];
      for (int i = 0; i < 3; ++i) {
        top_->cull_lo_i[i] = r.w[16 + i];
        top_->cull_hi_i[i] = r.w[19 + i];
      }
    }
  }

  void check_output(bool out_ready) {
    if (!top_->out_valid_o) {
      // no X (random-initialized state) may reach the outputs: idle outputs are zero
      if (top_->out_hit_o || top_->out_t_o || top_->out_u_o || top_->out_v_o || top_->out_id_o ||
          top_->out_outside_o || top_->out_tag_o || top_->out_cull_o)
        protocol_error("non-zero outputs while out_valid_o is low (cycle " +
                       std::to_string(cycle_) + ")");
      return;
    }
    if (!out_ready) return;
    const unsigned tag = top_->out_tag_o;
    if (tag_q_[tag].empty()) {
      protocol_error("result with tag " + std::to_string(tag) +
                     " that has no request in flight (duplicate?)");
      return;
    }
    const Req r = tag_q_[tag].front();
    tag_q_[tag].pop_front();
    if (order_.empty() || order_.front() != tag) {
      protocol_error("result out of acceptance order (tag " + std::to_string(tag) + ")");
    } else {
      order_.pop_front();
    }
    if (first_latency < 0) first_latency = static_cast<long>(cycle_ - r.accept_cycle);
    ++compared;
    const Expect e = expected(r);
    hits += e.hit;
    outside_n += e.outside;
    const bool ok = top_->out_cull_o == r.cull && top_->out_hit_o == e.hit &&
                    top_->out_outside_o == e.outside && top_->out_t_o == e.t &&
                    top_->out_u_o == e.u && top_->out_v_o == e.v && top_->out_id_o == e.id;
    ++op_vectors[r.origin];
    if (ok) return;
    ++op_mismatches[r.origin];
    char detail[320];
    std::snprintf(detail, sizeof detail,
                  "%s tag %u: rtl hit=%d outside=%d t=%08x u=%08x v=%08x id=%08x cull=%d; "
                  "model hit=%d outside=%d t=%08x u=%08x v=%08x id=%08x",
                  kOriginName[r.origin], tag, top_->out_hit_o, top_->out_outside_o, top_->out_t_o,
                  top_->out_u_o, top_->out_v_o, top_->out_id_o, top_->out_cull_o, e.hit, e.outside,
                  e.t, e.u, e.v, e.id);
    const std::string replay = std::string(argv0_) + " --xrand " + std::to_string(xrand_) +
                               " --replay " + (r.cull ? "cull " : "tri ") + verif::words_hex(r.w);
    mismatch(kOriginName[r.origin], detail, replay);
  }

  const char* argv0_;
  std::uint64_t xrand_;
  Vtrisect_iu* top_;
  std::vector<std::deque<Req>> tag_q_;
  std::deque<unsigned> order_;
};

// Offers a request until accepted, with random idle cycles before it (gap) and random
// output backpressure (stall) every cycle.
struct Driver {
  Bench& bench;
  fp::SplitMix64 rng;
  unsigned gap, stall;
  unsigned next_tag = 0;
  bool ready() { return !(stall && rng.next() % 100 < stall); }
  void send(Req r) {
    r.tag = next_tag++ % kTags;
    while (gap && rng.next() % 100 < gap) bench.cycle(nullptr, ready());
    while (!bench.cycle(&r, ready())) {}
  }
};

bool load_stream(const std::string& path, std::vector<Req>& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::vector<bits> w(18);
  while (in.read(reinterpret_cast<char*>(w.data()), 18 * 4)) {
    Req r;
    r.origin = kStream;
    r.w = w;
    out.push_back(r);
  }
  return true;
}

}  // namespace

// Throughput and latency of the perf run; -1 where it did not run.
// Its comparisons count with the main run's in the result file.
struct Perf {
  std::uint64_t requests = 0, compared = 0, mismatches = 0, protocol_errors = 0, cycles = 0;
  std::uint64_t op_vectors[kOrigins] = {}, op_mismatches[kOrigins] = {};
  double cycles_per_request = -1;
  long latency = -1;
  bool steady = true;
  verif::FirstMismatch first;
};

bool write_result(const std::string& path, int argc, char** argv, const Bench& bench,
                  const Perf& perf, std::uint64_t seed, std::uint64_t xrand,
                  const verif::JsonObject& options, bool pass) {
  verif::JsonObject out, params, ops, units, iu;
  params.u64("Fold", IU_FOLD).u64("Cull", IU_CULL).u64("TagBits", cfg::kIuTagBits)
      .u64("AddStages", kStages.add).u64("MulStages", kStages.mul).u64("RecStages", kStages.rec)
      .u64("CmpStages", kStages.cmp);
  for (int o = 0; o < kOrigins; ++o)
    ops.obj(kOriginName[o],
            verif::JsonObject().u64("vectors", bench.op_vectors[o] + perf.op_vectors[o])
                .u64("mismatches", bench.op_mismatches[o] + perf.op_mismatches[o]));
  iu.obj("latency", verif::measured(perf.latency, kLatency))
      .obj("cycles_per_request", verif::measured(perf.cycles_per_request, IU_FOLD))
      .boolean("steady", perf.steady).u64("perf_requests", perf.requests)
      .u64("perf_mismatches", perf.mismatches);
  units.obj("iu", iu);
  out.str("schema", verif::kSchema).str("harness", "iu_cosim").str("top", "trisect_iu")
      .raw("argv", verif::argv_json(argc, argv)).u64("seed", seed).u64("xrand", xrand)
      .obj("parameters", params).obj("options", options).obj("ops", ops)
      .u64("protocol_errors", bench.protocol_errors + perf.protocol_errors).obj("units", units)
      .u64("vectors", bench.compared + perf.compared)
      .u64("mismatches", bench.mismatches + perf.mismatches);
  (perf.first.set ? perf.first : bench.first).to_json(out);
  out.u64("cycles", bench.cycle_ + perf.cycles).u64("hits", bench.hits).u64("outside", bench.outside_n)
      .boolean("pass", pass);
  return verif::write_json(path, out);
}

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  std::uint64_t seed = 1, random_n = 0, perf_n = 0, xrand = 12345;
  unsigned gap = 25, stall = 30, cull_frac = 10;
  std::vector<std::string> streams;
  std::string json_path, replay_kind, replay_words;
  for (verif::ArgWalk a(argc, argv); a.more(); a.step()) {
    if (a.is("--seed")) seed = a.u64();
    else if (a.is("--random")) random_n = a.u64();
    else if (a.is("--perf")) perf_n = a.u64();
    else if (a.is("--gap")) gap = a.u32();
    else if (a.is("--stall")) stall = a.u32();
    else if (a.is("--cull-frac")) cull_frac = a.u32();
    else if (a.is("--xrand")) xrand = a.u64();
    else if (a.is("--stream")) streams.push_back(a.value());
    else if (a.is("--json")) json_path = a.value();
    else if (a.is("--replay")) {
      replay_kind = a.value();
      replay_words = a.value();
    } else if (!a.verilator_arg()) a.unknown();
  }
  verif::JsonObject options;
  Perf perf;
  if (!replay_kind.empty()) {
    Req r;
    r.cull = replay_kind == "cull";
    r.origin = r.cull ? kCull : kTri;
    r.w = verif::parse_words(replay_words.c_str());
    if (r.w.size() != (r.cull ? 22u : 18u)) {
      std::fprintf(stderr, "--replay %s needs %d hex words\n", replay_kind.c_str(), r.cull ? 22 : 18);
      return 2;
    }
    if (r.cull && !IU_CULL) {
      std::fprintf(stderr, "this build has Cull = 0\n");
      return 2;
    }
    Bench bench(argv[0], xrand);
    Driver drv{bench, fp::SplitMix64{seed}, 0, 0};
    drv.send(r);
    bench.drain();
    std::printf("replay: compared %llu mismatches %llu\n",
                static_cast<unsigned long long>(bench.compared),
                static_cast<unsigned long long>(bench.mismatches));
    const bool pass = bench.mismatches == 0 && bench.compared == 1;
    options.str("replay", replay_kind);
    if (!json_path.empty() && !write_result(json_path, argc, argv, bench, perf, seed, xrand, options, pass))
      return 2;
    return pass ? 0 : 1;
  }
  if (!IU_CULL) cull_frac = 0;
  std::printf("iu_cosim Fold=%d Cull=%d: seed %llu gap %u%% stall %u%% cull %u%% xrand %llu\n",
              IU_FOLD, IU_CULL, static_cast<unsigned long long>(seed), gap, stall, cull_frac,
              static_cast<unsigned long long>(xrand));

  // Throughput and latency: no gaps, no backpressure, back-to-back requests.
  if (perf_n) {
    Bench bench(argv[0], xrand);
    Gen gen{{fp::SplitMix64{seed ^ 0xf00dull}}};
    Driver drv{bench, fp::SplitMix64{seed}, 0, 0};
    bench.record_accepts = true;
    for (std::uint64_t n = 0; n < perf_n; ++n) drv.send(IU_CULL && n % 7 == 3 ? gen.cull() : gen.triangle());
    bench.drain();
    const auto& ac = bench.accept_cycles;
    for (std::size_t i = 1; i < ac.size(); ++i) perf.steady &= (ac[i] - ac[i - 1]) == IU_FOLD;
    perf.requests = ac.size();
    if (ac.size() > 1) perf.cycles_per_request = double(ac.back() - ac.front()) / double(ac.size() - 1);
    perf.latency = bench.first_latency;
    perf.compared = bench.compared;
    perf.cycles = bench.cycle_;
    perf.mismatches = bench.mismatches;
    perf.protocol_errors = bench.protocol_errors;
    for (int o = 0; o < kOrigins; ++o) {
      perf.op_vectors[o] = bench.op_vectors[o];
      perf.op_mismatches[o] = bench.op_mismatches[o];
    }
    perf.first = bench.first;
    std::printf("throughput: %llu requests, %.4f cycles per accepted request (Fold %d): %s\n",
                static_cast<unsigned long long>(perf.requests), perf.cycles_per_request, IU_FOLD,
                perf.steady ? "exactly one every Fold cycles" : "NOT steady");
    std::printf("latency: %ld cycles from acceptance to out_valid_o (expected %u)\n", perf.latency,
                kLatency);
    std::printf("perf mismatches %llu\n", static_cast<unsigned long long>(perf.mismatches));
  }

  Bench bench(argv[0], xrand);
  Gen gen{{fp::SplitMix64{seed ^ 0x5eedull}}};
  Driver drv{bench, fp::SplitMix64{seed}, gap, stall};
  for (std::uint64_t n = 0; n < random_n; ++n)
    drv.send(cull_frac && gen.u64() % 100 < cull_frac ? gen.cull() : gen.triangle());
  std::string streams_json = "[";
  for (const auto& path : streams) {
    std::vector<Req> reqs;
    if (!load_stream(path, reqs)) {
      std::fprintf(stderr, "cannot read stream %s\n", path.c_str());
      return 2;
    }
    for (auto& r : reqs) drv.send(r);
    std::printf("stream %s: %zu ray/triangle pairs\n", path.c_str(), reqs.size());
    streams_json += (streams_json.size() > 1 ? ", " : "") +
                    verif::JsonObject().str("path", path).u64("pairs", reqs.size()).dump();
  }
  bench.drain();
  std::printf("tests %llu (triangle %llu, cull %llu; hits %llu, outside %llu) compared %llu mismatches %llu cycles %llu\n",
              static_cast<unsigned long long>(bench.accepted), static_cast<unsigned long long>(bench.tri_n),
              static_cast<unsigned long long>(bench.cull_n), static_cast<unsigned long long>(bench.hits),
              static_cast<unsigned long long>(bench.outside_n), static_cast<unsigned long long>(bench.compared),
              static_cast<unsigned long long>(bench.mismatches), static_cast<unsigned long long>(bench.cycle_));
  const bool perf_ok = !perf_n || (perf.steady && perf.mismatches == 0 &&
                                   perf.latency == static_cast<long>(kLatency));
  const bool pass = perf_ok && bench.mismatches == 0 && bench.compared == bench.accepted &&
                    bench.compared + perf.requests > 0;
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  options.u64("random", random_n).u64("perf", perf_n).u64("gap_pct", gap).u64("stall_pct", stall)
      .u64("cull_pct", cull_frac).raw("streams", streams_json + "]");
  if (!json_path.empty() && !write_result(json_path, argc, argv, bench, perf, seed, xrand, options, pass))
    return 2;
  return pass ? 0 : 1;
}
