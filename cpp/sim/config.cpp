#include "sim/config.hpp"

#include <bit>
#include <cmath>
#include <stdexcept>

#include "trisect_config.hpp"

namespace trisect::sim {
namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("sim config: " + what); }

void require_pow2(const std::string& name, std::uint32_t v) {
  if (v == 0 || !std::has_single_bit(v)) bad(name + " must be a power of two > 0, got " + std::to_string(v));
}

CacheConfig cache_defaults(std::uint32_t size, std::uint32_t line, std::uint32_t ways, std::uint32_t banks,
                           const char* repl, std::uint32_t hit, std::uint32_t mshrs) {
  CacheConfig c;
  c.size_bytes = size;
  c.line_bytes = line;
  c.ways = ways;
  c.banks = banks;
  c.replacement = parse_replacement(repl);
  c.hit_latency = hit;
  c.mshrs = mshrs;
  return c;
}

}  // namespace

Replacement parse_replacement(const std::string& name) {
  if (name == "lru") return Replacement::kLru;
  if (name == "fifo") return Replacement::kFifo;
  if (name == "random") return Replacement::kRandom;
  bad("replacement must be one of lru, fifo, random, got '" + name + "'");
}

const char* replacement_name(Replacement r) {
  switch (r) {
    case Replacement::kLru: return "lru";
    case Replacement::kFifo: return "fifo";
    case Replacement::kRandom: return "random";
  }
  return "?";
}

std::uint64_t CacheConfig::storage_bits() const {
  const std::uint64_t lines = size_bytes / line_bytes;
  const unsigned offset_bits = std::countr_zero(line_bytes);
  const unsigned index_bits = std::countr_zero(sets());
  const std::uint64_t tag_bits = 32 - offset_bits - index_bits + 1;  // + valid
  return lines * (std::uint64_t(line_bytes) * 8 + tag_bits);
}

void CacheConfig::validate(const std::string& name) const {
  require_pow2(name + ".size_bytes", size_bytes);
  require_pow2(name + ".line_bytes", line_bytes);
  require_pow2(name + ".ways", ways);
  require_pow2(name + ".banks", banks);
  if (line_bytes < 4) bad(name + ".line_bytes must be >= 4");
  if (std::uint64_t(line_bytes) * ways > size_bytes)
    bad(name + ": size_bytes must be >= line_bytes * ways (at least one set)");
  if (banks > size_bytes / line_bytes) bad(name + ".banks must not exceed the number of lines");
  if (hit_latency < 1) bad(name + ".hit_latency must be >= 1");
  if (mshrs < 1) bad(name + ".mshrs must be >= 1");
}

SimConfig SimConfig::defaults() {
  SimConfig c;
  c.threads = cfg::kSimThreads;
  c.packet_width = cfg::kSimPacketWidth;
  c.cull_min_rays = cfg::kSimCullMinRays;
  c.units = cfg::kSimUnits;
  c.stack_entries = cfg::kSimStackEntries;
  c.traversal_units = cfg::kSimTraversalUnits;
  c.leaf_overlap = cfg::kSimLeafOverlap;
  c.clock_mhz = cfg::kSimClockMhz;
  c.fold = cfg::kIuFold;
  c.cull = cfg::kIuCull;
  c.add_stages = cfg::kIuAddStages;
  c.mul_stages = cfg::kIuMulStages;
  c.rec_stages = cfg::kIuRecStages;
  c.cmp_stages = cfg::kIuCmpStages;
  c.tag_bits = cfg::kIuTagBits;
  c.tu_latency = cfg::kTraversalLatency;
  c.stack_depth = cfg::kTraversalStackDepth;
  c.tile = cfg::kRenderTile;
  c.node = cache_defaults(cfg::kCacheNodeSizeBytes, cfg::kCacheNodeLineBytes, cfg::kCacheNodeWays,
                          cfg::kCacheNodeBanks, cfg::kCacheNodeReplacement, cfg::kCacheNodeHitLatency,
                          cfg::kCacheNodeMshrs);
  c.index = cache_defaults(cfg::kCacheIndexSizeBytes, cfg::kCacheIndexLineBytes, cfg::kCacheIndexWays,
                           cfg::kCacheIndexBanks, cfg::kCacheIndexReplacement, cfg::kCacheIndexHitLatency,
                           cfg::kCacheIndexMshrs);
  c.vertex = cache_defaults(cfg::kCacheVertexSizeBytes, cfg::kCacheVertexLineBytes, cfg::kCacheVertexWays,
                            cfg::kCacheVertexBanks, cfg::kCacheVertexReplacement, cfg::kCacheVertexHitLatency,
                            cfg::kCacheVertexMshrs);
  c.dram_latency_ns = cfg::kDramLatencyNs;
  c.dram_bandwidth_gbps = cfg::kDramBandwidthGbps;
  return c;
}

void SimConfig::validate() const {
  if (threads < 1) bad("sim.threads must be >= 1");
  if (threads > (1u << tag_bits))
    bad("sim.threads = " + std::to_string(threads) + " exceeds the 2^iu.tag_bits = " +
        std::to_string(1u << tag_bits) + " thread tags");
  require_pow2("sim.packet_width", packet_width);
  if (packet_width > 8) bad("sim.packet_width must be <= 8 (64 rays, one mask word)");
  if (tile % packet_width != 0) bad("sim.packet_width must divide render.tile");
  if (cull_min_rays < 1) bad("sim.cull_min_rays must be >= 1");
  if (units < 1 || units > 1024) bad("sim.units must be in 1..1024");
  if (traversal_units < 1 || traversal_units > 8) bad("sim.traversal_units must be in 1..8");
  if (!(clock_mhz > 0.0) || !std::isfinite(clock_mhz)) bad("clock_mhz must be a positive number");
  if (fold != 1 && fold != 2) bad("iu.fold must be 1 or 2, got " + std::to_string(fold));
  if (tu_latency < 1) bad("traversal.latency must be >= 1");
  if (stack_depth < 1) bad("traversal.stack_depth must be >= 1");
  if (stack_entries < 1 || stack_entries > stack_depth)
    bad("sim.stack_entries must be in 1..traversal.stack_depth");
  if (tile < 1) bad("render.tile must be >= 1");
  node.validate("cache.node");
  index.validate("cache.index");
  vertex.validate("cache.vertex");
  if (!(dram_latency_ns >= 0.0) || !std::isfinite(dram_latency_ns)) bad("dram.latency_ns must be >= 0");
  if (!(dram_bandwidth_gbps > 0.0) || !std::isfinite(dram_bandwidth_gbps))
    bad("dram.bandwidth_gbps must be > 0");
  if (dram_millibytes_per_cycle() < 1) bad("dram.bandwidth_gbps is below 0.001 bytes per cycle");
}

std::uint32_t SimConfig::dram_latency_cycles() const {
  return std::uint32_t(std::ceil(dram_latency_ns * clock_mhz / 1000.0 - 1e-9));
}

std::uint64_t SimConfig::dram_millibytes_per_cycle() const {
  // bytes/cycle = GB/s * 1e9 / (MHz * 1e6)
  return std::uint64_t(std::llround(dram_bandwidth_gbps * 1e6 / clock_mhz));
}

}  // namespace trisect::sim
