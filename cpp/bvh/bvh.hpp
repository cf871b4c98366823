// Binary BVH over a minimum-storage mesh: its memory image and its builder.
//
// The three arrays below (nodes, tri_indices, vertices) are exactly what the hardware reads
// from memory; the cycle simulator counts their bytes. Layout (little-endian), see
// docs/bvh.md:
//   Node, 64 B: box[0] (lo.xyz, hi.xyz: 6 x binary32 = 24 B), box[1] (24 B),
//               child[0], child[1] (uint32 each), 8 B zero padding.
//   child reference: bit 31 = leaf.
//     inner: bits 30..0 = index into nodes.
//     leaf:  bits 30..4 = first triangle (BVH order), bits 3..0 = triangle count;
//            count 0 = empty child (never visited; its box is the empty box).
//   triangle: 3 x uint32 vertex indices, 12 B; vertex: 3 x binary32, 12 B.
//   A child box is the exact box of its triangles widened outwards by one ulp per side
//   (padded_box below); an empty child stores lo = +inf, hi = -inf.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <vector>

#include "model/intersect.hpp"
#include "trisect_config.hpp"

namespace trisect::bvh {

using fp::bits;

inline constexpr std::uint32_t kLeafFlag = 1u << 31;
inline constexpr std::uint32_t kMaxLeafCount = 15;  // 4-bit count field

struct Node {
  bits box[2][6];           // child c: lo.x lo.y lo.z hi.x hi.y hi.z
  std::uint32_t child[2];
  std::uint32_t pad[2];
};
static_assert(sizeof(Node) == cfg::kBvhNodeBytes, "node layout must match config bvh.node_bytes");

constexpr bool is_leaf(std::uint32_t ref) { return (ref & kLeafFlag) != 0; }
constexpr std::uint32_t leaf_first(std::uint32_t ref) { return (ref & ~kLeafFlag) >> 4; }
constexpr std::uint32_t leaf_count(std::uint32_t ref) { return ref & 0xfu; }
constexpr std::uint32_t make_leaf(std::uint32_t first, std::uint32_t count) {
  return kLeafFlag | (first << 4) | count;
}

struct BuildParams {
  std::uint32_t max_leaf_size = cfg::kBvhMaxLeafSize;
  std::uint32_t sah_bins = cfg::kBvhSahBins;
  std::uint32_t max_depth = cfg::kBvhMaxDepth;
  double cost_traversal = cfg::kBvhCostTraversal;
  double cost_intersect = cfg::kBvhCostIntersect;
  // Polled while building: once it is true, build() stops by throwing BuildCancelled (Ctrl-C).
  const std::atomic<bool>* cancel = nullptr;
};

struct BuildCancelled : std::exception {
  const char* what() const noexcept override { return "BVH build cancelled"; }
};

struct Bvh {
  std::vector<Node> nodes;                 // nodes[0] is the root
  std::vector<std::uint32_t> tri_indices;  // 3 per triangle, in BVH order
  std::vector<std::uint32_t> tri_id;       // original face index of each BVH-order triangle
  std::vector<bits> vertices;              // 3 per vertex, as given
  model::Box bounds;                       // of the whole scene
  std::uint32_t depth = 0;                 // edges on the longest root-to-leaf path
};

// Next binary32 towards -inf / +inf of a finite value, in the flushed format (no subnormals):
// the 1-ulp outward padding of stored child boxes.
constexpr bits pad_down(bits a) {
  if ((a & 0x7f800000u) == 0) return 0x80800000u;  // +-0 (or subnormal) -> -min normal
  return (a & 0x80000000u) ? a + 1 : (a == 0x00800000u ? 0u : a - 1);
}
constexpr bits pad_up(bits a) { return pad_down(a ^ 0x80000000u) ^ 0x80000000u; }

// Deterministic: the same mesh and parameters give the same tree, byte for byte.
// Throws std::invalid_argument for an empty mesh, an out-of-range index or a non-finite
// vertex coordinate.
Bvh build(const std::vector<bits>& vertices, const std::vector<std::uint32_t>& indices,
          const BuildParams& params = {});

// SAH cost of a built tree, normalised to the scene box: sum over inner nodes of
// cost_traversal * A(node) / A(root) plus over leaves of cost_intersect * count * A(leaf) / A(root).
double sah_cost(const Bvh& bvh, const BuildParams& params = {});

}  // namespace trisect::bvh
