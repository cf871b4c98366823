// Configuration of the cycle-level simulator (docs/simulator.md).
//
// Defaults come from config/trisect.toml through generated/trisect_config.hpp, so the
// simulator's pipeline depths and Fold are the RTL's. Named variants (config/sim/*.toml) are
// overlaid in Python (trisect.sim) and passed in field by field; validate() rejects bad
// values with std::invalid_argument naming the field.
#pragma once

#include <cstdint>
#include <string>

namespace trisect::sim {

enum class Replacement { kLru, kFifo, kRandom };

Replacement parse_replacement(const std::string& name);
const char* replacement_name(Replacement r);

struct CacheConfig {
  std::uint32_t size_bytes = 0, line_bytes = 0, ways = 0, banks = 0;
  Replacement replacement = Replacement::kLru;
  std::uint32_t hit_latency = 1, mshrs = 1;
  std::uint32_t sets() const { return size_bytes / (line_bytes * ways); }
  // Data plus tag/valid bits, for the SRAM area model (addresses are 32-bit).
  std::uint64_t storage_bits() const;
  void validate(const std::string& name) const;  // name: "cache.node" etc., for the message
};

struct SimConfig {
  // [sim]
  std::uint32_t threads = 0, packet_width = 0, cull_min_rays = 0, units = 0;
  double clock_mhz = 0.0;
  // [iu]: the RTL's parameters
  std::uint32_t fold = 0;
  bool cull = false;
  std::uint32_t add_stages = 0, mul_stages = 0, rec_stages = 0, cmp_stages = 0, tag_bits = 0;
  // [traversal]
  std::uint32_t tu_latency = 0, stack_depth = 0;
  // [render]
  std::uint32_t tile = 0;
  // caches and [dram]
  CacheConfig node, index, vertex;
  double dram_latency_ns = 0.0, dram_bandwidth_gbps = 0.0;

  static SimConfig defaults();  // config/trisect.toml as generated
  void validate() const;

  // Latency of one ray-triangle test through the IU datapath: preprocess (one subtractor),
  // core (cross = mul + sub, then dot = mul + add + add), the second folded phase one cycle
  // behind the first (Fold - 1), normalize (REC, the t/u/v multipliers, the u + v adder, the
  // comparators). Same stage counts as the RTL ([iu] in config/trisect.toml).
  std::uint32_t iu_latency() const {
    return add_stages + (2 * mul_stages + 3 * add_stages) + (fold - 1) + rec_stages + mul_stages +
           add_stages + cmp_stages;
  }
  // Culling request: one dot module (mul + add + add), the plane offset adder, the sign test.
  std::uint32_t cull_latency() const { return mul_stages + 3 * add_stages + cmp_stages; }
  // IU issue slots a request occupies: a test needs the 24 core multiplies, i.e. Fold passes
  // over the 24 / Fold multipliers; a cull needs 12 multiplies, one pass in both variants.
  std::uint32_t test_occupancy() const { return fold; }
  std::uint32_t cull_occupancy() const { return 1; }
  std::uint32_t dram_latency_cycles() const;
  // Bus cap in thousandths of a byte per cycle (integer, so the cap is exact).
  std::uint64_t dram_millibytes_per_cycle() const;
  std::uint32_t packet_rays() const { return packet_width * packet_width; }
};

}  // namespace trisect::sim
