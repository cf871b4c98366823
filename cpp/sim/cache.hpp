// Set-associative, non-blocking, read-only cache in front of the shared DRAM.
//
// Timing (docs/simulator.md "Caches"): an access in cycle `now` to a resident line is ready
// at now + hit_latency. A miss allocates the line at once (victim chosen by the replacement
// policy among lines that are not being filled), reads it from DRAM, and is ready when the
// line has arrived. A later access to a line still being filled merges with that miss (no
// second DRAM read) and is ready at the same cycle. Lines are interleaved over the banks
// (bank = line number mod banks); each bank is single-ported (its area is that of a 1rw SRAM
// macro, docs/simulator.md "Area model"): it takes one access per cycle, and a line arriving
// from DRAM is written in its `ready` cycle (or the next free one), so a second access or an
// access meeting a fill write is a bank conflict and must retry. At most `mshrs` distinct
// lines may be in flight; a new miss beyond that must retry.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/config.hpp"
#include "sim/dram.hpp"
#include "sim/stats.hpp"

namespace trisect::sim {

class Cache {
 public:
  enum class Outcome { kHit, kMiss, kMerged, kBankConflict, kMshrFull };
  struct Access {
    Outcome outcome;
    std::uint64_t ready;  // valid unless the access must retry
    bool accepted() const { return outcome == Outcome::kHit || outcome == Outcome::kMiss || outcome == Outcome::kMerged; }
  };

  Cache(const CacheConfig& cfg, Dram& dram);
  // The line reads of misses go to `reader(now, bytes)` (returns the first cycle the line is
  // usable) instead of the Dram: the unit engine's memory port (sim/unit.cpp).
  using Reader = std::function<std::uint64_t(std::uint64_t now, std::uint32_t bytes)>;
  void set_reader(Reader r) { reader_ = std::move(r); }
  // One access to the line holding byte address `addr`.
  Access access(std::uint64_t now, std::uint64_t addr);
  void register_stats(StatRegistry& reg, const std::string& prefix);
  std::uint32_t line_bytes() const { return cfg_.line_bytes; }

  std::uint64_t accesses = 0, hits = 0, misses = 0, merged = 0, bank_conflicts = 0, mshr_stalls = 0,
                fill_bytes = 0, fill_conflicts = 0;

 private:
  struct Way {
    std::uint64_t tag = ~0ull;   // line number; ~0 = invalid
    std::uint64_t fill_done = 0; // first cycle the data is usable
    std::uint64_t stamp = 0;     // LRU: last use; FIFO: fill time
  };
  CacheConfig cfg_;
  Dram& dram_;
  Reader reader_;
  std::uint32_t line_shift_, set_mask_, bank_mask_;
  std::vector<Way> ways_;                  // sets x ways
  std::vector<std::uint64_t> bank_cycle_;  // last cycle each bank took an access (+1; 0 = never)
  std::vector<std::uint64_t> inflight_;    // fill_done of lines being filled
  std::vector<std::vector<std::uint64_t>> fill_writes_;  // per bank: cycles of pending fill writes
  std::uint64_t clock_ = 0;                // use counter for LRU stamps
  std::uint64_t lcg_ = 0x2545F4914F6CDD1Dull;
};

}  // namespace trisect::sim
