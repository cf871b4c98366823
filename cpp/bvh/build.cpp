// Binned-SAH BVH builder (docs/bvh.md).
//
// Determinism: min/max on flushed finite values and double arithmetic on normal float values
// (neither ever meets a subnormal, so the caller's MXCSR flush flags cannot change a result),
// in-place partitions of one index array, strict '<' tie-breaks in a fixed axis/plane order,
// no threads and no hashed containers.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "bvh/bvh.hpp"

#include <immintrin.h>

namespace trisect::bvh {
namespace {

// Box of flushed, finite binary32 values (lane 3 unused). Plain SSE min/max: with no NaN
// and no subnormal operand they pick the same value as fp::min/max and differ at most in the
// sign of a zero, which the 1-ulp padding of stored boxes erases (pad_down(+-0) = -min normal,
// pad_up(+-0) = +min normal). So the stored bits equal those of the padded exact box.
struct FBox {
  __m128 lo, hi;
  static FBox empty() { return {_mm_set1_ps(INFINITY), _mm_set1_ps(-INFINITY)}; }
  void grow(const FBox& o) {
    lo = _mm_min_ps(lo, o.lo);
    hi = _mm_max_ps(hi, o.hi);
  }
  void lanes(float* l, float* h) const {
    _mm_storeu_ps(l, lo);
    _mm_storeu_ps(h, hi);
  }
  bool is_empty() const { return _mm_cvtss_f32(lo) > _mm_cvtss_f32(hi); }
  static FBox from_bits(const bits* lo6) {  // lo.xyz hi.xyz
    return {_mm_setr_ps(fp::to_float(lo6[0]), fp::to_float(lo6[1]), fp::to_float(lo6[2]), 0.0f),
            _mm_setr_ps(fp::to_float(lo6[3]), fp::to_float(lo6[4]), fp::to_float(lo6[5]), 0.0f)};
  }
  double area() const {
    if (is_empty()) return 0.0;
    float l[4], h[4];
    lanes(l, h);
    double e[3];
    for (int i = 0; i < 3; ++i) e[i] = double(h[i]) - double(l[i]);
    return 2.0 * (e[0] * e[1] + e[1] * e[2] + e[2] * e[0]);
  }
};

// Stored child boxes are the exact box of the child's triangles widened by one ulp on every
// side (docs/bvh.md "Conservative boxes"): the intersection test's rounding can accept a ray
// that passes just outside a triangle's exact box (an edge on a box face), and the slab test
// must not cull that box. The empty box is stored as is.
void store_box(bits* dst, const FBox& b) {
  float l[4], h[4];
  b.lanes(l, h);
  for (int i = 0; i < 3; ++i) {
    dst[i] = b.is_empty() ? fp::from_float(l[i]) : pad_down(fp::from_float(l[i]));
    dst[3 + i] = b.is_empty() ? fp::from_float(h[i]) : pad_up(fp::from_float(h[i]));
  }
}

// Levels needed below a node of n triangles when every split halves (object median).
std::uint32_t median_levels(std::uint64_t n, std::uint32_t leaf) {
  std::uint32_t levels = 0;
  while (n > leaf) {
    n = (n + 1) / 2;
    ++levels;
  }
  return levels;
}

class Builder {
 public:
  Builder(const BuildParams& p, std::uint32_t m) : p_(p), box_(m), cen_(3 * std::size_t(m)), prims_(m) {}

  FBox& tri_box(std::uint32_t t) { return box_[t]; }
  void check_cancel() const {
    if (p_.cancel && p_.cancel->load(std::memory_order_relaxed)) throw BuildCancelled();
  }
  void set_centroid(std::uint32_t t) {
    float l[4], h[4];
    box_[t].lanes(l, h);
    for (int i = 0; i < 3; ++i) cen_[3 * std::size_t(t) + i] = 0.5 * (double(l[i]) + double(h[i]));
  }

  void run(Bvh& out) {
    const std::uint32_t m = std::uint32_t(prims_.size());
    for (std::uint32_t i = 0; i < m; ++i) prims_[i] = i;
    nodes_.reserve(2 * (std::size_t(m) / std::max<std::uint32_t>(1, p_.max_leaf_size)) + 2);
    if (m <= p_.max_leaf_size) {
      // Root is always an inner node: all triangles in child 0, child 1 empty.
      nodes_.push_back(Node{});
      Node& root = nodes_[0];
      store_box(root.box[0], range_box(0, m));
      store_box(root.box[1], FBox::empty());
      root.child[0] = make_leaf(0, m);
      root.child[1] = make_leaf(0, 0);
      depth_ = 1;
    } else {
      make_inner(0, m, 0);
    }
    out.nodes = std::move(nodes_);
    out.depth = depth_;
    out.tri_id = prims_;
  }

 private:
  FBox range_box(std::uint32_t b, std::uint32_t e) const {
    FBox r = FBox::empty();
    for (std::uint32_t i = b; i < e; ++i) r.grow(box_[prims_[i]]);
    return r;
  }

  // Child of a node at depth `depth`: a leaf if small enough, else an inner node.
  std::uint32_t build_child(std::uint32_t b, std::uint32_t e, std::uint32_t depth) {
    if (e - b <= p_.max_leaf_size) {
      depth_ = std::max(depth_, depth);
      return make_leaf(b, e - b);
    }
    return make_inner(b, e, depth);
  }

  std::uint32_t make_inner(std::uint32_t b, std::uint32_t e, std::uint32_t depth) {
    check_cancel();
    const std::uint32_t index = std::uint32_t(nodes_.size());
    nodes_.push_back(Node{});
    const std::uint32_t mid = split(b, e, depth);
    const FBox lb = range_box(b, mid), rb = range_box(mid, e);
    const std::uint32_t lref = build_child(b, mid, depth + 1);
    const std::uint32_t rref = build_child(mid, e, depth + 1);
    Node& node = nodes_[index];  // re-fetch: the recursion may have reallocated nodes_
    store_box(node.box[0], lb);
    store_box(node.box[1], rb);
    node.child[0] = lref;
    node.child[1] = rref;
    return index;
  }

  // Partitions prims_[b, e) and returns the first index of the right part.
  std::uint32_t split(std::uint32_t b, std::uint32_t e, std::uint32_t depth) {
    const std::uint32_t n = e - b;
    double cmin[3], cmax[3];
    for (int a = 0; a < 3; ++a) {
      cmin[a] = INFINITY;
      cmax[a] = -INFINITY;
    }
    for (std::uint32_t i = b; i < e; ++i) {
      const double* c = &cen_[3 * std::size_t(prims_[i])];
      for (int a = 0; a < 3; ++a) {
        cmin[a] = std::min(cmin[a], c[a]);
        cmax[a] = std::max(cmax[a], c[a]);
      }
    }
    const std::uint32_t nbins = p_.sah_bins;
    int best_axis = -1;
    std::uint32_t best_plane = 0, best_left = 0;
    double best_cost = INFINITY;
    // One pass bins the centroids on all three axes.
    double scale[3];
    bool active[3];
    for (int a = 0; a < 3; ++a) {
      active[a] = cmax[a] > cmin[a];
      scale[a] = active[a] ? double(nbins) / (cmax[a] - cmin[a]) : 0.0;
    }
    bin_count_.assign(3 * nbins, 0);
    bin_box_.assign(3 * nbins, FBox::empty());
    for (std::uint32_t i = b; i < e; ++i) {
      const std::uint32_t t = prims_[i];
      const double* c = &cen_[3 * std::size_t(t)];
      const FBox& tb = box_[t];
      for (int a = 0; a < 3; ++a) {
        const std::uint32_t k = a * nbins + bin_of(c[a], cmin[a], scale[a], nbins);
        ++bin_count_[k];
        bin_box_[k].grow(tb);
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (!active[a]) continue;
      const std::uint32_t* bin_count = &bin_count_[a * nbins];
      const FBox* bin_box = &bin_box_[a * nbins];
      // Sweep from the right to get the right-side areas, then from the left.
      right_area_.assign(nbins, 0.0);
      FBox acc = FBox::empty();
      for (std::uint32_t k = nbins - 1; k > 0; --k) {
        acc.grow(bin_box[k]);
        right_area_[k] = acc.area();
      }
      acc = FBox::empty();
      std::uint32_t left = 0;
      for (std::uint32_t k = 1; k < nbins; ++k) {  // plane k: bins [0, k) go left
        acc.grow(bin_box[k - 1]);
        left += bin_count[k - 1];
        const std::uint32_t right = n - left;
        if (left == 0 || right == 0) continue;
        // Cost up to the constant traversal term and the 1/A(parent) factor, which do not
        // change the argmin.
        const double cost = acc.area() * double(left) + right_area_[k] * double(right);
        if (cost < best_cost) {
          best_cost = cost;
          best_axis = a;
          best_plane = k;
          best_left = left;
        }
      }
    }
    // Depth budget: each child must still fit below max_depth with median splits.
    const std::uint32_t budget = p_.max_depth - depth - 1;
    const bool sah_ok = best_axis >= 0 && median_levels(best_left, p_.max_leaf_size) <= budget &&
                        median_levels(n - best_left, p_.max_leaf_size) <= budget;
    if (sah_ok) {
      const int a = best_axis;
      const auto mid = std::partition(prims_.begin() + b, prims_.begin() + e, [&](std::uint32_t t) {
        return bin_of(cen_[3 * std::size_t(t) + a], cmin[a], scale[a], nbins) < best_plane;
      });
      return std::uint32_t(mid - prims_.begin());
    }
    // Object median along the widest centroid axis; ties by triangle index (a strict total
    // order, so the two halves are uniquely defined).
    int a = 0;
    for (int k = 1; k < 3; ++k)
      if (cmax[k] - cmin[k] > cmax[a] - cmin[a]) a = k;
    const std::uint32_t mid = b + (n + 1) / 2;
    std::nth_element(prims_.begin() + b, prims_.begin() + mid, prims_.begin() + e,
                     [&](std::uint32_t x, std::uint32_t y) {
                       const double cx = cen_[3 * std::size_t(x) + a], cy = cen_[3 * std::size_t(y) + a];
                       return cx < cy || (cx == cy && x < y);
                     });
    return mid;
  }

  static std::uint32_t bin_of(double c, double cmin, double scale, std::uint32_t nbins) {
    const double f = (c - cmin) * scale;
    const std::uint32_t k = f <= 0.0 ? 0u : std::uint32_t(f);
    return std::min(k, nbins - 1);
  }

  const BuildParams& p_;
  std::vector<FBox> box_;
  std::vector<double> cen_;
  std::vector<std::uint32_t> prims_;
  std::vector<Node> nodes_;
  std::uint32_t depth_ = 0;
  std::vector<std::uint32_t> bin_count_;
  std::vector<FBox> bin_box_;
  std::vector<double> right_area_;
};

void validate(const std::vector<bits>& vertices, const std::vector<std::uint32_t>& indices,
              const BuildParams& p) {
  if (p.max_leaf_size < 1 || p.max_leaf_size > kMaxLeafCount)
    throw std::invalid_argument("max_leaf_size must be in [1, " + std::to_string(kMaxLeafCount) +
                                "], got " + std::to_string(p.max_leaf_size));
  if (p.sah_bins < 2 || p.sah_bins > 1024)
    throw std::invalid_argument("sah_bins must be in [2, 1024], got " + std::to_string(p.sah_bins));
  if (p.max_depth < 1 || p.max_depth > cfg::kTraversalStackDepth)
    throw std::invalid_argument("max_depth must be in [1, " + std::to_string(cfg::kTraversalStackDepth) +
                                "] (the traversal stack depth), got " + std::to_string(p.max_depth));
  if (!(p.cost_traversal >= 0.0 && p.cost_intersect > 0.0 && std::isfinite(p.cost_traversal) &&
        std::isfinite(p.cost_intersect)))
    throw std::invalid_argument("SAH costs must be finite, cost_intersect > 0 and cost_traversal >= 0");
  if (vertices.size() % 3 != 0)
    throw std::invalid_argument("vertex array length " + std::to_string(vertices.size()) +
                                " is not a multiple of 3");
  if (indices.size() % 3 != 0)
    throw std::invalid_argument("index array length " + std::to_string(indices.size()) +
                                " is not a multiple of 3");
  if (indices.empty()) throw std::invalid_argument("empty mesh: no triangles");
  const std::size_t nv = vertices.size() / 3, m = indices.size() / 3;
  // Leaf references hold the first triangle in 27 bits.
  if (m >= (std::size_t(1) << 27))
    throw std::invalid_argument("too many triangles: " + std::to_string(m) + " (limit 2^27 - 1)");
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if ((vertices[i] & 0x7f800000u) == 0x7f800000u) {
      static const char* kAxis = "xyz";
      throw std::invalid_argument("vertex " + std::to_string(i / 3) + " has a non-finite " +
                                  kAxis[i % 3] + " coordinate (" +
                                  std::to_string(fp::to_float(vertices[i])) + ")");
    }
  }
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= nv)
      throw std::invalid_argument("triangle " + std::to_string(i / 3) + " references vertex " +
                                  std::to_string(indices[i]) + ", but there are only " +
                                  std::to_string(nv) + " vertices");
  }
  if (median_levels(m, p.max_leaf_size) > p.max_depth)
    throw std::invalid_argument("max_depth " + std::to_string(p.max_depth) + " is too small for " +
                                std::to_string(m) + " triangles");
}

}  // namespace

Bvh build(const std::vector<bits>& vertices, const std::vector<std::uint32_t>& indices,
          const BuildParams& params) {
  validate(vertices, indices, params);
  const std::uint32_t m = std::uint32_t(indices.size() / 3);
  Builder builder(params, m);
  // Scene bounds with the datapath's exact min/max (the sign of a zero is kept here).
  bits lo[3] = {fp::kPosInf, fp::kPosInf, fp::kPosInf};
  bits hi[3] = {fp::kPosInf | fp::kSignMask, fp::kPosInf | fp::kSignMask, fp::kPosInf | fp::kSignMask};
  for (std::uint32_t t = 0; t < m; ++t) {
    if ((t & 0xffffu) == 0) builder.check_cancel();
    FBox& tb = builder.tri_box(t);
    tb = FBox::empty();
    for (int k = 0; k < 3; ++k) {
      const bits* v = &vertices[3 * std::size_t(indices[3 * std::size_t(t) + k])];
      const float p[4] = {fp::to_float(fp::daz(v[0])), fp::to_float(fp::daz(v[1])), fp::to_float(fp::daz(v[2])), 0.0f};
      const __m128 pv = _mm_loadu_ps(p);
      tb.lo = _mm_min_ps(tb.lo, pv);
      tb.hi = _mm_max_ps(tb.hi, pv);
      for (int i = 0; i < 3; ++i) {
        lo[i] = fp::min(lo[i], v[i]);
        hi[i] = fp::max(hi[i], v[i]);
      }
    }
    builder.set_centroid(t);
  }
  Bvh out;
  builder.run(out);
  out.tri_indices.resize(3 * std::size_t(m));
  for (std::uint32_t i = 0; i < m; ++i) {
    std::memcpy(&out.tri_indices[3 * std::size_t(i)], &indices[3 * std::size_t(out.tri_id[i])],
                3 * sizeof(std::uint32_t));
  }
  out.vertices = vertices;
  for (int i = 0; i < 3; ++i) {
    out.bounds.lo[i] = lo[i];
    out.bounds.hi[i] = hi[i];
  }
  return out;
}

double sah_cost(const Bvh& bvh, const BuildParams& params) {
  bits rb[6];
  for (int i = 0; i < 3; ++i) {
    rb[i] = bvh.bounds.lo[i];
    rb[3 + i] = bvh.bounds.hi[i];
  }
  const double ar = FBox::from_bits(rb).area();
  if (bvh.nodes.empty()) return 0.0;
  // Explicit stack: (node index, area of its box).
  std::vector<std::pair<std::uint32_t, double>> todo{{0u, ar}};
  double cost = 0.0;
  while (!todo.empty()) {
    const auto [index, area] = todo.back();
    todo.pop_back();
    cost += params.cost_traversal * area;
    const Node& node = bvh.nodes[index];
    for (int c = 0; c < 2; ++c) {
      const FBox cb = FBox::from_bits(node.box[c]);
      const std::uint32_t ref = node.child[c];
      if (is_leaf(ref))
        cost += params.cost_intersect * leaf_count(ref) * cb.area();
      else
        todo.push_back({ref, cb.area()});
    }
  }
  // A degenerate (flat or point) scene has zero area: report the unnormalised sum.
  return ar > 0.0 ? cost / ar : cost;
}

}  // namespace trisect::bvh
