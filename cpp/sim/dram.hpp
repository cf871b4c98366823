// External memory: a fixed access latency, then the data crosses one shared bus that moves at
// most `cap` bytes per cycle (kept in thousandths of a byte, integer, so the cap is exact).
// Requests are served in arrival order; every byte is counted.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/stats.hpp"

namespace trisect::sim {

class Dram {
 public:
  Dram(std::uint32_t latency_cycles, std::uint64_t millibytes_per_cycle);
  // A read of `bytes` issued at cycle `now`: the bus moves its data from cycle now + latency
  // on (or when the earlier transfers are done); returns the first cycle in which the
  // requester can use the data (the cycle after the one that moved its last byte).
  std::uint64_t read(std::uint64_t now, std::uint32_t bytes);
  void register_stats(StatRegistry& reg, const std::string& prefix);
  // Test hook: record, per cycle, the bytes the bus moved (off by default: it costs memory).
  void enable_trace() { trace_ = true; }
  const std::vector<std::uint64_t>& trace_millibytes() const { return trace_mb_; }
  std::uint64_t cap_millibytes() const { return cap_; }
  std::uint64_t bytes() const { return bytes_; }
  std::uint64_t busy_cycles() const { return busy_cycles_; }

 private:
  std::uint32_t latency_;
  std::uint64_t cap_;       // millibytes per cycle
  std::uint64_t pos_ = 0;   // bus position in millibytes: cycle c spans [c*cap, (c+1)*cap)
  std::uint64_t bytes_ = 0, reads_ = 0, busy_cycles_ = 0, queue_cycles_ = 0;
  bool trace_ = false;
  std::vector<std::uint64_t> trace_mb_;
};

}  // namespace trisect::sim
