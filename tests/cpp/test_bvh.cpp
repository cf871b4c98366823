// BVH builder: structural invariants, exact boxes, depth/leaf limits, determinism, input
// validation. Random meshes print their seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bvh/bvh.hpp"

#include "test_mesh.hpp"

using namespace trisect;
using test_util::Mesh;
using bvh::Bvh;
using fp::bits;

namespace {

// Small random triangles in a cube, a few of them degenerate (repeated or collinear vertices).
Mesh random_soup(std::uint32_t seed, std::size_t n) {
  std::printf("random_soup seed=%u n=%zu\n", seed, n);
  std::mt19937 rng(seed);
  return test_util::random_soup(rng, n, {.spread = 0.1f, .repeat_every = 17, .collinear_every = 19});
}

bool box_bits_equal(const bits* a, const bits* b) { return std::memcmp(a, b, 6 * sizeof(bits)) == 0; }

// Exact box of BVH-order triangles [first, first + count).
void exact_box(const Bvh& b, std::uint32_t first, std::uint32_t count, bits* out) {
  for (int i = 0; i < 3; ++i) {
    out[i] = fp::kPosInf;
    out[3 + i] = fp::kPosInf | fp::kSignMask;
  }
  for (std::uint32_t t = first; t < first + count; ++t)
    for (int k = 0; k < 3; ++k) {
      const bits* p = &b.vertices[3 * std::size_t(b.tri_indices[3 * std::size_t(t) + k])];
      for (int i = 0; i < 3; ++i) {
        out[i] = fp::min(out[i], p[i]);
        out[3 + i] = fp::max(out[3 + i], p[i]);
      }
    }
}

// The stored (padded) box: every side one ulp outwards.
void padded_box(const Bvh& b, std::uint32_t first, std::uint32_t count, bits* out) {
  exact_box(b, first, count, out);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(fp::to_float(bvh::pad_down(out[i])), fp::to_float(out[i]));
    EXPECT_GT(fp::to_float(bvh::pad_up(out[3 + i])), fp::to_float(out[3 + i]));
    out[i] = bvh::pad_down(out[i]);
    out[3 + i] = bvh::pad_up(out[3 + i]);
  }
}

struct Walk {
  std::vector<int> covered;  // times each BVH-order triangle is in a leaf
  std::uint32_t depth = 0, inner = 0, leaves = 0, empty = 0;
};

// Returns [first, end) of the BVH-order triangles below a child and checks its box.
std::pair<std::uint32_t, std::uint32_t> walk(const Bvh& b, std::uint32_t ref, const bits* box, std::uint32_t depth,
                                             const bvh::BuildParams& p, Walk& w) {
  if (bvh::is_leaf(ref)) {
    const std::uint32_t first = bvh::leaf_first(ref), n = bvh::leaf_count(ref);
    EXPECT_LE(n, p.max_leaf_size);
    if (n == 0) {
      ++w.empty;
      // Empty box lo = +inf, hi = -inf.
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(box[i], fp::kPosInf);
        EXPECT_EQ(box[3 + i], fp::kPosInf | fp::kSignMask);
      }
      return {0, 0};
    }
    ++w.leaves;
    w.depth = std::max(w.depth, depth);
    for (std::uint32_t t = first; t < first + n; ++t) ++w.covered.at(t);
    bits eb[6];
    padded_box(b, first, n, eb);
    EXPECT_TRUE(box_bits_equal(eb, box)) << "leaf box is not the padded exact box of its triangles";
    return {first, first + n};
  }
  ++w.inner;
  EXPECT_LT(ref, b.nodes.size());
  const bvh::Node& node = b.nodes[ref];
  const auto l = walk(b, node.child[0], node.box[0], depth + 1, p, w);
  const auto r = walk(b, node.child[1], node.box[1], depth + 1, p, w);
  // Subtrees are contiguous ranges, left then right.
  EXPECT_EQ(l.second, r.first);
  bits eb[6];
  padded_box(b, l.first, r.second - l.first, eb);
  EXPECT_TRUE(box_bits_equal(eb, box)) << "inner box is not the padded exact box of its subtree";
  return {l.first, r.second};
}

void check_invariants(const Bvh& b, const Mesh& m, const bvh::BuildParams& p) {
  const std::size_t n = m.tris();
  ASSERT_EQ(b.tri_id.size(), n);
  ASSERT_EQ(b.tri_indices.size(), 3 * n);
  ASSERT_EQ(b.vertices, m.v);
  // tri_id is a permutation and tri_indices follows it.
  std::vector<int> seen(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_LT(b.tri_id[i], n);
    ++seen[b.tri_id[i]];
    for (int k = 0; k < 3; ++k) EXPECT_EQ(b.tri_indices[3 * i + k], m.f[3 * std::size_t(b.tri_id[i]) + k]);
  }
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << "triangle " << i;
  Walk w;
  w.covered.assign(n, 0);
  ASSERT_FALSE(b.nodes.empty());
  const bvh::Node& root = b.nodes[0];
  std::uint32_t lo = 0, hi = 0;
  bits rb[6];
  for (int c = 0; c < 2; ++c) {
    const auto r = walk(b, root.child[c], root.box[c], 1, p, w);
    if (c == 0) lo = r.first;
    if (r.second > r.first) hi = r.second;
  }
  ++w.inner;
  exact_box(b, 0, std::uint32_t(n), rb);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b.bounds.lo[i], rb[i]);
    EXPECT_EQ(b.bounds.hi[i], rb[3 + i]);
  }
  EXPECT_EQ(lo, 0u);
  EXPECT_EQ(hi, n);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(w.covered[i], 1) << "BVH-order triangle " << i;
  EXPECT_EQ(w.inner, b.nodes.size()) << "unreachable or shared nodes";
  EXPECT_EQ(w.depth, b.depth);
  EXPECT_LE(b.depth, p.max_depth);
  // Only the root of a scene with <= max_leaf_size triangles has an empty child.
  EXPECT_EQ(w.empty, n <= p.max_leaf_size ? 1u : 0u);
}

bool same_bytes(const Bvh& a, const Bvh& b) {
  return a.nodes.size() == b.nodes.size() &&
         std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(bvh::Node)) == 0 &&
         a.tri_indices == b.tri_indices && a.tri_id == b.tri_id && a.depth == b.depth;
}

}  // namespace

TEST(Bvh, PaddingSteps) {
  EXPECT_EQ(bvh::pad_down(fp::kOne), 0x3f7fffffu);
  EXPECT_EQ(bvh::pad_up(fp::kOne), 0x3f800001u);
  EXPECT_EQ(bvh::pad_down(0xbf800000u), 0xbf800001u);
  EXPECT_EQ(bvh::pad_up(0xbf800000u), 0xbf7fffffu);
  EXPECT_EQ(bvh::pad_down(0u), 0x80800000u);  // no subnormals: -min normal
  EXPECT_EQ(bvh::pad_down(0x80000000u), 0x80800000u);
  EXPECT_EQ(bvh::pad_up(0u), 0x00800000u);
  EXPECT_EQ(bvh::pad_up(0x80000000u), 0x00800000u);
  EXPECT_EQ(bvh::pad_down(0x00800000u), 0u);
  EXPECT_EQ(bvh::pad_up(0x80800000u), 0x80000000u);
  EXPECT_EQ(bvh::pad_up(0x7f7fffffu), fp::kPosInf);
}

TEST(Bvh, LayoutIsFixed) {
  static_assert(sizeof(bvh::Node) == 64);
  EXPECT_EQ(offsetof(bvh::Node, box), 0u);
  EXPECT_EQ(offsetof(bvh::Node, child), 48u);
  EXPECT_EQ(bvh::leaf_first(bvh::make_leaf(12345, 7)), 12345u);
  EXPECT_EQ(bvh::leaf_count(bvh::make_leaf(12345, 7)), 7u);
  EXPECT_TRUE(bvh::is_leaf(bvh::make_leaf(0, 0)));
}

TEST(Bvh, RandomSoupInvariants) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const Mesh m = random_soup(seed, 3000 + 500 * seed);
    for (std::uint32_t leaf : {1u, 4u, 15u}) {
      bvh::BuildParams p;
      p.max_leaf_size = leaf;
      const Bvh b = bvh::build(m.v, m.f, p);
      check_invariants(b, m, p);
      EXPECT_GT(bvh::sah_cost(b, p), 0.0);
    }
  }
}

TEST(Bvh, GridInvariantsAndSahBeatsMedian) {
  const Mesh m = test_util::grid(80, 1.0f);
  bvh::BuildParams p;
  p.max_leaf_size = 4;  // the property was measured at this leaf size, not the default's
  const Bvh b = bvh::build(m.v, m.f, p);
  check_invariants(b, m, p);
  // Very few bins still has to give a valid tree.
  bvh::BuildParams p2 = p;
  p2.sah_bins = 2;
  const Bvh b2 = bvh::build(m.v, m.f, p2);
  check_invariants(b2, m, p2);
  EXPECT_LE(bvh::sah_cost(b, p), bvh::sah_cost(b2, p) * 1.001);
}

TEST(Bvh, Deterministic) {
  const Mesh m = random_soup(7, 5000);
  const Bvh a = bvh::build(m.v, m.f);
  const Bvh b = bvh::build(m.v, m.f);
  EXPECT_TRUE(same_bytes(a, b));
  // The caller's MXCSR flush flags must not change the tree.
  fp::FpEnvGuard guard;
  const Bvh c = bvh::build(m.v, m.f);
  EXPECT_TRUE(same_bytes(a, c));
}

TEST(Bvh, DepthBudgetForcesMedianSplits) {
  // Exponentially spaced triangles: pure SAH peels one triangle per level.
  Mesh m;
  for (int i = 0; i < 300; ++i) {
    const float x = std::ldexp(1.0f, i / 3) * (1.0f + 0.1f * float(i % 3));
    const auto a = m.add_vertex(x, 0, 0), b = m.add_vertex(x, 1e-3f, 0), c = m.add_vertex(x, 0, 1e-3f);
    m.add_tri(a, b, c);
  }
  for (std::uint32_t max_depth : {64u, 20u, 7u}) {
    bvh::BuildParams p;
    p.max_depth = max_depth;
    const Bvh b = bvh::build(m.v, m.f, p);
    check_invariants(b, m, p);
    EXPECT_LE(b.depth, max_depth);
  }
  bvh::BuildParams p;
  p.max_leaf_size = 4;
  p.max_depth = 6;  // 300 triangles in leaves of 4 need 7 levels
  EXPECT_THROW(bvh::build(m.v, m.f, p), std::invalid_argument);
}

TEST(Bvh, IdenticalCentroids) {
  // All triangles share one centroid: only median splits are possible.
  Mesh m;
  for (int i = 0; i < 100; ++i) {
    const float s = 1.0f + float(i);
    const auto a = m.add_vertex(-s, -s, 0), b = m.add_vertex(s, s, 0), c = m.add_vertex(s, -s, 0),
               d = m.add_vertex(-s, s, 0);
    m.add_tri(a, b, i % 2 ? c : d);
  }
  const Bvh b = bvh::build(m.v, m.f);
  check_invariants(b, m, {});
}

TEST(Bvh, SingleTriangle) {
  Mesh m;
  m.add_tri(m.add_vertex(0, 0, 0), m.add_vertex(1, 0, 0), m.add_vertex(0, 1, 0));
  const Bvh b = bvh::build(m.v, m.f);
  ASSERT_EQ(b.nodes.size(), 1u);
  EXPECT_EQ(b.nodes[0].child[0], bvh::make_leaf(0, 1));
  EXPECT_EQ(b.nodes[0].child[1], bvh::make_leaf(0, 0));
  EXPECT_EQ(b.depth, 1u);
  check_invariants(b, m, {});
}

TEST(Bvh, DegenerateTrianglesKept) {
  Mesh m;
  const auto a = m.add_vertex(0, 0, 0), b = m.add_vertex(1, 1, 1), c = m.add_vertex(2, 2, 2);
  for (int i = 0; i < 10; ++i) m.add_tri(a, a, a);
  for (int i = 0; i < 10; ++i) m.add_tri(a, b, c);
  const Bvh bv = bvh::build(m.v, m.f);
  check_invariants(bv, m, {});
}

TEST(Bvh, ValidationMessages) {
  Mesh m;
  m.add_tri(m.add_vertex(0, 0, 0), m.add_vertex(1, 0, 0), m.add_vertex(0, 1, 0));
  auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("<no exception>");
  };
  EXPECT_NE(message([&] { bvh::build(m.v, {}); }).find("empty"), std::string::npos);
  {
    Mesh bad = m;
    bad.add_tri(0, 1, 7);
    const std::string s = message([&] { bvh::build(bad.v, bad.f); });
    EXPECT_NE(s.find("triangle 1"), std::string::npos) << s;
    EXPECT_NE(s.find("vertex 7"), std::string::npos) << s;
  }
  for (float badval : {NAN, INFINITY, -INFINITY}) {
    Mesh bad = m;
    bad.add_vertex(0, 0, 0);
    bad.add_vertex(0, badval, 0);
    const std::string s = message([&] { bvh::build(bad.v, bad.f); });
    EXPECT_NE(s.find("vertex 4"), std::string::npos) << s;
    EXPECT_NE(s.find(" y "), std::string::npos) << s;
  }
  std::vector<bits> short_v(m.v.begin(), m.v.end() - 1);
  EXPECT_NE(message([&] { bvh::build(short_v, m.f); }).find("multiple of 3"), std::string::npos);
  bvh::BuildParams p;
  p.max_leaf_size = 16;
  EXPECT_NE(message([&] { bvh::build(m.v, m.f, p); }).find("max_leaf_size"), std::string::npos);
  p = {};
  p.max_depth = 65;
  EXPECT_NE(message([&] { bvh::build(m.v, m.f, p); }).find("max_depth"), std::string::npos);
  p = {};
  p.sah_bins = 1;
  EXPECT_NE(message([&] { bvh::build(m.v, m.f, p); }).find("sah_bins"), std::string::npos);
}
