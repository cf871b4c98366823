// Pipelined datapath units of the ray tracing unit, as timing models with narrow
// interfaces (can_accept / send): the traversal unit (one node step per cycle) and the
// intersection unit (one test every Fold cycles, culling requests on the same multipliers).
// The arithmetic they stand for is the functional model's pure functions (bvh/traverse.hpp,
// model/intersect.hpp), evaluated by the simulator when the result is due.
#pragma once

#include <cstdint>

#include "sim/config.hpp"
#include "sim/stats.hpp"

namespace trisect::sim {

// Traversal units: `width` fully pipelined traversal units (1 in the paper's design), each
// accepting one (ray, node) step per cycle; a step's result is ready `latency` cycles later.
class TraversalUnit {
 public:
  TraversalUnit(std::uint32_t latency, std::uint32_t width = 1) : latency_(latency), width_(width) {}
  bool can_accept(std::uint64_t now) const { return now != cycle_ || used_ < width_; }
  // Issues one step in cycle `now`; returns the cycle its result is available.
  std::uint64_t send(std::uint64_t now) {
    if (now != cycle_) {
      cycle_ = now;
      used_ = 0;
    }
    ++used_;
    ++steps;
    return now + latency_;
  }
  void register_stats(StatRegistry& reg, const std::string& prefix) { reg.add(prefix + ".steps", &steps); }
  std::uint64_t steps = 0;

 private:
  std::uint32_t latency_, width_;
  std::uint64_t cycle_ = ~0ull;
  std::uint32_t used_ = 0;
};

// Intersection unit (timing of rtl/trisect_iu.sv): one request (ray-triangle test or frustum cull)
// accepted every Fold cycles; the datapath never stalls and each result is valid
// iu_latency() cycles after its acceptance, in order. (The simulator's thread result
// registers always take results, so the RTL's output FIFO never fills.)
class IntersectionUnit {
 public:
  explicit IntersectionUnit(const SimConfig& cfg)
      : test_occ_(cfg.test_occupancy()), cull_occ_(cfg.cull_occupancy()),
        test_lat_(cfg.iu_latency()), cull_lat_(cfg.cull_latency()) {}
  bool can_accept(std::uint64_t now) const { return now >= next_; }
  std::uint64_t send_test(std::uint64_t now) {
    next_ = now + test_occ_;
    busy_cycles += test_occ_;
    ++tests;
    return now + test_lat_;
  }
  std::uint64_t send_cull(std::uint64_t now) {
    next_ = now + cull_occ_;
    busy_cycles += cull_occ_;
    ++culls;
    return now + cull_lat_;
  }
  void register_stats(StatRegistry& reg, const std::string& prefix) {
    reg.add(prefix + ".tests", &tests);
    reg.add(prefix + ".culls", &culls);
    reg.add(prefix + ".busy_cycles", &busy_cycles);
  }
  std::uint64_t tests = 0, culls = 0, busy_cycles = 0;

 private:
  std::uint32_t test_occ_, cull_occ_, test_lat_, cull_lat_;
  std::uint64_t next_ = 0;
};

}  // namespace trisect::sim
