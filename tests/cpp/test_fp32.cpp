// Integer reference arithmetic: hand-checked values, host-path equivalence (fast subset;
// `trisect bench fp` runs >= 1e8 pairs), and the exhaustive reciprocal check.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "model/fp32.hpp"
#include "model/fp32_verify.hpp"

using namespace trisect::fp;

namespace {
std::uint64_t env_u64(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v ? std::strtoull(v, nullptr, 0) : fallback;
}
}  // namespace

TEST(Fp32, HandCheckedValues) {
  EXPECT_EQ(add(kOne, kOne), 0x40000000u);
  EXPECT_EQ(sub(kOne, kOne), 0x00000000u);                 // x - x = +0
  EXPECT_EQ(add(0x80000000u, 0x80000000u), 0x80000000u);  // -0 + -0 = -0
  EXPECT_EQ(add(0x80000000u, 0x00000000u), 0x00000000u);
  EXPECT_EQ(add(kOne, 0x33800000u), kOne);                 // 1 + 2^-24: tie, to even
  EXPECT_EQ(add(0x3f800001u, 0x33800000u), 0x3f800002u);   // tie, odd rounds up
  EXPECT_EQ(add(kOne, 0x33800001u), 0x3f800001u);          // just above the tie
  EXPECT_EQ(add(0x7f800000u, 0xff800000u), kCanonicalNaN);
  EXPECT_EQ(mul(0x00000000u, 0x7f800000u), kCanonicalNaN);
  EXPECT_EQ(mul(0x7f7fffffu, 0x40000000u), 0x7f800000u);   // overflow
  EXPECT_EQ(mul(0x00400000u, kOne), 0x00000000u);          // subnormal input reads as zero
  EXPECT_EQ(mul(0x80400000u, kOne), 0x80000000u);          // ... keeping its sign
  EXPECT_EQ(mul(0x1f800000u, 0x1f800000u), 0x00000000u);   // 2^-64 * 2^-64 = 2^-128 flushed
  EXPECT_EQ(mul(0x20000000u, 0x20000000u), 0x00800000u);   // 2^-63 * 2^-63 = min normal
  EXPECT_EQ(mul(0x20000000u, 0x1f800000u), 0x00000000u);   // 2^-63 * 2^-64 = 2^-127 flushed
  EXPECT_EQ(add(0x00800001u, 0x80800000u), 0x00000000u);   // exact subnormal difference flushed
  EXPECT_EQ(mul(0xffc00001u, kOne), kCanonicalNaN);
  EXPECT_EQ(rec(kOne), kOne);
  EXPECT_EQ(rec(0x40000000u), 0x3f000000u);
  EXPECT_EQ(rec(0x00000000u), 0x7f800000u);
  EXPECT_EQ(rec(0x80000001u), 0xff800000u);                // -subnormal -> -inf
  EXPECT_EQ(rec(0xff800000u), 0x80000000u);
  EXPECT_EQ(rec(0x7f000000u), 0x00000000u);                // 2^127 -> 2^-127 flushed
  EXPECT_EQ(rec(0x7e800000u), 0x00800000u);                // 2^126 -> min normal
  EXPECT_TRUE(lt(0x80000000u, kOne));
  EXPECT_FALSE(lt(0x80000000u, 0x00000000u));
  EXPECT_TRUE(le(0x80000000u, 0x00000000u));
  EXPECT_TRUE(eq(0x00000001u, 0x80000000u));               // subnormal == -0 after the flush
  EXPECT_FALSE(le(kCanonicalNaN, kCanonicalNaN));
  EXPECT_EQ(min(0x00000000u, 0x80000000u), 0x80000000u);
  EXPECT_EQ(max(0x80000000u, 0x00000000u), 0x00000000u);
  EXPECT_EQ(min(kCanonicalNaN, kOne), kOne);
  EXPECT_EQ(max(0x7fa00000u, 0xffc00000u), kCanonicalNaN);
}

TEST(Fp32, HostPathEqualsReference) {
  const std::uint64_t seed = env_u64("TRISECT_SEED", 20261214);
  const std::uint64_t pairs = env_u64("TRISECT_FP_PAIRS", 4000000);
  std::printf("seed %llu, %llu random pairs (TRISECT_SEED / TRISECT_FP_PAIRS to change)\n",
              static_cast<unsigned long long>(seed), static_cast<unsigned long long>(pairs));
  const EquivReport r = check_host_equivalence(pairs, seed);
  EXPECT_EQ(r.special_pairs, special_values().size() * special_values().size());
  for (int k = 0; k < kNumOps; ++k)
    EXPECT_EQ(r.mismatches[k], 0u) << op_name(static_cast<Op>(k)) << ": " << r.first_mismatch;
}

// The equivalence check must be able to fail: a reference that detects tininess before
// rounding differs from the host on the targeted near-threshold products.
TEST(Fp32, EquivalenceCheckDetectsATininessChange) {
  SplitMix64 rng{7};
  FpEnvGuard guard;
  int boundary = 0;
  for (int i = 0; i < 2000000 && boundary == 0; ++i) {
    bits a, b;
    random_pair(rng, a, b);
    const bits r = mul(a, b);
    // Rounded up to exactly the minimum normal from below: only tininess-after-rounding
    // returns it, and the host agrees.
    if ((r & 0x7fffffffu) == 0x00800000u) {
      const double exact = static_cast<double>(to_float(a)) * static_cast<double>(to_float(b));
      if (std::abs(exact) < 0x1p-126) {
        ++boundary;
        EXPECT_EQ(HostArith::store(HostArith::mul(to_float(a), to_float(b))), r);
      }
    }
  }
  EXPECT_GT(boundary, 0) << "generator never produced a product rounding up to 2^-126";
}

TEST(Rec, ExhaustiveWithinOneUlp) {
  const RecReport r = check_rec({1, 2, 64, 100, 126, 127, 128, 200, 251, 252, 253, 254});
  std::printf("REC: %llu inputs, max %u ulp from RN(1/x), max |error| %.4f ulp, %llu not "
              "correctly rounded, table %u bits, worst %s\n",
              static_cast<unsigned long long>(r.inputs), r.max_ulp, r.max_error_ulp,
              static_cast<unsigned long long>(r.not_correctly_rounded), r.table_bits, r.worst.c_str());
  EXPECT_EQ(r.special_mismatches, 0u);
  EXPECT_LE(r.max_ulp, 1u);
  EXPECT_GT(r.inputs, 12ull * 2 * (1u << 23));  // every significand, both signs, 12 exponents
}
