// Profile families and supply-budget measurements against closed forms.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "stickslip/optimize/budget.h"
#include "stickslip/optimize/profile_family.h"

namespace stickslip::optimize {
namespace {

TEST(ProfileFamily, DefaultsAreValidForEveryKind) {
  for (FamilyKind k : {FamilyKind::kSine, FamilyKind::kFourier, FamilyKind::kPiecewiseLinear}) {
    const ProfileFamily f = ProfileFamily::Default(k, 8.0);
    std::string error;
    EXPECT_TRUE(f.IsValid(&error)) << FamilyKindName(k) << ": " << error;
    EXPECT_EQ(f.Names().size(), f.size());
  }
}

TEST(ProfileFamily, SineParametersMapToTheSimulatorsSine) {
  const ProfileFamily f = ProfileFamily::Default(FamilyKind::kSine, 8.0);
  const VoltageProfile v = f.ToProfile({4.0, 4.0, 30.0});
  EXPECT_EQ(v.kind, VoltageKind::kSine);
  EXPECT_EQ(v.v0, 4.0);
  EXPECT_EQ(v.v1, 4.0);
  EXPECT_EQ(v.omega_v, 30.0);
  std::vector<double> p;
  ASSERT_TRUE(f.ParametersOf(v, &p));
  EXPECT_EQ(p, (std::vector<double>{4.0, 4.0, 30.0}));
}

TEST(ProfileFamily, FourierRepresentsTheSineAsFirstSineHarmonic) {
  const ProfileFamily f = ProfileFamily::Default(FamilyKind::kFourier, 8.0, 3);
  std::vector<double> p;
  ASSERT_TRUE(f.ParametersOf(VoltageProfile::Sine(4.0, 4.0, 30.0), &p));
  const VoltageProfile v = f.ToProfile(p);
  for (double t : {0.0, 0.013, 0.1, 1.7})
    EXPECT_NEAR(v(t), 4.0 + 4.0 * std::sin(30.0 * t), 1e-12) << t;
}

TEST(ProfileFamily, PiecewiseLinearIsPeriodicThroughItsKnots) {
  ProfileFamily f = ProfileFamily::Default(FamilyKind::kPiecewiseLinear, 8.0, 4);
  const VoltageProfile v = f.ToProfile({0.4, 0.0, 8.0, 8.0, 2.0});
  ASSERT_TRUE(v.periodic);
  std::string error;
  ASSERT_TRUE(v.IsValid(&error)) << error;
  EXPECT_NEAR(v(0.1), 8.0, 1e-12);
  EXPECT_NEAR(v(0.35), 1.0, 1e-12);        // halfway from knot3 = 2 back to knot0 = 0
  EXPECT_NEAR(v(0.4 + 0.05), 4.0, 1e-12);  // next period
}

TEST(ProfileFamily, LowerAboveUpperNamesTheParameter) {
  ProfileFamily f = ProfileFamily::Default(FamilyKind::kSine, 8.0);
  f.lower[2] = 50.0;
  f.upper[2] = 40.0;
  std::string error;
  EXPECT_FALSE(f.IsValid(&error));
  EXPECT_NE(error.find("omega_v"), std::string::npos) << error;
  EXPECT_NE(error.find("lower bound 50 > upper bound 40"), std::string::npos) << error;
}

// (1/T) int_0^T (v0 + v1 sin wt)^2 dt in closed form.
double SineMeanSquare(double v0, double v1, double w, double T) {
  return v0 * v0 + 0.5 * v1 * v1 + 2.0 * v0 * v1 * (1.0 - std::cos(w * T)) / (w * T) -
         v1 * v1 * std::sin(2.0 * w * T) / (4.0 * w * T);
}

TEST(MeasureVoltage, PaperSineOverThirtySecondsMatchesClosedForm) {
  const VoltageMeasures m = MeasureVoltage(VoltageProfile::Sine(4.0, 4.0, 30.0), 30.0);
  // 5-point Gauss-Legendre on 1/16 period panels is exact to rounding
  // (error ~ (h w)^10 / 10! ~ 1e-15); golden section to 1e-13 s moves the
  // peak by ~ v1 w^2 dt^2 / 2, far below 1e-12 V.
  EXPECT_NEAR(m.rms, std::sqrt(SineMeanSquare(4.0, 4.0, 30.0, 30.0)), 1e-12);
  EXPECT_NEAR(m.peak, 8.0, 1e-12);
  // The nominal sqrt(16 + 8) = 4.899 V holds over whole periods only: 30 s is
  // 143.24 periods of 30 rad/s, and the partial one lifts the RMS to 4.9023 V.
  EXPECT_NEAR(m.rms, 4.9023068601672, 1e-12);
  EXPECT_GT(m.rms, std::sqrt(24.0));
}

TEST(MeasureVoltage, ShortHorizonPeakIsTheLargestValueReached) {
  // Over [0, 0.02] s, 4 + 4 sin(30 t) only rises: the peak is at t = 0.02.
  const VoltageMeasures m = MeasureVoltage(VoltageProfile::Sine(4.0, 4.0, 30.0), 0.02);
  EXPECT_NEAR(m.peak, 4.0 + 4.0 * std::sin(0.6), 1e-12);
}

TEST(MeasureVoltage, TriangleWaveIsExact) {
  ProfileFamily f = ProfileFamily::Default(FamilyKind::kPiecewiseLinear, 8.0, 2);
  // 0 -> 8 -> 0 every 0.5 s over 10 whole periods: RMS = 8 / sqrt(3).
  const VoltageMeasures m = MeasureVoltage(f.ToProfile({0.5, 0.0, 8.0}), 5.0);
  EXPECT_NEAR(m.peak, 8.0, 1e-15);
  EXPECT_NEAR(m.rms, 8.0 / std::sqrt(3.0), 1e-12);
}

TEST(MeasureVoltage, FourierPeakBetweenGridPoints) {
  // v = 1 + cos(t) + cos(2 t)/4: max at t = 0 is 2.25 (v' = -sin t - sin 2t/2).
  const VoltageProfile v = VoltageProfile::Fourier(1.0, 1.0, {1.0, 0.25}, {0.0, 0.0});
  EXPECT_NEAR(MeasureVoltage(v, 20.0).peak, 2.25, 1e-12);
}

TEST(CheckBudget, ReportsTheLargestRelativeExcess) {
  SupplyBudget b;
  b.v_peak = 8.0;
  b.v_rms = 4.0;
  ConstraintValues c;
  c.peak = 8.0;
  c.rms = 5.0;
  CheckBudget(b, &c);
  EXPECT_FALSE(c.feasible);
  EXPECT_NEAR(c.violation, 0.25, 1e-15);
  c.rms = 4.0;
  CheckBudget(b, &c);
  EXPECT_TRUE(c.feasible);
}

TEST(CheckBudget, PowerLimitNeedsAMeasuredPower) {
  SupplyBudget b;
  b.p_mean = 10.0;
  ConstraintValues c;  // power NaN
  CheckBudget(b, &c);
  EXPECT_FALSE(c.feasible);
}

}  // namespace
}  // namespace stickslip::optimize
