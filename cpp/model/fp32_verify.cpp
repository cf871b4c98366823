#include "model/fp32_verify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

namespace trisect::fp {

std::vector<bits> special_values() {
  std::vector<bits> v = {
      0x00000000u, 0x00000001u, 0x007fffffu, 0x00400000u,  // +0, subnormals
      0x00800000u, 0x00800001u, 0x00ffffffu,              // around min normal
      0x7f7fffffu, 0x7f7ffffeu, 0x7f000000u,              // around max
      0x7f800000u,                                        // +inf
      0x7fc00000u, 0x7f800001u, 0x7fffffffu, 0x7fa00000u, // NaNs (quiet, signalling payloads)
      0x3f800000u, 0x3f800001u, 0x3f7fffffu, 0x3f800002u, // around 1
      0x3f000000u, 0x40000000u, 0x3fffffffu, 0x3fc00000u,
      0x33800000u, 0x33800001u, 0x34000000u, 0x33ffffffu, // 2^-24 .. ties when added to 1
      0x4b800000u, 0x4b800001u, 0x4b7fffffu,              // 2^24 region
      0x1f800000u, 0x1f800001u, 0x5f800000u, 0x5f7fffffu, // 2^-64, 2^64 (traversal clamp)
      0x20000000u, 0x1fffffffu, 0x60000000u,              // products straddling 2^-126 / max
      0x3fb504f3u, 0x3f3504f3u, 0x3eaaaaabu, 0x40490fdbu, // sqrt2, 1/sqrt2, 1/3, pi
  };
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) v.push_back(v[i] ^ kSignMask);
  return v;
}

void random_pair(SplitMix64& rng, bits& a, bits& b) {
  const std::uint64_t r = rng.next();
  const std::uint64_t s = rng.next();
  a = static_cast<bits>(r);
  b = static_cast<bits>(r >> 32);
  const bits frac_a = a & 0x807fffffu, frac_b = b & 0x807fffffu;
  switch (s % 7) {
    case 0:  // uniform bit patterns (all classes, weighted by encoding space)
      break;
    case 1: {  // tame: exponents 124..130 around 1
      a = frac_a | static_cast<bits>(124 + (s >> 8) % 7) << 23;
      b = frac_b | static_cast<bits>(124 + (s >> 16) % 7) << 23;
      break;
    }
    case 2: {  // products near the underflow threshold: ea + eb - 127 in [-2, 2]
      const int ea = 1 + static_cast<int>((s >> 8) % 200);
      const int eb = std::clamp(127 - ea + static_cast<int>((s >> 16) % 5) - 1, 1, 254);
      a = frac_a | static_cast<bits>(ea) << 23;
      b = frac_b | static_cast<bits>(eb) << 23;
      break;
    }
    case 3: {  // sums/differences of small normals (results near or below 2^-126)
      a = frac_a | static_cast<bits>(1 + (s >> 8) % 3) << 23;
      b = frac_b | static_cast<bits>(1 + (s >> 16) % 3) << 23;
      break;
    }
    case 4: {  // near-cancellation: same exponent or one apart, opposite signs
      const bits e = static_cast<bits>(1 + (s >> 8) % 254);
      a = frac_a | e << 23;
      b = ((frac_b & 0x7fffffu) | ((~a) & kSignMask)) | std::min<bits>(254, e + ((s >> 20) & 1)) << 23;
      break;
    }
    case 5: {  // b within a few ulps of 2^-126 / a or 2^128 / a: products that round to
               // exactly the minimum normal or the overflow threshold (tininess and
               // overflow detected after rounding). The host double only picks operands.
      a = (a & 0x807fffffu) | static_cast<bits>(2 + (s >> 8) % 250) << 23;
      const double target = ((s >> 16) & 1) ? 0x1p-126 : 0x1p128;
      const double q = target / static_cast<double>(std::abs(to_float(a)));
      if (!(q > 0x1p-126 && q < 0x1p127)) break;
      b = from_float(static_cast<float>(q)) + static_cast<bits>((s >> 20) % 5) - 2u;
      b |= (r >> 63) ? kSignMask : 0u;
      break;
    }
    default: {  // exponent distance 0..40: alignment shifts, guard/round/sticky, ties
      const bits e = static_cast<bits>(41 + (s >> 8) % 200);
      a = frac_a | e << 23;
      b = frac_b | (e - static_cast<bits>((s >> 16) % 41)) << 23;
      // sparse fraction bits make exact ties frequent
      if ((s >> 24) & 1) b &= 0xff800000u | (0x7fffffu << ((s >> 26) % 23));
      break;
    }
  }
}

const char* op_name(Op op) {
  static const char* names[] = {"add", "sub", "mul", "lt", "le", "eq", "min", "max"};
  return names[static_cast<int>(op)];
}

namespace {

bits canon(bits x) { return is_nan(x) ? kCanonicalNaN : x; }

// Both results of one operation as comparable bits (booleans as 0/1).
void eval(Op op, bits a, bits b, bits& ref, bits& host) {
  const float fa = to_float(a), fb = to_float(b);
  using H = HostArith;
  switch (op) {
    case Op::kAdd: ref = add(a, b); host = H::store(H::add(fa, fb)); break;
    case Op::kSub: ref = sub(a, b); host = H::store(H::sub(fa, fb)); break;
    case Op::kMul: ref = mul(a, b); host = H::store(H::mul(fa, fb)); break;
    case Op::kLt: ref = lt(a, b); host = H::lt(fa, fb); break;
    case Op::kLe: ref = le(a, b); host = H::le(fa, fb); break;
    case Op::kEq: ref = eq(a, b); host = (fa == fb); break;
    case Op::kMin: ref = min(a, b); host = H::store(H::min(fa, fb)); break;
    case Op::kMax: ref = max(a, b); host = H::store(H::max(fa, fb)); break;
  }
  ref = canon(ref);
}

struct Counter {
  std::uint64_t mism[kNumOps] = {};
  std::string first;
  void check(bits a, bits b) {
    for (int k = 0; k < kNumOps; ++k) {
      bits r, h;
      eval(static_cast<Op>(k), a, b, r, h);
      if (r != h) {
        if (first.empty()) {
          char buf[128];
          std::snprintf(buf, sizeof buf, "%s(0x%08x, 0x%08x): reference 0x%08x host 0x%08x",
                        op_name(static_cast<Op>(k)), a, b, r, h);
          first = buf;
        }
        ++mism[k];
      }
    }
  }
};

}  // namespace

EquivReport check_host_equivalence(std::uint64_t random_pairs, std::uint64_t seed, unsigned threads) {
  EquivReport rep;
  rep.seed = seed;
  rep.random_pairs = random_pairs;
  const auto sv = special_values();
  Counter total;
  {
    FpEnvGuard guard;
    for (bits a : sv)
      for (bits b : sv) total.check(a, b);
  }
  rep.special_pairs = sv.size() * sv.size();
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  // Fixed-size chunks, each with its own stream: results independent of the thread count.
  constexpr std::uint64_t kChunk = 1u << 20;
  const std::uint64_t chunks = (random_pairs + kChunk - 1) / kChunk;
  std::vector<Counter> per_chunk(chunks);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      FpEnvGuard guard;  // MXCSR is per thread
      for (std::uint64_t c = t; c < chunks; c += threads) {
        SplitMix64 rng{seed ^ (0xa0761d6478bd642full * (c + 1))};
        const std::uint64_t n = std::min(kChunk, random_pairs - c * kChunk);
        for (std::uint64_t i = 0; i < n; ++i) {
          bits a, b;
          random_pair(rng, a, b);
          per_chunk[c].check(a, b);
        }
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& c : per_chunk) {
    for (int k = 0; k < kNumOps; ++k) total.mism[k] += c.mism[k];
    if (total.first.empty()) total.first = c.first;
  }
  std::copy(std::begin(total.mism), std::end(total.mism), rep.mismatches);
  rep.first_mismatch = total.first;
  return rep;
}

bits rec_correctly_rounded(bits a) {
  if (const auto exact = rec_exact(a)) return *exact;
  const bits s = a & kSignMask;
  const int e = static_cast<int>((a >> 23) & 0xff);
  const std::uint64_t m = (a & 0x7fffffu) | 0x800000u;  // 1/x = 2^(127-e) * 2^23/m
  // 2^47/m in [2^23, 2^24): the 24-bit significand of 2/m, rounded to nearest even.
  const std::uint64_t num = std::uint64_t{1} << 47;
  std::uint64_t q = num / m;
  const std::uint64_t rem = num % m;
  if (2 * rem > m || (2 * rem == m && (q & 1))) ++q;
  int re = 253 - e;
  if (q == (1u << 24)) {
    q >>= 1;
    ++re;
  }
  if (re <= 0) return s;
  return s | static_cast<bits>(re) << 23 | (static_cast<bits>(q) & 0x7fffffu);
}

RecReport check_rec(const std::vector<int>& exponents) {
  RecReport rep;
  rep.table_bits = (1u << cfg::kRecIndexBits) *
                   (cfg::kRecC0FracBits + cfg::kRecC1FracBits + cfg::kRecC2FracBits);
  for (int e : exponents) {
    for (bits sign : {0u, kSignMask}) {
      for (std::uint32_t f = 0; f < (1u << 23); ++f) {
        const bits x = sign | static_cast<bits>(e) << 23 | f;
        const bits ours = rec(x), cr = rec_correctly_rounded(x);
        ++rep.inputs;
        if (ours == cr) continue;
        ++rep.not_correctly_rounded;
        // Flushed results: both must be zero; a nonzero/zero disagreement is a special mismatch.
        if (is_zero(ours) != is_zero(cr) || sign_of(ours) != sign_of(cr)) {
          ++rep.special_mismatches;
          continue;
        }
        const std::uint32_t d = ours > cr ? ours - cr : cr - ours;
        if (d > rep.max_ulp) {
          rep.max_ulp = d;
          char buf[64];
          std::snprintf(buf, sizeof buf, "rec(0x%08x) = 0x%08x, RN = 0x%08x", x, ours, cr);
          rep.worst = buf;
        }
      }
    }
    // Exact error before the final comparison, in ulps of the result: for x = 1.f the result
    // significand q (units 2^-24 of 1/m) versus 2^47 / m.
    if (e == 127) {
      for (std::uint32_t f = 1; f < (1u << 23); ++f) {
        const bits r = rec(0x3f800000u | f);
        const std::uint64_t m = 0x800000u | f;
        // r = 2^(E_r - 127) * (1 + F_r/2^23); its significand in units of 2^-24 for r < 1:
        const int er = static_cast<int>((r >> 23) & 0xff);
        const std::uint64_t q = (static_cast<std::uint64_t>(r & 0x7fffffu) | 0x800000u) << (er - 126);
        // q < 2^25 and m < 2^24: the product fits in 64 bits.
        const double err = std::abs(static_cast<double>(static_cast<std::int64_t>(q * m) - (std::int64_t{1} << 47))) /
                           static_cast<double>(m);
        rep.max_error_ulp = std::max(rep.max_error_ulp, err);
      }
    }
  }
  // Specials: zeros, subnormals, infinities, NaNs and the flush boundary.
  // Non-normal inputs and powers of two must give exactly the rounded result; other normal
  // specials are already covered by the exhaustive sweep when their exponent is listed.
  for (bits x : special_values()) {
    const std::uint32_t e = (x >> 23) & 0xff;
    if (e != 0 && e != 255 && (x & 0x7fffffu) != 0) continue;
    ++rep.inputs;
    if (rec(x) != rec_correctly_rounded(x)) ++rep.special_mismatches;
  }
  return rep;
}

}  // namespace trisect::fp
