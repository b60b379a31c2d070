// The native steppers' root location (guard_locator.h) on witnesses whose
// roots are known exactly: the crossing is reported at the end of a final
// bracket no wider than 4 eps max(|t|, 1) past the root, in the direction
// asked for, and the bracket closes in a few evaluations also where the
// witness at one end of the bracket is at rounding level.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "integrators/guard_locator.h"

namespace stickslip {
namespace {

using internal::GuardLocator;
using internal::kMaxWitnesses;

constexpr double kEps = std::numeric_limits<double>::epsilon();

// g(t) = (t - r) (1 + a (t - r)) in slot 0, falling through r for a step
// [t_lo, t_hi] that contains it; the other slots stay positive.
struct Falling {
  double r, a;
  void operator()(double t, double* g) const {
    const double d = t - r;
    g[0] = -d * (1.0 + a * d);
    for (int i = 1; i < kMaxWitnesses; ++i) g[i] = 1.0;
  }
};

TEST(GuardLocator, ReportsTheEndOfABracketOfAFewUlpPastTheRoot) {
  // Roots anywhere in the step, near its ends too (where the first secant
  // point lands within an ulp of an end), at t ~ 1 and t ~ 30, curved
  // either way.
  for (double t_lo : {0.25, 29.997}) {
    const double h = 2e-3;
    for (double frac : {1e-12, 1e-6, 0.013, 0.5, 0.77, 1.0 - 1e-6, 1.0 - 1e-12}) {
      for (double a : {-300.0, 0.0, 300.0}) {
        const Falling w{t_lo + frac * h, a};
        double g0[kMaxWitnesses], g1[kMaxWitnesses];
        w(t_lo, g0);
        w(t_lo + h, g1);
        GuardLocator locator;
        locator.Reset(g0);
        const int directions[1] = {-1};
        locator.SetWitnesses(1, directions);
        double t_root = 0.0;
        long evaluations = 0;
        const int found = locator.Check(t_lo, t_lo + h, g1, w, &t_root, &evaluations);
        ASSERT_EQ(found, 0) << frac << " " << a;
        // tol = 4 eps max(|t|, 1), plus an ulp of rounding in the root r.
        const double tol = 4.0 * kEps * std::max(std::fabs(t_lo + h), 1.0);
        EXPECT_GE(t_root, w.r - kEps * w.r) << frac << " " << a;
        EXPECT_LE(t_root, w.r + tol + kEps * w.r) << frac << " " << a;
        // Regula falsi converges superlinearly and a step of tol closes the
        // bracket at the end; bisection from ~1e-9 of the step down to tol
        // (what the iteration fell back to before) takes ~20.
        EXPECT_LE(evaluations, 12) << frac << " " << a;
      }
    }
  }
}

TEST(GuardLocator, IgnoresACrossingInTheOtherDirection) {
  const Falling w{1.0005, 0.0};
  double g0[kMaxWitnesses], g1[kMaxWitnesses];
  w(1.0, g0);
  w(1.001, g1);
  GuardLocator locator;
  locator.Reset(g0);
  const int rising[1] = {+1};
  locator.SetWitnesses(1, rising);
  double t_root = 0.0;
  long evaluations = 0;
  EXPECT_EQ(locator.Check(1.0, 1.001, g1, w, &t_root, &evaluations), -1);
  EXPECT_EQ(evaluations, 0);
}

}  // namespace
}  // namespace stickslip
