// Helpers shared by the Verilator co-simulation harnesses (verif/*/*_cosim.cpp): the hex form
// of a failing vector that --replay reads back, random operand classes, and the command-line
// walker (a missing value after a flag exits with code 2).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "model/fp32.hpp"
#include "model/fp32_verify.hpp"
#include "verilated.h"

namespace trisect::verif {

using fp::bits;

// "0000abcd,3f800000,..." - the words of a vector as printed beside a mismatch.
inline std::string words_hex(const std::vector<bits>& w) {
  std::string s;
  char buf[16];
  for (std::size_t i = 0; i < w.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%08x", i ? "," : "", w[i]);
    s += buf;
  }
  return s;
}

// The inverse of words_hex (any separator).
inline std::vector<bits> parse_words(const char* s) {
  std::vector<bits> w;
  for (const char* p = s; *p;) {
    char* end;
    w.push_back(static_cast<bits>(std::strtoul(p, &end, 16)));
    if (end == p) break;
    p = *end ? end + 1 : end;
  }
  return w;
}

// Random stimulus on a seeded SplitMix64: uniform doubles, floats in a range, bit patterns
// of floats, and the special values of fp::special_values().
struct Rand {
  fp::SplitMix64 rng;
  std::uint64_t u64() { return rng.next(); }
  double uni() { return static_cast<double>(u64() >> 11) * 0x1p-53; }
  float f(double lo, double hi) { return static_cast<float>(lo + (hi - lo) * uni()); }
  static bits b(float x) { return fp::from_float(x); }
  bits special() {
    static const std::vector<bits> sv = fp::special_values();
    return sv[u64() % sv.size()];
  }
};

// Registers without reset start from random values (the harnesses are built with
// --x-initial unique), seeded so that a run can be repeated: any that leaks into an output
// after reset shows up as a mismatch.
inline void randomize_unreset_state(std::uint64_t xrand) {
  Verilated::randReset(2);
  Verilated::randSeed(static_cast<int>(xrand & 0x7fffffff));
}

// `cycles` clock edges with the inputs as they are, then reset released (rst_ni, active low).
template <class Top>
void reset(Top* top, int cycles) {
  top->rst_ni = 0;
  for (int i = 0; i < cycles; ++i) {
    top->clk_i = 0;
    top->eval();
    top->clk_i = 1;
    top->eval();
  }
  top->rst_ni = 1;
}

// for (ArgWalk a(argc, argv); a.more(); a.step()) { if (a.is("--seed")) seed = a.u64(); ... }
class ArgWalk {
 public:
  ArgWalk(int argc, char** argv) : argc_(argc), argv_(argv) {}
  bool more() const { return i_ < argc_; }
  void step() { ++i_; }
  const std::string& flag() {
    cur_ = argv_[i_];
    return cur_;
  }
  bool is(const char* name) { return flag() == name; }
  // The value after the current flag.
  const char* value() {
    if (i_ + 1 >= argc_) {
      std::fprintf(stderr, "missing value after %s\n", argv_[i_]);
      std::exit(2);
    }
    return argv_[++i_];
  }
  std::uint64_t u64() { return std::strtoull(value(), nullptr, 0); }
  unsigned u32() { return static_cast<unsigned>(std::strtoul(value(), nullptr, 0)); }
  // Verilator's own +verilator+... arguments are left to Verilated::commandArgs.
  bool verilator_arg() { return flag().rfind("+verilator", 0) == 0; }
  [[noreturn]] void unknown() {
    std::fprintf(stderr, "unknown argument %s\n", argv_[i_]);
    std::exit(2);
  }

 private:
  int argc_;
  char** argv_;
  int i_ = 1;
  std::string cur_;
};

}  // namespace trisect::verif
