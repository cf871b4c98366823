// Configuration of the cycle-level simulator (docs/simulator.md, docs/configuration.md).
//
// The fields, their defaults and the key table (name, type, range, setter) are generated from
// config/trisect.toml into generated/trisect_config.hpp (cfg::RunParams, cfg::kRunKeys), so
// the simulator's pipeline depths and Fold are the RTL's. This file is the one validator of
// configuration values: set_key() type- and range-checks one value before it is stored,
// SimConfig::validate() checks every key's range and the rules that relate keys. Errors are
// std::invalid_argument with one line naming the key and what is allowed.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "trisect_config.hpp"

namespace trisect::sim {

using Replacement = cfg::Replacement;
using CacheConfig = cfg::CacheParams;

std::uint32_t cache_sets(const CacheConfig& c);
// Data plus tag/valid bits, for the SRAM area model (addresses are 32-bit).
std::uint64_t cache_storage_bits(const CacheConfig& c);
// The geometry the cache's index masks need: powers of two, at least one set, banks <= lines,
// hit_latency and mshrs >= 1. name ("cache.node") prefixes the message.
void check_cache_geometry(const CacheConfig& c, const std::string& name);

// A configuration value as the caller has it, before any conversion: an integer that did not
// fit 64 bits (a huge Python int) keeps only its text and is rejected as out of range.
struct RawValue {
  enum class Kind { kInt, kBigInt, kReal, kBool, kString, kOther } kind = Kind::kInt;
  std::int64_t i = 0;
  double r = 0.0;
  bool b = false;
  std::string s;  // kString: the value; kBigInt: its text; kOther: how to show it (a list, None, ...)

  static RawValue integer(std::int64_t v) { return {Kind::kInt, v, 0.0, false, {}}; }
  static RawValue big_integer(std::string text) { return {Kind::kBigInt, 0, 0.0, false, std::move(text)}; }
  static RawValue real(double v) { return {Kind::kReal, 0, v, false, {}}; }
  static RawValue boolean(bool v) { return {Kind::kBool, 0, 0.0, v, {}}; }
  static RawValue string(std::string v) { return {Kind::kString, 0, 0.0, false, std::move(v)}; }
  static RawValue other(std::string shown) { return {Kind::kOther, 0, 0.0, false, std::move(shown)}; }
};

// The table entry of "section.key", or nullptr.
const cfg::RunKey* find_key(std::string_view name);

struct SimConfig : cfg::RunParams {
  static SimConfig defaults() { return {}; }  // config/trisect.toml as generated

  // Type- and range-checks v for `key` and stores it; unknown keys and sections are errors.
  void set(std::string_view key, const RawValue& v);
  // Every key's range, then the cross-key rules (threads <= 2^tag_bits, cache geometry, ...).
  void validate() const;

  // Cycles from the IU accepting a request to its result being valid at the output: the
  // pipeline (cfg::iu_pipeline_latency, the RTL's timeline) plus one cycle through the output
  // FIFO. Culling requests travel the same pipeline and leave in order with the same latency.
  std::uint32_t iu_latency() const {
    return cfg::iu_pipeline_latency(iu.fold, iu.add_stages, iu.mul_stages, iu.rec_stages, iu.cmp_stages) + 1;
  }
  std::uint32_t cull_latency() const { return iu_latency(); }
  // IU issue slots a request occupies: the RTL accepts one request (test or cull) every Fold
  // cycles (Fold 2 runs phase A then phase B on one cross and two dot modules; a cull does
  // planes 0, 1 in phase A and 2, 3 in phase B).
  std::uint32_t test_occupancy() const { return iu.fold; }
  std::uint32_t cull_occupancy() const { return iu.fold; }
  // One pipelined node step of the traversal unit (rtl/trisect_tu_step.sv).
  std::uint32_t tu_latency() const { return cfg::tu_latency(iu.add_stages, iu.mul_stages); }
  std::uint32_t dram_latency_cycles() const;
  // Bus cap in thousandths of a byte per cycle (integer, so the cap is exact).
  std::uint64_t dram_millibytes_per_cycle() const;
  std::uint32_t packet_rays() const { return sim.packet_width * sim.packet_width; }
};

}  // namespace trisect::sim
