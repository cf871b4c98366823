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
  // Entries of each thread's on-chip stack; deeper entries spill to external memory.
  std::uint32_t stack_entries = 0;
  std::uint32_t traversal_units = 0;  // TU pipelines per ray tracing unit
  bool leaf_overlap = false;          // traverse on while a leaf's tests are in the IU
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

  // Cycles from the IU accepting a request to its result being valid at the output, as in
  // rtl/iu.sv (H3): preprocess (sub), cross (mul + sub), dot (mul + add + add), the REC wait
  // (RecStages; Fold 2 with a combinational REC still waits one cycle for phase B's t', v'),
  // the scaling multiplier, the u + v adder, the comparators, then one cycle through the
  // output FIFO (out_valid rises Latency + 1 cycles after accept). Culling requests travel
  // the same pipeline and leave in order with the same latency.
  std::uint32_t iu_pipeline_latency() const {
    const std::uint32_t t_norm = add_stages + (mul_stages + add_stages) + (mul_stages + 2 * add_stages);
    const std::uint32_t rec_wait = (fold == 2 && rec_stages == 0) ? 1 : rec_stages;
    return t_norm + rec_wait + mul_stages + add_stages + cmp_stages;
  }
  std::uint32_t iu_latency() const { return iu_pipeline_latency() + 1; }
  std::uint32_t cull_latency() const { return iu_latency(); }
  // IU issue slots a request occupies: the RTL accepts one request (test or cull) every Fold
  // cycles (Fold 2 runs phase A then phase B on one cross and two dot modules; a cull does
  // planes 0, 1 in phase A and 2, 3 in phase B).
  std::uint32_t test_occupancy() const { return fold; }
  std::uint32_t cull_occupancy() const { return fold; }
  std::uint32_t dram_latency_cycles() const;
  // Bus cap in thousandths of a byte per cycle (integer, so the cap is exact).
  std::uint64_t dram_millibytes_per_cycle() const;
  std::uint32_t packet_rays() const { return packet_width * packet_width; }
};

}  // namespace trisect::sim
