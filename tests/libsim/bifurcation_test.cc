// Stroboscopic samples and Lyapunov exponents of a sweep: sampling leaves
// the stick times bit for bit as they are, the samples sit at t_skip + k T,
// and in a regular band of the paper's curve (mu = 0.75) the Poincare map
// has a fixed point and a non-positive exponent while in a chaotic band
// (mu = 1.1, inside the paper's 0.96-1.18) the samples never repeat and the
// exponent is clearly positive: two independent indicators that agree.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "stickslip/sweep.h"

namespace stickslip {
namespace {

std::map<long, SweepPoint> Sweep(const Scenario& base, const SweepOptions& options,
                                 const std::vector<double>& mu) {
  std::map<long, SweepPoint> out;
  std::string error;
  EXPECT_TRUE(RunSweep(base, SimulatorOptions{}, {{"mu", mu}}, options, {},
                       [&](const SweepPoint& p) { out[p.index] = p; }, &error))
      << error;
  return out;
}

TEST(Poincare, SamplingLeavesTheStickTimesAloneAndSitsAtTheStrobeTimes) {
  Scenario base;
  base.t_a = 4;
  SweepOptions plain;
  plain.threads = 2;
  SweepOptions strobed = plain;
  strobed.poincare.enabled = true;
  strobed.poincare.t_skip = 1.0;
  const auto a = Sweep(base, plain, {0.8, 1.3}), b = Sweep(base, strobed, {0.8, 1.3});
  const double period = 2 * M_PI / 30;
  EXPECT_EQ(StrobePeriod(base, strobed.poincare), period);
  for (const auto& [i, p] : b) {
    EXPECT_EQ(p.stick_time, a.at(i).stick_time);  // recording changes no step
    EXPECT_EQ(p.steps, a.at(i).steps);
    // t_skip + k T <= 4 for k = 0 .. floor(3 / T) = 14.
    ASSERT_EQ(p.strobe.size(), 15u);
    for (size_t k = 0; k < p.strobe.size(); ++k) {
      EXPECT_NEAR(p.strobe[k].t, 1.0 + k * period, 1e-14);
      EXPECT_GE(p.strobe[k].alpha_mod, 0.0);
      EXPECT_LT(p.strobe[k].alpha_mod, 2 * M_PI);
    }
  }
}

TEST(Poincare, RegularAndChaoticBandsOfThePapersCurve) {
  Scenario base;  // the paper's set-up, t_a = 30 s
  SweepOptions o;
  o.threads = 2;
  o.poincare.enabled = true;
  o.poincare.t_skip = 10;
  o.lyapunov = true;
  const auto p = Sweep(base, o, {0.75, 1.1});
  const SweepPoint& regular = p.at(0);
  const SweepPoint& chaotic = p.at(1);
  ASSERT_TRUE(regular.ok && chaotic.ok);
  ASSERT_GT(regular.strobe.size(), 90u);  // (30 - 10) / (2 pi / 30) = 95 periods
  // A fixed point of the Poincare map after the transient: omega repeats to
  // the integration accuracy (rtol 1e-10 on ~10 rad/s, 1e-8 leaves room).
  for (size_t k = 40; k < regular.strobe.size(); ++k) {
    EXPECT_NEAR(regular.strobe[k].omega, regular.strobe[k - 1].omega, 1e-8) << k;
  }
  // The chaotic point: no period up to 8 fits the last 40 samples to 1e-3 rad/s.
  for (size_t period = 1; period <= 8; ++period) {
    double worst = 0;
    for (size_t k = chaotic.strobe.size() - 40; k < chaotic.strobe.size(); ++k) {
      worst = std::fmax(worst, std::fabs(chaotic.strobe[k].omega - chaotic.strobe[k - period].omega));
    }
    EXPECT_GT(worst, 1e-3) << "period " << period;
  }
  ASSERT_TRUE(regular.lyapunov_estimated && chaotic.lyapunov_estimated);
  // A stable periodic orbit contracts (lambda <= 0 up to the fit's noise of
  // ~0.05 1/s); the chaotic band separates at > 0.5 1/s (measured 2.5).
  EXPECT_LT(regular.lyapunov_exponent, 0.05);
  EXPECT_GT(chaotic.lyapunov_exponent, 0.5);
}

TEST(Poincare, InvalidOptionsAndAVoltageWithoutPeriod) {
  PoincareOptions o;
  o.enabled = true;
  o.t_skip = -1;
  std::string e;
  EXPECT_FALSE(o.IsValid(&e));
  EXPECT_EQ(e, "poincare.t_skip = -1: must be >= 0 [s]");
  Scenario constant;
  constant.voltage = VoltageProfile::Constant(4);
  EXPECT_EQ(StrobePeriod(constant, PoincareOptions{}), 0.0);
  PoincareOptions given;
  given.period = 0.5;
  EXPECT_EQ(StrobePeriod(constant, given), 0.5);
}

}  // namespace
}  // namespace stickslip
