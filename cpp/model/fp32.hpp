// Bit-accurate binary32 arithmetic of the trisect datapath (docs/fp-semantics.md).
//
// Two implementations of the same rules:
//  * trisect::fp::add/sub/mul/rec/... : pure integer code on uint32_t bit patterns. This is
//    the golden reference the RTL is compared with; it never touches host floats.
//  * trisect::fp::HostArith : the host's SSE add/sub/mul under FTZ+DAZ (FpEnvGuard), used
//    for speed in the renderer. Its equality with the reference is proven by
//    tests/cpp/test_fp32_equiv.cpp and the `trisect bench fp` command.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>

#include "trisect_config.hpp"

namespace trisect::fp {

using bits = std::uint32_t;

inline constexpr bits kCanonicalNaN = cfg::kFpCanonicalNan;
inline constexpr bits kPosInf = 0x7f800000u;
inline constexpr bits kOne = 0x3f800000u;
inline constexpr bits kSignMask = 0x80000000u;

constexpr bool is_nan(bits a) { return (a & 0x7fffffffu) > kPosInf; }
constexpr bool is_inf(bits a) { return (a & 0x7fffffffu) == kPosInf; }
// Zero after the subnormal-input flush (exponent field zero).
constexpr bool is_zero(bits a) { return (a & 0x7f800000u) == 0; }
constexpr bool sign_of(bits a) { return (a >> 31) != 0; }
// Denormals-are-zero on input: a subnormal reads as the zero of its sign.
constexpr bits daz(bits a) { return is_zero(a) ? (a & kSignMask) : a; }

// Arithmetic, round to nearest even, flush-to-zero with tininess after rounding.
bits add(bits a, bits b);
bits sub(bits a, bits b);
bits mul(bits a, bits b);
// Reciprocal from the lookup table plus Taylor term; within 1 ulp of the rounded 1/x.
bits rec(bits a);
// The reciprocal's exact cases after the input flush, the same for rec() and its correctly
// rounded oracle: NaN -> canonical NaN, +-0 -> +-inf, +-inf -> +-0, a power of two -> its
// reciprocal (+-0 when that underflows). Empty for any other input, which is then normal.
constexpr std::optional<bits> rec_exact(bits a) {
  a = daz(a);
  const bits s = a & kSignMask;
  if (is_nan(a)) return kCanonicalNaN;
  if (is_zero(a)) return s | kPosInf;
  if (is_inf(a)) return s;
  if ((a & 0x7fffffu) != 0) return std::nullopt;
  const int re = 254 - static_cast<int>((a >> 23) & 0xffu);
  return re <= 0 ? s : s | (static_cast<bits>(re) << 23);
}

// Comparisons after the input flush; any NaN compares false; -0 == +0.
bool lt(bits a, bits b);
bool le(bits a, bits b);
bool eq(bits a, bits b);
// min/max: a NaN operand is ignored (both NaN: canonical NaN); min(-0,+0) = -0,
// max(-0,+0) = +0; a subnormal operand is returned flushed.
bits min(bits a, bits b);
bits max(bits a, bits b);

inline bits from_float(float f) { bits b; std::memcpy(&b, &f, 4); return b; }
inline float to_float(bits b) { float f; std::memcpy(&f, &b, 4); return f; }

// Reference arithmetic as a policy for the templated datapath (intersect.hpp).
struct RefArith {
  using value = bits;
  static value load(bits b) { return b; }
  static bits store(value v) { return v; }
  static value add(value a, value b) { return fp::add(a, b); }
  static value sub(value a, value b) { return fp::sub(a, b); }
  static value mul(value a, value b) { return fp::mul(a, b); }
  static value rec(value a) { return fp::rec(a); }
  static bool lt(value a, value b) { return fp::lt(a, b); }
  static bool le(value a, value b) { return fp::le(a, b); }
  static value min(value a, value b) { return fp::min(a, b); }
  static value max(value a, value b) { return fp::max(a, b); }
  static bool sign(value a) { return sign_of(a); }
  static bool is_finite_nonzero(value a) { return !is_zero(a) && (a & 0x7f800000u) != 0x7f800000u; }
};

// Sets MXCSR to round-to-nearest with FTZ and DAZ for the current thread and restores it.
// HostArith results equal the reference only inside such a guard.
class FpEnvGuard {
 public:
  FpEnvGuard();
  ~FpEnvGuard();
  FpEnvGuard(const FpEnvGuard&) = delete;
  FpEnvGuard& operator=(const FpEnvGuard&) = delete;
 private:
  unsigned saved_;
};

// Branch-light min/max for the host path (12 per slab test): the same rules as fp::min/max,
// written as a comparison of keys in the IEEE total order (-0 below +0) instead of the
// reference's case analysis; the two are compared by the equivalence check.
constexpr bits host_select(bits a, bits b, bool pick_low) {
  const bool na = is_nan(a), nb = is_nan(b);
  if (na | nb) [[unlikely]] {
    if (na && nb) return kCanonicalNaN;
    return daz(na ? b : a);  // a NaN operand is ignored
  }
  a = daz(a);
  b = daz(b);
  const auto key = [](bits x) { return (x & kSignMask) ? ~x : (x | kSignMask); };
  return pick_low ? (key(a) <= key(b) ? a : b) : (key(a) >= key(b) ? a : b);
}

// Host SSE arithmetic. NaN results may carry another sign or payload than the canonical
// NaN; every operation maps any NaN operand to a NaN, so NaN-ness is identical and
// store() canonicalises once at the output (proof in docs/fp-semantics.md).
struct HostArith {
  using value = float;
  static value load(bits b) { return to_float(b); }
  static bits store(value v) { bits b = from_float(v); return is_nan(b) ? kCanonicalNaN : b; }
  static value add(value a, value b) { return a + b; }
  static value sub(value a, value b) { return a - b; }
  static value mul(value a, value b) { return a * b; }
  static value rec(value a) { return to_float(fp::rec(from_float(a))); }
  static bool lt(value a, value b) { return a < b; }
  static bool le(value a, value b) { return a <= b; }
  static value min(value a, value b) { return to_float(host_select(from_float(a), from_float(b), true)); }
  static value max(value a, value b) { return to_float(host_select(from_float(a), from_float(b), false)); }
  static bool sign(value a) { return sign_of(from_float(a)); }
  static bool is_finite_nonzero(value a) { return RefArith::is_finite_nonzero(from_float(a)); }
};

}  // namespace trisect::fp
