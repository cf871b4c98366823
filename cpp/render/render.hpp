// Functional renderer: traces rays through the BVH with the bit-accurate arithmetic.
//
// Work is split into items (8x8 pixel tiles for camera rays, chunks of rays otherwise) that
// std::threads take from an atomic counter. Every pixel's result depends only on its ray and
// the statistics are integer sums and maxima, so the output does not depend on the thread
// count or on which thread traced what.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bvh/bvh.hpp"
#include "bvh/traverse.hpp"
#include "render/camera.hpp"

namespace trisect::render {

// Caller-owned output arrays, one element per ray (camera images: index y * width + x).
// A miss writes hit = 0, t = +inf, u = v = 0, tri_id = -1.
struct HitBuffers {
  std::uint8_t* hit;
  fp::bits* t;
  fp::bits* u;
  fp::bits* v;
  std::int64_t* tri_id;  // original face index
};

struct FrameStats {
  std::uint64_t rays = 0;
  std::uint64_t hits = 0;
  std::uint64_t node_steps = 0;
  std::uint64_t tri_tests = 0;
  std::uint64_t cull_tests = 0;  // packet mode: frustum-vs-child-box tests
  std::uint32_t max_stack = 0;   // deepest traversal stack of any ray
  void add(const FrameStats& o);
};

struct TraceOptions {
  unsigned threads = 0;    // 0 = std::thread::hardware_concurrency()
  bool reference = false;  // fp::RefArith (integer reference) instead of fp::HostArith
  // Camera images only: each tile is a packet whose frustum is culled against the child
  // boxes of every node the packet reaches (docs/bvh.md "Packets"). Same per-pixel results.
  bool packet = false;
  // Workers read this before each work item and stop taking items once it is true: the call
  // then returns early with partly written buffers and partial statistics (Ctrl-C).
  const std::atomic<bool>* cancel = nullptr;
  // Incremented after each finished work item, for progress reports from another thread.
  std::atomic<std::size_t>* items_done = nullptr;
};

// Work items of a camera band of rows [row_begin, row_end): tiles of cfg::kRenderTile pixels.
std::size_t tile_count(std::uint32_t width, std::uint32_t row_begin, std::uint32_t row_end);

// Frustum of the camera rays of pixels [x0, x1) x [y0, y1): model::packet_frustum of the tile's
// corner rays (binary32, the hardware's, conservative for every coordinate of magnitude at
// most `mag`, see model::frustum_magnitude). false if the corner rays do not span a cone (a
// tile one pixel wide or high): no culling then.
bool packet_frustum(const Camera& cam, std::uint32_t x0, std::uint32_t y0, std::uint32_t x1, std::uint32_t y1,
                    fp::bits mag, model::Frustum& out);

// Arbitrary rays.
FrameStats trace_rays(const bvh::Bvh& bvh, const model::Ray* rays, std::size_t n, const HitBuffers& out,
                      const TraceOptions& opt = {});

// Image rows [row_begin, row_end) of the camera; row_begin must be a multiple of the tile
// size (cfg::kRenderTile) so that bands of rows consist of whole tiles.
FrameStats render_rows(const bvh::Bvh& bvh, const Camera& cam, std::uint32_t row_begin, std::uint32_t row_end,
                       const HitBuffers& out, const TraceOptions& opt = {});

// Whole image into owned buffers (C++ tests, benchmarks).
struct Frame {
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> hit;
  std::vector<fp::bits> t, u, v;
  std::vector<std::int64_t> tri_id;
  FrameStats stats;
  HitBuffers buffers();
};
Frame render_frame(const bvh::Bvh& bvh, const Camera& cam, const TraceOptions& opt = {});

}  // namespace trisect::render
