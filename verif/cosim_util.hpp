// Helpers shared by the Verilator co-simulation harnesses (verif/*/*_cosim.cpp): the hex form
// of a failing vector that --replay reads back, random operand classes, the command-line
// walker (a missing value after a flag exits with code 2) and the JSON result file
// (--json PATH; schema in docs/rtl.md).
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "model/fp32.hpp"
#include "model/fp32_verify.hpp"
#include "trisect_config.hpp"
#include "verilated.h"

// Pipeline depths of the build: the Verilator build passes -G<Unit>Stages and the same value
// as -DIU_<UNIT>_STAGES; without them the RTL and the harness take the configured depths.
#ifndef IU_ADD_STAGES
#define IU_ADD_STAGES (trisect::cfg::kIuAddStages)
#endif
#ifndef IU_MUL_STAGES
#define IU_MUL_STAGES (trisect::cfg::kIuMulStages)
#endif
#ifndef IU_REC_STAGES
#define IU_REC_STAGES (trisect::cfg::kIuRecStages)
#endif
#ifndef IU_CMP_STAGES
#define IU_CMP_STAGES (trisect::cfg::kIuCmpStages)
#endif

namespace trisect::verif {

struct StageParams {
  unsigned add = IU_ADD_STAGES, mul = IU_MUL_STAGES, rec = IU_REC_STAGES, cmp = IU_CMP_STAGES;
};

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

// A JSON object written key by key, in insertion order (the harness results of docs/rtl.md).
class JsonObject {
 public:
  JsonObject& raw(const std::string& key, const std::string& json) {
    body_ += (body_.empty() ? "" : ", ") + quote(key) + ": " + json;
    return *this;
  }
  JsonObject& str(const std::string& key, const std::string& v) { return raw(key, quote(v)); }
  JsonObject& u64(const std::string& key, std::uint64_t v) { return raw(key, std::to_string(v)); }
  JsonObject& i64(const std::string& key, long long v) { return raw(key, std::to_string(v)); }
  JsonObject& num(const std::string& key, double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return raw(key, buf);
  }
  JsonObject& boolean(const std::string& key, bool v) { return raw(key, v ? "true" : "false"); }
  JsonObject& null(const std::string& key) { return raw(key, "null"); }
  JsonObject& obj(const std::string& key, const JsonObject& v) { return raw(key, v.dump()); }
  std::string dump() const { return "{" + body_ + "}"; }

  static std::string quote(const std::string& s) {
    std::string q = "\"";
    for (const unsigned char c : s) {
      if (c == '"' || c == '\\') {
        q += '\\';
        q += static_cast<char>(c);
      } else if (c < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        q += buf;
      } else {
        q += static_cast<char>(c);
      }
    }
    return q + "\"";
  }

 private:
  std::string body_;
};

// {"measured": m, "expected": e}; a measurement that was not taken (m < 0) is null.
inline JsonObject measured(double m, double e) {
  JsonObject o;
  if (m < 0) o.null("measured");
  else o.num("measured", m);
  return o.num("expected", e);
}

// The command line as run, for the result file.
inline std::string argv_json(int argc, char** argv) {
  std::string s = "[";
  for (int i = 0; i < argc; ++i) s += (i ? ", " : "") + JsonObject::quote(argv[i]);
  return s + "]";
}

// Writes `obj` to `path` through a temporary sibling renamed into place, so that a reader
// never sees half a file. Returns false (after a message) when the file cannot be written.
inline bool write_json(const std::string& path, const JsonObject& obj) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) {
    std::perror(tmp.c_str());
    return false;
  }
  const std::string text = obj.dump() + "\n";
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::perror(path.c_str());
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

// The first failure of a run: what was compared and the command that replays it alone.
struct FirstMismatch {
  bool set = false;
  std::string op, detail, replay;
  void note(const std::string& o, const std::string& d, const std::string& r) {
    if (set) return;
    set = true;
    op = o;
    detail = d;
    replay = r;
  }
  void to_json(JsonObject& out) const {
    if (!set) {
      out.null("first_mismatch");
      return;
    }
    JsonObject m;
    m.str("op", op).str("detail", detail);
    if (replay.empty()) m.null("replay");
    else m.str("replay", replay);
    out.obj("first_mismatch", m);
  }
};

// A harness's failure counts, its first failure and the first few printed. A mismatch is a
// result whose bits differ from the model's; a protocol error a result lost, duplicated, out
// of order, late or early, or an output that is not zero while invalid. `mismatches` counts
// both.
struct Failures {
  static constexpr std::uint64_t kPrinted = 10;
  std::uint64_t mismatches = 0, protocol_errors = 0;
  FirstMismatch first;

  void mismatch(const std::string& op, const std::string& detail, const std::string& replay) {
    first.note(op, detail, replay);
    if (++mismatches <= kPrinted)
      std::printf("MISMATCH %s\n  replay: %s\n", detail.c_str(), replay.c_str());
  }
  void protocol_error(const std::string& msg, std::uint64_t n = 1) {
    protocol_errors += n;
    mismatches += n;
    first.note("protocol", msg, "");
    if (protocol_errors <= kPrinted) std::printf("FAIL: %s\n", msg.c_str());
  }
};

inline constexpr const char* kSchema = "trisect.cosim/1";

}  // namespace trisect::verif
