// Traversal and renderer: BVH result == brute force (same closest-hit rule) bit for bit,
// RefArith == HostArith, degenerate rays, thread-count independence. Seeds are printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "bvh/bvh.hpp"
#include "bvh/traverse.hpp"
#include "render/camera.hpp"
#include "render/render.hpp"

#include "test_mesh.hpp"

using namespace trisect;
using test_util::Mesh;
using bvh::Bvh;
using bvh::HitRecord;
using fp::bits;
using model::Ray;

namespace {

// Random triangles, some with a repeated vertex, some added twice (equal-t ties).
Mesh random_soup(std::mt19937& rng, std::size_t n) {
  return test_util::random_soup(rng, n, {.spread = 0.15f, .repeat_every = 23, .duplicate_every = 31});
}

// An n x n terrain with a soup of `tris` triangles floating `height` above it, centred and
// half as wide as the terrain, for occlusion. The seed is printed.
Bvh terrain_with_soup(std::uint32_t seed, std::uint32_t n, std::size_t tris, float height) {
  std::printf("terrain_with_soup seed=%u\n", seed);
  std::mt19937 rng(seed);
  Mesh m = test_util::grid(n, 2.0f);
  const Mesh soup = random_soup(rng, tris);
  const std::uint32_t base = std::uint32_t(m.v.size() / 3);
  const float centre = float(n) / 2, scale = float(n) / 4;
  for (std::size_t i = 0; i < soup.v.size(); i += 3)
    m.add_vertex(centre + scale * fp::to_float(soup.v[i]), centre + scale * fp::to_float(soup.v[i + 1]),
                 height + 2 * fp::to_float(soup.v[i + 2]));
  for (std::uint32_t idx : soup.f) m.f.push_back(base + idx);
  return bvh::build(m.v, m.f);
}

// The same closest hit in every pixel, found with the same triangle tests.
void expect_same_hits(const render::Frame& a, const render::Frame& b) {
  EXPECT_EQ(a.hit, b.hit);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.tri_id, b.tri_id);
  EXPECT_EQ(a.stats.tri_tests, b.stats.tri_tests);
}

// Unit cube [0,1]^3, each face split into k x k squares (2 triangles each).
Mesh cube(std::uint32_t k) {
  Mesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (std::uint32_t j = 0; j < k; ++j)
        for (std::uint32_t i = 0; i < k; ++i) {
          std::uint32_t idx[4];
          for (int c = 0; c < 4; ++c) {
            float p[3];
            p[axis] = float(side);
            p[(axis + 1) % 3] = float(i + (c == 1 || c == 2)) / float(k);
            p[(axis + 2) % 3] = float(j + (c >= 2)) / float(k);
            idx[c] = m.add_vertex(p[0], p[1], p[2]);
          }
          m.add_tri(idx[0], idx[1], idx[2]);
          m.add_tri(idx[0], idx[2], idx[3]);
        }
  return m;
}

Ray make_ray(float ox, float oy, float oz, float dx, float dy, float dz, float tmin = 0.0f,
             float tmax = INFINITY) {
  Ray r;
  r.o = {fp::from_float(ox), fp::from_float(oy), fp::from_float(oz)};
  r.d = {fp::from_float(dx), fp::from_float(dy), fp::from_float(dz)};
  r.tmin = fp::from_float(tmin);
  r.tmax = fp::from_float(tmax);
  return r;
}

// Rays aimed at random points of random triangles (so most hit), plus random directions.
std::vector<Ray> random_rays(std::mt19937& rng, const Mesh& m, std::size_t n, float spread) {
  std::uniform_real_distribution<float> u01(0.0f, 1.0f), pos(-spread, spread);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  std::vector<Ray> rays;
  const std::size_t tris = m.f.size() / 3;
  for (std::size_t i = 0; i < n; ++i) {
    const float ox = pos(rng), oy = pos(rng), oz = pos(rng);
    float d[3];
    if (i % 4 != 3) {
      const std::size_t t = std::uniform_int_distribution<std::size_t>(0, tris - 1)(rng);
      float a = u01(rng), b = u01(rng);
      if (a + b > 1) a = 1 - a, b = 1 - b;
      for (int k = 0; k < 3; ++k) {
        const float p0 = m.coord(m.f[3 * t], k), p1 = m.coord(m.f[3 * t + 1], k), p2 = m.coord(m.f[3 * t + 2], k);
        const float target = p0 + a * (p1 - p0) + b * (p2 - p0);
        d[k] = target - (k == 0 ? ox : k == 1 ? oy : oz);
      }
    } else {
      for (float& x : d) x = nd(rng);
    }
    float tmin = 0.0f, tmax = INFINITY;
    if (i % 7 == 5) tmin = 0.5f * u01(rng);
    if (i % 5 == 4) tmax = 0.3f + u01(rng);
    rays.push_back(make_ray(ox, oy, oz, d[0], d[1], d[2], tmin, tmax));
  }
  return rays;
}

::testing::AssertionResult same(const HitRecord& a, const HitRecord& b) {
  if (a.hit != b.hit) return ::testing::AssertionFailure() << "hit " << a.hit << " vs " << b.hit;
  if (!a.hit) return ::testing::AssertionSuccess();
  if (a.t != b.t || a.u != b.u || a.v != b.v || a.prim != b.prim)
    return ::testing::AssertionFailure() << std::hex << "t " << a.t << "/" << b.t << " u " << a.u << "/" << b.u
                                         << " v " << a.v << "/" << b.v << std::dec << " prim " << a.prim << "/"
                                         << b.prim;
  return ::testing::AssertionSuccess();
}

// BVH traversal (host path) vs brute force (host path) on every ray; RefArith traversal and
// brute force on every `ref_every`-th ray, which must agree in record and counters.
void check_rays(const Bvh& b, const std::vector<Ray>& rays, std::size_t ref_every, std::size_t* hits_out = nullptr) {
  fp::FpEnvGuard guard;
  std::size_t hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    bvh::TraceStats sh, sr;
    const HitRecord h = bvh::trace<fp::HostArith>(b, rays[i], sh);
    ASSERT_TRUE(same(h, bvh::brute_force<fp::HostArith>(b, rays[i])))
        << "ray " << i << std::hexfloat << " o " << fp::to_float(rays[i].o[0]) << " " << fp::to_float(rays[i].o[1]) << " "
        << fp::to_float(rays[i].o[2]) << " d " << fp::to_float(rays[i].d[0]) << " " << fp::to_float(rays[i].d[1]) << " "
        << fp::to_float(rays[i].d[2]) << " t " << fp::to_float(rays[i].tmin) << " " << fp::to_float(rays[i].tmax);
    EXPECT_LE(sh.max_stack, b.depth);
    hits += h.hit;
    if (ref_every && i % ref_every == 0) {
      const HitRecord r = bvh::trace<fp::RefArith>(b, rays[i], sr);
      ASSERT_TRUE(same(h, r)) << "ref traversal, ray " << i;
      EXPECT_EQ(sh.node_steps, sr.node_steps);
      EXPECT_EQ(sh.tri_tests, sr.tri_tests);
      ASSERT_TRUE(same(r, bvh::brute_force<fp::RefArith>(b, rays[i]))) << "ref brute force, ray " << i;
    }
  }
  if (hits_out) *hits_out = hits;
}

}  // namespace

TEST(RaySetup, DirectionClamp) {
  EXPECT_EQ(bvh::clamp_direction(0x00000000u), 0x1f800000u);
  EXPECT_EQ(bvh::clamp_direction(0x80000000u), 0x9f800000u);
  EXPECT_EQ(bvh::clamp_direction(0x00000001u), 0x1f800000u);  // subnormal
  EXPECT_EQ(bvh::clamp_direction(0x1f7fffffu), 0x1f800000u);  // just below 2^-64
  EXPECT_EQ(bvh::clamp_direction(0x9f000000u), 0x9f800000u);
  EXPECT_EQ(bvh::clamp_direction(0x1f800000u), 0x1f800000u);  // 2^-64 itself is kept
  EXPECT_EQ(bvh::clamp_direction(0x1f800001u), 0x1f800001u);
  EXPECT_EQ(bvh::clamp_direction(0x3f800000u), 0x3f800000u);
  EXPECT_EQ(bvh::clamp_direction(0x7fc00000u), 0x7fc00000u);
  EXPECT_EQ(bvh::clamp_direction(0xff800000u), 0xff800000u);
  // The reciprocal of the clamped direction is finite.
  const auto rs = bvh::setup_ray<fp::RefArith>(make_ray(0, 0, 0, 0.0f, -0.0f, 1.0f));
  EXPECT_EQ(rs.inv[0], 0x5f800000u);  // 2^64
  EXPECT_EQ(rs.inv[1], 0xdf800000u);  // -2^64
  EXPECT_EQ(rs.inv[2], fp::kOne);
  EXPECT_TRUE(rs.par[0] && rs.par[1] && !rs.par[2]);
  EXPECT_TRUE(!rs.free[0] && !rs.free[1] && !rs.free[2] && rs.any_par);
  const auto rt = bvh::setup_ray<fp::RefArith>(make_ray(0, 0, 0, 1e-30f, 1e-40f, 0x1p-64f));
  EXPECT_TRUE(rt.free[0] && !rt.par[0]);  // tiny, non-zero: unconstrained axis
  EXPECT_TRUE(rt.par[1] && !rt.free[1]);  // subnormal reads as zero
  EXPECT_TRUE(!rt.par[2] && !rt.free[2]); // 2^-64 is an ordinary component
}

TEST(NodeStep, NearChildFirstTieToChildZero) {
  bvh::Node node{};
  auto set_box = [&](int c, float x0, float x1) {
    const float lo[3] = {x0, -1, -1}, hi[3] = {x1, 1, 1};
    for (int i = 0; i < 3; ++i) {
      node.box[c][i] = fp::from_float(lo[i]);
      node.box[c][3 + i] = fp::from_float(hi[i]);
    }
  };
  node.child[0] = bvh::make_leaf(0, 1);
  node.child[1] = bvh::make_leaf(1, 1);
  const auto rs = bvh::setup_ray<fp::RefArith>(make_ray(0, 0, 0, 1, 0, 0));
  set_box(0, 5, 6);
  set_box(1, 2, 3);
  auto ns = bvh::node_step<fp::RefArith>(rs, node, fp::kPosInf);
  EXPECT_EQ(ns.count, 2);
  EXPECT_EQ(ns.first, node.child[1]);
  EXPECT_EQ(ns.second, node.child[0]);
  EXPECT_EQ(ns.tnear_second, fp::from_float(5.0f));
  set_box(1, 5, 7);  // same tnear: child 0 first
  ns = bvh::node_step<fp::RefArith>(rs, node, fp::kPosInf);
  EXPECT_EQ(ns.first, node.child[0]);
  // tbest in front of both boxes: nothing visited.
  ns = bvh::node_step<fp::RefArith>(rs, node, fp::from_float(4.0f));
  EXPECT_EQ(ns.count, 0);
  // An empty child is never visited, even if its box bits would pass.
  node.child[1] = bvh::make_leaf(0, 0);
  ns = bvh::node_step<fp::RefArith>(rs, node, fp::kPosInf);
  EXPECT_EQ(ns.count, 1);
  EXPECT_EQ(ns.first, node.child[0]);
}

TEST(Trace, RandomSoupMatchesBruteForce) {
  for (std::uint32_t seed : {11u, 12u}) {
    std::printf("RandomSoup seed=%u\n", seed);
    std::mt19937 rng(seed);
    const Mesh m = random_soup(rng, 2500);
    for (std::uint32_t leaf : {1u, 4u, 15u}) {
      bvh::BuildParams p;
      p.max_leaf_size = leaf;
      const Bvh b = bvh::build(m.v, m.f, p);
      const auto rays = random_rays(rng, m, 1500, 1.6f);
      std::size_t hits = 0;
      check_rays(b, rays, 50, &hits);
      EXPECT_GT(hits, rays.size() / 3);  // the test must exercise hits
    }
  }
}

TEST(Trace, GridMatchesBruteForce) {
  const std::uint32_t seed = 21;
  std::printf("Grid seed=%u\n", seed);
  std::mt19937 rng(seed);
  const Mesh m = test_util::grid(60, 2.0f);
  const Bvh b = bvh::build(m.v, m.f);
  std::uniform_real_distribution<float> xy(-5.0f, 65.0f), tilt(-0.5f, 0.5f), h(-2.5f, 2.5f);
  std::vector<Ray> rays;
  for (int i = 0; i < 3000; ++i) {
    if (i % 3 == 0)  // grazing: nearly horizontal through the height field
      rays.push_back(make_ray(xy(rng), xy(rng), h(rng), tilt(rng), tilt(rng), 0.02f * tilt(rng)));
    else
      rays.push_back(make_ray(xy(rng), xy(rng), 8.0f, tilt(rng), tilt(rng), -1.0f));
  }
  std::size_t hits = 0;
  check_rays(b, rays, 40, &hits);
  EXPECT_GT(hits, rays.size() / 2);
}

TEST(Trace, AxisParallelAndTinyDirections) {
  const Mesh m = test_util::grid(20, 2.0f);
  const Bvh b = bvh::build(m.v, m.f);
  std::vector<Ray> rays;
  // Zero, clamped (|d| < 2^-64) and subnormal components: the parallel-axis slab rule.
  const float tiny[] = {0.0f, -0.0f, 1e-30f, -1e-30f, 1e-40f /* subnormal */, 0x1p-65f};
  for (float x = -0.5f; x < 20.0f; x += 0.75f)
    for (float y = -0.5f; y < 20.0f; y += 1.25f)
      for (float t : tiny) {
        rays.push_back(make_ray(x, y, 5.0f, t, t, -1.0f));       // straight down
        rays.push_back(make_ray(x, -1.0f, 0.1f, t, 1.0f, t));    // along +y, through the surface
        rays.push_back(make_ray(-1.0f, y, -0.2f, 1.0f, -t, t));  // along +x
        rays.push_back(make_ray(x, y, -5.0f, t, -t, 1.0f));      // from below
      }
  check_rays(b, rays, 25);
}

TEST(Trace, NearParallelRaysOnSharedEdges) {
  // Rays with a tiny, unclamped (|d| >= 2^-64) component running along grid lines, i.e. within
  // rounding distance of box faces, through edges shared by triangles on both sides of a
  // face. With exact boxes, the intersection test of the triangle across the face accepts
  // such rays while the slab test rejects its box (17% of these rays differed); the builder's
  // 1-ulp outward padding of every stored box (docs/bvh.md) makes them agree.
  const Mesh m = test_util::grid(20, 2.0f);
  const Bvh b = bvh::build(m.v, m.f);
  fp::FpEnvGuard guard;
  for (float oz : {5.0f, 5000.0f})
    for (float x = -0.5f; x < 20.0f; x += 0.75f)
      for (float y = -0.5f; y < 20.0f; y += 1.25f)
        for (float t : {1e-19f, -1e-19f, 1e-12f, 1e-9f}) {
          const Ray r = make_ray(x, y, oz, t, t, -1.0f);
          bvh::TraceStats st;
          ASSERT_TRUE(same(bvh::trace<fp::HostArith>(b, r, st), bvh::brute_force<fp::HostArith>(b, r)))
              << "ray at " << x << "," << y << "," << oz << " d " << t;
        }
}

TEST(Trace, RaysAlongBoxFaces) {
  // Rays in the planes of the cube's faces and its subdivision lines, where slab tests meet
  // t0 = t1 = 0 and edge hits (u or v exactly 0) decide.
  const Mesh m = cube(4);
  for (std::uint32_t leaf : {1u, 4u}) {
    bvh::BuildParams p;
    p.max_leaf_size = leaf;
    const Bvh b = bvh::build(m.v, m.f, p);
    std::vector<Ray> rays;
    for (int i = 0; i <= 8; ++i)
      for (int j = 0; j <= 8; ++j) {
        const float s = float(i) / 8.0f, q = float(j) / 8.0f;
        for (float z : {0.0f, -0.0f}) {
          rays.push_back(make_ray(0.0f, -1.0f, s, z, 1.0f, z));   // in the face x = 0
          rays.push_back(make_ray(1.0f, s, -1.0f, z, z, 1.0f));   // in the face x = 1
          rays.push_back(make_ray(s, q, 2.0f, z, z, -1.0f));      // down onto the grid lines
          rays.push_back(make_ray(s, 0.0f, q, z, z, z));          // zero direction: never hits
        }
        rays.push_back(make_ray(0.0f, q, s, 1.0f, 0.0f, 0.0f));  // origin on the face, inward
        rays.push_back(make_ray(0.0f, q, s, -1.0f, 0.0f, 0.0f)); // origin on the face, outward
        rays.push_back(make_ray(s, q, 0.5f, 0.3f, -0.2f, 0.0f)); // from inside
      }
    check_rays(b, rays, 10);
  }
}

TEST(Trace, SpecialValueRays) {
  // Non-finite origins, huge directions (1/d flushes to 0), NaN and odd intervals: the host
  // path (SSE slab tests) must give the reference's records and counters.
  std::mt19937 rng(51);
  std::printf("SpecialValueRays seed=51\n");
  const Mesh m = random_soup(rng, 600);
  const Bvh b = bvh::build(m.v, m.f);
  const float specials[] = {0.0f, -0.0f, 0.5f, -0.7f, 1e-30f, 3e38f, -3e38f, INFINITY, -INFINITY, NAN, 1e-40f};
  std::uniform_int_distribution<int> pick(0, int(std::size(specials)) - 1);
  std::uniform_real_distribution<float> pos(-1.2f, 1.2f);
  std::vector<Ray> rays;
  for (int i = 0; i < 600; ++i) {
    float o[3], d[3];
    for (int k = 0; k < 3; ++k) {
      o[k] = i % 3 == 0 ? specials[pick(rng)] : pos(rng);
      d[k] = i % 2 == 0 ? specials[pick(rng)] : pos(rng);
    }
    const float tmin = i % 4 == 0 ? specials[pick(rng)] : 0.0f;
    const float tmax = i % 5 == 0 ? specials[pick(rng)] : INFINITY;
    rays.push_back(make_ray(o[0], o[1], o[2], d[0], d[1], d[2], tmin, tmax));
  }
  check_rays(b, rays, 1);
}

TEST(Trace, SingleTriangleAndInterval) {
  Mesh m;
  m.add_tri(m.add_vertex(0, 0, 0), m.add_vertex(1, 0, 0), m.add_vertex(0, 1, 0));
  const Bvh b = bvh::build(m.v, m.f);
  fp::FpEnvGuard guard;
  bvh::TraceStats st;
  HitRecord h = bvh::trace<fp::HostArith>(b, make_ray(0.25f, 0.25f, 1.0f, 0, 0, -1), st);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.t, fp::kOne);
  EXPECT_EQ(h.u, fp::from_float(0.25f));
  EXPECT_EQ(h.v, fp::from_float(0.25f));
  EXPECT_EQ(h.prim, 0u);
  EXPECT_EQ(st.node_steps, 1u);
  EXPECT_EQ(st.tri_tests, 1u);
  EXPECT_FALSE(bvh::trace<fp::HostArith>(b, make_ray(0.75f, 0.75f, 1.0f, 0, 0, -1), st).hit);
  // [tmin, tmax): t = 1 is outside [0, 1) and inside [1, 2).
  EXPECT_FALSE(bvh::trace<fp::HostArith>(b, make_ray(0.25f, 0.25f, 1.0f, 0, 0, -1, 0.0f, 1.0f), st).hit);
  EXPECT_TRUE(bvh::trace<fp::HostArith>(b, make_ray(0.25f, 0.25f, 1.0f, 0, 0, -1, 1.0f, 2.0f), st).hit);
  EXPECT_FALSE(bvh::trace<fp::HostArith>(b, make_ray(0.25f, 0.25f, 1.0f, 0, 0, -1, 1.5f, 2.0f), st).hit);
}

TEST(Trace, EqualDistanceTieTakesSmallestPrim) {
  Mesh m;
  for (int k = 0; k < 40; ++k) {  // 40 copies of the same triangle
    m.add_tri(m.add_vertex(0, 0, 0), m.add_vertex(1, 0, 0), m.add_vertex(0, 1, 0));
  }
  bvh::BuildParams p;
  p.max_leaf_size = 1;
  const Bvh b = bvh::build(m.v, m.f, p);
  fp::FpEnvGuard guard;
  bvh::TraceStats st;
  const HitRecord h = bvh::trace<fp::HostArith>(b, make_ray(0.2f, 0.3f, 1.0f, 0, 0, -1), st);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.prim, 0u);
  EXPECT_EQ(st.tri_tests, 40u);  // every copy has to be tested (t == tbest is still visited)
}

TEST(Camera, Validation) {
  using D3 = render::Camera::D3;
  const D3 e{0, 0, 0}, t{0, 0, -1}, u{0, 1, 0};
  EXPECT_NO_THROW(render::Camera(e, t, u, 60, 8, 8));
  EXPECT_THROW(render::Camera(e, e, u, 60, 8, 8), std::invalid_argument);
  EXPECT_THROW(render::Camera(e, t, D3{0, 0, 2}, 60, 8, 8), std::invalid_argument);
  EXPECT_THROW(render::Camera(e, t, D3{0, 0, 0}, 60, 8, 8), std::invalid_argument);
  EXPECT_THROW(render::Camera(e, t, u, 0, 8, 8), std::invalid_argument);
  EXPECT_THROW(render::Camera(e, t, u, 180, 8, 8), std::invalid_argument);
  EXPECT_THROW(render::Camera(e, t, u, 60, 0, 8), std::invalid_argument);
  EXPECT_THROW(render::Camera(e, t, u, 60, 8, 0), std::invalid_argument);
  EXPECT_THROW(render::Camera(D3{NAN, 0, 0}, t, u, 60, 8, 8), std::invalid_argument);
  // Centre pixel of an odd image looks straight at the target; y = 0 is the top row.
  const render::Camera c(e, t, u, 90, 3, 3);
  const Ray r = c.ray(1, 1);
  EXPECT_EQ(r.d[0], 0u);
  EXPECT_EQ(r.d[2], fp::from_float(-1.0f));
  EXPECT_GT(fp::to_float(c.ray(1, 0).d[1]), 0.0f);
  EXPECT_LT(fp::to_float(c.ray(0, 1).d[0]), 0.0f);
}

TEST(Render, ThreadsAndArithmeticDoNotChangeTheFrame) {
  const Bvh b = terrain_with_soup(31, 40, 800, 4.0f);
  // 37 x 29: partial tiles on both edges.
  const render::Camera cam({-10, -10, 15}, {20, 20, 0}, {0, 0, 1}, 50, 37, 29);
  render::TraceOptions opt;
  opt.threads = 1;
  const render::Frame f1 = render::render_frame(b, cam, opt);
  for (unsigned th : {2u, 3u, 0u}) {
    opt.threads = th;
    const render::Frame f = render::render_frame(b, cam, opt);
    expect_same_hits(f, f1);
    EXPECT_EQ(f.stats.node_steps, f1.stats.node_steps);
    EXPECT_EQ(f.stats.max_stack, f1.stats.max_stack);
  }
  opt.threads = 2;
  opt.reference = true;
  const render::Frame fr = render::render_frame(b, cam, opt);
  expect_same_hits(fr, f1);
  EXPECT_EQ(fr.stats.node_steps, f1.stats.node_steps);
  EXPECT_EQ(f1.stats.rays, 37u * 29u);
  EXPECT_EQ(f1.stats.cull_tests, 0u);
  std::uint64_t hits = 0;
  fp::FpEnvGuard guard;
  for (std::uint32_t y = 0; y < 29; ++y)
    for (std::uint32_t x = 0; x < 37; ++x) {
      const std::size_t i = std::size_t(y) * 37 + x;
      const HitRecord h = bvh::brute_force<fp::HostArith>(b, cam.ray(x, y));
      ASSERT_EQ(bool(f1.hit[i]), h.hit) << x << "," << y;
      hits += h.hit;
      if (h.hit) {
        EXPECT_EQ(f1.t[i], h.t);
        EXPECT_EQ(f1.tri_id[i], std::int64_t(b.tri_id[h.prim]));
      } else {
        EXPECT_EQ(f1.tri_id[i], -1);
      }
    }
  EXPECT_EQ(f1.stats.hits, hits);
  EXPECT_GT(hits, 37u * 29u / 3);
}

TEST(Render, PacketModeGivesTheSameFrame) {
  const Bvh b = terrain_with_soup(61, 48, 1500, 3.0f);
  // 45 x 33: partial tiles, including one-pixel-wide ones (no frustum) on the right edge.
  for (const auto& cam : {render::Camera({-8, -8, 14}, {24, 24, 0}, {0, 0, 1}, 40, 45, 33),
                          render::Camera({24, 24, 30}, {24.5, 24, 0}, {0, 1, 0}, 70, 41, 33)}) {
    render::TraceOptions opt;
    opt.threads = 2;
    const render::Frame single = render::render_frame(b, cam, opt);
    for (bool ref : {false, true}) {
      opt.packet = true;
      opt.reference = ref;
      const render::Frame p = render::render_frame(b, cam, opt);
      expect_same_hits(p, single);
      EXPECT_GT(p.stats.cull_tests, 0u);
      // Culling must remove some node steps, never add any.
      EXPECT_LT(p.stats.node_steps, single.stats.node_steps);
      std::printf("packet ref=%d: node steps %llu -> %llu, cull tests %llu\n", int(ref),
                  (unsigned long long)single.stats.node_steps, (unsigned long long)p.stats.node_steps,
                  (unsigned long long)p.stats.cull_tests);
    }
  }
}

TEST(Render, PacketFrustumContainsTileRays) {
  const render::Camera cam({1, 2, 3}, {0, 0, 0}, {0, 1, 0}, 60, 64, 48);
  model::Frustum f;
  ASSERT_TRUE(render::packet_frustum(cam, 8, 16, 16, 24, fp::from_float(10.0f), f));
  EXPECT_FALSE(render::packet_frustum(cam, 63, 0, 64, 8, fp::from_float(10.0f), f));  // one pixel wide
  ASSERT_TRUE(render::packet_frustum(cam, 8, 16, 16, 24, fp::from_float(10.0f), f));
  // Points along every ray of the tile are inside all planes; points along rays of a tile
  // two tiles away are outside at least one.
  auto inside = [&](const Ray& r, float t) {
    bool in = true;
    for (const auto& pl : f.planes) {
      double s = fp::to_float(pl.d);
      for (int i = 0; i < 3; ++i)
        s += double(fp::to_float(pl.n[i])) * (fp::to_float(r.o[i]) + t * double(fp::to_float(r.d[i])));
      in = in && s >= 0;
    }
    return in;
  };
  for (std::uint32_t y = 16; y < 24; ++y)
    for (std::uint32_t x = 8; x < 16; ++x)
      for (float t : {0.5f, 3.0f, 9.0f}) EXPECT_TRUE(inside(cam.ray(x, y), t)) << x << "," << y;
  for (float t : {3.0f, 9.0f}) {
    EXPECT_FALSE(inside(cam.ray(30, 20), t));
    EXPECT_FALSE(inside(cam.ray(12, 40), t));
  }
}

TEST(Render, TraceRaysMatchesPerRayTrace) {
  std::mt19937 rng(41);
  std::printf("TraceRays seed=41\n");
  const Mesh m = random_soup(rng, 1000);
  const Bvh b = bvh::build(m.v, m.f);
  const auto rays = random_rays(rng, m, 1000, 1.5f);
  const std::size_t n = rays.size();
  std::vector<std::uint8_t> hit(n);
  std::vector<bits> t(n), u(n), v(n);
  std::vector<std::int64_t> id(n);
  render::TraceOptions opt;
  opt.threads = 2;
  const auto st = render::trace_rays(b, rays.data(), n, {hit.data(), t.data(), u.data(), v.data(), id.data()}, opt);
  EXPECT_EQ(st.rays, n);
  fp::FpEnvGuard guard;
  bvh::TraceStats ts;
  for (std::size_t i = 0; i < n; ++i) {
    const HitRecord h = bvh::trace<fp::HostArith>(b, rays[i], ts);
    ASSERT_EQ(bool(hit[i]), h.hit);
    EXPECT_EQ(id[i], h.hit ? std::int64_t(b.tri_id[h.prim]) : -1);
    EXPECT_EQ(t[i], h.hit ? h.t : fp::kPosInf);
  }
  EXPECT_EQ(st.node_steps, ts.node_steps);
  EXPECT_EQ(st.tri_tests, ts.tri_tests);
}
