// Trace validation and the data-only noise estimate.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "stickslip/identify/random.h"
#include "stickslip/identify/trace.h"

namespace stickslip::identify {
namespace {

Trace Small() {
  Trace t;
  t.t = {0.0, 0.1, 0.2};
  t.current = {1.0, 2.0, 3.0};
  return t;
}

TEST(Trace, ValidTraceIsAccepted) {
  std::string error;
  EXPECT_TRUE(Small().IsValid(&error)) << error;
}

TEST(Trace, RejectsNonIncreasingTimeNamingTheSample) {
  Trace t = Small();
  t.t[2] = 0.1;
  std::string error;
  ASSERT_FALSE(t.IsValid(&error));
  EXPECT_NE(error.find("t[2] = 0.1"), std::string::npos) << error;
  EXPECT_NE(error.find("strictly increasing"), std::string::npos) << error;
}

TEST(Trace, RejectsNonFiniteValues) {
  Trace t = Small();
  t.current[1] = std::nan("");
  std::string error;
  ASSERT_FALSE(t.IsValid(&error));
  EXPECT_NE(error.find("current[1]"), std::string::npos) << error;
}

TEST(Trace, RejectsSizeMismatchAndNoChannelNotANegativeStart) {
  std::string error;
  Trace a = Small();
  a.angle = {1.0};
  EXPECT_FALSE(a.IsValid(&error));
  EXPECT_NE(error.find("angle has 1 samples"), std::string::npos) << error;
  Trace b = Small();
  // A time column may start anywhere (a fit takes its first sample as
  // t = 0): a negative first time is valid.
  b.t[0] = -0.1;
  EXPECT_TRUE(b.IsValid(&error)) << error;
  Trace c = Small();
  c.current.clear();
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("neither"), std::string::npos) << error;
}

TEST(EstimateNoiseSigma, RecoversWhiteNoiseOnASmoothSignal) {
  // 20000 samples of sin(t) + 0.01 N(0, 1) at dt = 1e-3: the second
  // difference of the signal (~1e-6) is negligible against the noise; the
  // median estimator's relative sd is about 1.4 / sqrt(n) ~ 1%, so 5% is a
  // 5-sigma margin.
  NormalGenerator g(42);
  std::vector<double> y;
  for (int i = 0; i < 20000; ++i) y.push_back(std::sin(1e-3 * i) + 0.01 * g.Normal());
  EXPECT_NEAR(EstimateNoiseSigma(y), 0.01, 5e-4);
}

}  // namespace
}  // namespace stickslip::identify
