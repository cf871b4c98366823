// Functional BVH traversal: pure functions, templated on the arithmetic policy
// (fp::RefArith = integer golden reference, fp::HostArith = proven-equal host path, valid
// only inside an fp::FpEnvGuard).
//
// The exact rules (ray setup, slab test, node step, closest-hit rule, pop test) are written
// down in docs/bvh.md; the cycle-level simulator reuses these functions, so every operation
// here is one the traversal or intersection unit performs, in the same order.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>

#include <type_traits>

#include "bvh/bvh.hpp"
#include "model/intersect.hpp"
#include "trisect_config.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace trisect::bvh {

// tfar is widened by this factor (1 + 2^-20) before the visit test so that the rounding of
// sub/mul/rec in the slab test cannot cull a box the exact ray enters.
inline constexpr bits kSlabScale = 0x3f800008u;
// Direction components smaller than 2^-64 in magnitude are replaced by +-2^-64 before the
// reciprocal: the traversal never divides by zero and never sees an infinite 1/d.
inline constexpr bits kDirFloor = 0x1f800000u;
inline constexpr std::uint32_t kDirFloorExp = 63;
inline constexpr std::uint32_t kNoPrim = 0xffffffffu;

static_assert(cfg::kBvhMaxDepth <= cfg::kTraversalStackDepth,
              "a tree deeper than the traversal stack could overflow it");

constexpr bits clamp_direction(bits d) {
  return ((d >> 23) & 0xffu) >= kDirFloorExp ? d : ((d & fp::kSignMask) | kDirFloor);
}

// Per-ray constants, hoisted once per ray (docs/bvh.md "Ray setup").
template <class A>
struct RayState {
  using V = typename A::value;
  model::Ray ray;  // the original ray: triangles are tested against it, unchanged
  V o[3];
  V inv[3];        // A::rec of the clamped direction
  // Clamped axes (|d_i| < 2^-64, docs/bvh.md): par = d_i reads as zero (the ray stays in
  // the plane o_i), free = tiny but non-zero (the axis does not constrain the ray).
  bool par[3];
  bool free[3];
  bool any_par;    // some axis is par or free: the host path takes the scalar slab test
  V tmin, tmax;    // flushed (a subnormal reads as zero, as in every comparison)
};

template <class A>
RayState<A> setup_ray(const model::Ray& ray) {
  RayState<A> rs;
  rs.ray = ray;
  for (int i = 0; i < 3; ++i) {
    rs.o[i] = A::load(ray.o[i]);
    const bits dc = clamp_direction(ray.d[i]);
    const std::uint32_t e = (ray.d[i] >> 23) & 0xffu;
    rs.par[i] = e == 0;
    rs.free[i] = e != 0 && e < kDirFloorExp;
    rs.inv[i] = A::rec(A::load(dc));
  }
  rs.any_par = false;
  for (int i = 0; i < 3; ++i) rs.any_par = rs.any_par || rs.par[i] || rs.free[i];
  rs.tmin = A::load(fp::daz(ray.tmin));
  rs.tmax = A::load(fp::daz(ray.tmax));
  return rs;
}

#if defined(__SSE2__)
namespace sse {
inline __m128 sel(__m128 m, __m128 a, __m128 b) { return _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)); }
// fp::min / fp::max lane by lane, for operands that are not subnormal (a NaN result may be
// any NaN encoding, as everywhere in HostArith). minps/maxps return the second operand when
// the two are equal or unordered; the fix-ups give -0 (min) / +0 (max) for equal zeros and
// ignore a NaN second operand.
inline __m128 min_exact(__m128 a, __m128 b) {
  __m128 m = _mm_min_ps(a, b);
  m = sel(_mm_cmpeq_ps(a, b), _mm_or_ps(a, b), m);
  return sel(_mm_cmpunord_ps(b, b), a, m);
}
inline __m128 max_exact(__m128 a, __m128 b) {
  __m128 m = _mm_max_ps(a, b);
  m = sel(_mm_cmpeq_ps(a, b), _mm_and_ps(a, b), m);
  return sel(_mm_cmpunord_ps(b, b), a, m);
}
template <int L>
inline __m128 lane(__m128 v) { return _mm_shuffle_ps(v, v, _MM_SHUFFLE(L, L, L, L)); }

// The slab tests of both children of a node for HostArith (node_step below), same
// operations and the same reduction order as slab_test, so the same bits. Lanes: (t0 of
// child 0, t1 of child 0, t0 of child 1, t1 of child 1) per axis; the results are in lanes 0
// and 2. Operands of min/max are never subnormal: sub/mul results are flushed (FTZ),
// tmin/tmax are flushed at setup and tbest is tmax or a product. Returns a 2-bit visit mask
// (before the empty-child rule).
inline unsigned node_slabs_host(const float* o, const float* inv, float tmin, const Node& node, float tbest,
                                float tnear[2]) {
  const float* b0 = reinterpret_cast<const float*>(node.box[0]);
  const float* b1 = reinterpret_cast<const float*>(node.box[1]);
  constexpr int kPick03 = _MM_SHUFFLE(3, 0, 3, 0);
  // (lo_i, hi_i) of both children: words i and i + 3 of each box.
  const __m128 x = _mm_shuffle_ps(_mm_loadu_ps(b0), _mm_loadu_ps(b1), kPick03);
  const __m128 y = _mm_shuffle_ps(_mm_loadu_ps(b0 + 1), _mm_loadu_ps(b1 + 1), kPick03);
  const __m128 z = _mm_shuffle_ps(_mm_loadu_ps(b0 + 2), _mm_loadu_ps(b1 + 2), kPick03);
  constexpr int kSwap = _MM_SHUFFLE(2, 3, 0, 1);
  __m128 nr[3], fr[3];
  const __m128 axis[3] = {x, y, z};
  for (int i = 0; i < 3; ++i) {
    const __m128 t = _mm_mul_ps(_mm_sub_ps(axis[i], _mm_set1_ps(o[i])), _mm_set1_ps(inv[i]));
    const __m128 ts = _mm_shuffle_ps(t, t, kSwap);  // lanes 0, 2: t1 of each child
    nr[i] = min_exact(t, ts);                       // min(t0, t1)
    fr[i] = max_exact(t, ts);
  }
  const __m128 tn = max_exact(max_exact(max_exact(nr[0], nr[1]), nr[2]), _mm_set1_ps(tmin));
  __m128 tf = min_exact(min_exact(min_exact(fr[0], fr[1]), fr[2]), _mm_set1_ps(tbest));
  tf = _mm_mul_ps(tf, _mm_set1_ps(fp::to_float(kSlabScale)));
  alignas(16) float tnv[4];
  _mm_store_ps(tnv, tn);
  tnear[0] = tnv[0];
  tnear[1] = tnv[2];
  const unsigned m = unsigned(_mm_movemask_ps(_mm_cmple_ps(tn, tf)));  // ordered: NaN -> false
  return (m & 1u) | ((m >> 1) & 2u);
}
}  // namespace sse
#endif

// Slab test of one child box against [tmin, tbest]. Returns the visit decision; tnear is
// written whether or not the box is visited (the node step orders children by it).
template <class A>
inline bool slab_test(const RayState<A>& rs, const bits* box, typename A::value tbest,
                      typename A::value& tnear) {
  using T = A;
  using V = typename A::value;
  V nr[3], fr[3];
  for (int i = 0; i < 3; ++i) {
    const V dlo = T::sub(T::load(box[i]), rs.o[i]);
    const V dhi = T::sub(T::load(box[3 + i]), rs.o[i]);
    if (rs.par[i] || rs.free[i]) [[unlikely]] {
      // d_i reads as zero: the ray stays in the closed slab (lo - o <= 0 <= hi - o, read from
      // the subtractors' sign/zero bits) for every t, or never enters it. Multiplying by the
      // clamped 1/d instead would move a ray lying in a face plane off the face.
      // 0 < |d_i| < 2^-64: the ray may still cross the slab at a huge t; the clamped 1/d
      // would underestimate that t, so the axis is left unconstrained (a superset).
      const bool inside = rs.free[i] || (T::le(dlo, T::load(0u)) && T::le(T::load(0u), dhi));
      nr[i] = T::load(inside ? fp::kPosInf | fp::kSignMask : fp::kPosInf);
      fr[i] = T::load(inside ? fp::kPosInf : fp::kPosInf | fp::kSignMask);
      continue;
    }
    const V t0 = T::mul(dlo, rs.inv[i]);
    const V t1 = T::mul(dhi, rs.inv[i]);
    nr[i] = T::min(t0, t1);
    fr[i] = T::max(t0, t1);
  }
  tnear = T::max(T::max(T::max(nr[0], nr[1]), nr[2]), rs.tmin);
  V tfar = T::min(T::min(T::min(fr[0], fr[1]), fr[2]), tbest);
  tfar = T::mul(tfar, T::load(kSlabScale));
  return T::le(tnear, tfar);
}

// One node step: the ray against both child boxes of an inner node ("one node step per
// cycle" of the traversal unit). count = children to visit; `first` is visited next and, when
// count == 2, `second` (with its tnear) is pushed on the stack.
template <class A>
struct NodeStep {
  using V = typename A::value;
  int count = 0;
  std::uint32_t first = 0, second = 0;
  V tnear_second{};
};

template <class A>
inline NodeStep<A> node_step(const RayState<A>& rs, const Node& node, typename A::value tbest,
                             unsigned culled = 0) {
  using V = typename A::value;
  NodeStep<A> ns;
  V tn[2]{};
  bool hit[2];
  auto is_empty = [](std::uint32_t ref) { return is_leaf(ref) && leaf_count(ref) == 0; };
  bool done = false;
#if defined(__SSE2__)
  if constexpr (std::is_same_v<A, fp::HostArith>) {
    if (!rs.any_par) [[likely]] {
      const unsigned m = sse::node_slabs_host(rs.o, rs.inv, rs.tmin, node, tbest, tn);
      hit[0] = (m & 1u) && !is_empty(node.child[0]);
      hit[1] = (m & 2u) && !is_empty(node.child[1]);
      done = true;
    }
  }
#endif
  // An empty child (leaf with count 0) is never visited; its empty box is not evaluated.
  for (int c = 0; c < 2 && !done; ++c) hit[c] = !is_empty(node.child[c]) && slab_test<A>(rs, node.box[c], tbest, tn[c]);
  // Children outside the packet frustum (bit c of `culled`, packet mode) are not visited.
  hit[0] = hit[0] && !(culled & 1u);
  hit[1] = hit[1] && !(culled & 2u);
  if (hit[0] && hit[1]) {
    // Near child first; a tie goes to child 0.
    const int n = A::lt(tn[1], tn[0]) ? 1 : 0;
    ns.count = 2;
    ns.first = node.child[n];
    ns.second = node.child[1 - n];
    ns.tnear_second = tn[1 - n];
  } else if (hit[0] || hit[1]) {
    ns.count = 1;
    ns.first = node.child[hit[0] ? 0 : 1];
  }
  return ns;
}

// The result buffer of one ray. prim is the BVH-order triangle index.
struct HitRecord {
  bool hit = false;
  bits t = 0, u = 0, v = 0;
  std::uint32_t prim = kNoPrim;
};

// Closest-hit rule: accept a hit if there is none yet, or it is strictly nearer, or it is at
// the same distance (equal as FP values, so -0 == +0) with a smaller BVH-order index. This is
// a strict total order on the hits of a ray, so the final record does not depend on the order
// in which triangles are tested.
template <class A>
inline bool accept_hit(const HitRecord& best, bits t, std::uint32_t prim) {
  if (!best.hit) return true;
  const auto a = A::load(t), b = A::load(best.t);
  if (A::lt(a, b)) return true;
  return A::le(a, b) && A::le(b, a) && prim < best.prim;
}

template <class A>
inline typename A::value current_tbest(const RayState<A>& rs, const HitRecord& best) {
  return best.hit ? A::load(best.t) : rs.tmax;
}

struct TraceStats {
  std::uint64_t node_steps = 0;
  std::uint64_t tri_tests = 0;
  std::uint64_t cull_tests = 0;  // packet mode only
  std::uint32_t max_stack = 0;   // deepest stack of any ray
  void add(const TraceStats& o) {
    node_steps += o.node_steps;
    tri_tests += o.tri_tests;
    cull_tests += o.cull_tests;
    max_stack = std::max(max_stack, o.max_stack);
  }
};

inline model::Tri load_triangle(const Bvh& bvh, std::uint32_t prim) {
  const std::uint32_t* ix = &bvh.tri_indices[3 * std::size_t(prim)];
  model::Tri tri;
  for (int k = 0; k < 3; ++k) {
    const bits* v = &bvh.vertices[3 * std::size_t(ix[k])];
    model::Vec3& dst = k == 0 ? tri.v0 : (k == 1 ? tri.v1 : tri.v2);
    dst = {v[0], v[1], v[2]};
  }
  return tri;
}

// Test one triangle against the ray's original (tmin, tmax) and update the record.
template <class A>
inline void test_triangle(const Bvh& bvh, const model::Ray& ray, std::uint32_t prim, HitRecord& best) {
  const model::IuResult r = model::intersect<A>(ray, load_triangle(bvh, prim));
  if (r.hit && accept_hit<A>(best, r.t, prim)) best = {true, r.t, r.u, r.v, prim};
}

template <class A>
inline void test_leaf(const Bvh& bvh, const RayState<A>& rs, std::uint32_t ref, HitRecord& best,
                      TraceStats& st) {
  const std::uint32_t first = leaf_first(ref), n = leaf_count(ref);
  for (std::uint32_t i = 0; i < n; ++i) test_triangle<A>(bvh, rs.ray, first + i, best);
  st.tri_tests += n;
}

// Pop test (docs/bvh.md): an entry is visited iff le(tnear, mul(tbest, kSlabScale)) with the
// tnear stored at push time. This is the decision a recomputed slab test would make.
template <class A>
inline bool pop_visit(typename A::value tnear, typename A::value tbest) {
  return A::le(tnear, A::mul(tbest, A::load(kSlabScale)));
}

// Packet culling hook of trace(): cull(node_index) returns the children of that inner node
// whose boxes lie outside the packet frustum (bit c = child c). No packet: nothing culled.
struct NoCull {
  unsigned operator()(std::uint32_t) const { return 0; }
};

// Mask of the non-empty children of a node.
inline unsigned live_children(const Node& node) {
  unsigned m = 0;
  for (int c = 0; c < 2; ++c)
    if (!(is_leaf(node.child[c]) && leaf_count(node.child[c]) == 0)) m |= 1u << c;
  return m;
}

// Closest hit of one ray: depth-first, near child first, per-ray stack of
// cfg::kTraversalStackDepth entries (ref, tnear). The root (node 0) is always an inner node.
// Packet mode (cull != NoCull): a node whose live children are all outside the packet
// frustum costs no node step (the packet skips it); otherwise culled children are excluded
// from the node step. The frustum is conservative, so the record is the same.
template <class A, class Cull = NoCull>
HitRecord trace(const Bvh& bvh, const model::Ray& ray, TraceStats& st, const Cull& cull = {}) {
  using V = typename A::value;
  struct Entry {
    std::uint32_t ref;
    V tnear;
  };
  // Entries on the stack are siblings of nodes on the current root path, at most one per
  // level, so depth <= max_depth <= stack depth bounds it.
  assert(bvh.depth <= cfg::kTraversalStackDepth);
  std::array<Entry, cfg::kTraversalStackDepth> stack;
  std::uint32_t sp = 0;
  const RayState<A> rs = setup_ray<A>(ray);
  HitRecord best;
  V tbest = rs.tmax;
  std::uint32_t ref = 0;
  for (;;) {
    if (!is_leaf(ref)) {
      const Node& node = bvh.nodes[ref];
      const unsigned culled = cull(ref);
      const bool skip = culled != 0 && (live_children(node) & ~culled) == 0;
      NodeStep<A> ns;
      if (!skip) {
        ++st.node_steps;
        ns = node_step<A>(rs, node, tbest, culled);
      }
      if (ns.count == 2) {
        assert(sp < cfg::kTraversalStackDepth);
        stack[sp++] = {ns.second, ns.tnear_second};
        st.max_stack = std::max(st.max_stack, sp);
      }
      if (ns.count > 0) {
        ref = ns.first;
        continue;
      }
    } else {
      test_leaf<A>(bvh, rs, ref, best, st);
      tbest = current_tbest<A>(rs, best);
    }
    bool found = false;
    while (sp > 0) {
      const Entry& e = stack[--sp];
      if (pop_visit<A>(e.tnear, tbest)) {
        ref = e.ref;
        found = true;
        break;
      }
    }
    if (!found) return best;
  }
}

// Every triangle, in BVH order, with the same closest-hit rule: the traversal must return
// exactly this record (tests/cpp/test_trace.cpp).
template <class A>
HitRecord brute_force(const Bvh& bvh, const model::Ray& ray) {
  HitRecord best;
  const std::uint32_t m = std::uint32_t(bvh.tri_id.size());
  for (std::uint32_t p = 0; p < m; ++p) test_triangle<A>(bvh, ray, p, best);
  return best;
}

}  // namespace trisect::bvh
