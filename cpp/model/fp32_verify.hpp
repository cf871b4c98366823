// Verification kernels shared by the C++ tests and `trisect bench fp`: host path against
// the integer reference, and the exhaustive reciprocal error measurement.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/fp32.hpp"

namespace trisect::fp {

// The special operand values whose full cross product is checked for every operation.
std::vector<bits> special_values();

// Deterministic generator (splitmix64) so every random test can be replayed from its seed.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
};

// Random operand pair from a mix of classes: uniform bit patterns, values near 1,
// products and differences near the underflow threshold, near-cancellation.
void random_pair(SplitMix64& rng, bits& a, bits& b);

enum class Op { kAdd, kSub, kMul, kLt, kLe, kEq, kMin, kMax };
inline constexpr int kNumOps = 8;
const char* op_name(Op op);

struct EquivReport {
  std::uint64_t special_pairs = 0;    // per operation
  std::uint64_t random_pairs = 0;     // per operation
  std::uint64_t mismatches[kNumOps] = {};
  std::string first_mismatch;         // hex operands and both results, empty if none
  std::uint64_t seed = 0;
};

// Compares fp::HostArith (inside an FpEnvGuard) with the integer reference, bit for bit after
// NaN canonicalization, on the special cross product and `random_pairs` random pairs.
// Splits the random part over `threads` threads (0 = hardware concurrency); the result does
// not depend on the thread count.
EquivReport check_host_equivalence(std::uint64_t random_pairs, std::uint64_t seed, unsigned threads = 0);

struct RecReport {
  std::uint64_t inputs = 0;            // significands x exponents checked
  std::uint64_t not_correctly_rounded = 0;
  std::uint32_t max_ulp = 0;           // max |rec(x) - RN(1/x)| in units in the last place
  double max_error_ulp = 0.0;          // max |rec(x) - 1/x| in ulps of the result (exact)
  std::uint64_t special_mismatches = 0;
  std::uint32_t table_bits = 0;        // 2^index_bits x (c0 + c1 + c2 field widths)
  std::string worst;                   // input with the largest error (hex)
};

// Exhaustive over all 2^23 significands for each biased exponent in `exponents`
// (both signs), plus the specials (zeros, subnormals, infinities, NaNs, flush boundary).
RecReport check_rec(const std::vector<int>& exponents);

// Correctly rounded (nearest-even) reciprocal with the datapath's flush rules; test oracle.
bits rec_correctly_rounded(bits a);

}  // namespace trisect::fp
