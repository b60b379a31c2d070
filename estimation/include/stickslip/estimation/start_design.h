// stickslip/estimation/start_design.h — seeded space-filling points in
// [0, 1)^d, for multi-start fits and global design searches.
//
//   Halton: point i (i = 1 .. n) has coordinate k = the radical inverse of i
//           in the k-th prime base (2, 3, 5, ...), shifted by a
//           Cranley–Patterson rotation u + s_k mod 1, one shift s_k per
//           dimension drawn from std::mt19937_64(seed): low-discrepancy, and
//           a different point set for each seed.
//   Latin hypercube: each dimension cut into n strata, one point per
//           stratum, strata permuted (Fisher–Yates) and jittered within the
//           stratum with draws from std::mt19937_64(seed).
// Uniform draws are the top 53 bits of one engine output times 2^-53 and
// permutation indices engine() mod (i + 1): bits, not <random>
// distributions, so the points are the same on every platform and standard
// library.
#ifndef STICKSLIP_ESTIMATION_START_DESIGN_H_
#define STICKSLIP_ESTIMATION_START_DESIGN_H_

#include <cstdint>
#include <vector>

namespace stickslip::estimation {

enum class StartDesign { kHalton, kLatinHypercube };
const char* StartDesignName(StartDesign design);  // "halton", "lhs"

// n points (n <= 0: none) of dimension d >= 0, every coordinate in [0, 1).
std::vector<std::vector<double>> HaltonPoints(int n, int d, std::uint64_t seed);
std::vector<std::vector<double>> LatinHypercubePoints(int n, int d, std::uint64_t seed);
std::vector<std::vector<double>> StartDesignPoints(StartDesign design, int n, int d,
                                                   std::uint64_t seed);

// The radical inverse of `index` in `base` >= 2: its base-b digits mirrored
// about the radix point (6 = 110_2 -> 0.011_2 = 0.375).
double RadicalInverse(unsigned long index, unsigned base);
// The k-th prime, k = 0, 1, 2, ... -> 2, 3, 5, ...
unsigned NthPrime(int k);

}  // namespace stickslip::estimation

#endif  // STICKSLIP_ESTIMATION_START_DESIGN_H_
