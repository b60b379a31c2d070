// Randomised QMC: the digitally shifted Sobol' points keep the net property
// (one point per elementary interval), the rotated Halton points are the
// radical inverses plus one shift, and on a smooth integrand with a known
// value the replicate error is far below plain Monte Carlo's at equal N.
#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "stickslip/estimation/start_design.h"
#include "stickslip/uq/qmc.h"
#include "stickslip/uq/random_stream.h"

namespace stickslip::uq {
namespace {

// The elementary interval index of u at 2^-bits resolution.
long Cell(double u, int bits) { return static_cast<long>(std::floor(std::ldexp(u, bits))); }

TEST(Sobol, FirstPowerOfTwoPointsAreStratifiedInEveryCoordinate) {
  const int m = 10, dims = 8;
  for (std::uint64_t replicate : {0u, 1u, 5u}) {
    const RandomizedQmc qmc(QmcSequence::kSobol, dims, 99, replicate);
    std::vector<std::set<long>> cells(dims);
    for (std::uint64_t i = 0; i < (1u << m); ++i) {
      const std::vector<double> u = qmc.Point(i);
      for (int k = 0; k < dims; ++k) cells[static_cast<size_t>(k)].insert(Cell(u[static_cast<size_t>(k)], m));
    }
    // A (t, m, s)-net has one point in each interval [j 2^-m, (j+1) 2^-m) of
    // every one-dimensional projection; a digital shift permutes the intervals.
    for (int k = 0; k < dims; ++k) EXPECT_EQ(cells[static_cast<size_t>(k)].size(), 1u << m) << k;
  }
}

TEST(Sobol, FirstTwoDimensionsAreAZeroMTwoNetAfterTheShift) {
  // Sobol's first two coordinates have t = 0: every box 2^-a x 2^-(m-a)
  // holds exactly one of the first 2^m points.
  const int m = 8;
  const RandomizedQmc qmc(QmcSequence::kSobol, 2, 3, 2);
  for (int a = 0; a <= m; ++a) {
    std::set<std::pair<long, long>> boxes;
    for (std::uint64_t i = 0; i < (1u << m); ++i) {
      const std::vector<double> u = qmc.Point(i);
      boxes.insert({Cell(u[0], a), Cell(u[1], m - a)});
    }
    EXPECT_EQ(boxes.size(), 1u << m) << "a = " << a;
  }
}

TEST(Halton, PointsAreRadicalInversesRotatedByOneShiftPerCoordinate) {
  const RandomizedQmc qmc(QmcSequence::kHalton, 3, 11, 4);
  const std::vector<double> origin = qmc.Point(0);  // the shift itself
  for (std::uint64_t i = 1; i < 50; ++i) {
    const std::vector<double> u = qmc.Point(i);
    for (int k = 0; k < 3; ++k) {
      double d = u[static_cast<size_t>(k)] - origin[static_cast<size_t>(k)];
      d -= std::floor(d);
      // Two roundings of numbers below 1 (and the clamp to the open interval).
      EXPECT_NEAR(d, estimation::RadicalInverse(i, estimation::NthPrime(k)), 1e-15);
    }
  }
}

TEST(RandomizedQmc, ReplicatesAreShiftedDifferently) {
  const RandomizedQmc a(QmcSequence::kSobol, 2, 5, 0), b(QmcSequence::kSobol, 2, 5, 1);
  EXPECT_NE(a.Point(3), b.Point(3));
  EXPECT_EQ(a.Point(3), RandomizedQmc(QmcSequence::kSobol, 2, 5, 0).Point(3));
  EXPECT_THROW(RandomizedQmc(QmcSequence::kSobol, MaxQmcDimension(QmcSequence::kSobol) + 1, 1, 0),
               std::invalid_argument);
}

// prod_k (pi/2) sin(pi u_k) over (0, 1)^3 integrates to exactly 1.
double SineProduct(const std::vector<double>& u) {
  double f = 1;
  for (double x : u) f *= 0.5 * M_PI * std::sin(M_PI * x);
  return f;
}

TEST(RandomizedQmc, ErrorOnASmoothIntegrandIsFarBelowMonteCarlo) {
  const int n = 1024, replicates = 32, dims = 3;
  for (QmcSequence seq : {QmcSequence::kSobol, QmcSequence::kHalton}) {
    SCOPED_TRACE(QmcSequenceName(seq));
    double qmc_sq = 0, mc_sq = 0, qmc_mean = 0;
    for (int r = 0; r < replicates; ++r) {
      const RandomizedQmc qmc(seq, dims, 17, static_cast<std::uint64_t>(r));
      CounterStream stream(17, static_cast<std::uint64_t>(r), 1);
      double q = 0, m = 0;
      for (int i = 0; i < n; ++i) {
        q += SineProduct(qmc.Point(static_cast<std::uint64_t>(i)));
        std::vector<double> u(dims);
        for (double& x : u) x = stream.NextUniform();
        m += SineProduct(u);
      }
      q /= n;
      m /= n;
      qmc_sq += (q - 1) * (q - 1);
      mc_sq += (m - 1) * (m - 1);
      qmc_mean += q / replicates;
    }
    const double qmc_rmse = std::sqrt(qmc_sq / replicates);
    const double mc_rmse = std::sqrt(mc_sq / replicates);
    // Monte Carlo: sd(f) / sqrt(n) = sqrt((pi^2/8)^3 - 1) / 32 = 0.029, met
    // within the chi-square spread of an RMS over 32 replicates (relative sd
    // 1/sqrt(64) = 12.5%; 35% is almost 3 of them).
    EXPECT_NEAR(mc_rmse, 0.0293, 0.35 * 0.0293);
    // Randomised QMC converges like (log n)^s / n on a smooth integrand:
    // more than 10x better at n = 1024 (measured: Sobol 213x, Halton 17x).
    EXPECT_LT(qmc_rmse, mc_rmse / 10);
    // Unbiased: the replicate mean is within 4 of its standard errors of 1.
    EXPECT_NEAR(qmc_mean, 1.0, 4 * qmc_rmse / std::sqrt(replicates));
  }
}

}  // namespace
}  // namespace stickslip::uq
