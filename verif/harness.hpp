// What the storage, memory and control harnesses (verif/ctrl, verif/sram, verif/cache,
// verif/mem) share on top of cosim_util.hpp: the command-line flags every one of them takes,
// the Verilated top and its clock, the replay command of a failure and the frame of the JSON
// result file (docs/rtl.md). The older harnesses (verif/fp, iu, tu) keep their own copies:
// their sources key stored results.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cosim_util.hpp"
#include "verilated.h"

namespace trisect::verif {

// --seed S, --random N, --json PATH, and Verilator's +verilator+... arguments.
struct RunArgs {
  std::uint64_t seed = 1, random = 100000;
  std::string json;
};

// Walks the command line: the common flags into the result, every other one to
// `extra(ArgWalk&)`, which returns whether it took it; an unknown flag exits with code 2.
template <class Extra>
RunArgs parse_args(int argc, char** argv, Extra extra) {
  RunArgs r;
  for (ArgWalk a(argc, argv); a.more(); a.step()) {
    if (a.is("--seed")) r.seed = a.u64();
    else if (a.is("--random")) r.random = a.u64();
    else if (a.is("--json")) r.json = a.value();
    else if (!extra(a) && !a.verilator_arg()) a.unknown();
  }
  return r;
}

// A Verilated top in a context of its own (declared first: the top ends before its context).
template <class Top>
struct VerilatedTop {
  std::unique_ptr<VerilatedContext> ctx;
  std::unique_ptr<Top> top;
};

// Clock edges of the power-up reset, during which the assertions are off: until reset has
// reached every register, some still hold their random start values, and the requests computed
// from them are arbitrary (an SRAM address beyond its words, say). Two: the unit's blocks reset
// from a register loaded from rst_ni (trisect_rtu's blk_rst_n_q), so their reset takes effect
// at the second edge.
inline constexpr int kPowerUpEdges = 2;

// reset(top, cycles) with the inputs as they are, then the clock low and the inputs of the
// first cycle evaluated.
template <class Top>
void reset_and_start(Top* top, int cycles) {
  reset(top, cycles);
  top->clk_i = 0;
  top->eval();
}

// The context takes the command line (its +verilator+... arguments); the registers without
// reset start from values seeded by `xrand` (randomize_unreset_state); then the top is made and
// taken through the power-up reset. The harness's own reset follows, with the assertions on.
template <class Top>
VerilatedTop<Top> make_top(int argc, char** argv, std::uint64_t xrand) {
  VerilatedTop<Top> v;
  v.ctx = std::make_unique<VerilatedContext>();
  v.ctx->commandArgs(argc, argv);
  randomize_unreset_state(xrand);
  v.top = std::make_unique<Top>(v.ctx.get());
  if constexpr (requires { v.top->rst_ni; }) {  // a top without a reset has no power-up state
    v.ctx->assertOn(false);
    reset_and_start(v.top.get(), kPowerUpEdges);
    v.ctx->assertOn(true);
  }
  return v;
}

// One rising and one falling clock edge (clk_i), the inputs as they are.
template <class Top>
void clock_edge(Top* top) {
  top->clk_i = 1;
  top->eval();
  top->clk_i = 0;
  top->eval();
}

// "<harness> --seed S --random N": the start of the command that replays a run.
inline std::string replay_command(const char* argv0, const RunArgs& r) {
  return std::string(argv0) + " --seed " + std::to_string(r.seed) + " --random " + std::to_string(r.random);
}

// {"vectors": n, "mismatches": mm}: one entry of a result's "ops".
inline JsonObject op_result(std::uint64_t vectors, std::uint64_t mismatches) {
  return JsonObject().u64("vectors", vectors).u64("mismatches", mismatches);
}

// A result's "counters", {"<name>": {"model": m, "rtl": r}, ...}: `differ` counts the entries
// whose two numbers differ, each also reported as mism("counters", "<name>: model m, RTL r").
struct CounterTable {
  JsonObject json;
  std::uint64_t differ = 0;
  template <class Mism>
  void add(const std::string& name, std::uint64_t model, std::uint64_t rtl, Mism&& mism) {
    json.obj(name, JsonObject().u64("model", model).u64("rtl", rtl));
    if (model == rtl) return;
    ++differ;
    mism("counters", name + ": model " + std::to_string(model) + ", RTL " + std::to_string(rtl));
  }
};

// The fields a result file starts with: what ran, on which top, with what.
inline JsonObject result_head(const char* harness, const char* top, int argc, char** argv, std::uint64_t seed,
                              std::uint64_t xrand, const JsonObject& params, const JsonObject& options,
                              const JsonObject& ops) {
  JsonObject o;
  o.str("schema", kSchema).str("harness", harness).str("top", top).raw("argv", argv_json(argc, argv))
      .u64("seed", seed).u64("xrand", xrand).obj("parameters", params).obj("options", options).obj("ops", ops);
  return o;
}

// The verdict fields that follow: protocol errors, the units (if any), vectors, mismatches and
// the first failure.
inline void result_failures(JsonObject& o, const Failures& f, std::uint64_t vectors,
                            const JsonObject* units = nullptr) {
  o.u64("protocol_errors", f.protocol_errors);
  if (units) o.obj("units", *units);
  o.u64("vectors", vectors).u64("mismatches", f.mismatches);
  f.first.to_json(o);
}

}  // namespace trisect::verif
