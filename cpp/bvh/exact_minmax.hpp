// fp::min / fp::max semantics (docs/fp-semantics.md) as branch-light inline integer code.
//
// The BVH builder uses it to form child boxes exactly as the datapath's min/max would, and the
// traversal uses it for the host fast path (TravArith<HostArith>), because HostArith::min/max
// are out-of-line calls and the slab test needs 12 of them per child box. Equality with the
// integer reference is tested in tests/cpp/test_trace.cpp (special-value cross product and
// random pairs).
#pragma once

#include <cstdint>

#include "model/fp32.hpp"

namespace trisect::bvh::exact {

using fp::bits;

// Key of a flushed, non-NaN value in the IEEE total order (-0 sorts below +0), so that the
// smaller key is exactly fp::min's choice: min(-0, +0) = -0, max(-0, +0) = +0.
constexpr std::uint32_t order_key(bits a) {
  return (a & fp::kSignMask) ? ~a : (a | fp::kSignMask);
}

constexpr bits min(bits a, bits b) {
  const bool na = fp::is_nan(a), nb = fp::is_nan(b);
  if (na | nb) [[unlikely]] {
    if (na && nb) return fp::kCanonicalNaN;
    return fp::daz(na ? b : a);  // a NaN operand is ignored
  }
  a = fp::daz(a);
  b = fp::daz(b);
  return order_key(a) <= order_key(b) ? a : b;
}

constexpr bits max(bits a, bits b) {
  const bool na = fp::is_nan(a), nb = fp::is_nan(b);
  if (na | nb) [[unlikely]] {
    if (na && nb) return fp::kCanonicalNaN;
    return fp::daz(na ? b : a);
  }
  a = fp::daz(a);
  b = fp::daz(b);
  return order_key(a) >= order_key(b) ? a : b;
}

}  // namespace trisect::bvh::exact
