// Mesh builder shared by the C++ tests: a shared vertex array of binary32 bit patterns and
// index triples, the layout bvh::build takes.
#pragma once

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

}  // namespace trisect::test_util
