// Cycle-level simulator of the ray tracing unit (docs/simulator.md).
//
// One frame of primary rays through `units` ray tracing units that share one DRAM bus. Each
// unit: ray generator (tiles, packets, packet frustum), thread scheduler (`threads` packets
// in flight, each with its stack), traversal unit, intersection unit (tests and culling),
// node / triangle-index / vertex caches, result buffer. The arithmetic is the functional model's
// (bvh/traverse.hpp, model/intersect.hpp, fp::HostArith inside FpEnvGuard), so the per-ray
// results are those of the functional renderer, bit for bit.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bvh/bvh.hpp"
#include "bvh/traverse.hpp"
#include "model/intersect.hpp"
#include "render/camera.hpp"
#include "sim/config.hpp"

namespace trisect::sim {

class StatRegistry;  // sim/stats.hpp

struct SimResult {
  std::vector<bvh::HitRecord> hits;  // one per pixel, row-major; prim is the BVH-order index
  std::uint64_t cycles = 0;          // cycles until the last ray's result is written
  std::string stats_json;            // every registered counter (docs/simulator.md)
};

// Called after every 1 % of the rays with (rays finished, rays total); may throw to abort.
using Progress = std::function<void(std::uint64_t, std::uint64_t)>;
// Called at least every kInterruptPeriodMs of wall time while the cycle loop runs, however
// few rays finish; throws to abort (the Python binding raises KeyboardInterrupt through it).
using Interrupt = std::function<void()>;
inline constexpr int kInterruptPeriodMs = 50;

// Primary rays of `camera` (pixel (x, y) = rays[y * width + x]).
SimResult simulate(const bvh::Bvh& bvh, const render::Camera& camera, const SimConfig& cfg,
                   const Progress& progress = {}, const Interrupt& interrupt = {});

// Arbitrary rays laid out as a width x height image (tiles and packets are formed over this
// layout). A packet is frustum-culled only when all its rays share one origin.
SimResult simulate_rays(const bvh::Bvh& bvh, const std::vector<model::Ray>& rays, std::uint32_t width,
                        std::uint32_t height, const SimConfig& cfg, const Progress& progress = {},
                        const Interrupt& interrupt = {});

// Child c's box of a node as the culling test takes it (both engines' culling requests).
inline model::Box child_box(const bvh::Node& node, int c) {
  model::Box box;
  for (int i = 0; i < 3; ++i) {
    box.lo[i] = node.box[c][i];
    box.hi[i] = node.box[c][3 + i];
  }
  return box;
}

// The configuration quantities both engines report (config.*), derived ones included.
void register_config_stats(StatRegistry& reg, const SimConfig& cfg);

}  // namespace trisect::sim
