// Voltage profiles (stickslip/voltage.h): values against their definitions.
#include "stickslip/voltage.h"

#include <gtest/gtest.h>

#include <cmath>

namespace stickslip {
namespace {

TEST(Voltage, SineIsThePapersEquation4) {
  const VoltageProfile v = VoltageProfile::Sine(4.0, 4.0, 30.0);
  for (double t : {0.0, 0.01, 0.3, 7.7})
    EXPECT_DOUBLE_EQ(v(t), 4.0 + 4.0 * std::sin(30.0 * t));
}

TEST(Voltage, FourierRecurrenceMatchesDirectSum) {
  const VoltageProfile v =
      VoltageProfile::Fourier(1.0, 7.0, {0.5, -0.25, 0.125}, {2.0, 0.0, -1.0});
  for (double t : {0.0, 0.123, 1.7, 29.9}) {
    double direct = 1.0;
    for (int k = 1; k <= 3; ++k) {
      direct += v.a[k - 1] * std::cos(k * 7.0 * t) + v.b[k - 1] * std::sin(k * 7.0 * t);
    }
    // The angle-addition recurrence loses a few ulps per harmonic.
    EXPECT_NEAR(v(t), direct, 1e-13);
    // Derivative against a central difference (truncation ~ h^2 v''' ~ 1e-8).
    const double h = 1e-5;
    EXPECT_NEAR(v.Derivative(t), (v(t + h) - v(t - h)) / (2 * h), 1e-5);
  }
}

TEST(Voltage, PiecewiseLinearInterpolatesAndHolds) {
  const VoltageProfile v = VoltageProfile::PiecewiseLinear({0.0, 1.0, 3.0}, {0.0, 2.0, -2.0});
  EXPECT_DOUBLE_EQ(v(-1.0), 0.0);  // held before the first knot
  EXPECT_DOUBLE_EQ(v(0.5), 1.0);
  EXPECT_DOUBLE_EQ(v(2.0), 0.0);
  EXPECT_DOUBLE_EQ(v(10.0), -2.0);  // held after the last knot
  EXPECT_DOUBLE_EQ(v.Derivative(0.5), 2.0);
  EXPECT_DOUBLE_EQ(v.Derivative(2.0), -2.0);
  const std::vector<double> kinks = v.Kinks(0.0, 5.0);
  ASSERT_EQ(kinks.size(), 2u);  // t = 0 is not inside (0, 5]
  EXPECT_EQ(kinks[0], 1.0);
  EXPECT_EQ(kinks[1], 3.0);
}

TEST(Voltage, PeriodicPiecewiseLinearRepeatsAndReportsEveryKink) {
  const VoltageProfile v =
      VoltageProfile::PiecewiseLinear({0.0, 0.25, 1.0}, {0.0, 1.0, 0.0}, true);
  EXPECT_NEAR(v(2.125), v(0.125), 1e-12);
  EXPECT_NEAR(v(0.125), 0.5, 1e-12);
  const std::vector<double> kinks = v.Kinks(0.0, 3.0);
  // Knots at 0.25 + k and 1 + k: 0.25, 1, 1.25, 2, 2.25, 3.
  ASSERT_EQ(kinks.size(), 6u);
  EXPECT_NEAR(kinks[0], 0.25, 1e-15);
  EXPECT_NEAR(kinks[5], 3.0, 1e-15);
}

TEST(Voltage, InvalidTablesAreRejectedNamingTheKnot) {
  std::string error;
  VoltageProfile v = VoltageProfile::PiecewiseLinear({0.0, 2.0, 1.0}, {0, 0, 0});
  EXPECT_FALSE(v.IsValid(&error));
  EXPECT_NE(error.find("times[2] = 1"), std::string::npos) << error;
  v = VoltageProfile::PiecewiseLinear({0.0, 1.0}, {0.0});
  EXPECT_FALSE(v.IsValid(&error));
  v = VoltageProfile::Sine(std::nan(""), 1.0, 1.0);
  EXPECT_FALSE(v.IsValid(&error));
  EXPECT_NE(error.find("v0"), std::string::npos) << error;
}

TEST(Voltage, NamedAccessDependsOnKind) {
  VoltageProfile v = VoltageProfile::Fourier(1.0, 7.0, {0.5}, {2.0});
  double x = 0.0;
  EXPECT_TRUE(v.Get("a1", &x));
  EXPECT_EQ(x, 0.5);
  EXPECT_TRUE(v.Set("b1", 3.0));
  EXPECT_EQ(v.b[0], 3.0);
  EXPECT_FALSE(v.Get("a2", &x));
  EXPECT_FALSE(v.Get("v1", &x));
  VoltageProfile c = VoltageProfile::Constant(6.0);
  EXPECT_TRUE(c.Get("v0", &x));
  EXPECT_FALSE(c.Get("omega_v", &x));
}

}  // namespace
}  // namespace stickslip
