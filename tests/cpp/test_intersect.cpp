// Intersection and culling datapath: folded == unfolded bit for bit, reference == host
// path, and agreement with a float64 Moller-Trumbore on random and degenerate cases; the
// packet frustum, and the frustum builder's program against it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "model/fp32_verify.hpp"
#include "model/frustum.hpp"
#include "model/intersect.hpp"
#include "sim/frustum_ref.hpp"

using namespace trisect;
using namespace trisect::model;
using fp::from_float;
using fp::to_float;

namespace {

std::uint64_t seed_from_env() {
  const char* v = std::getenv("TRISECT_SEED");
  const std::uint64_t s = v ? std::strtoull(v, nullptr, 0) : 424242;
  std::printf("seed %llu (TRISECT_SEED to change)\n", static_cast<unsigned long long>(s));
  return s;
}

double uni(fp::SplitMix64& r) { return static_cast<double>(r.next() >> 11) * 0x1p-53; }

Vec3 v3(double x, double y, double z) {
  return {from_float(static_cast<float>(x)), from_float(static_cast<float>(y)),
          from_float(static_cast<float>(z))};
}

struct F64Hit {
  bool hit;
  double t, u, v, det;
};

// Textbook Moller-Trumbore in float64 on the same binary32 inputs.
F64Hit mt64(const Ray& r, const Tri& tr) {
  auto g = [](const Vec3& a) {
    return std::array<double, 3>{to_float(a[0]), to_float(a[1]), to_float(a[2])};
  };
  const auto o = g(r.o), d = g(r.d), a = g(tr.v0), b = g(tr.v1), c = g(tr.v2);
  const std::array<double, 3> e1{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const std::array<double, 3> e2{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const std::array<double, 3> t{o[0] - a[0], o[1] - a[1], o[2] - a[2]};
  auto cross = [](auto x, auto y) {
    return std::array<double, 3>{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
  };
  auto dot = [](auto x, auto y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  const auto p = cross(d, e2), q = cross(t, e1);
  const double det = dot(p, e1);
  if (det == 0) return {false, 0, 0, 0, 0};
  const double u = dot(p, t) / det, v = dot(q, d) / det, tt = dot(q, e2) / det;
  const bool hit = u >= 0 && v >= 0 && u + v <= 1 && tt >= to_float(r.tmin) && tt < to_float(r.tmax);
  return {hit, tt, u, v, det};
}

void expect_same(const IuResult& a, const IuResult& b) {
  EXPECT_EQ(a.hit, b.hit);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.det, b.det);
}

Ray random_ray_at(fp::SplitMix64& rng, const Tri& tri, double spread) {
  // Aim at a random barycentric point of the triangle (slightly outside too) from a random origin.
  const double bu = uni(rng) * (1 + 2 * spread) - spread, bv = uni(rng) * (1 + 2 * spread) - spread;
  Vec3 target;
  for (int i = 0; i < 3; ++i) {
    const double a = to_float(tri.v0[i]), b = to_float(tri.v1[i]), c = to_float(tri.v2[i]);
    target[i] = from_float(static_cast<float>(a + bu * (b - a) + bv * (c - a)));
  }
  const Vec3 o = v3(uni(rng) * 8 - 4, uni(rng) * 8 - 4, uni(rng) * 8 - 4);
  Vec3 d;
  for (int i = 0; i < 3; ++i) d[i] = from_float(to_float(target[i]) - to_float(o[i]));
  return {o, d, 0u, fp::kPosInf};
}

Tri random_tri(fp::SplitMix64& rng, double scale) {
  auto p = [&] { return v3((uni(rng) * 2 - 1) * scale, (uni(rng) * 2 - 1) * scale, (uni(rng) * 2 - 1) * scale); };
  return {p(), p(), p()};
}

}  // namespace

TEST(Intersect, FoldedEqualsUnfoldedAndHostEqualsReference) {
  fp::SplitMix64 rng{seed_from_env()};
  fp::FpEnvGuard guard;
  for (int i = 0; i < 300000; ++i) {
    Tri tri;
    Ray ray;
    if (i % 3 == 0) {  // raw random bit patterns: specials, NaN, Inf, subnormals
      for (auto* v : {&tri.v0, &tri.v1, &tri.v2, &ray.o, &ray.d})
        for (auto& c : *v) c = static_cast<fp::bits>(rng.next());
      ray.tmin = static_cast<fp::bits>(rng.next());
      ray.tmax = static_cast<fp::bits>(rng.next());
    } else {
      tri = random_tri(rng, 1.0);
      ray = random_ray_at(rng, tri, 0.1);
    }
    const IuResult ref = intersect_ref(ray, tri);
    expect_same(ref, intersect_folded_ref(ray, tri));
    expect_same(ref, intersect<fp::HostArith>(ray, tri));
    expect_same(ref, intersect_folded<fp::HostArith>(ray, tri));
    if (HasFailure()) {
      std::printf("failing vector %d\n", i);
      return;
    }
  }
}

TEST(Intersect, AgreesWithFloat64MollerTrumbore) {
  fp::SplitMix64 rng{seed_from_env()};
  int n = 0, agree = 0, clear = 0, clear_agree = 0, hits = 0, t_close = 0;
  double max_rel_t = 0;
  for (int i = 0; i < 200000; ++i) {
    const Tri tri = random_tri(rng, i % 2 ? 1.0 : 1000.0);
    const Ray ray = random_ray_at(rng, tri, 0.2);
    const IuResult r = intersect_ref(ray, tri);
    const F64Hit h = mt64(ray, tri);
    ++n;
    agree += (r.hit == h.hit);
    // Away from the edges (barycentric margin 1e-4), the answers must agree exactly.
    const double margin = std::min({std::abs(h.u), std::abs(h.v), std::abs(1 - h.u - h.v)});
    if (margin > 1e-4 && std::abs(h.det) > 1e-6) {
      ++clear;
      clear_agree += (r.hit == h.hit);
    }
    if (r.hit && h.hit) {
      ++hits;
      const double rel = std::abs(to_float(r.t) - h.t) / std::abs(h.t);
      max_rel_t = std::max(max_rel_t, rel);
      t_close += rel <= 1e-4;
    }
  }
  std::printf("hit agreement %d/%d (%.5f%%); away from edges %d/%d; %d common hits, %d with "
              "|dt|/t <= 1e-4, max |dt|/t %.3g (origins close to the plane: cancellation in t')\n",
              agree, n, 100.0 * agree / n, clear_agree, clear, hits, t_close, max_rel_t);
  EXPECT_EQ(clear_agree, clear);
  EXPECT_GE(static_cast<double>(agree) / n, 0.9995);
  EXPECT_GE(static_cast<double>(t_close) / hits, 0.999);
}

TEST(Intersect, DegenerateCases) {
  const Tri tri{v3(0, 0, 0), v3(1, 0, 0), v3(0, 1, 0)};
  auto ray = [](Vec3 o, Vec3 d) { return Ray{o, d, 0u, fp::kPosInf}; };
  // Straight hit in the interior.
  IuResult r = intersect_ref(ray(v3(0.25, 0.25, 1), v3(0, 0, -1)), tri);
  EXPECT_TRUE(r.hit);
  EXPECT_EQ(to_float(r.t), 1.0f);
  EXPECT_EQ(to_float(r.u), 0.25f);
  EXPECT_EQ(to_float(r.v), 0.25f);
  // Vertices and edges are inside (u >= 0, v >= 0, u + v <= 1 are closed).
  EXPECT_TRUE(intersect_ref(ray(v3(0, 0, 1), v3(0, 0, -1)), tri).hit);
  EXPECT_TRUE(intersect_ref(ray(v3(1, 0, 1), v3(0, 0, -1)), tri).hit);
  EXPECT_TRUE(intersect_ref(ray(v3(0.5, 0, 1), v3(0, 0, -1)), tri).hit);
  EXPECT_TRUE(intersect_ref(ray(v3(0.5, 0.5, 1), v3(0, 0, -1)), tri).hit);
  EXPECT_FALSE(intersect_ref(ray(v3(0.6, 0.5, 1), v3(0, 0, -1)), tri).hit);
  // Parallel ray in the triangle's plane: det = 0 exactly, never a hit.
  r = intersect_ref(ray(v3(-1, 0.2, 0), v3(1, 0, 0)), tri);
  EXPECT_FALSE(r.hit);
  EXPECT_EQ(r.det & 0x7fffffffu, 0u);
  // Zero-area triangles (repeated vertex, collinear) never hit.
  EXPECT_FALSE(intersect_ref(ray(v3(0, 0, 1), v3(0, 0, -1)), Tri{v3(0, 0, 0), v3(0, 0, 0), v3(0, 1, 0)}).hit);
  EXPECT_FALSE(intersect_ref(ray(v3(0.5, 0, 1), v3(0, 0, -1)), Tri{v3(0, 0, 0), v3(1, 0, 0), v3(2, 0, 0)}).hit);
  // Behind the origin, and the half-open [tmin, tmax) interval.
  EXPECT_FALSE(intersect_ref(ray(v3(0.25, 0.25, -1), v3(0, 0, -1)), tri).hit);
  Ray limited = ray(v3(0.25, 0.25, 1), v3(0, 0, -1));
  limited.tmax = fp::kOne;  // t == tmax is excluded
  EXPECT_FALSE(intersect_ref(limited, tri).hit);
  limited.tmax = fp::kPosInf;
  limited.tmin = fp::kOne;  // t == tmin is included
  EXPECT_TRUE(intersect_ref(limited, tri).hit);
  // Huge coordinates overflow to Inf/NaN and tiny ones flush to zero: no hit, no crash.
  const Tri huge{v3(0, 0, 0), v3(1e30, 0, 0), v3(0, 1e30, 0)};
  EXPECT_FALSE(intersect_ref(ray(v3(1e29, 1e29, 1e30), v3(0, 0, -1e30)), huge).hit);
  const Tri tiny{v3(0, 0, 0), v3(1e-30, 0, 0), v3(0, 1e-30, 0)};
  EXPECT_FALSE(intersect_ref(ray(v3(1e-31, 1e-31, 1e-30), v3(0, 0, -1)), tiny).hit);
  // Moderate scales work: 1e-6 and 1e6.
  const Tri small{v3(0, 0, 0), v3(1e-6, 0, 0), v3(0, 1e-6, 0)};
  EXPECT_TRUE(intersect_ref(ray(v3(2.5e-7, 2.5e-7, 1e-6), v3(0, 0, -1)), small).hit);
  const Tri big{v3(0, 0, 0), v3(1e6, 0, 0), v3(0, 1e6, 0)};
  EXPECT_TRUE(intersect_ref(ray(v3(2.5e5, 2.5e5, 1e6), v3(0, 0, -1)), big).hit);
  // NaN in the ray: no hit.
  Ray bad = ray(v3(0.25, 0.25, 1), v3(0, 0, -1));
  bad.o[0] = fp::kCanonicalNaN;
  EXPECT_FALSE(intersect_ref(bad, tri).hit);
}

TEST(Cull, BoxAgainstFrustum) {
  // Frustum of the unit cube's neighbourhood: x in [-1, 1], y in [-1, 1] (4 planes).
  Frustum f;
  f.planes[0] = {v3(1, 0, 0), from_float(1.0f)};    // x >= -1
  f.planes[1] = {v3(-1, 0, 0), from_float(1.0f)};   // x <= 1
  f.planes[2] = {v3(0, 1, 0), from_float(1.0f)};    // y >= -1
  f.planes[3] = {v3(0, -1, 0), from_float(1.0f)};   // y <= 1
  auto box = [](double x0, double y0, double x1, double y1) {
    return Box{v3(x0, y0, 0), v3(x1, y1, 1)};
  };
  EXPECT_FALSE(cull_ref(f, box(-0.5, -0.5, 0.5, 0.5)).outside);
  EXPECT_FALSE(cull_ref(f, box(0.5, 0.5, 3, 3)).outside);    // overlaps a corner
  EXPECT_TRUE(cull_ref(f, box(1.5, -0.5, 3, 0.5)).outside);
  EXPECT_TRUE(cull_ref(f, box(-3, -3, -2, -2)).outside);
  EXPECT_FALSE(cull_ref(f, box(1, 0, 2, 0.5)).outside);      // touching counts as inside
  // Host path equals the reference on random boxes and planes.
  fp::SplitMix64 rng{seed_from_env()};
  fp::FpEnvGuard guard;
  for (int i = 0; i < 100000; ++i) {
    Frustum g;
    for (auto& p : g.planes) {
      p.n = v3(uni(rng) * 2 - 1, uni(rng) * 2 - 1, uni(rng) * 2 - 1);
      p.d = from_float(static_cast<float>(uni(rng) * 2 - 1));
    }
    const Box b{v3(uni(rng) - 1, uni(rng) - 1, uni(rng) - 1), v3(uni(rng), uni(rng), uni(rng))};
    const CullResult r = cull_ref(g, b), h = cull<fp::HostArith>(g, b);
    ASSERT_EQ(r.outside, h.outside) << i;
    ASSERT_EQ(r.dist, h.dist) << i;
    // Sound: a box reported outside lies (up to rounding) behind one plane entirely.
    if (r.outside) {
      bool separated = false;
      for (const auto& p : g.planes) {
        bool all_behind = true;
        for (int c = 0; c < 8; ++c) {
          double s = to_float(p.d);
          for (int k = 0; k < 3; ++k) s += to_float(p.n[k]) * to_float(((c >> k) & 1) ? b.hi[k] : b.lo[k]);
          all_behind = all_behind && s < 1e-6;
        }
        separated = separated || all_behind;
      }
      const bool all_out = separated;
      ASSERT_TRUE(all_out) << i;
    }
  }
}

// ---- packet frustum (model::packet_frustum) ----------------------------------------------

namespace {

// Does the ray o + t d, t >= 0, meet the box? Slab test in float64 on the binary32 inputs.
bool ray_meets_box64(const Vec3& o, const Vec3& d, const Box& b) {
  double t0 = 0, t1 = INFINITY;
  for (int i = 0; i < 3; ++i) {
    const double oi = to_float(o[i]), di = to_float(d[i]), lo = to_float(b.lo[i]), hi = to_float(b.hi[i]);
    if (di == 0) {
      if (oi < lo || oi > hi) return false;
      continue;
    }
    double a = (lo - oi) / di, c = (hi - oi) / di;
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1;
}

}  // namespace

TEST(Frustum, PacketFrustumNeverCullsABoxItsRaysMeet) {
  // Random pinhole packets (k x k rays, directions affine in the pixel as a camera makes them,
  // rounded to binary32), narrow (nearly parallel corners) to wide, scenes from 1e-2 to 1e3
  // units; boxes placed on and just beside the packet's rays, and boxes along rays well
  // outside it. Every box any ray of the packet meets (float64 slab test) must stay inside;
  // the host path equals the reference bit for bit; and the far boxes must mostly be culled.
  fp::SplitMix64 rng{seed_from_env()};
  fp::FpEnvGuard guard;
  std::uint64_t met = 0, far_boxes = 0, far_culled = 0, packets = 0;
  for (int it = 0; it < 20000; ++it) {
    const double scene = std::pow(10.0, uni(rng) * 5 - 2);
    const Vec3 o = v3((uni(rng) * 2 - 1) * scene, (uni(rng) * 2 - 1) * scene, (uni(rng) * 2 - 1) * scene);
    // An orthonormal-ish camera frame from a random forward direction.
    double f[3] = {uni(rng) * 2 - 1, uni(rng) * 2 - 1, uni(rng) * 2 - 1};
    const double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (fl < 1e-3) continue;
    for (double& x : f) x /= fl;
    double r[3] = {f[1], -f[0], 0};
    if (std::fabs(f[2]) > 0.9) r[0] = 1, r[1] = 0, r[2] = 0;
    double u[3] = {f[1] * r[2] - f[2] * r[1], f[2] * r[0] - f[0] * r[2], f[0] * r[1] - f[1] * r[0]};
    auto unit = [](double* v) {
      const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (int i = 0; i < 3; ++i) v[i] /= l;
    };
    unit(r);
    unit(u);
    const double pixel = std::pow(10.0, uni(rng) * 3.5 - 4.5);  // 3e-5 .. 0.1 rad per pixel
    const int k = 2 + int(rng.next() % 4);                     // 2x2 .. 5x5 rays
    auto dir = [&](double x, double y) {  // x, y in pixels from the packet's centre
      return v3(f[0] + x * pixel * r[0] + y * pixel * u[0], f[1] + x * pixel * r[1] + y * pixel * u[1],
                f[2] + x * pixel * r[2] + y * pixel * u[2]);
    };
    const double h = (k - 1) / 2.0;
    std::vector<Vec3> rays;
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x) rays.push_back(dir(x - h, y - h));
    const std::array<Vec3, 4> corners = {rays[0], rays[k - 1], rays[k * k - 1], rays[k * (k - 1)]};
    const double bound = scene * (1 + uni(rng) * 3);
    const Box bounds{v3(-bound, -bound, -bound), v3(bound, bound, bound)};
    const bits mag = frustum_magnitude(o, bounds);
    Frustum fr, fh;
    const bool ok = packet_frustum<fp::RefArith>(corners, o, mag, fr);
    ASSERT_EQ(ok, packet_frustum<fp::HostArith>(corners, o, mag, fh)) << it;
    if (!ok) continue;
    ++packets;
    for (int p = 0; p < 4; ++p) {
      ASSERT_EQ(fr.planes[p].n, fh.planes[p].n) << it;
      ASSERT_EQ(fr.planes[p].d, fh.planes[p].d) << it;
    }
    const double lim = to_float(mag);
    auto make_box = [&](const double* c, double half) {
      Box b;
      for (int i = 0; i < 3; ++i) {
        b.lo[i] = from_float(static_cast<float>(std::max(-lim, c[i] - half)));
        b.hi[i] = from_float(static_cast<float>(std::min(lim, c[i] + half)));
      }
      return b;
    };
    for (int j = 0; j < 24; ++j) {
      // A box around a point on (or, for the far boxes, well outside) the packet's cone.
      const bool far = j >= 16;
      const double ex = far ? (uni(rng) < 0.5 ? -1 : 1) * (h + 3 + uni(rng) * 4 * k) : (uni(rng) * 2 - 1) * (h + 0.3);
      const double ey = far ? (uni(rng) * 2 - 1) * (h + 2) : (uni(rng) * 2 - 1) * (h + 0.3);
      const Vec3 dv = dir(ex, ey);
      const double t = std::pow(10.0, uni(rng) * 2 - 1.5) * scene;
      double c[3];
      for (int i = 0; i < 3; ++i) c[i] = to_float(o[i]) + t * to_float(dv[i]);
      const double half = t * pixel * std::pow(10.0, uni(rng) * 3 - 3);  // 1e-3 .. 1 pixel at t
      if (std::fabs(c[0]) > lim || std::fabs(c[1]) > lim || std::fabs(c[2]) > lim) continue;
      const Box b = make_box(c, half);
      const bool outside = cull_ref(fr, b).outside;
      bool hit = false;
      for (const Vec3& d : rays) hit = hit || ray_meets_box64(o, d, b);
      if (hit) {
        ++met;
        ASSERT_FALSE(outside) << "packet " << it << " box " << j << ": a ray of the packet meets a culled box";
      }
      if (far && !hit) {
        ++far_boxes;
        far_culled += outside;
      }
    }
  }
  std::printf("frustum: %llu packets, %llu boxes met by a ray (none culled), far boxes culled %llu of %llu\n",
              (unsigned long long)packets, (unsigned long long)met, (unsigned long long)far_culled,
              (unsigned long long)far_boxes);
  EXPECT_GT(packets, 15000u);
  EXPECT_GT(met, 50000u);
  EXPECT_GT(far_culled * 10, far_boxes * 8);  // culling still works: > 80 % of the far boxes
}

TEST(Frustum, NoFrustumWithoutACone) {
  const Vec3 o = v3(0, 0, 0), d = v3(0, 0, 1);
  const Box bounds{v3(-1, -1, -1), v3(1, 1, 1)};
  Frustum f;
  // Parallel corners, a NaN corner, an infinite bound: no frustum (no culling).
  EXPECT_FALSE(packet_frustum<fp::RefArith>({d, d, d, d}, o, frustum_magnitude(o, bounds), f));
  EXPECT_FALSE(packet_frustum<fp::RefArith>({d, v3(0.1, 0, 1), v3(NAN, 0.1, 1), v3(0, 0.1, 1)}, o,
                                            frustum_magnitude(o, bounds), f));
  const Box inf{v3(-1, -1, -1), v3(INFINITY, 1, 1)};
  EXPECT_EQ(frustum_magnitude(o, inf), 0x7f800000u);
  EXPECT_FALSE(packet_frustum<fp::RefArith>({v3(-0.1, -0.1, 1), v3(0.1, -0.1, 1), v3(0.1, 0.1, 1), v3(-0.1, 0.1, 1)},
                                            o, frustum_magnitude(o, inf), f));
  EXPECT_TRUE(packet_frustum<fp::RefArith>({v3(-0.1, -0.1, 1), v3(0.1, -0.1, 1), v3(0.1, 0.1, 1), v3(-0.1, 0.1, 1)},
                                           o, frustum_magnitude(o, bounds), f));
}

// ---- the frustum builder's program (tools/gen_frustum.py, rtl/trisect_frustum.sv) --------
// It is model::packet_frustum: same return value, and the same planes whenever it returns
// true, on camera-like packets, on raw bit patterns (special values, subnormals, huge and tiny
// exponents) and on the degenerate corners that must give no frustum. And its timing model
// is the RTL's issue rule at every stage count the configuration allows.

namespace {

fp::bits f32(double x) { return fp::from_float(static_cast<float>(x)); }

// A word: mostly ordinary values of a random scale, sometimes a special value or raw bits.
fp::bits word(fp::SplitMix64& r, double scale) {
  switch (r.next() % 16) {
    case 0: return static_cast<fp::bits>(r.next());
    case 1: {
      static const std::vector<fp::bits> kSpecial = fp::special_values();
      return kSpecial[r.next() % kSpecial.size()];
    }
    default: return f32((uni(r) * 2 - 1) * scale);
  }
}

}  // namespace

TEST(FrustumProgram, EqualsPacketFrustum) {
  fp::SplitMix64 rng{seed_from_env()};
  std::uint64_t ok_count = 0, n = 0;
  for (int it = 0; it < 200000; ++it, ++n) {
    std::array<Vec3, 4> c;
    Vec3 o;
    fp::bits mag;
    if (it % 4 != 0) {
      // a pinhole packet: corners around a forward direction, spread from 1e-6 to 1
      const double spread = std::pow(10.0, -6 * uni(rng));
      const double f[3] = {uni(rng) * 2 - 1, uni(rng) * 2 - 1, uni(rng) * 2 - 1};
      const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k)
        c[k] = {f32(f[0] + sx[k] * spread), f32(f[1] + sy[k] * spread), f32(f[2] + spread * (uni(rng) - 0.5))};
      const double scene = std::pow(10.0, uni(rng) * 10 - 4);
      o = {f32((uni(rng) * 2 - 1) * scene), f32((uni(rng) * 2 - 1) * scene), f32((uni(rng) * 2 - 1) * scene)};
      const Box b{{f32(-scene), f32(-scene), f32(-scene)}, {f32(scene), f32(scene), f32(scene)}};
      mag = frustum_magnitude(o, b);
    } else {
      const double scale = std::pow(2.0, int(rng.next() % 200) - 100);
      for (auto& v : c)
        for (auto& x : v) x = word(rng, scale);
      for (auto& x : o) x = word(rng, scale);
      mag = word(rng, scale) & ~fp::kSignMask;
    }
    Frustum want{}, got{};
    const bool w = packet_frustum<fp::RefArith>(c, o, mag, want);
    const bool g = frustum::run<fp::RefArith>(c, o, mag, got);
    ASSERT_EQ(w, g) << "packet " << it;
    if (w) {
      ++ok_count;
      for (int k = 0; k < 4; ++k) {
        for (int i = 0; i < 3; ++i) ASSERT_EQ(want.planes[k].n[i], got.planes[k].n[i]) << it << " plane " << k;
        ASSERT_EQ(want.planes[k].d, got.planes[k].d) << it << " plane " << k;
      }
    }
  }
  std::printf("frustum program: %llu packets, %llu with a frustum\n", static_cast<unsigned long long>(n),
              static_cast<unsigned long long>(ok_count));
  EXPECT_GT(ok_count, n / 2);  // the camera-like packets mostly make one
}

TEST(FrustumProgram, NoFrustumWithoutACone) {
  const Vec3 d = {f32(0.1), f32(0.2), f32(1)}, o = {0, 0, 0};
  const Box b{{f32(-1), f32(-1), f32(-1)}, {f32(1), f32(1), f32(1)}};
  Frustum f{};
  EXPECT_FALSE(frustum::run<fp::RefArith>({d, d, d, d}, o, frustum_magnitude(o, b), f));
  const std::array<Vec3, 4> cone = {Vec3{f32(-0.1), f32(-0.1), f32(1)}, Vec3{f32(0.1), f32(-0.1), f32(1)},
                                    Vec3{f32(0.1), f32(0.1), f32(1)}, Vec3{f32(-0.1), f32(0.1), f32(1)}};
  EXPECT_TRUE(frustum::run<fp::RefArith>(cone, o, frustum_magnitude(o, b), f));
  EXPECT_FALSE(frustum::run<fp::RefArith>(cone, o, fp::kPosInf, f));  // an infinite bound
}

TEST(FrustumProgram, LatencyGrowsWithTheStages) {
  // At least one cycle per operation; deeper units never make it faster.
  const unsigned base = frustum::latency(0, 0);
  EXPECT_GE(base, frustum::kProgram.size() + 2);
  for (unsigned a = 0; a <= 8; ++a)
    for (unsigned m = 0; m <= 8; ++m) {
      EXPECT_LE(frustum::latency(a, m), frustum::latency(a + 1, m));
      EXPECT_LE(frustum::latency(a, m), frustum::latency(a, m + 1));
    }
  std::printf("frustum latency: %u cycles at 0/0 stages, %u at 2/2, %u at 8/8\n", base, frustum::latency(2, 2),
              frustum::latency(8, 8));
}
