// Integer reference of the trisect binary32 arithmetic (docs/fp-semantics.md).
// Every result is computed from the bit patterns with exact integer arithmetic.
#include "model/fp32.hpp"

#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#endif

namespace trisect::fp {
namespace {

constexpr std::uint32_t kFracMask = 0x7fffffu;
constexpr std::uint32_t kHidden = 0x800000u;
constexpr int kBias = 127;

constexpr std::uint32_t exp_of(bits a) { return (a >> 23) & 0xffu; }
constexpr std::uint32_t sig_of(bits a) { return (a & kFracMask) | kHidden; }

// Round-to-nearest-even right shift of an exact magnitude; the caller has folded any lost
// low-order bits into bit 0 (sticky).
std::uint64_t shift_round_rne(std::uint64_t s, int shift) {
  if (shift <= 0) return s << -shift;
  const std::uint64_t q = s >> shift;
  const std::uint64_t rem = s & ((std::uint64_t{1} << shift) - 1);
  const std::uint64_t half = std::uint64_t{1} << (shift - 1);
  return (rem > half || (rem == half && (q & 1))) ? q + 1 : q;
}

int msb_index(std::uint64_t x) { return 63 - __builtin_clzll(x); }

// Pack a non-zero exact magnitude sig * 2^(exp2) (exp2 = unbiased exponent of bit 0):
// round to 24 bits with an unbounded exponent, then overflow to Inf or flush a result
// below 2^-126 (tininess after rounding).
bits pack(bool sign, std::uint64_t sig, int exp2) {
  const int p = msb_index(sig);
  std::uint64_t q = shift_round_rne(sig, p - 23);
  int e = exp2 + p + kBias;  // biased exponent of the leading bit
  if (q == (std::uint64_t{1} << 24)) {
    q >>= 1;
    ++e;
  }
  const bits s = sign ? kSignMask : 0u;
  if (e >= 255) return s | kPosInf;
  if (e <= 0) return s;
  return s | (static_cast<bits>(e) << 23) | (static_cast<bits>(q) & kFracMask);
}

std::int64_t order_key(bits a) {  // a is flushed and not NaN
  const std::int64_t mag = a & 0x7fffffffu;
  return sign_of(a) ? -mag : mag;
}

}  // namespace

bits add(bits a, bits b) {
  a = daz(a);
  b = daz(b);
  if (is_nan(a) || is_nan(b)) return kCanonicalNaN;
  if (is_inf(a)) return (is_inf(b) && sign_of(a) != sign_of(b)) ? kCanonicalNaN : a;
  if (is_inf(b)) return b;
  if (is_zero(a) && is_zero(b)) return a & b & kSignMask;
  if (is_zero(a)) return b;
  if (is_zero(b)) return a;
  if ((a & 0x7fffffffu) < (b & 0x7fffffffu)) std::swap(a, b);  // |a| >= |b|
  const int d = static_cast<int>(exp_of(a) - exp_of(b));
  // 32 guard bits: cancellation only happens for d <= 1, where nothing is shifted out;
  // otherwise guard, round and the sticky bit decide the rounding exactly.
  const std::uint64_t ma = std::uint64_t{sig_of(a)} << 32;
  std::uint64_t mb = std::uint64_t{sig_of(b)} << 32;
  if (d >= 60) {
    mb = 1;  // only the sticky bit survives
  } else if (d > 0) {
    const bool sticky = (mb & ((std::uint64_t{1} << d) - 1)) != 0;
    mb = (mb >> d) | (sticky ? 1u : 0u);
  }
  const bool subtract = sign_of(a) != sign_of(b);
  const std::uint64_t s = subtract ? ma - mb : ma + mb;
  if (s == 0) return 0u;  // x + (-x) = +0 under round-to-nearest
  return pack(sign_of(a), s, static_cast<int>(exp_of(a)) - kBias - 23 - 32);
}

bits sub(bits a, bits b) { return add(a, b ^ kSignMask); }

bits mul(bits a, bits b) {
  a = daz(a);
  b = daz(b);
  const bits s = (a ^ b) & kSignMask;
  if (is_nan(a) || is_nan(b)) return kCanonicalNaN;
  if (is_inf(a) || is_inf(b)) return (is_zero(a) || is_zero(b)) ? kCanonicalNaN : s | kPosInf;
  if (is_zero(a) || is_zero(b)) return s;
  const std::uint64_t p = std::uint64_t{sig_of(a)} * sig_of(b);
  return pack(s != 0, p, static_cast<int>(exp_of(a) + exp_of(b)) - 2 * kBias - 46);
}

bits rec(bits a) {
  if (const auto exact = rec_exact(a)) return *exact;
  const bits s = a & kSignMask;
  const int e = static_cast<int>(exp_of(a));
  const std::uint32_t f = a & kFracMask;
  constexpr int K = cfg::kRecIndexBits, R = 23 - K;
  constexpr int W0 = cfg::kRecC0FracBits, W1 = cfg::kRecC1FracBits, W2 = cfg::kRecC2FracBits;
  constexpr int S = cfg::kRecSqDropBits;
  const std::uint32_t i = f >> R;
  const std::int64_t dx = static_cast<std::int64_t>(f & ((1u << R) - 1)) - (1 << (R - 1));
  // >> on a negative int64 is an arithmetic shift (floor) in C++20.
  const std::int64_t t1 = (static_cast<std::int64_t>(cfg::kRecTable[i].c1) * dx) >> (W1 + 23 - W0);
  const std::int64_t sq = (dx * dx) >> S;
  const std::int64_t t2 = (static_cast<std::int64_t>(cfg::kRecTable[i].c2) * sq) >> (W2 + 46 - S - W0);
  const std::int64_t y = static_cast<std::int64_t>(cfg::kRecTable[i].c0) - t1 + t2;
  std::int64_t q = (y + (std::int64_t{1} << (W0 - 25))) >> (W0 - 24);
  int re = 253 - e;
  if (q == (std::int64_t{1} << 24)) {
    q >>= 1;
    ++re;
  }
  if (re <= 0) return s;
  return s | (static_cast<bits>(re) << 23) | (static_cast<bits>(q) & kFracMask);
}

bool lt(bits a, bits b) {
  a = daz(a);
  b = daz(b);
  if (is_nan(a) || is_nan(b)) return false;
  return order_key(a) < order_key(b);
}

bool le(bits a, bits b) {
  a = daz(a);
  b = daz(b);
  if (is_nan(a) || is_nan(b)) return false;
  return order_key(a) <= order_key(b);
}

bool eq(bits a, bits b) {
  a = daz(a);
  b = daz(b);
  if (is_nan(a) || is_nan(b)) return false;
  return order_key(a) == order_key(b);
}

namespace {
// Shared by min and max: pick_low selects the smaller operand.
bits select(bits a, bits b, bool pick_low) {
  a = daz(a);
  b = daz(b);
  if (is_nan(a)) return is_nan(b) ? kCanonicalNaN : b;
  if (is_nan(b)) return a;
  const std::int64_t ka = order_key(a), kb = order_key(b);
  if (ka != kb) return ((ka < kb) == pick_low) ? a : b;
  // Equal values differ only for ±0: min prefers -0, max +0.
  return pick_low ? (a | b) : (a & b);
}
}  // namespace

bits min(bits a, bits b) { return select(a, b, true); }
bits max(bits a, bits b) { return select(a, b, false); }

#if defined(__x86_64__) || defined(__i386__)
// MXCSR: RC (bits 13-14) = 00 round to nearest, FTZ = bit 15, DAZ = bit 6.
FpEnvGuard::FpEnvGuard() : saved_(_mm_getcsr()) { _mm_setcsr((saved_ & ~0x6000u) | 0x8040u); }
FpEnvGuard::~FpEnvGuard() { _mm_setcsr(saved_); }
#else
#error "fp::HostArith needs x86 SSE (MXCSR FTZ/DAZ); port FpEnvGuard to this target first"
#endif

}  // namespace trisect::fp
