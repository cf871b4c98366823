// Co-simulation of rtl/fp_{add,mul,rec,cmp}.sv against the integer reference
// (cpp/model/fp32.cpp), every output bit compared, tags checked, no result lost or extra.
//
//   fp_cosim [--seed S] [--random N] [--special] [--rec-exp E,E,...] [--gap PCT]
//   fp_cosim --replay OP A B        (OP: add sub mul rec cmp; A, B hex bit patterns)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "../cosim_util.hpp"
#include "Vfp_cosim_top.h"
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
};

struct UnitStats {
  const char* name;
  std::uint64_t compared = 0, mismatches = 0;
  std::deque<Vec> pending;
};

class Bench {
 public:
  explicit Bench(const char* argv0) : argv0_(argv0) {
    top_.rst_ni = 0;
    top_.valid_i = 0;
    for (int i = 0; i < 4; ++i) tick();
    top_.rst_ni = 1;
  }

  // One cycle: apply inputs, sample the outputs of this cycle, then the rising edge.
  void cycle(const Vec* v) {
    top_.valid_i = v != nullptr;
    if (v) {
      top_.a_i = v->a;
      top_.b_i = v->b;
      top_.sub_i = v->sub;
      top_.tag_i = v->tag;
      for (auto* u : {&add_, &mul_, &rec_, &cmp_}) u->pending.push_back(*v);
    }
    top_.clk_i = 0;
    top_.eval();
    check_outputs();
    top_.clk_i = 1;
    top_.eval();
  }

  void drain() {
    for (int i = 0; i < 64; ++i) cycle(nullptr);
    for (auto* u : {&add_, &mul_, &rec_, &cmp_}) {
      if (!u->pending.empty()) {
        std::printf("FAIL %s: %zu results lost\n", u->name, u->pending.size());
        ++u->mismatches;
      }
    }
  }

  int report(bool print) const {
    std::uint64_t bad = 0;
    for (const auto* u : {&add_, &mul_, &rec_, &cmp_}) {
      if (print) std::printf("  %-3s vectors %12llu  mismatches %llu\n", u->name,
                             static_cast<unsigned long long>(u->compared),
                             static_cast<unsigned long long>(u->mismatches));
      bad += u->mismatches;
    }
    return bad ? 1 : 0;
  }

 private:
  void tick() {
    top_.clk_i = 0;
    top_.eval();
    top_.clk_i = 1;
    top_.eval();
  }

  bool take(UnitStats& u, bool valid, std::uint16_t tag, Vec& v) {
    if (!valid) return false;
    if (u.pending.empty()) {
      std::printf("FAIL %s: result without a request (tag %u)\n", u.name, tag);
      ++u.mismatches;
      return false;
    }
    v = u.pending.front();
    u.pending.pop_front();
    ++u.compared;
    if (tag != v.tag) {
      std::printf("FAIL %s: tag %u, expected %u\n", u.name, tag, v.tag);
      ++u.mismatches;
    }
    return true;
  }

  void fail(UnitStats& u, const char* op, const Vec& v, const std::string& got,
            const std::string& want) {
    if (++u.mismatches <= 10) {
      std::printf("MISMATCH %s a=0x%08x b=0x%08x rtl=%s model=%s\n  replay: %s --replay %s 0x%08x 0x%08x\n",
                  op, v.a, v.b, got.c_str(), want.c_str(), argv0_, op, v.a, v.b);
    }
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
      if (top_.add_y_o != want) fail(add_, v.sub ? "sub" : "add", v, hex(top_.add_y_o), hex(want));
    }
    if (take(mul_, top_.mul_valid_o, top_.mul_tag_o, v)) {
      const bits want = fp::mul(v.a, v.b);
      if (top_.mul_y_o != want) fail(mul_, "mul", v, hex(top_.mul_y_o), hex(want));
    }
    if (take(rec_, top_.rec_valid_o, top_.rec_tag_o, v)) {
      const bits want = fp::rec(v.a);
      if (top_.rec_y_o != want) fail(rec_, "rec", v, hex(top_.rec_y_o), hex(want));
    }
    if (take(cmp_, top_.cmp_valid_o, top_.cmp_tag_o, v)) {
      const bool lt = fp::lt(v.a, v.b), le = fp::le(v.a, v.b), eq = fp::eq(v.a, v.b);
      const bits mn = fp::min(v.a, v.b), mx = fp::max(v.a, v.b);
      if (top_.cmp_lt_o != lt || top_.cmp_le_o != le || top_.cmp_eq_o != eq ||
          top_.cmp_min_o != mn || top_.cmp_max_o != mx) {
        char got[96], want[96];
        std::snprintf(got, sizeof got, "lt%d le%d eq%d min 0x%08x max 0x%08x", top_.cmp_lt_o,
                      top_.cmp_le_o, top_.cmp_eq_o, top_.cmp_min_o, top_.cmp_max_o);
        std::snprintf(want, sizeof want, "lt%d le%d eq%d min 0x%08x max 0x%08x", lt, le, eq, mn, mx);
        fail(cmp_, "cmp", v, got, want);
      }
    }
  }

  const char* argv0_;
  Vfp_cosim_top top_;
  UnitStats add_{"add"}, mul_{"mul"}, rec_{"rec"}, cmp_{"cmp"};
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

int main(int argc, char** argv) {
  Verilated::commandArgs(argc, argv);
  std::uint64_t seed = 1, random_n = 0;
  unsigned gap = 20;
  bool special = false;
  std::vector<int> rec_exps;
  for (verif::ArgWalk a(argc, argv); a.more(); a.step()) {
    if (a.is("--seed")) seed = a.u64();
    else if (a.is("--random")) random_n = a.u64();
    else if (a.is("--special")) special = true;
    else if (a.is("--rec-exp")) rec_exps = parse_list(a.value());
    else if (a.is("--gap")) gap = a.u32();
    else if (a.is("--replay")) {
      const std::string op = a.value();
      const bits x = static_cast<bits>(std::strtoul(a.value(), nullptr, 16));
      const bits y = static_cast<bits>(std::strtoul(a.value(), nullptr, 16));
      Bench bench(argv[0]);
      const Vec v{x, y, op == "sub", 0};
      bench.cycle(&v);
      bench.drain();
      std::printf("replay %s a=0x%08x b=0x%08x\n", op.c_str(), x, y);
      return bench.report(true);
    } else if (!a.verilator_arg()) a.unknown();
  }
  std::printf("fp_cosim: seed %llu gap %u%%\n", static_cast<unsigned long long>(seed), gap);
  Bench bench(argv[0]);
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
  const int rc = bench.report(true);
  std::printf("%s\n", rc ? "FAIL" : "PASS");
  return rc;
}
