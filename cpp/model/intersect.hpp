// Ray-triangle intersection and frustum culling in hardware operation order.
//
// Pure functions of their inputs: no mesh storage, no BVH. Templated on the arithmetic
// policy (fp::RefArith = integer golden reference, fp::HostArith = proven-equal host path).
// The order of every operation below is the hardware's (docs/fp-semantics.md,
// docs/intersection.md); the folded schedule only changes when each runs, never its
// operands, which tests/cpp/test_intersect.cpp checks by running both schedules.
#pragma once

#include <array>

#include "model/fp32.hpp"

namespace trisect::model {

using fp::bits;
using Vec3 = std::array<bits, 3>;

struct Ray {
  Vec3 o, d;
  bits tmin, tmax;  // hit accepted for tmin <= t < tmax
};

struct Tri {
  Vec3 v0, v1, v2;
};

// Outputs of the intersection unit. t, u, v are produced (and compared with the RTL)
// whether or not the test hits.
struct IuResult {
  bool hit;
  bits t, u, v;
  bits det;  // internal, exposed for debugging and the co-simulation scoreboard
};

// Plane: a point p is inside when n . p + d >= 0.
struct Plane {
  Vec3 n;
  bits d;
};
struct Frustum {
  std::array<Plane, 4> planes;
};
struct Box {
  Vec3 lo, hi;
};
struct CullResult {
  bool outside;                 // the box lies entirely outside at least one plane
  std::array<bits, 4> dist;     // n . p_k + d for the box corner furthest along n
};

// --- vector modules (one cross module = 6 mul + 3 sub, one dot module = 3 mul + 2 add) ---
template <class A>
struct VecOps {
  using V = typename A::value;
  using V3 = std::array<V, 3>;
  static V3 sub3(const V3& a, const V3& b) {
    return {A::sub(a[0], b[0]), A::sub(a[1], b[1]), A::sub(a[2], b[2])};
  }
  static V3 cross(const V3& a, const V3& b) {
    return {A::sub(A::mul(a[1], b[2]), A::mul(a[2], b[1])),
            A::sub(A::mul(a[2], b[0]), A::mul(a[0], b[2])),
            A::sub(A::mul(a[0], b[1]), A::mul(a[1], b[0]))};
  }
  // (a0*b0 + a1*b1) + a2*b2: the dot module's adder tree.
  static V dot(const V3& a, const V3& b) {
    return A::add(A::add(A::mul(a[0], b[0]), A::mul(a[1], b[1])), A::mul(a[2], b[2]));
  }
  static V3 load3(const Vec3& v) { return {A::load(v[0]), A::load(v[1]), A::load(v[2])}; }
};

// Normalization stage and hit test, shared by both schedules.
template <class A>
IuResult normalize(typename A::value det, typename A::value tp, typename A::value up,
                   typename A::value vp, const Ray& ray) {
  using V = typename A::value;
  const V inv = A::rec(det);
  const V t = A::mul(tp, inv);
  const V u = A::mul(up, inv);
  const V v = A::mul(vp, inv);
  const V uv = A::add(u, v);
  const V zero = A::load(0u), one = A::load(fp::kOne);
  const bool hit = A::is_finite_nonzero(det) && A::le(zero, u) && A::le(zero, v) &&
                   A::le(uv, one) && A::le(A::load(ray.tmin), t) && A::lt(t, A::load(ray.tmax));
  return {hit, A::store(t), A::store(u), A::store(v), A::store(det)};
}

// Moller-Trumbore, unfolded order (Fold = 1): preprocess, core, normalize.
template <class A>
IuResult intersect(const Ray& ray, const Tri& tri) {
  using O = VecOps<A>;
  const auto v0 = O::load3(tri.v0);
  // preprocess: 9 subtractions
  const auto e1 = O::sub3(O::load3(tri.v1), v0);
  const auto e2 = O::sub3(O::load3(tri.v2), v0);
  const auto tv = O::sub3(O::load3(ray.o), v0);
  const auto d = O::load3(ray.d);
  // core: 2 cross + 4 dot
  const auto p = O::cross(d, e2);
  const auto q = O::cross(tv, e1);
  return normalize<A>(O::dot(p, e1), O::dot(q, e2), O::dot(p, tv), O::dot(q, d), ray);
}

// The paper's folded core (Fold = 2): one cross and two dot modules, phase A then phase B.
// Each phase's module inputs are selected by the phase; the results are the same values.
template <class A>
IuResult intersect_folded(const Ray& ray, const Tri& tri) {
  using O = VecOps<A>;
  using V3 = typename O::V3;
  const auto v0 = O::load3(tri.v0);
  const auto e1 = O::sub3(O::load3(tri.v1), v0);
  const auto e2 = O::sub3(O::load3(tri.v2), v0);
  const auto tv = O::sub3(O::load3(ray.o), v0);
  const auto d = O::load3(ray.d);
  typename A::value det{}, tp{}, up{}, vp{};
  for (int phase = 0; phase < 2; ++phase) {
    // cross module operands: A = (D, E2), B = (T, E1)
    const V3& ca = phase == 0 ? d : tv;
    const V3& cb = phase == 0 ? e2 : e1;
    const V3 c = O::cross(ca, cb);
    // dot module 0: A = P.E1 (det), B = Q.E2 (t'); dot module 1: A = P.T (u'), B = Q.D (v')
    const auto r0 = O::dot(c, phase == 0 ? e1 : e2);
    const auto r1 = O::dot(c, phase == 0 ? tv : d);
    if (phase == 0) { det = r0; up = r1; } else { tp = r0; vp = r1; }
  }
  return normalize<A>(det, tp, up, vp, ray);
}

// Frustum (4 planes) against an axis-aligned box on the same 12 multipliers.
template <class A>
CullResult cull(const Frustum& f, const Box& box) {
  using O = VecOps<A>;
  CullResult r{false, {}};
  for (int k = 0; k < 4; ++k) {
    const Plane& pl = f.planes[k];
    typename O::V3 p, n = O::load3(pl.n);
    // Corner furthest along n: chosen by the sign bits, no arithmetic.
    for (int i = 0; i < 3; ++i) p[i] = A::load(fp::sign_of(pl.n[i]) ? box.lo[i] : box.hi[i]);
    const auto s = A::add(O::dot(n, p), A::load(pl.d));
    r.dist[k] = A::store(s);
    r.outside = r.outside || A::lt(s, A::load(0u));
  }
  return r;
}

// Reference-arithmetic entry points (compiled once in intersect.cpp).
IuResult intersect_ref(const Ray& ray, const Tri& tri);
IuResult intersect_folded_ref(const Ray& ray, const Tri& tri);
CullResult cull_ref(const Frustum& f, const Box& box);

}  // namespace trisect::model
