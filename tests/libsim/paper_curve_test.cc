// The paper's Fig. 3 regime boundaries (docs/checks.md, check 6).
#include <gtest/gtest.h>

#include "stickslip/hybrid_simulator.h"
#include "stickslip/sensitivity.h"

namespace stickslip {
namespace {

Scenario Paper(double mu) {
  Scenario s;
  s.model.mu = mu;
  return s;
}

double StickTime(double mu, Centripetal form = Centripetal::kQuadratic) {
  Scenario s = Paper(mu);
  s.model.centripetal = form;
  const SimulationResult r = Simulate(s);
  EXPECT_TRUE(r.ok) << r.message;
  return r.stick_time;
}

TEST(PaperCurve, NoStickBelowTheOnsetBetween05And06) {
  // With the quadratic centripetal term the onset lies between 0.5 and 0.6
  // (docs/model.md; paper: 0.57). Below it the motor never stops: exactly zero.
  EXPECT_EQ(StickTime(0.3), 0.0);
  EXPECT_EQ(StickTime(0.5), 0.0);
  // At 0.6 stick exists; the value itself is tolerance-sensitive (about
  // 0.66 s, +-0.05 between tolerances), so only its existence is asserted.
  EXPECT_GT(StickTime(0.6), 0.1);
}

TEST(PaperCurve, PrintedCentripetalTermMovesTheOnsetAbove07) {
  EXPECT_EQ(StickTime(0.6, Centripetal::kAsPrinted), 0.0);
  EXPECT_EQ(StickTime(0.7, Centripetal::kAsPrinted), 0.0);
  EXPECT_GT(StickTime(0.7), 1.0);  // while the physical model sticks there
}

TEST(PaperCurve, OnlyStickAboveTheUpperThreshold) {
  // mu_upper = 2.831 in closed form (closed_form_test.cc); the paper's 2.84.
  EXPECT_EQ(StickTime(2.85), 30.0);
  EXPECT_EQ(StickTime(3.5), 30.0);
  EXPECT_LT(StickTime(2.8), 30.0);
}

TEST(PaperCurve, MoreFrictionCanGiveLessStickTime) {
  // Pairs (lower mu, higher mu) where the stick time drops by more than a
  // second, at points whose stick time is converged (default vs rtol/100
  // agree to 1e-6 s), so the drop is physics, not integration error.
  const std::pair<double, double> pairs[] = {{0.70, 0.90}, {1.25, 1.55}};
  SensitivityOptions sens;
  sens.estimate_lyapunov = false;
  for (const auto& [lo, hi] : pairs) {
    const SensitivityEstimate a = EstimateSensitivity(Paper(lo), {}, sens);
    const SensitivityEstimate b = EstimateSensitivity(Paper(hi), {}, sens);
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_TRUE(a.converged) << lo << ": " << a.stick_time_difference;
    EXPECT_TRUE(b.converged) << hi << ": " << b.stick_time_difference;
    EXPECT_GT(a.stick_time, b.stick_time + 1.0) << lo << " vs " << hi;
  }
}

}  // namespace
}  // namespace stickslip
