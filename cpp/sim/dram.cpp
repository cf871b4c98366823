#include "sim/dram.hpp"

#include <algorithm>
#include <stdexcept>

namespace trisect::sim {

Dram::Dram(std::uint32_t latency_cycles, std::uint64_t millibytes_per_cycle)
    : latency_(latency_cycles), cap_(millibytes_per_cycle) {
  if (cap_ == 0) throw std::invalid_argument("dram: bandwidth cap must be > 0");
}

std::uint64_t Dram::read(std::uint64_t now, std::uint32_t bytes) {
  const std::uint64_t earliest = (now + latency_) * cap_;  // data may flow from cycle now+latency
  if (pos_ > earliest) queue_cycles_ += (pos_ - earliest) / cap_;
  const std::uint64_t start = std::max(pos_, earliest);
  const std::uint64_t end = start + std::uint64_t(bytes) * 1000;
  // Cycles in which this transfer moves data (overlaps with the previous transfer's last
  // cycle are shared, so count only cycles not already counted).
  const std::uint64_t first_cycle = start / cap_, last_cycle = (end - 1) / cap_;
  const std::uint64_t prev_last = pos_ == 0 ? ~0ull : (pos_ - 1) / cap_;
  busy_cycles_ += last_cycle - first_cycle + 1 - (prev_last == first_cycle ? 1 : 0);
  if (trace_) {
    if (trace_mb_.size() <= last_cycle) trace_mb_.resize(last_cycle + 1, 0);
    for (std::uint64_t c = first_cycle; c <= last_cycle; ++c) {
      const std::uint64_t lo = std::max(start, c * cap_), hi = std::min(end, (c + 1) * cap_);
      trace_mb_[c] += hi - lo;
    }
  }
  pos_ = end;
  bytes_ += bytes;
  ++reads_;
  return last_cycle + 1;
}

void Dram::register_stats(StatRegistry& reg, const std::string& prefix) {
  reg.add(prefix + ".bytes", &bytes_);
  reg.add(prefix + ".reads", &reads_);
  reg.add(prefix + ".busy_cycles", &busy_cycles_);
  reg.add(prefix + ".queue_cycles", &queue_cycles_);
}

}  // namespace trisect::sim
