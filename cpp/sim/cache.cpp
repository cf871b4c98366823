#include "sim/cache.hpp"

#include <algorithm>
#include <bit>

namespace trisect::sim {

Cache::Cache(const CacheConfig& cfg, Dram& dram) : cfg_(cfg), dram_(dram) {
  check_cache_geometry(cfg_, "cache");
  line_shift_ = std::countr_zero(cfg_.line_bytes);
  set_mask_ = cache_sets(cfg_) - 1;
  bank_mask_ = cfg_.banks - 1;
  ways_.resize(std::size_t(cache_sets(cfg_)) * cfg_.ways);
  bank_cycle_.assign(cfg_.banks, 0);
  fill_writes_.assign(cfg_.banks, {});
  inflight_.reserve(cfg_.mshrs);
}

Cache::Access Cache::access(std::uint64_t now, std::uint64_t addr) {
  const std::uint64_t line = addr >> line_shift_;
  const std::uint32_t bank = std::uint32_t(line) & bank_mask_;
  if (bank_cycle_[bank] == now + 1) {
    ++bank_conflicts;
    return {Outcome::kBankConflict, 0};
  }
  auto& writes = fill_writes_[bank];
  writes.erase(std::remove_if(writes.begin(), writes.end(), [now](std::uint64_t t) { return t < now; }),
               writes.end());
  if (std::find(writes.begin(), writes.end(), now) != writes.end()) {
    ++bank_conflicts;
    ++fill_conflicts;
    return {Outcome::kBankConflict, 0};
  }
  // Retire finished fills from the miss-status registers.
  inflight_.erase(std::remove_if(inflight_.begin(), inflight_.end(), [now](std::uint64_t t) { return t <= now; }),
                  inflight_.end());
  Way* set = &ways_[std::size_t(line & set_mask_) * cfg_.ways];
  for (std::uint32_t w = 0; w < cfg_.ways; ++w) {
    Way& way = set[w];
    if (way.tag != line) continue;
    bank_cycle_[bank] = now + 1;
    ++accesses;
    if (cfg_.replacement == Replacement::kLru) way.stamp = ++clock_;
    if (way.fill_done > now) {
      ++merged;
      return {Outcome::kMerged, way.fill_done};
    }
    ++hits;
    return {Outcome::kHit, now + cfg_.hit_latency};
  }
  if (inflight_.size() >= cfg_.mshrs) {
    ++mshr_stalls;
    return {Outcome::kMshrFull, 0};
  }
  // Victim: an invalid way first, else by policy among ways not being filled.
  Way* victim = nullptr;
  for (std::uint32_t w = 0; w < cfg_.ways && !victim; ++w)
    if (set[w].tag == ~0ull) victim = &set[w];
  if (!victim) {
    if (cfg_.replacement == Replacement::kRandom) {
      lcg_ = lcg_ * 6364136223846793005ull + 1442695040888963407ull;
      const std::uint32_t start = std::uint32_t(lcg_ >> 33) & (cfg_.ways - 1);
      for (std::uint32_t k = 0; k < cfg_.ways && !victim; ++k) {
        Way& w = set[(start + k) & (cfg_.ways - 1)];
        if (w.fill_done <= now) victim = &w;
      }
    } else {
      for (std::uint32_t w = 0; w < cfg_.ways; ++w)
        if (set[w].fill_done <= now && (!victim || set[w].stamp < victim->stamp)) victim = &set[w];
    }
  }
  if (!victim) {  // every way of the set is being filled: behaves like a full MSHR file
    ++mshr_stalls;
    return {Outcome::kMshrFull, 0};
  }
  bank_cycle_[bank] = now + 1;
  ++accesses;
  ++misses;
  fill_bytes += cfg_.line_bytes;
  const std::uint64_t mem = reader_ ? reader_(now, cfg_.line_bytes) : dram_.read(now, cfg_.line_bytes);
  const std::uint64_t ready = std::max(mem, now + cfg_.hit_latency);
  victim->tag = line;
  victim->fill_done = ready;
  victim->stamp = ++clock_;
  inflight_.push_back(ready);
  // The fill takes the bank's single port in its arrival cycle, or the next one no other fill
  // of this bank has (the requester is served from the arriving line at `ready` either way).
  std::uint64_t write = ready;
  while (std::find(writes.begin(), writes.end(), write) != writes.end()) ++write;
  writes.push_back(write);
  return {Outcome::kMiss, ready};
}

void Cache::register_stats(StatRegistry& reg, const std::string& prefix) {
  reg.add(prefix + ".accesses", &accesses);
  reg.add(prefix + ".hits", &hits);
  reg.add(prefix + ".misses", &misses);
  reg.add(prefix + ".merged", &merged);
  reg.add(prefix + ".bank_conflicts", &bank_conflicts);
  reg.add(prefix + ".mshr_stalls", &mshr_stalls);
  reg.add(prefix + ".fill_bytes", &fill_bytes);
  reg.add(prefix + ".fill_conflicts", &fill_conflicts);
}

}  // namespace trisect::sim
