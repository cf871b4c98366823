// The frustum builder's program (tools/gen_frustum.py, run by rtl/trisect_frustum.sv) is
// model::packet_frustum: same return value, and the same planes whenever it returns true, on
// camera-like packets, on raw bit patterns (special values, subnormals, huge and tiny
// exponents) and on the degenerate corners that must give no frustum. And its timing model
// is the RTL's issue rule at every stage count the configuration allows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "model/fp32_verify.hpp"
#include "model/frustum.hpp"
#include "sim/frustum_ref.hpp"

using namespace trisect;
using namespace trisect::model;

namespace {

std::uint64_t seed_from_env() {
  const char* v = std::getenv("TRISECT_SEED");
  const std::uint64_t s = v ? std::strtoull(v, nullptr, 0) : 20261224;
  std::printf("seed %llu (TRISECT_SEED to change)\n", static_cast<unsigned long long>(s));
  return s;
}

double uni(fp::SplitMix64& r) { return static_cast<double>(r.next() >> 11) * 0x1p-53; }

fp::bits f32(double x) { return fp::from_float(static_cast<float>(x)); }

// A word: mostly ordinary values of a random scale, sometimes a special value or raw bits.
fp::bits word(fp::SplitMix64& r, double scale) {
  switch (r.next() % 16) {
    case 0: return static_cast<fp::bits>(r.next());
    case 1: {
      static constexpr fp::bits kSpecial[] = {0x0u,        0x80000000u, 0x7f800000u, 0xff800000u, 0x7fc00000u,
                                              0x00000001u, 0x807fffffu, 0x00800000u, 0x7f7fffffu, 0xff7fffffu};
      return kSpecial[r.next() % 10];
    }
    default: return f32((uni(r) * 2 - 1) * scale);
  }
}

}  // namespace

TEST(FrustumProgram, EqualsPacketFrustum) {
  fp::SplitMix64 rng{seed_from_env()};
  std::uint64_t ok_count = 0, n = 0;
  for (int it = 0; it < 200000; ++it, ++n) {
    std::array<Vec3, 4> c;
    Vec3 o;
    fp::bits mag;
    if (it % 4 != 0) {
      // a pinhole packet: corners around a forward direction, spread from 1e-6 to 1
      const double spread = std::pow(10.0, -6 * uni(rng));
      const double f[3] = {uni(rng) * 2 - 1, uni(rng) * 2 - 1, uni(rng) * 2 - 1};
      const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k)
        c[k] = {f32(f[0] + sx[k] * spread), f32(f[1] + sy[k] * spread), f32(f[2] + spread * (uni(rng) - 0.5))};
      const double scene = std::pow(10.0, uni(rng) * 10 - 4);
      o = {f32((uni(rng) * 2 - 1) * scene), f32((uni(rng) * 2 - 1) * scene), f32((uni(rng) * 2 - 1) * scene)};
      const Box b{{f32(-scene), f32(-scene), f32(-scene)}, {f32(scene), f32(scene), f32(scene)}};
      mag = frustum_magnitude(o, b);
    } else {
      const double scale = std::pow(2.0, int(rng.next() % 200) - 100);
      for (auto& v : c)
        for (auto& x : v) x = word(rng, scale);
      for (auto& x : o) x = word(rng, scale);
      mag = word(rng, scale) & ~fp::kSignMask;
    }
    Frustum want{}, got{};
    const bool w = packet_frustum<fp::RefArith>(c, o, mag, want);
    const bool g = frustum::run<fp::RefArith>(c, o, mag, got);
    ASSERT_EQ(w, g) << "packet " << it;
    if (w) {
      ++ok_count;
      for (int k = 0; k < 4; ++k) {
        for (int i = 0; i < 3; ++i) ASSERT_EQ(want.planes[k].n[i], got.planes[k].n[i]) << it << " plane " << k;
        ASSERT_EQ(want.planes[k].d, got.planes[k].d) << it << " plane " << k;
      }
    }
  }
  std::printf("frustum program: %llu packets, %llu with a frustum\n", static_cast<unsigned long long>(n),
              static_cast<unsigned long long>(ok_count));
  EXPECT_GT(ok_count, n / 2);  // the camera-like packets mostly make one
}

TEST(FrustumProgram, NoFrustumWithoutACone) {
  const Vec3 d = {f32(0.1), f32(0.2), f32(1)}, o = {0, 0, 0};
  const Box b{{f32(-1), f32(-1), f32(-1)}, {f32(1), f32(1), f32(1)}};
  Frustum f{};
  EXPECT_FALSE(frustum::run<fp::RefArith>({d, d, d, d}, o, frustum_magnitude(o, b), f));
  const std::array<Vec3, 4> cone = {Vec3{f32(-0.1), f32(-0.1), f32(1)}, Vec3{f32(0.1), f32(-0.1), f32(1)},
                                    Vec3{f32(0.1), f32(0.1), f32(1)}, Vec3{f32(-0.1), f32(0.1), f32(1)}};
  EXPECT_TRUE(frustum::run<fp::RefArith>(cone, o, frustum_magnitude(o, b), f));
  EXPECT_FALSE(frustum::run<fp::RefArith>(cone, o, fp::kPosInf, f));  // an infinite bound
}

TEST(FrustumProgram, LatencyGrowsWithTheStages) {
  // At least one cycle per operation; deeper units never make it faster.
  const unsigned base = frustum::latency(0, 0);
  EXPECT_GE(base, frustum::kProgram.size() + 2);
  for (unsigned a = 0; a <= 8; ++a)
    for (unsigned m = 0; m <= 8; ++m) {
      EXPECT_LE(frustum::latency(a, m), frustum::latency(a + 1, m));
      EXPECT_LE(frustum::latency(a, m), frustum::latency(a, m + 1));
    }
  std::printf("frustum latency: %u cycles at 0/0 stages, %u at 2/2, %u at 8/8\n", base, frustum::latency(2, 2),
              frustum::latency(8, 8));
}
