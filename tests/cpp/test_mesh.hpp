// Mesh builder shared by the C++ tests: a shared vertex array of binary32 bit patterns and
// index triples, the layout bvh::build takes.
#pragma once

#include <cmath>
#include <cstdint>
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

}  // namespace trisect::test_util
