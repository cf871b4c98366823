// The frustum of a packet of camera rays, in binary32 on the IU's cross and dot modules.
//
// A pure function of the packet's four corner directions, their common origin and a bound on
// the scene's coordinates; the simulator's packets and the renderer's packet mode both build
// their frustums here, so that culling is the same wherever it runs (docs/simulator.md
// "Packets"). No square root and no division: the planes are not normalized, and the margin
// that keeps culling conservative scales with the normal instead.
#pragma once

#include <algorithm>
#include <array>

#include "model/intersect.hpp"
#include "trisect_frustum.hpp"

namespace trisect::model {

// 2^-16: the plane offset's margin relative to the size of the plane's terms (defined with
// the frustum builder's program, tools/gen_frustum.py, which rtl/trisect_frustum.sv runs).
inline constexpr bits kFrustumMargin = frustum::kMargin;

// A bound on |coordinate| of the origin and of every box of the scene: the largest magnitude
// among them (exact: a comparison of the magnitudes' bits). Infinity if any is not finite,
// which packet_frustum refuses.
inline bits frustum_magnitude(const Vec3& origin, const Box& bounds) {
  bits m = 0;
  for (int i = 0; i < 3; ++i)
    for (bits b : {origin[i], bounds.lo[i], bounds.hi[i]}) {
      const bits a = b & ~fp::kSignMask;
      m = std::max(m, a >= fp::kPosInf ? fp::kPosInf : a);
    }
  return m;
}

// Four planes through the origin `o` and consecutive corner directions `c` (in order around
// the packet). The normal n_k = c_k x e_k with the edge e_k = c_(k+1) - c_k (equal to
// c_k x c_(k+1), but without its cancellation: neighbouring corners are nearly parallel, and
// their own cross product would lose the normal's direction to rounding), as the IU computes
// its edges and cross products; turned towards the sum of the corners by a sign flip. The
// offset d_k = -(n_k . o) (a dot module) is raised by the margin
//     2^-16 * (mag * (P_k + N_k) + |d_k|),  P_k = sum of the six |c_k,j e_k,l|,  N_k = sum of |n_k,i|.
// With u = 2^-24 and every |coordinate| <= mag, the test n . p + d >= 0 of a box corner p can
// be wrong by at most about u * (7 P_k mag + 11 N_k mag + 2 |d_k|): the edges' and the
// normals' rounding, the IU's dot product and sum, this function's own dot product, and the
// rays' directions, which lie inside the corners' cone only up to their rounding. The margin
// is 2^8 u times its terms: more than 16 times that bound (docs/simulator.md "Packets"). The
// order of operations is the hardware's. False, and no culling, when the corners do not span
// a cone (parallel corners, a single row or column) or a value is not finite: never culling
// is always sound.
template <class A>
bool packet_frustum(const std::array<Vec3, 4>& c, const Vec3& o, bits mag, Frustum& out) {
  using O = VecOps<A>;
  using V = typename A::value;
  using V3 = typename O::V3;
  auto flip = [](V x) { return A::load(A::store(x) ^ fp::kSignMask); };
  auto abs = [](V x) { return A::load(A::store(x) & ~fp::kSignMask); };
  std::array<V3, 4> d;
  for (int k = 0; k < 4; ++k) d[k] = O::load3(c[k]);
  V3 mid;
  for (int i = 0; i < 3; ++i) mid[i] = A::add(A::add(d[0][i], d[1][i]), A::add(d[2][i], d[3][i]));
  const V3 ov = O::load3(o);
  const V m = A::load(mag);
  const V eps = A::load(kFrustumMargin);
  for (int k = 0; k < 4; ++k) {
    const V3& a = d[k];
    const V3 b = O::sub3(d[(k + 1) & 3], a);
    // The cross module: n_i = a_j b_l - a_l b_j, (i, j, l) cyclic, as VecOps::cross.
    const std::array<V, 6> prod = {A::mul(a[1], b[2]), A::mul(a[2], b[1]), A::mul(a[2], b[0]),
                                   A::mul(a[0], b[2]), A::mul(a[0], b[1]), A::mul(a[1], b[0])};
    V3 n = {A::sub(prod[0], prod[1]), A::sub(prod[2], prod[3]), A::sub(prod[4], prod[5])};
    const V side = O::dot(n, mid);
    if (!A::is_finite_nonzero(side)) return false;  // no cone (or the corners are not finite)
    if (A::sign(side))
      for (V& x : n) x = flip(x);
    const V dist = flip(O::dot(n, ov));
    const V p_sum = A::add(A::add(A::add(abs(prod[0]), abs(prod[1])), A::add(abs(prod[2]), abs(prod[3]))),
                           A::add(abs(prod[4]), abs(prod[5])));
    const V n_sum = A::add(A::add(abs(n[0]), abs(n[1])), abs(n[2]));
    const V margin = A::mul(A::add(A::mul(A::add(p_sum, n_sum), m), abs(dist)), eps);
    const V off = A::add(dist, margin);
    Plane& pl = out.planes[k];
    for (int i = 0; i < 3; ++i) pl.n[i] = A::store(n[i]);
    pl.d = A::store(off);
    for (bits x : {pl.n[0], pl.n[1], pl.n[2], pl.d})
      if (fp::is_nan(x) || fp::is_inf(x)) return false;
    if (!A::is_finite_nonzero(margin)) return false;  // overflowed or underflowed: no slack
  }
  return true;
}

}  // namespace trisect::model
