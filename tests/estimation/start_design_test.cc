// Start designs: the Halton sequence against hand-computed radical inverses,
// the Cranley–Patterson rotation as a pure shift mod 1, and the Latin
// hypercube's one-point-per-stratum property.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "stickslip/estimation/start_design.h"

namespace stickslip::estimation {
namespace {

TEST(StartDesign, RadicalInverseMirrorsDigits) {
  // Base 2: 1 = 1_2 -> 0.1_2, 2 = 10_2 -> 0.01_2, 3 -> 0.11_2, 6 = 110_2 -> 0.011_2.
  // Sums of powers of 2: exact in binary floating point.
  EXPECT_EQ(RadicalInverse(1, 2), 0.5);
  EXPECT_EQ(RadicalInverse(2, 2), 0.25);
  EXPECT_EQ(RadicalInverse(3, 2), 0.75);
  EXPECT_EQ(RadicalInverse(6, 2), 0.375);
  EXPECT_EQ(RadicalInverse(0, 7), 0.0);
  // Base 3: 5 = 12_3 -> 0.21_3 = 2/3 + 1/9 = 7/9; two roundings of ~1e-16.
  EXPECT_NEAR(RadicalInverse(5, 3), 7.0 / 9.0, 1e-15);
  // Base 5: 7 = 12_5 -> 0.21_5 = 2/5 + 1/25 = 11/25.
  EXPECT_NEAR(RadicalInverse(7, 5), 11.0 / 25.0, 1e-15);
}

TEST(StartDesign, NthPrime) {
  const unsigned primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29};
  for (int k = 0; k < 10; ++k) EXPECT_EQ(NthPrime(k), primes[k]) << k;
  EXPECT_EQ(NthPrime(167), 997u);  // the 168th prime, the last below 1000
}

TEST(StartDesign, HaltonIsARotatedHaltonSequence) {
  const int n = 40, d = 4;
  const auto a = HaltonPoints(n, d, 11);
  const auto b = HaltonPoints(n, d, 12);
  ASSERT_EQ(a.size(), static_cast<size_t>(n));
  bool differs = false;
  for (int k = 0; k < d; ++k) {
    for (int i = 0; i < n; ++i) {
      const double u = a[static_cast<size_t>(i)][static_cast<size_t>(k)];
      EXPECT_GE(u, 0.0);
      EXPECT_LT(u, 1.0);
      differs = differs || u != b[static_cast<size_t>(i)][static_cast<size_t>(k)];
      // The rotation is one shift per dimension: point i minus point 0 is,
      // mod 1, the unrotated difference. Each coordinate carries one
      // rounding of the shift addition and one of the floor: 1e-15 covers
      // both with margin.
      double got = u - a[0][static_cast<size_t>(k)];
      double want = RadicalInverse(static_cast<unsigned long>(i + 1), NthPrime(k)) -
                    RadicalInverse(1, NthPrime(k));
      got -= std::floor(got);
      want -= std::floor(want);
      const double diff = std::fabs(got - want);
      EXPECT_LT(std::min(diff, 1.0 - diff), 1e-15) << "i " << i << " k " << k;
    }
  }
  EXPECT_TRUE(differs) << "two seeds gave the same rotation";
  EXPECT_EQ(HaltonPoints(n, d, 11), a) << "same seed, same points";
  EXPECT_EQ(StartDesignPoints(StartDesign::kHalton, n, d, 11), a);
}

TEST(StartDesign, LatinHypercubeHasOnePointPerStratum) {
  const int n = 25, d = 3;
  const auto pts = LatinHypercubePoints(n, d, 5);
  ASSERT_EQ(pts.size(), static_cast<size_t>(n));
  for (int k = 0; k < d; ++k) {
    std::vector<int> strata;
    for (const auto& p : pts) strata.push_back(static_cast<int>(std::floor(p[static_cast<size_t>(k)] * n)));
    std::sort(strata.begin(), strata.end());
    for (int i = 0; i < n; ++i) EXPECT_EQ(strata[static_cast<size_t>(i)], i) << "dimension " << k;
  }
  EXPECT_EQ(StartDesignPoints(StartDesign::kLatinHypercube, n, d, 5), pts);
}

TEST(StartDesign, EmptyDesigns) {
  EXPECT_TRUE(HaltonPoints(0, 3, 1).empty());
  EXPECT_TRUE(LatinHypercubePoints(-2, 3, 1).empty());
  const auto zero_d = HaltonPoints(3, 0, 1);
  ASSERT_EQ(zero_d.size(), 3u);
  EXPECT_TRUE(zero_d[0].empty());
}

}  // namespace
}  // namespace stickslip::estimation
