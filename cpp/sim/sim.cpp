// Cycle loop of the ray tracing unit. Structure (docs/simulator.md):
//  * per cycle, per unit, in this order: thread wake-ups due this cycle, ray generator,
//    node / index / vertex cache ports, traversal unit issue, intersection unit issue;
//  * a thread waits on exactly one thing at a time (a cache request list, the TU, the IU, a
//    fixed delay); when its wait ends it evaluates the functional step (the functional model's pure functions)
//    and moves to its next wait;
//  * when no queue holds work the loop jumps to the next wake-up (exact: nothing can happen
//    in between).
#include "sim/sim.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <queue>
#include <stdexcept>

#include "model/frustum.hpp"
#include "sim/cache.hpp"
#include "sim/dram.hpp"
#include "sim/stats.hpp"
#include "sim/unit.hpp"
#include "sim/units.hpp"

namespace trisect::sim {
namespace {

using A = fp::HostArith;
using V = A::value;
using bits = fp::bits;

constexpr std::uint32_t kNodeBytes = cfg::kBvhNodeBytes;
constexpr std::uint32_t kIndexBytes = cfg::kBvhIndexBytes;
constexpr std::uint32_t kVertexBytes = cfg::kBvhVertexBytes;

// Fixed-capacity FIFO of thread ids (capacity = threads: a thread waits in one queue at most).
class RingQueue {
 public:
  void init(std::uint32_t cap) { buf_.assign(std::bit_ceil(std::max(cap, 1u)), 0); }
  bool empty() const { return head_ == tail_; }
  std::uint32_t front() const { return buf_[head_ & (buf_.size() - 1)]; }
  void pop() { ++head_; }
  void push(std::uint32_t v) { buf_[tail_++ & (buf_.size() - 1)] = v; }

 private:
  std::vector<std::uint32_t> buf_;
  std::uint64_t head_ = 0, tail_ = 0;
};

enum class Phase : std::uint8_t {
  kFree, kStart, kNodeFetched, kLeaderStepped, kCulled, kStepped, kIndexFetched, kVertexFetched, kTested, kIssued, kPopped, kRefilled, kDrain, kDone
};

struct Packet {
  std::uint32_t first;   // into the packet ray-id list
  std::uint32_t count;
  bool frustum_ok;
  model::Frustum frustum;
};

struct Thread {
  Phase phase = Phase::kFree;
  std::uint32_t packet = 0, ray0 = 0, nrays = 0;
  std::uint32_t ref = 0;    // node or leaf being visited
  std::uint64_t mask = 0;   // rays of the packet taking part in this visit
  std::uint32_t sp = 0;                // entries on the stack (on chip + spilled)
  std::uint32_t onchip = 0;            // of which in the on-chip stack
  std::uint32_t ops = 0, op_i = 0;     // work items of the current wait (lines, steps, tests)
  std::uint64_t ready = 0;             // latest completion among issued items
  std::uint64_t start = 0;             // cycle the packet entered the thread
  std::uint32_t culled = 0;            // child c outside the frustum: bit c
  std::uint64_t done_mask = 0;         // rays already stepped at this node (leader-first)
  std::vector<std::uint64_t> lines;    // cache request list (byte addresses, one per line)
  // Leaf overlap: the tests of one leaf in flight while the thread traverses on.
  bool pending = false;
  std::uint32_t pending_ref = 0;
  std::uint64_t pending_mask = 0, pending_ready = 0;
};

// The thread's next wait: `ops` work items (cache lines, TU steps, IU requests) from its
// queue, then `next`.
void await_ops(Thread& t, std::uint32_t ops, Phase next) {
  t.ops = ops;
  t.op_i = 0;
  t.ready = 0;
  t.phase = next;
}

// An empty leaf: the padding child of a node (bvh.hpp), never stepped into or culled.
constexpr bool empty_child(std::uint32_t ref) { return bvh::is_leaf(ref) && bvh::leaf_count(ref) == 0; }

struct Wake {
  std::uint64_t t;
  std::uint32_t unit, tid;
  bool operator>(const Wake& o) const {
    if (t != o.t) return t > o.t;
    if (unit != o.unit) return unit > o.unit;
    return tid > o.tid;
  }
};

struct Counters {
  std::uint64_t node_visits = 0, leaf_visits = 0, cull_skips = 0, culled_children = 0, pops = 0,
                pop_skips = 0, packets = 0, rays = 0, hits = 0, thread_busy_cycles = 0, raygen_cycles = 0,
                iu_wait_cycles = 0, max_stack = 0, cull_saved_steps = 0, stack_spills = 0, stack_refills = 0, stack_bytes = 0;
};

struct Unit {
  Unit(const SimConfig& cfg, Dram& dram)
      : node(cfg.cache.node, dram), index(cfg.cache.index, dram), vertex(cfg.cache.vertex, dram),
        tu(cfg.tu_latency(), cfg.sim.traversal_units), iu(cfg) {}
  Cache node, index, vertex;
  TraversalUnit tu;
  IntersectionUnit iu;
  RingQueue node_q, index_q, vertex_q, tu_q, iu_q;
  std::vector<Thread> threads;
  std::vector<std::uint32_t> free_threads;  // stack of free slots (lowest id on top)
  std::vector<std::uint32_t> packets;       // packet ids assigned to this unit, in order
  std::size_t next_packet = 0;
  std::uint64_t raygen_free = 0;            // first cycle the ray generator can start a packet
  // Stack storage: thread t, level k at [t * depth + k]; per-ray tnear at [.. * P + r].
  std::vector<std::uint32_t> stack_ref;
  std::vector<std::uint64_t> stack_mask;
  std::vector<V> stack_tnear;
  Counters c;
};

class Simulator {
 public:
  Simulator(const bvh::Bvh& bvh, const std::vector<model::Ray>& rays, std::uint32_t width, std::uint32_t height,
            const SimConfig& cfg)
      : bvh_(bvh), rays_(rays), w_(width), h_(height), cfg_(cfg),
        dram_(cfg.dram_latency_cycles(), cfg.dram_millibytes_per_cycle()), P_(cfg.packet_rays()),
        depth_(cfg.traversal.stack_depth), stack_entry_bytes_(4 + (P_ + 7) / 8 + 4 * P_) {
    if (std::uint64_t(width) * height != rays.size())
      throw std::invalid_argument("simulate: rays.size() must equal width * height");
    if (width == 0 || height == 0) throw std::invalid_argument("simulate: empty image");
    if (bvh.nodes.empty()) throw std::invalid_argument("simulate: empty BVH");
    if (bvh.depth > cfg.traversal.stack_depth)
      throw std::invalid_argument("simulate: BVH depth " + std::to_string(bvh.depth) +
                                  " exceeds the traversal stack depth " + std::to_string(cfg.traversal.stack_depth));
  }

  SimResult run(const Progress& progress, const Interrupt& interrupt);

 private:
  void make_packets();
  void build_frustum(Packet& p);
  void start_thread(Unit& u, std::uint32_t uid, std::uint32_t tid, std::uint64_t now);
  void advance(Unit& u, std::uint32_t uid, std::uint32_t tid, std::uint64_t now);
  void begin_visit(Unit& u, std::uint32_t uid, std::uint32_t tid, std::uint64_t now);
  void pop_or_finish(Unit& u, std::uint32_t uid, std::uint32_t tid, std::uint64_t now);
  void finish(Unit& u, std::uint32_t tid, std::uint64_t now);
  void apply_leaf(const Thread& t, std::uint32_t ref, std::uint64_t mask);
  void serve_cache(Cache& cache, RingQueue& q, Unit& u, std::uint32_t uid, std::uint64_t now);
  void wake_at(std::uint32_t uid, std::uint32_t tid, std::uint64_t t) { wakes_.push({t, uid, tid}); }
  void add_lines(Thread& t, std::uint64_t lo, std::uint64_t hi, std::uint32_t line_bytes);
  std::uint32_t ray_of(const Thread& t, std::uint32_t r) const { return packet_rays_[t.ray0 + r]; }
  V tbest(std::uint32_t ray) const { return bvh::current_tbest<A>(state_[ray], hits_[ray]); }

  const bvh::Bvh& bvh_;
  const std::vector<model::Ray>& rays_;
  std::uint32_t w_, h_;
  SimConfig cfg_;
  Dram dram_;
  std::uint32_t P_, depth_;
  std::uint32_t stack_entry_bytes_;  // one stack entry in memory: ref, ray mask, tnear per ray
  std::vector<Packet> packets_;
  std::vector<std::uint32_t> packet_rays_;
  std::vector<bvh::RayState<A>> state_;
  std::vector<bvh::HitRecord> hits_;
  std::vector<Unit> units_;
  std::priority_queue<Wake, std::vector<Wake>, std::greater<Wake>> wakes_;
  std::uint64_t rays_done_ = 0, last_result_ = 0;
};

// Tiles of render.tile x render.tile pixels in scanline order; inside a tile, packets of
// packet_width x packet_width in scanline order; inside a packet, rays in scanline order.
// Pixels outside the image are simply absent (edge packets are smaller).
void Simulator::make_packets() {
  const std::uint32_t T = cfg_.render.tile, pw = cfg_.sim.packet_width;
  packet_rays_.reserve(rays_.size());
  for (std::uint32_t ty = 0; ty < h_; ty += T)
    for (std::uint32_t tx = 0; tx < w_; tx += T)
      for (std::uint32_t py = ty; py < std::min(ty + T, h_); py += pw)
        for (std::uint32_t px = tx; px < std::min(tx + T, w_); px += pw) {
          Packet p{std::uint32_t(packet_rays_.size()), 0, false, {}};
          for (std::uint32_t y = py; y < std::min(py + pw, h_); ++y)
            for (std::uint32_t x = px; x < std::min(px + pw, w_); ++x) packet_rays_.push_back(y * w_ + x);
          p.count = std::uint32_t(packet_rays_.size()) - p.first;
          if (P_ > 1 && cfg_.iu.cull) build_frustum(p);
          packets_.push_back(p);
        }
}

// The packet frustum (model::packet_frustum, binary32 in hardware order): planes through the
// common origin and the corner rays, in order around the packet, with a margin that keeps
// culling conservative for any box of the scene.
void Simulator::build_frustum(Packet& p) {
  const model::Ray& r0 = rays_[packet_rays_[p.first]];
  for (std::uint32_t i = 0; i < p.count; ++i)
    if (rays_[packet_rays_[p.first + i]].o != r0.o) return;  // no common apex
  const std::uint32_t id0 = packet_rays_[p.first], id1 = packet_rays_[p.first + p.count - 1];
  const std::uint32_t x0 = id0 % w_, y0 = id0 / w_, x1 = id1 % w_, y1 = id1 / w_;
  if (x0 == x1 || y0 == y1) return;  // a single row or column: no cone
  auto dir = [&](std::uint32_t x, std::uint32_t y) { return rays_[y * w_ + x].d; };
  const std::array<model::Vec3, 4> c = {dir(x0, y0), dir(x1, y0), dir(x1, y1), dir(x0, y1)};
  p.frustum_ok = model::packet_frustum<A>(c, r0.o, model::frustum_magnitude(r0.o, bvh_.bounds), p.frustum);
}

void Simulator::add_lines(Thread& t, std::uint64_t lo, std::uint64_t hi, std::uint32_t line_bytes) {
  for (std::uint64_t a = lo & ~std::uint64_t(line_bytes - 1); a < hi; a += line_bytes) {
    if (std::find(t.lines.begin(), t.lines.end(), a) == t.lines.end()) t.lines.push_back(a);
  }
}

void Simulator::start_thread(Unit& u, std::uint32_t uid, std::uint32_t tid, std::uint64_t now) {
  Thread& t = u.threads[tid];
  const std::uint32_t pid = u.packets[u.next_packet++];
  const Packet& p = packets_[pid];
  t.packet = pid;
  t.ray0 = p.first;
  t.nrays = p.count;
  t.sp = 0;
  t.onchip = 0;
  t.pending = false;
  t.ref = 0;  // the root is an inner node (bvh.hpp)
  t.mask = p.count == 64 ? ~0ull : ((1ull << p.count) - 1);
  for (std::uint32_t r = 0; r < p.count; ++r) {
    const std::uint32_t id = ray_of(t, r);
    state_[id] = bvh::setup_ray<A>(rays_[id]);
    hits_[id] = bvh::HitRecord{};
  }
  // Ray setup (REC of the direction) streams one ray per cycle through the generator.
  u.raygen_free = now + p.count;
  u.c.raygen_cycles += p.count;
  u.c.packets++;
  u.c.rays += p.count;
  t.phase = Phase::kStart;
  t.start = now;
  wake_at(uid, tid, now + p.count);
}

void Simulator::begin_visit(Unit& u, std::uint32_t, std::uint32_t tid, std::uint64_t) {
  Thread& t = u.threads[tid];
  t.lines.clear();
  if (!bvh::is_leaf(t.ref)) {
    const std::uint64_t a = std::uint64_t(t.ref) * kNodeBytes;
    add_lines(t, a, a + kNodeBytes, u.node.line_bytes());
    await_ops(t, std::uint32_t(t.lines.size()), Phase::kNodeFetched);
    u.node_q.push(tid);
  } else {
    const std::uint64_t first = bvh::leaf_first(t.ref), n = bvh::leaf_count(t.ref);
    add_lines(t, first * kIndexBytes, (first + n) * kIndexBytes, u.index.line_bytes());
    await_ops(t, std::uint32_t(t.lines.size()), Phase::kIndexFetched);
    u.index_q.push(tid);
  }
}

void Simulator::pop_or_finish(Unit& u, std::uint32_t uid, std::uint32_t tid, std::uint64_t now) {
  Thread& t = u.threads[tid];
  std::uint32_t popped = 0;
  while (t.sp > 0) {
    if (t.onchip == 0) {
      // On-chip stack empty, entries spilled: refill up to stack_entries of them from memory
      // (one read); the thread waits for it, then pops on.
      const std::uint32_t n = std::min(t.sp, cfg_.sim.stack_entries);
      t.onchip = n;
      ++u.c.stack_refills;
      u.c.stack_bytes += n * stack_entry_bytes_;
      u.c.pops += popped;
      t.phase = Phase::kRefilled;
      wake_at(uid, tid, std::max(dram_.read(now + popped, n * stack_entry_bytes_), now + popped + 1));
      return;
    }
    --t.sp;
    --t.onchip;
    ++popped;
    const std::size_t k = std::size_t(tid) * depth_ + t.sp;
    std::uint64_t m = 0;
    for (std::uint64_t em = u.stack_mask[k]; em; em &= em - 1) {
      const std::uint32_t r = std::countr_zero(em);
      if (bvh::pop_visit<A>(u.stack_tnear[k * P_ + r], tbest(ray_of(t, r)))) m |= 1ull << r;
    }
    if (m) {
      t.ref = u.stack_ref[k];
      t.mask = m;
      break;
    }
    ++u.c.pop_skips;
  }
  u.c.pops += popped;
  // Found an entry: the stack reads take one cycle each, then the visit starts.
  if (t.mask != 0 && popped > 0) {
    t.phase = Phase::kPopped;
    wake_at(uid, tid, now + popped);
    return;
  }
  if (t.pending) {  // stack exhausted: wait for the leaf results still in flight
    t.phase = Phase::kDrain;
    wake_at(uid, tid, std::max(t.pending_ready, now + popped));
    return;
  }
  if (popped > 0) {  // the failed pops still take their cycles before the slot is free
    t.phase = Phase::kDone;
    wake_at(uid, tid, now + popped);
    return;
  }
  finish(u, tid, now);
}

// Stack exhausted: the results are already in the result buffer (hits_); free the slot.
void Simulator::finish(Unit& u, std::uint32_t tid, std::uint64_t now) {
  Thread& t = u.threads[tid];
  for (std::uint32_t r = 0; r < t.nrays; ++r) u.c.hits += hits_[ray_of(t, r)].hit;
  rays_done_ += t.nrays;
  last_result_ = std::max(last_result_, now);
  t.phase = Phase::kFree;
  u.c.thread_busy_cycles += now - t.start;
  u.free_threads.push_back(tid);
}

void Simulator::apply_leaf(const Thread& t, std::uint32_t ref, std::uint64_t mask) {
  const std::uint32_t first = bvh::leaf_first(ref), n = bvh::leaf_count(ref);
  for (std::uint64_t m = mask; m; m &= m - 1) {
    const std::uint32_t id = ray_of(t, std::countr_zero(m));
    for (std::uint32_t i = 0; i < n; ++i) bvh::test_triangle<A>(bvh_, rays_[id], first + i, hits_[id]);
  }
}

void Simulator::advance(Unit& u, std::uint32_t uid, std::uint32_t tid, std::uint64_t now) {
  Thread& t = u.threads[tid];
  const Packet& pk = packets_[t.packet];
  // Leaf results in flight become visible (best t of the rays) once they are valid.
  if (t.pending && t.pending_ready <= now) {
    apply_leaf(t, t.pending_ref, t.pending_mask);
    t.pending = false;
  }
  switch (t.phase) {
    case Phase::kStart:
    case Phase::kPopped:
      begin_visit(u, uid, tid, now);
      return;
    case Phase::kNodeFetched: {
      ++u.c.node_visits;
      t.culled = 0;
      t.done_mask = 0;
      const std::uint32_t active = std::popcount(t.mask);
      if (pk.frustum_ok && active >= cfg_.sim.cull_min_rays) {
        // Leader-first (docs/simulator.md "Packets"): the TU issues the packet's rays back to
        // back; when the first active ray misses both children, its result comes back after
        // the TU latency, by which time min(latency, active) rays have been issued, and the
        // scheduler then asks the IU to cull both child boxes against the packet frustum. If
        // both are outside, the remaining steps are skipped.
        const bvh::Node& node = bvh_.nodes[t.ref];
        const std::uint32_t lead = ray_of(t, std::countr_zero(t.mask));
        bool any = false;
        for (int c = 0; c < 2 && !any; ++c) {
          V tn;
          const std::uint32_t ref = node.child[c];
          any = !empty_child(ref) &&
                bvh::slab_test<A>(state_[lead], node.box[c], tbest(lead), tn);
        }
        if (!any && active > cfg_.tu_latency()) {
          std::uint64_t first = 0, m = t.mask;
          for (std::uint32_t k = 0; k < cfg_.tu_latency(); ++k, m &= m - 1) first |= m & (~m + 1);
          t.done_mask = first;
          await_ops(t, cfg_.tu_latency(), Phase::kLeaderStepped);
          u.tu_q.push(tid);
          return;
        }
      }
      await_ops(t, active, Phase::kStepped);
      u.tu_q.push(tid);
      return;
    }
    case Phase::kLeaderStepped: {
      // Culling requests on the IU, one per non-empty child box.
      const bvh::Node& node = bvh_.nodes[t.ref];
      const std::uint32_t live = bvh::live_children(node);
      for (int c = 0; c < 2; ++c) {
        if (!(live >> c & 1)) continue;
        if (model::cull<A>(pk.frustum, child_box(node, c)).outside) t.culled |= 1u << c;
      }
      await_ops(t, std::popcount(live), Phase::kCulled);
      u.iu_q.push(tid);
      return;
    }
    case Phase::kCulled: {
      const std::uint32_t live = bvh::live_children(bvh_.nodes[t.ref]);
      u.c.culled_children += std::popcount(t.culled);
      if ((live & ~t.culled) == 0) {  // every child outside the frustum: skip the other steps
        ++u.c.cull_skips;
        u.c.cull_saved_steps += std::popcount(t.mask & ~t.done_mask);
        t.mask = 0;
        pop_or_finish(u, uid, tid, now);
        return;
      }
      // Rays already stepped keep their results (the culled child is forced out: sound,
      // a box outside the frustum is missed by every ray of the packet).
      await_ops(t, std::popcount(t.mask & ~t.done_mask), Phase::kStepped);
      if (t.ops == 0) {
        wake_at(uid, tid, now + 1);
        return;
      }
      u.tu_q.push(tid);
      return;
    }
    case Phase::kStepped: {
      const bvh::Node& node = bvh_.nodes[t.ref];
      std::uint64_t cm[2] = {0, 0};
      V tn[2][64];
      int leader_first = -1;
      for (std::uint64_t m = t.mask; m; m &= m - 1) {
        const std::uint32_t r = std::countr_zero(m), id = ray_of(t, r);
        const V tb = tbest(id);
        if (P_ == 1) {
          // Single rays: exactly the functional renderer's node step.
          const bvh::NodeStep<A> ns = bvh::node_step<A>(state_[id], node, tb);
          const int f = ns.count == 0 ? -1 : (ns.first == node.child[0] ? 0 : 1);
          if (ns.count >= 1) {
            cm[f] |= 1;
            leader_first = f;
          }
          if (ns.count == 2) {
            cm[1 - f] |= 1;
            tn[1 - f][0] = ns.tnear_second;
          }
          break;
        }
        bool hit[2];
        for (int c = 0; c < 2; ++c) {
          const std::uint32_t ref = node.child[c];
          hit[c] = !empty_child(ref) && !(t.culled >> c & 1) &&
                   bvh::slab_test<A>(state_[id], node.box[c], tb, tn[c][r]);
          if (hit[c]) cm[c] |= 1ull << r;
        }
        if (leader_first < 0 && (hit[0] || hit[1]))
          leader_first = hit[0] && hit[1] ? (A::lt(tn[1][r], tn[0][r]) ? 1 : 0) : (hit[0] ? 0 : 1);
      }
      if (leader_first < 0) {
        t.mask = 0;
        pop_or_finish(u, uid, tid, now);
        return;
      }
      const int f = leader_first, s = 1 - f;
      if (cm[s]) {
        const std::size_t k = std::size_t(tid) * depth_ + t.sp;
        if (t.sp >= depth_) throw std::logic_error("traversal stack overflow");  // excluded by bvh.depth check
        u.stack_ref[k] = node.child[s];
        u.stack_mask[k] = cm[s];
        for (std::uint64_t m = cm[s]; m; m &= m - 1) {
          const std::uint32_t r = std::countr_zero(m);
          u.stack_tnear[k * P_ + r] = tn[s][r];
        }
        ++t.sp;
        if (t.onchip == cfg_.sim.stack_entries) {
          // On-chip stack full: its bottom entry is written to memory (posted, no wait).
          dram_.read(now, stack_entry_bytes_);
          ++u.c.stack_spills;
          u.c.stack_bytes += stack_entry_bytes_;
        } else {
          ++t.onchip;
        }
        u.c.max_stack = std::max<std::uint64_t>(u.c.max_stack, t.sp);
      }
      if (cm[f]) {
        t.ref = node.child[f];
        t.mask = cm[f];
        begin_visit(u, uid, tid, now);
      } else {
        t.mask = 0;
        pop_or_finish(u, uid, tid, now);
      }
      return;
    }
    case Phase::kIndexFetched: {
      ++u.c.leaf_visits;
      const std::uint32_t first = bvh::leaf_first(t.ref), n = bvh::leaf_count(t.ref);
      t.lines.clear();
      for (std::uint32_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
          const std::uint64_t v = bvh_.tri_indices[3 * std::size_t(first + i) + k];
          add_lines(t, v * kVertexBytes, (v + 1) * kVertexBytes, u.vertex.line_bytes());
        }
      await_ops(t, std::uint32_t(t.lines.size()), Phase::kVertexFetched);
      u.vertex_q.push(tid);
      return;
    }
    case Phase::kVertexFetched:
      if (t.pending) {  // one leaf in flight per thread: wait for the previous one's results
        wake_at(uid, tid, t.pending_ready);
        return;
      }
      await_ops(t, std::popcount(t.mask) * bvh::leaf_count(t.ref), Phase::kTested);
      u.iu_q.push(tid);
      return;
    case Phase::kTested:
      apply_leaf(t, t.ref, t.mask);
      t.mask = 0;
      pop_or_finish(u, uid, tid, now);
      return;
    case Phase::kIssued:
      // Leaf overlap: the tests are issued; their results arrive at pending_ready while the
      // thread pops on with the best t it has (conservative: it may visit more, never less).
      t.pending = true;
      t.pending_ref = t.ref;
      t.pending_mask = t.mask;
      t.pending_ready = t.ready;
      t.mask = 0;
      pop_or_finish(u, uid, tid, now);
      return;
    case Phase::kDrain:
      finish(u, tid, now);
      return;
    case Phase::kDone:
      finish(u, tid, now);
      return;
    case Phase::kRefilled:
      pop_or_finish(u, uid, tid, now);
      return;
    case Phase::kFree:
      break;
  }
  throw std::logic_error("simulator: wake-up of a free thread");
}

// Serve a cache's request queue in order: each thread's lines in order, as long as the cache
// accepts (a bank conflict or a full MSHR file stops the port for this cycle).
void Simulator::serve_cache(Cache& cache, RingQueue& q, Unit& u, std::uint32_t uid, std::uint64_t now) {
  while (!q.empty()) {
    const std::uint32_t tid = q.front();
    Thread& t = u.threads[tid];
    while (t.op_i < t.ops) {
      const Cache::Access a = cache.access(now, t.lines[t.op_i]);
      if (!a.accepted()) return;
      t.ready = std::max(t.ready, a.ready);
      ++t.op_i;
    }
    q.pop();
    wake_at(uid, tid, std::max(t.ready, now + 1));
  }
}

SimResult Simulator::run(const Progress& progress, const Interrupt& interrupt) {
  fp::FpEnvGuard guard;  // HostArith equals the reference only under FTZ/DAZ/RNE
  make_packets();
  state_.resize(rays_.size());
  hits_.assign(rays_.size(), bvh::HitRecord{});
  units_.reserve(cfg_.sim.units);
  for (std::uint32_t i = 0; i < cfg_.sim.units; ++i) {
    units_.emplace_back(cfg_, dram_);
    Unit& u = units_.back();
    u.threads.resize(cfg_.sim.threads);
    // Longest request list: a full leaf, 15 triangles x 3 vertices x 2 lines each.
    for (Thread& t : u.threads) t.lines.reserve(6 * bvh::kMaxLeafCount);
    for (std::uint32_t k = cfg_.sim.threads; k-- > 0;) u.free_threads.push_back(k);
    for (RingQueue* q : {&u.node_q, &u.index_q, &u.vertex_q, &u.tu_q, &u.iu_q}) q->init(cfg_.sim.threads);
    u.stack_ref.assign(std::size_t(cfg_.sim.threads) * depth_, 0);
    u.stack_mask.assign(std::size_t(cfg_.sim.threads) * depth_, 0);
    u.stack_tnear.assign(std::size_t(cfg_.sim.threads) * depth_ * P_, V{});
  }
  // Tiles are dealt to the units round-robin (a unit renders every units-th tile).
  {
    const std::uint32_t tiles_x = (w_ + cfg_.render.tile - 1) / cfg_.render.tile;
    for (std::uint32_t p = 0; p < packets_.size(); ++p) {
      const std::uint32_t id = packet_rays_[packets_[p].first];
      const std::uint32_t tile = (id / w_ / cfg_.render.tile) * tiles_x + (id % w_) / cfg_.render.tile;
      units_[tile % cfg_.sim.units].packets.push_back(p);
    }
  }

  const std::uint64_t total = rays_.size();
  std::uint64_t next_report = total / 100 + 1, now = 0;
  // The clock is read every 1024 iterations (one iteration is at most a few microseconds).
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::milliseconds(kInterruptPeriodMs);
  auto next_poll = Clock::now() + period;
  std::uint32_t iterations = 0;
  for (;;) {
    if (interrupt && (++iterations & 1023u) == 0 && Clock::now() >= next_poll) {
      interrupt();
      next_poll = Clock::now() + period;
    }
    while (!wakes_.empty() && wakes_.top().t == now) {
      const Wake w = wakes_.top();
      wakes_.pop();
      advance(units_[w.unit], w.unit, w.tid, now);
    }
    bool busy = false, pending = false;
    std::uint64_t next_gen = ~0ull;
    for (std::uint32_t uid = 0; uid < units_.size(); ++uid) {
      Unit& u = units_[uid];
      if (u.next_packet < u.packets.size()) {
        pending = true;
        if (!u.free_threads.empty()) {
          if (u.raygen_free <= now) {
            const std::uint32_t tid = u.free_threads.back();
            u.free_threads.pop_back();
            start_thread(u, uid, tid, now);
          }
          next_gen = std::min(next_gen, u.raygen_free);
        }
      }
      serve_cache(u.node, u.node_q, u, uid, now);
      serve_cache(u.index, u.index_q, u, uid, now);
      serve_cache(u.vertex, u.vertex_q, u, uid, now);
      // traversal_units pipelines: each takes one step per cycle from the queue head.
      while (!u.tu_q.empty() && u.tu.can_accept(now)) {
        const std::uint32_t tid = u.tu_q.front();
        Thread& t = u.threads[tid];
        t.ready = std::max(t.ready, u.tu.send(now));
        if (++t.op_i == t.ops) {
          u.tu_q.pop();
          wake_at(uid, tid, t.ready);
        }
      }
      if (!u.iu_q.empty()) {
        if (u.iu.can_accept(now)) {
          const std::uint32_t tid = u.iu_q.front();
          Thread& t = u.threads[tid];
          t.ready = t.phase == Phase::kCulled ? u.iu.send_cull(now) : u.iu.send_test(now);
          if (++t.op_i == t.ops) {
            u.iu_q.pop();
            if (t.phase == Phase::kTested && cfg_.sim.leaf_overlap) {
              t.phase = Phase::kIssued;  // continue next cycle, results still in flight
              wake_at(uid, tid, now + 1);
            } else {
              wake_at(uid, tid, t.ready);
            }
          }
        } else {
          ++u.c.iu_wait_cycles;
        }
      }
      busy = busy || !u.node_q.empty() || !u.index_q.empty() || !u.vertex_q.empty() || !u.tu_q.empty() ||
             !u.iu_q.empty();
    }
    if (progress && rays_done_ >= next_report) {
      progress(rays_done_, total);
      next_report = rays_done_ + total / 100 + 1;
    }
    if (busy) {
      ++now;
      continue;
    }
    // Nothing queued: jump to the next event (a wake-up or the ray generator becoming free).
    std::uint64_t next = wakes_.empty() ? ~0ull : wakes_.top().t;
    if (next_gen != ~0ull) next = std::min(next, std::max(next_gen, now + 1));
    if (next == ~0ull) {
      if (pending) throw std::logic_error("simulator deadlock: packets left but nothing to wait for");
      break;
    }
    now = std::max(next, now + 1);
  }
  if (progress) progress(rays_done_, total);

  // ---- statistics ----
  SimResult res;
  res.cycles = last_result_;
  // Totals over the units, registered once each (a unit's counters are its components').
  std::vector<std::pair<std::string, std::uint64_t>> tot;
  auto acc = [&](const std::string& name, std::uint64_t x, bool is_max = false) {
    for (auto& [n, val] : tot)
      if (n == name) {
        val = is_max ? std::max(val, x) : val + x;
        return;
      }
    tot.emplace_back(name, x);
  };
  for (std::uint32_t uid = 0; uid < units_.size(); ++uid) {
    const Unit& u = units_[uid];
    for (const auto& [cname, cc] : {std::pair<const char*, const Cache*>{"node_cache", &u.node},
                                    {"index_cache", &u.index}, {"vertex_cache", &u.vertex}}) {
      const std::string p = cname;
      acc(p + ".accesses", cc->accesses);
      acc(p + ".hits", cc->hits);
      acc(p + ".misses", cc->misses);
      acc(p + ".merged", cc->merged);
      acc(p + ".bank_conflicts", cc->bank_conflicts);
      acc(p + ".mshr_stalls", cc->mshr_stalls);
      acc(p + ".fill_bytes", cc->fill_bytes);
      acc(p + ".fill_conflicts", cc->fill_conflicts);
    }
    acc("tu.steps", u.tu.steps);
    acc("iu.tests", u.iu.tests);
    acc("iu.culls", u.iu.culls);
    acc("iu.busy_cycles", u.iu.busy_cycles);
    acc("iu.wait_cycles", u.c.iu_wait_cycles);
    acc("sched.node_visits", u.c.node_visits);
    acc("sched.leaf_visits", u.c.leaf_visits);
    acc("sched.cull_skips", u.c.cull_skips);
    acc("sched.culled_children", u.c.culled_children);
    acc("sched.cull_saved_steps", u.c.cull_saved_steps);
    acc("sched.stack_spills", u.c.stack_spills);
    acc("sched.stack_refills", u.c.stack_refills);
    acc("sched.stack_bytes", u.c.stack_bytes);
    acc("sched.pops", u.c.pops);
    acc("sched.pop_skips", u.c.pop_skips);
    acc("raygen.packets", u.c.packets);
    acc("raygen.rays", u.c.rays);
    acc("raygen.busy_cycles", u.c.raygen_cycles);
    acc("result.hits", u.c.hits);
    acc("sched.thread_busy_cycles", u.c.thread_busy_cycles);
    acc("sched.max_stack", u.c.max_stack, true);
  }
  tot.emplace_back("cycles", res.cycles);
  tot.emplace_back("units", units_.size());
  StatRegistry reg;
  for (const auto& [n, v] : tot) reg.add(n, &v);
  dram_.register_stats(reg, "dram");
  if (units_.size() > 1) {  // per-unit detail, from the components' own registrations
    for (std::uint32_t uid = 0; uid < units_.size(); ++uid) {
      Unit& u = units_[uid];
      std::string p = std::to_string(uid);  // (built by append: GCC 12 -Wrestrict false positive)
      p.insert(0, 1, 'u');
      p += '.';
      u.node.register_stats(reg, p + "node_cache");
      u.index.register_stats(reg, p + "index_cache");
      u.vertex.register_stats(reg, p + "vertex_cache");
      u.tu.register_stats(reg, p + "tu");
      u.iu.register_stats(reg, p + "iu");
    }
  }
  register_config_stats(reg, cfg_);
  res.stats_json = reg.json();
  res.hits = std::move(hits_);
  return res;
}

}  // namespace

void register_config_stats(StatRegistry& reg, const SimConfig& cfg) {
  reg.add_real("config.threads", cfg.sim.threads);
  reg.add_real("config.packet_width", cfg.sim.packet_width);
  reg.add_real("config.fold", cfg.iu.fold);
  reg.add_real("config.iu_latency", cfg.iu_latency());
  reg.add_real("config.cull_latency", cfg.cull_latency());
  reg.add_real("config.tu_latency", cfg.tu_latency());
  reg.add_real("config.dram_latency_cycles", cfg.dram_latency_cycles());
  reg.add_real("config.dram_bytes_per_cycle", double(cfg.dram_millibytes_per_cycle()) / 1000.0);
  reg.add_real("config.clock_mhz", cfg.sim.clock_mhz);
}

SimResult simulate_rays(const bvh::Bvh& bvh, const std::vector<model::Ray>& rays, std::uint32_t width,
                        std::uint32_t height, const SimConfig& cfg, const Progress& progress,
                        const Interrupt& interrupt) {
  cfg.validate();  // before any component is built from it
  Simulator s(bvh, rays, width, height, cfg);  // checks the arguments
  // The configurations the RTL implements run on the unit engine (the RTL's timing, cycle
  // for cycle: sim/unit.hpp); the simulator-only ones on the exploration engine below.
  if (unit_engine_unsupported(cfg).empty()) return simulate_unit(bvh, rays, width, height, cfg, progress, interrupt);
  return s.run(progress, interrupt);
}

SimResult simulate(const bvh::Bvh& bvh, const render::Camera& camera, const SimConfig& cfg,
                   const Progress& progress, const Interrupt& interrupt) {
  std::vector<model::Ray> rays(std::size_t(camera.width()) * camera.height());
  for (std::uint32_t y = 0; y < camera.height(); ++y)
    for (std::uint32_t x = 0; x < camera.width(); ++x) rays[std::size_t(y) * camera.width() + x] = camera.ray(x, y);
  return simulate_rays(bvh, rays, camera.width(), camera.height(), cfg, progress, interrupt);
}

}  // namespace trisect::sim
