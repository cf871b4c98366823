// Co-simulation of rtl/trisect_fp_{add,mul,rec,cmp}.sv against the integer reference
// (cpp/model/fp32.cpp), every output bit compared, tags checked, no result lost or extra.
//
//   fp_cosim [--seed S] [--random N] [--special] [--rec-exp E,E,...] [--gap PCT] [--json PATH]
//   fp_cosim --replay OP A B        (OP: add sub mul rec cmp; A, B hex bit patterns)
//
// --json PATH writes the result in the schema of docs/rtl.md ("trisect.cosim/1"); stdout is
// for people only.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <utility>
#include <string>
#include <vector>

#include "../cosim_util.hpp"
#include "Vtrisect_fp_cosim_top.h"
#include "model/fp32.hpp"
#include "model/fp32_verify.hpp"
#include "verilated.h"

using trisect::fp::bits;
namespace verif = trisect::verif;
namespace fp = trisect::fp;

namespace {

struct Vec {
  bits a, b;
  bool sub;
  std::uint16_t tag;
  std::uint64_t cycle = 0;  // when it entered the units
};

// One FP unit: its results in flight and its measured latency (every result must take the
// unit's Stages cycles).
struct UnitStats {
  const char* name;
  unsigned stages;
  std::uint64_t compared = 0, mismatches = 0;
  long latency = -1;
  std::deque<Vec> pending;
};

// Vectors and mismatches per operation (add and sub share the adder).
struct OpStats {
  std::uint64_t vectors = 0, mismatches = 0;
};

class Bench {
 public:
  explicit Bench(const char* argv0) : argv0_(argv0) {
    top_.valid_i = 0;
    verif::reset(&top_, 4);
  }

  std::uint64_t cycles = 0, protocol_errors = 0;
  OpStats add_op, sub_op, mul_op, rec_op, cmp_op;
  verif::FirstMismatch first;

  // One cycle: apply inputs, sample the outputs of this cycle, then the rising edge.
  void cycle(const Vec* v) {
    top_.valid_i = v != nullptr;
    if (v) {
      top_.a_i = v->a;
      top_.b_i = v->b;
      top_.sub_i = v->sub;
      top_.tag_i = v->tag;
      Vec q = *v;
      q.cycle = cycles;
      for (auto* u : {&add_, &mul_, &rec_, &cmp_}) u->pending.push_back(q);
    }
    top_.clk_i = 0;
    top_.eval();
    check_outputs();
    top_.clk_i = 1;
    top_.eval();
    ++cycles;
  }

  void drain() {
    for (int i = 0; i < 64; ++i) cycle(nullptr);
    for (auto* u : {&add_, &mul_, &rec_, &cmp_}) {
      if (!u->pending.empty()) {
        char msg[96];
        std::snprintf(msg, sizeof msg, "%s: %zu results lost", u->name, u->pending.size());
        protocol_error(u, msg);
      }
    }
  }

  std::uint64_t mismatches() const {
    return add_op.mismatches + sub_op.mismatches + mul_op.mismatches + rec_op.mismatches +
           cmp_op.mismatches + protocol_errors;
  }
  std::uint64_t vectors() const {
    return add_op.vectors + sub_op.vectors + mul_op.vectors + rec_op.vectors + cmp_op.vectors;
  }

  void print_report() const {
    for (const auto* u : {&add_, &mul_, &rec_, &cmp_})
      std::printf("  %-3s vectors %12llu  mismatches %llu  latency %ld (Stages %u)\n", u->name,
                  static_cast<unsigned long long>(u->compared),
                  static_cast<unsigned long long>(u->mismatches), u->latency, u->stages);
    if (protocol_errors)
      std::printf("  protocol errors %llu\n", static_cast<unsigned long long>(protocol_errors));
  }

  // ops, units (latency), protocol errors, first mismatch: the result file's measurements.
  void to_json(verif::JsonObject& out) const {
    verif::JsonObject ops, units;
    const std::pair<const char*, const OpStats*> op_list[] = {
        {"add", &add_op}, {"sub", &sub_op}, {"mul", &mul_op}, {"rec", &rec_op}, {"cmp", &cmp_op}};
    for (const auto& [name, o] : op_list)
      ops.obj(name, verif::JsonObject().u64("vectors", o->vectors).u64("mismatches", o->mismatches));
    for (const auto* u : {&add_, &mul_, &rec_, &cmp_}) {
      verif::JsonObject unit;
      unit.obj("latency", verif::measured(u->latency, u->stages)).null("cycles_per_request");
      units.obj(u->name, unit);
    }
    out.obj("ops", ops).u64("protocol_errors", protocol_errors).obj("units", units)
        .u64("vectors", vectors()).u64("mismatches", mismatches());
    first.to_json(out);
    out.u64("cycles", cycles);
  }

 private:
  void protocol_error(UnitStats* u, const std::string& msg) {
    ++protocol_errors;
    if (u) ++u->mismatches;
    std::printf("FAIL %s\n", msg.c_str());
    first.note(u ? u->name : "", msg, "");
  }

  bool take(UnitStats& u, bool valid, std::uint16_t tag, Vec& v) {
    if (!valid) return false;
    if (u.pending.empty()) {
      protocol_error(&u, std::string(u.name) + ": result without a request (tag " +
                             std::to_string(tag) + ")");
      return false;
    }
    v = u.pending.front();
    u.pending.pop_front();
    ++u.compared;
    const long lat = static_cast<long>(cycles - v.cycle);
    if (u.latency < 0) u.latency = lat;
    if (lat != u.latency || lat != static_cast<long>(u.stages))
      protocol_error(&u, std::string(u.name) + ": a result after " + std::to_string(lat) +
                             " cycles, Stages " + std::to_string(u.stages));
    if (tag != v.tag)
      protocol_error(&u, std::string(u.name) + ": tag " + std::to_string(tag) + ", expected " +
                             std::to_string(v.tag));
    return true;
  }

  // Every compared vector passes through here; `describe()` gives (rtl, model) as text and
  // runs only for a mismatch (formatting every vector would dominate the run time).
  template <class Describe>
  void result(UnitStats& u, const char* op, OpStats& o, const Vec& v, bool ok, Describe describe) {
    ++o.vectors;
    if (ok) return;
    ++o.mismatches;
    const auto [got, want] = describe();
    char replay[160], detail[256];
    std::snprintf(replay, sizeof replay, "%s --replay %s 0x%08x 0x%08x", argv0_, op, v.a, v.b);
    std::snprintf(detail, sizeof detail, "%s a=0x%08x b=0x%08x rtl=%s model=%s", op, v.a, v.b,
                  got.c_str(), want.c_str());
    first.note(op, detail, replay);
    if (++u.mismatches <= 10) std::printf("MISMATCH %s\n  replay: %s\n", detail, replay);
  }

  static std::string hex(bits x) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08x", x);
    return buf;
  }

  void check_outputs() {
    Vec v;
    if (take(add_, top_.add_valid_o, top_.add_tag_o, v)) {
      const bits want = v.sub ? fp::sub(v.a, v.b) : fp::add(v.a, v.b);
      const bits got = top_.add_y_o;
      result(add_, v.sub ? "sub" : "add", v.sub ? sub_op : add_op, v, got == want,
             [&] { return std::pair{hex(got), hex(want)}; });
    }
    if (take(mul_, top_.mul_valid_o, top_.mul_tag_o, v)) {
      const bits want = fp::mul(v.a, v.b), got = top_.mul_y_o;
      result(mul_, "mul", mul_op, v, got == want, [&] { return std::pair{hex(got), hex(want)}; });
    }
    if (take(rec_, top_.rec_valid_o, top_.rec_tag_o, v)) {
      const bits want = fp::rec(v.a), got = top_.rec_y_o;
      result(rec_, "rec", rec_op, v, got == want, [&] { return std::pair{hex(got), hex(want)}; });
    }
    if (take(cmp_, top_.cmp_valid_o, top_.cmp_tag_o, v)) {
      const bool lt = fp::lt(v.a, v.b), le = fp::le(v.a, v.b), eq = fp::eq(v.a, v.b);
      const bits mn = fp::min(v.a, v.b), mx = fp::max(v.a, v.b);
      const bool ok = top_.cmp_lt_o == lt && top_.cmp_le_o == le && top_.cmp_eq_o == eq &&
                      top_.cmp_min_o == mn && top_.cmp_max_o == mx;
      result(cmp_, "cmp", cmp_op, v, ok, [&] {
        char got[96], want[96];
        std::snprintf(got, sizeof got, "lt%d le%d eq%d min 0x%08x max 0x%08x", top_.cmp_lt_o,
                      top_.cmp_le_o, top_.cmp_eq_o, top_.cmp_min_o, top_.cmp_max_o);
        std::snprintf(want, sizeof want, "lt%d le%d eq%d min 0x%08x max 0x%08x", lt, le, eq, mn, mx);
        return std::pair{std::string(got), std::string(want)};
      });
    }
  }

  const char* argv0_;
  Vtrisect_fp_cosim_top top_;
  const verif::StageParams st_;
  UnitStats add_{"add", st_.add}, mul_{"mul", st_.mul}, rec_{"rec", st_.rec}, cmp_{"cmp", st_.cmp};
};

// Feeds vectors with random input gaps (gap_pct percent of cycles idle).
struct Feeder {
  Bench& bench;
  fp::SplitMix64 rng;
  unsigned gap_pct;
  std::uint16_t tag = 0;
  void push(bits a, bits b, bool sub) {
    while (gap_pct && rng.next() % 100 < gap_pct) bench.cycle(nullptr);
    const Vec v{a, b, sub, tag++};
    bench.cycle(&v);
  }
};

std::vector<int> parse_list(const char* s) {
  std::vector<int> out;
  for (const char* p = s; *p;) {
    char* end;
    out.push_back(static_cast<int>(std::strtol(p, &end, 0)));
    p = *end ? end + 1 : end;
  }
  return out;
}

}  // namespace

// The result file: configuration, options and the bench's measurements.
bool write_result(const std::string& path, int argc, char** argv, const Bench& bench,
                  std::uint64_t seed, const verif::JsonObject& options, bool pass) {
  const verif::StageParams st;
  verif::JsonObject out, params;
  params.u64("AddStages", st.add).u64("MulStages", st.mul).u64("RecStages", st.rec)
      .u64("CmpStages", st.cmp).u64("TagBits", 16);
  out.str("schema", verif::kSchema).str("harness", "fp_cosim").str("top", "trisect_fp_cosim_top")
      .raw("argv", verif::argv_json(argc, argv)).u64("seed", seed).null("xrand")
      .obj("parameters", params).obj("options", options);
  bench.to_json(out);
  out.boolean("pass", pass);
  return verif::write_json(path, out);
}

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  std::uint64_t seed = 1, random_n = 0;
  unsigned gap = 20;
  bool special = false, replay = false;
  std::string replay_op, json_path;
  bits replay_a = 0, replay_b = 0;
  std::vector<int> rec_exps;
  std::string rec_exps_arg;
  for (verif::ArgWalk a(argc, argv); a.more(); a.step()) {
    if (a.is("--seed")) seed = a.u64();
    else if (a.is("--random")) random_n = a.u64();
    else if (a.is("--special")) special = true;
    else if (a.is("--rec-exp")) rec_exps = parse_list((rec_exps_arg = a.value()).c_str());
    else if (a.is("--gap")) gap = a.u32();
    else if (a.is("--json")) json_path = a.value();
    else if (a.is("--replay")) {
      replay = true;
      replay_op = a.value();
      replay_a = static_cast<bits>(std::strtoul(a.value(), nullptr, 16));
      replay_b = static_cast<bits>(std::strtoul(a.value(), nullptr, 16));
    } else if (!a.verilator_arg()) a.unknown();
  }
  verif::JsonObject options;
  Bench bench(argv[0]);
  if (replay) {
    options.str("replay", replay_op);
    const Vec v{replay_a, replay_b, replay_op == "sub", 0};
    bench.cycle(&v);
    bench.drain();
    std::printf("replay %s a=0x%08x b=0x%08x\n", replay_op.c_str(), replay_a, replay_b);
  } else {
    options.u64("random", random_n).boolean("special", special).str("rec_exps", rec_exps_arg)
        .u64("gap_pct", gap);
    std::printf("fp_cosim: seed %llu gap %u%%\n", static_cast<unsigned long long>(seed), gap);
    Feeder feed{bench, fp::SplitMix64{seed}, gap};
    fp::SplitMix64 rng{seed ^ 0x5eedull};

    if (special) {
      const auto sv = fp::special_values();
      for (bits a : sv)
        for (bits b : sv)
          for (int s = 0; s < 2; ++s) feed.push(a, b, s != 0);
      std::printf("special cross product: %zu x %zu values, add and sub\n", sv.size(), sv.size());
    }
    for (std::uint64_t n = 0; n < random_n; ++n) {
      bits a, b;
      const std::uint64_t r = rng.next();
      switch (r % 4) {
        case 0:  // uniform bit patterns
          a = static_cast<bits>(r >> 8);
          b = static_cast<bits>(rng.next());
          break;
        case 1: {  // tame values near 1 (exponents 120..134)
          const std::uint64_t s = rng.next();
          a = (static_cast<bits>(s) & 0x807fffffu) | static_cast<bits>(120 + (r >> 8) % 15) << 23;
          b = (static_cast<bits>(s >> 32) & 0x807fffffu) | static_cast<bits>(120 + (r >> 16) % 15) << 23;
          break;
        }
        default:  // the model's mix: underflow/overflow boundaries, cancellation, ties
          fp::random_pair(rng, a, b);
          break;
      }
      feed.push(a, b, (r >> 40) & 1);
    }
    if (random_n) std::printf("random: %llu vectors\n", static_cast<unsigned long long>(random_n));
    for (int e : rec_exps) {
      for (bits s = 0; s < 2; ++s)
        for (bits f = 0; f < (1u << 23); ++f)
          feed.push(s << 31 | static_cast<bits>(e) << 23 | f, static_cast<bits>(rng.next()), f & 1);
      std::printf("rec exhaustive: exponent %d, all 2^23 significands, both signs\n", e);
    }
    bench.drain();
  }
  bench.print_report();
  const bool pass = bench.mismatches() == 0 && bench.vectors() > 0;
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  if (!json_path.empty() && !write_result(json_path, argc, argv, bench, seed, options, pass)) return 2;
  return pass ? 0 : 1;
}
