// Mesh builder shared by the C++ tests: a shared vertex array of binary32 bit patterns and
// index triples, the layout bvh::build takes.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "model/fp32.hpp"

namespace trisect::test_util {

struct Mesh {
  std::vector<fp::bits> v;       // 3 per vertex
  std::vector<std::uint32_t> f;  // 3 per triangle
  std::uint32_t add_vertex(float x, float y, float z) {
    v.push_back(fp::from_float(x));
    v.push_back(fp::from_float(y));
    v.push_back(fp::from_float(z));
    return std::uint32_t(v.size() / 3 - 1);
  }
  void add_tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) { f.insert(f.end(), {a, b, c}); }
  std::size_t tris() const { return f.size() / 3; }
  float coord(std::uint32_t vi, int k) const { return fp::to_float(v[3 * vi + k]); }
};

// Height field z = amplitude * sin(0.3 x) cos(0.2 y) on an n x n vertex grid: shared vertices,
// 2 (n-1)^2 triangles.
inline Mesh grid(std::uint32_t n, float amplitude) {
  Mesh m;
  for (std::uint32_t j = 0; j < n; ++j)
    for (std::uint32_t i = 0; i < n; ++i)
      m.add_vertex(float(i), float(j), amplitude * std::sin(0.3f * float(i)) * std::cos(0.2f * float(j)));
  for (std::uint32_t j = 0; j + 1 < n; ++j)
    for (std::uint32_t i = 0; i + 1 < n; ++i) {
      const std::uint32_t a = j * n + i;
      m.add_tri(a, a + 1, a + n + 1);
      m.add_tri(a, a + n + 1, a + n);
    }
  return m;
}

// What random_soup makes degenerate: every repeat_every-th triangle repeats a vertex (zero
// area), every collinear_every-th has collinear vertices, every duplicate_every-th is added
// twice (equal-t ties); 0 = none.
struct SoupShape {
  float spread;  // vertices lie within +-spread of their triangle's centre, per axis
  std::uint32_t repeat_every = 0, collinear_every = 0, duplicate_every = 0;
};

// n small random triangles with centres in [-1, 1]^3.
inline Mesh random_soup(std::mt19937& rng, std::size_t n, const SoupShape& shape) {
  std::uniform_real_distribution<float> pos(-1.0f, 1.0f), off(-shape.spread, shape.spread);
  const auto every = [](std::size_t i, std::uint32_t k) { return k != 0 && i % k == 0; };
  Mesh m;
  for (std::size_t i = 0; i < n; ++i) {
    const float cx = pos(rng), cy = pos(rng), cz = pos(rng);
    const auto a = m.add_vertex(cx + off(rng), cy + off(rng), cz + off(rng));
    const auto b = m.add_vertex(cx + off(rng), cy + off(rng), cz + off(rng));
    std::uint32_t c;
    if (every(i, shape.repeat_every)) {
      c = a;
    } else if (every(i, shape.collinear_every)) {
      c = m.add_vertex(2 * m.coord(b, 0) - m.coord(a, 0), 2 * m.coord(b, 1) - m.coord(a, 1),
                       2 * m.coord(b, 2) - m.coord(a, 2));
    } else {
      c = m.add_vertex(cx + off(rng), cy + off(rng), cz + off(rng));
    }
    m.add_tri(a, b, c);
    if (every(i, shape.duplicate_every)) m.add_tri(a, b, c);
  }
  return m;
}

}  // namespace trisect::test_util
