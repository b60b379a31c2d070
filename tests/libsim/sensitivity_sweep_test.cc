// Sweeps (stickslip/sweep.h) and sensitivity estimates (stickslip/sensitivity.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "stickslip/sensitivity.h"
#include "stickslip/sweep.h"

namespace stickslip {
namespace {

TEST(Sweep, RangeOfFig3Has351PointsEndingAtStop) {
  const std::vector<double> v = RangeValues(0.0, 3.5, 0.01);
  ASSERT_EQ(v.size(), 351u);
  EXPECT_EQ(v.front(), 0.0);
  EXPECT_NEAR(v.back(), 3.5, 1e-12);
  EXPECT_NEAR(v[57], 0.57, 1e-15);  // start + i * step: no accumulated drift
  EXPECT_TRUE(RangeValues(1.0, 0.0, 0.1).empty());
  EXPECT_TRUE(RangeValues(0.0, 1.0, 0.0).empty());
}

std::map<long, SweepPoint> RunAll(const std::vector<SweepAxis>& axes, int threads,
                                  std::vector<long> skip = {}) {
  Scenario base;
  base.t_a = 4.0;
  SweepOptions so;
  so.threads = threads;
  std::map<long, SweepPoint> out;
  std::string error;
  EXPECT_TRUE(RunSweep(base, {}, axes, so, skip,
                       [&](const SweepPoint& p) { out[p.index] = p; }, &error))
      << error;
  return out;
}

TEST(Sweep, ParallelResultsAreIdenticalToSerial) {
  const std::vector<SweepAxis> axes = {{"mu", {0.3, 0.6, 1.0, 1.5, 2.0, 2.5}}};
  const auto serial = RunAll(axes, 1);
  const auto parallel = RunAll(axes, 2);
  ASSERT_EQ(serial.size(), 6u);
  ASSERT_EQ(parallel.size(), 6u);
  for (const auto& [i, p] : serial) {
    EXPECT_EQ(p.stick_time, parallel.at(i).stick_time);  // bit for bit
    EXPECT_EQ(p.steps, parallel.at(i).steps);
  }
}

TEST(Sweep, SkippedPointsAreNotRun) {
  const std::vector<SweepAxis> axes = {{"mu", {0.5, 1.0, 1.5, 2.0}}};
  const auto out = RunAll(axes, 2, {1, 3});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out.count(0) && out.count(2));
}

TEST(Sweep, GridPointsEqualDirectSimulationsAtTheSameValues) {
  const std::vector<SweepAxis> axes = {{"mu", {1.0, 2.0}}, {"v1", {2.0, 3.0, 4.0}}};
  ASSERT_EQ(SweepSize(axes), 6);
  const auto out = RunAll(axes, 2);
  ASSERT_EQ(out.size(), 6u);
  for (const auto& [i, p] : out) {
    const std::vector<double> v = SweepValues(axes, i);
    EXPECT_EQ(v, p.values);
    Scenario s;
    s.t_a = 4.0;
    s.model.mu = v[0];
    s.voltage.v1 = v[1];
    EXPECT_EQ(Simulate(s, SimulatorOptions{}, RecordOptions::None()).stick_time, p.stick_time)
        << i;
  }
  EXPECT_EQ(out.at(4).values, (std::vector<double>{2.0, 3.0}));  // row-major
}

TEST(Sweep, CancellationStopsStartingPoints) {
  Scenario base;
  base.t_a = 2.0;
  std::atomic<bool> cancel{false};
  SweepOptions so;
  so.threads = 1;  // serial: exactly one point finishes before the flag is seen
  so.cancel = &cancel;
  int seen = 0;
  std::string error;
  const bool ok = RunSweep(base, {}, {{"mu", RangeValues(0.5, 2.0, 0.1)}}, so, {},
                           [&](const SweepPoint&) {
                             ++seen;
                             cancel = true;
                           },
                           &error);
  EXPECT_FALSE(ok);
  EXPECT_EQ(seen, 1);
  EXPECT_NE(error.find("cancelled"), std::string::npos);
}

TEST(Sweep, RejectsUnknownParametersAndEmptyAxes) {
  std::string error;
  auto ignore = [](const SweepPoint&) {};
  EXPECT_FALSE(RunSweep({}, {}, {{"muu", {1.0}}}, {}, {}, ignore, &error));
  EXPECT_NE(error.find("muu"), std::string::npos);
  EXPECT_FALSE(RunSweep({}, {}, {{"mu", {}}}, {}, {}, ignore, &error));
  EXPECT_NE(error.find("empty"), std::string::npos);
}

TEST(Sensitivity, ConvergedPointIsMarkedConverged) {
  Scenario s;
  s.model.mu = 2.0;  // converged: docs/accuracy.md, the Fig. 3 sweep
  SensitivityOptions o;
  o.estimate_lyapunov = false;
  const SensitivityEstimate e = EstimateSensitivity(s, {}, o);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_TRUE(e.converged);
  EXPECT_LT(e.stick_time_difference, 1e-6);
  EXPECT_GE(e.leading_episodes_agreeing, 100);
}

TEST(Sensitivity, NearTheOnsetTheStickTimeIsFlaggedAsUnconverged) {
  // Near the onset of stick (mu ~ 0.6) the 30 s stick time changes in its
  // second digit between rtol 1e-10 and 1e-12 (docs/accuracy.md) while the first
  // episodes still agree; the estimate must say so.
  Scenario s;
  s.model.mu = 0.6;
  const SensitivityEstimate e = EstimateSensitivity(s, {}, SensitivityOptions{});
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_FALSE(e.converged);
  EXPECT_GT(e.stick_time_difference, 1e-4);
  EXPECT_GE(e.leading_episodes_agreeing, 1);
  ASSERT_TRUE(e.lyapunov.ok) << e.lyapunov.message;
  // Exponential divergence of nearby trajectories.
  EXPECT_GT(e.lyapunov.exponent, 0.1);
}

TEST(Sensitivity, PureStickHasZeroLyapunovExponent) {
  // Above the upper threshold alpha stays frozen and omega = 0. A
  // displacement in alpha stays exactly as it is (nothing moves the angle),
  // one in omega dies within nanoseconds (the displaced run slips, stops and
  // sticks) and one in the current decays like exp(-(r/l) t) (0.6 ms): after
  // the first interval the displacement is the angle's, renormalised to
  // delta0 and found delta0 again, so every ln(growth) is 0 up to the
  // rounding of alpha + delta0 (2e-16 rad on 1e-7: ~2e-9 per interval).
  Scenario s;
  s.model.mu = 3.0;
  s.t_a = 5.0;
  const SensitivityEstimate e = EstimateSensitivity(s, {}, SensitivityOptions{});
  ASSERT_TRUE(e.ok) << e.message;
  ASSERT_TRUE(e.lyapunov.ok) << e.lyapunov.message;
  EXPECT_NEAR(e.lyapunov.exponent, 0.0, 1e-6);
  EXPECT_LT(e.lyapunov.std_error, 1e-6);
  EXPECT_TRUE(e.converged);
}

}  // namespace
}  // namespace stickslip
