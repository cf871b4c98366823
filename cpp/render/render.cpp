#include "render/render.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "model/frustum.hpp"

namespace trisect::render {

void FrameStats::add(const FrameStats& o) {
  rays += o.rays;
  hits += o.hits;
  node_steps += o.node_steps;
  tri_tests += o.tri_tests;
  cull_tests += o.cull_tests;
  max_stack = std::max(max_stack, o.max_stack);
}

HitBuffers Frame::buffers() { return {hit.data(), t.data(), u.data(), v.data(), tri_id.data()}; }

namespace {

// One ray: trace and write its outputs; no allocation.
template <class A, class Cull = bvh::NoCull>
inline void trace_one(const bvh::Bvh& bvh, const model::Ray& ray, std::size_t i, const HitBuffers& out,
                      bvh::TraceStats& ts, FrameStats& fs, const Cull& cull = {}) {
  const bvh::HitRecord h = bvh::trace<A>(bvh, ray, ts, cull);
  ++fs.rays;
  if (h.hit) {
    ++fs.hits;
    out.hit[i] = 1;
    out.t[i] = h.t;
    out.u[i] = h.u;
    out.v[i] = h.v;
    out.tri_id[i] = bvh.tri_id[h.prim];
  } else {
    out.hit[i] = 0;
    out.t[i] = fp::kPosInf;
    out.u[i] = 0;
    out.v[i] = 0;
    out.tri_id[i] = -1;
  }
}

// Runs work(item, stats) for items [0, n) on up to `threads` threads. Every thread traces
// inside an FpEnvGuard (HostArith needs it; the reference ignores it), keeps its own
// counters, and the counters are summed at the end.
unsigned thread_count(std::size_t n, unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  return unsigned(std::min<std::size_t>(threads, std::max<std::size_t>(n, 1)));
}

// work(item, trace_stats, frame_stats, thread_index)
template <class Work>
FrameStats parallel_items(std::size_t n, const TraceOptions& opt, const Work& work) {
  const unsigned threads = thread_count(n, opt.threads);
  std::atomic<std::size_t> next{0};
  std::vector<FrameStats> per(threads);
  auto body = [&](unsigned k) {
    fp::FpEnvGuard guard;
    bvh::TraceStats ts;
    FrameStats& fs = per[k];
    for (;;) {
      if (opt.cancel && opt.cancel->load(std::memory_order_relaxed)) break;
      const std::size_t item = next.fetch_add(1, std::memory_order_relaxed);
      if (item >= n) break;
      work(item, ts, fs, k);
      if (opt.items_done) opt.items_done->fetch_add(1, std::memory_order_relaxed);
    }
    fs.node_steps = ts.node_steps;
    fs.tri_tests = ts.tri_tests;
    fs.cull_tests = ts.cull_tests;
    fs.max_stack = ts.max_stack;
  };
  if (threads == 1) {
    body(0);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (unsigned k = 1; k < threads; ++k) pool.emplace_back(body, k);
    body(0);
    for (auto& th : pool) th.join();
  }
  FrameStats total;
  for (const auto& s : per) total.add(s);
  return total;
}

constexpr std::size_t kRayChunk = 256;

template <class A>
FrameStats trace_rays_t(const bvh::Bvh& bvh, const model::Ray* rays, std::size_t n, const HitBuffers& out,
                        const TraceOptions& opt) {
  const std::size_t chunks = (n + kRayChunk - 1) / kRayChunk;
  return parallel_items(chunks, opt, [&](std::size_t c, bvh::TraceStats& ts, FrameStats& fs, unsigned) {
    const std::size_t end = std::min(n, (c + 1) * kRayChunk);
    for (std::size_t i = c * kRayChunk; i < end; ++i) trace_one<A>(bvh, rays[i], i, out, ts, fs);
  });
}

// Per-thread cull results of the current packet: node -> culled-children mask, valid when
// stamp == epoch (one epoch per packet, so nothing is cleared between packets).
struct CullMemo {
  std::vector<std::uint32_t> stamp;
  std::vector<std::uint8_t> mask;
  std::uint32_t epoch = 0;
};

template <class A>
struct PacketCull {
  const bvh::Bvh& bvh;
  const model::Frustum& frustum;
  CullMemo& memo;
  std::uint64_t& tests;
  // The first ray of the packet to reach a node has both live child boxes culled (one IU
  // culling test each); the packet shares the result.
  unsigned operator()(std::uint32_t n) const {
    if (memo.stamp[n] == memo.epoch) return memo.mask[n];
    const bvh::Node& node = bvh.nodes[n];
    const unsigned live = bvh::live_children(node);
    unsigned m = 0;
    for (int c = 0; c < 2; ++c) {
      if (!(live >> c & 1u)) continue;
      ++tests;
      const fp::bits* b = node.box[c];
      const model::Box box{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}};
      if (model::cull<A>(frustum, box).outside) m |= 1u << c;
    }
    memo.stamp[n] = memo.epoch;
    memo.mask[n] = std::uint8_t(m);
    return m;
  }
};

template <class A>
FrameStats render_rows_t(const bvh::Bvh& bvh, const Camera& cam, std::uint32_t row_begin, std::uint32_t row_end,
                         const HitBuffers& out, const TraceOptions& opt) {
  const bool packet = opt.packet;
  constexpr std::uint32_t T = cfg::kRenderTile;
  const std::uint32_t w = cam.width();
  const std::uint32_t tiles_x = (w + T - 1) / T;
  const std::uint32_t tiles_y = (row_end - row_begin + T - 1) / T;
  const std::size_t n = std::size_t(tiles_x) * tiles_y;
  std::vector<CullMemo> memos(packet ? thread_count(n, opt.threads) : 0);
  for (auto& m : memos) {
    m.stamp.assign(bvh.nodes.size(), 0);
    m.mask.assign(bvh.nodes.size(), 0);
  }
  const fp::bits mag = packet ? model::frustum_magnitude(cam.ray(0, 0).o, bvh.bounds) : 0;
  return parallel_items(n, opt, [&](std::size_t item, bvh::TraceStats& ts, FrameStats& fs, unsigned k) {
    const std::uint32_t x0 = std::uint32_t(item % tiles_x) * T;
    const std::uint32_t y0 = row_begin + std::uint32_t(item / tiles_x) * T;
    const std::uint32_t x1 = std::min(w, x0 + T), y1 = std::min(row_end, y0 + T);
    model::Frustum frustum;
    if (packet && packet_frustum(cam, x0, y0, x1, y1, mag, frustum)) {
      CullMemo& memo = memos[k];
      ++memo.epoch;
      const PacketCull<A> cull{bvh, frustum, memo, ts.cull_tests};
      for (std::uint32_t y = y0; y < y1; ++y)
        for (std::uint32_t x = x0; x < x1; ++x)
          trace_one<A>(bvh, cam.ray(x, y), std::size_t(y) * w + x, out, ts, fs, cull);
      return;
    }
    for (std::uint32_t y = y0; y < y1; ++y)
      for (std::uint32_t x = x0; x < x1; ++x)
        trace_one<A>(bvh, cam.ray(x, y), std::size_t(y) * w + x, out, ts, fs, bvh::NoCull{});
  });
}

}  // namespace

FrameStats trace_rays(const bvh::Bvh& bvh, const model::Ray* rays, std::size_t n, const HitBuffers& out,
                      const TraceOptions& opt) {
  return opt.reference ? trace_rays_t<fp::RefArith>(bvh, rays, n, out, opt)
                       : trace_rays_t<fp::HostArith>(bvh, rays, n, out, opt);
}

FrameStats render_rows(const bvh::Bvh& bvh, const Camera& cam, std::uint32_t row_begin, std::uint32_t row_end,
                       const HitBuffers& out, const TraceOptions& opt) {
  if (row_begin > row_end || row_end > cam.height() || row_begin % cfg::kRenderTile != 0)
    throw std::invalid_argument("render_rows: rows must be a tile-aligned range inside the image");
  return opt.reference ? render_rows_t<fp::RefArith>(bvh, cam, row_begin, row_end, out, opt)
                       : render_rows_t<fp::HostArith>(bvh, cam, row_begin, row_end, out, opt);
}

std::size_t tile_count(std::uint32_t width, std::uint32_t row_begin, std::uint32_t row_end) {
  constexpr std::uint32_t T = cfg::kRenderTile;
  return std::size_t((width + T - 1) / T) * ((row_end - row_begin + T - 1) / T);
}

bool packet_frustum(const Camera& cam, std::uint32_t x0, std::uint32_t y0, std::uint32_t x1, std::uint32_t y1,
                    fp::bits mag, model::Frustum& out) {
  if (x1 <= x0 + 1 || y1 <= y0 + 1) return false;
  // Corner rays in order around the tile: top-left, top-right, bottom-right, bottom-left.
  const std::uint32_t cx[4] = {x0, x1 - 1, x1 - 1, x0}, cy[4] = {y0, y0, y1 - 1, y1 - 1};
  std::array<model::Vec3, 4> c;
  for (int k = 0; k < 4; ++k) c[k] = cam.ray(cx[k], cy[k]).d;
  return model::packet_frustum<fp::RefArith>(c, cam.ray(x0, y0).o, mag, out);
}

Frame render_frame(const bvh::Bvh& bvh, const Camera& cam, const TraceOptions& opt) {
  Frame f;
  f.width = cam.width();
  f.height = cam.height();
  const std::size_t n = std::size_t(f.width) * f.height;
  f.hit.resize(n);
  f.t.resize(n);
  f.u.resize(n);
  f.v.resize(n);
  f.tri_id.resize(n);
  f.stats = render_rows(bvh, cam, 0, f.height, f.buffers(), opt);
  return f;
}

}  // namespace trisect::render
