// Synthesised traces: reproducible noise, exact quantisation, the noise-free
// channels equal to the simulation.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/random.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/synthesize.h"
#include "sensor_readings.h"

namespace stickslip::identify {
namespace {

TEST(NormalGenerator, IsTheDocumentedBoxMullerOnMt19937_64) {
  // Recompute the first pair from the engine by hand: the numbers are fixed
  // by the standard's mt19937_64 and the formula in random.h, on every
  // platform.
  std::mt19937_64 e(123);
  const double u1 = (static_cast<double>(e() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = (static_cast<double>(e() >> 11) + 1.0) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  NormalGenerator g(123);
  EXPECT_EQ(g.Normal(), r * std::cos(6.283185307179586 * u2));
  EXPECT_EQ(g.Normal(), r * std::sin(6.283185307179586 * u2));
}

TEST(NormalGenerator, HasUnitVarianceAndZeroMean) {
  // n = 200000: the sd of the sample mean is 1/sqrt(n) = 2.2e-3 and of the
  // sample variance sqrt(2/n) = 3.2e-3; the bounds are > 4 sd.
  NormalGenerator g(7);
  double s = 0.0, s2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = g.Normal();
    s += z;
    s2 += z * z;
  }
  EXPECT_NEAR(s / n, 0.0, 1e-2);
  EXPECT_NEAR(s2 / n, 1.0, 1.5e-2);
}

TEST(SynthesisOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(SynthesisOptions{}.IsValid(&error)) << error;
}

TEST(FitOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(FitOptions{}.IsValid(&error)) << error;
}

Scenario Short(double t_a) {
  Scenario s;
  s.t_a = t_a;
  return s;
}

TEST(Synthesize, NoiseFreeTraceIsTheSimulationAtTheSampleTimes) {
  SynthesisOptions o;
  o.sample_rate = 200;
  o.voltage = true;
  const SynthesisResult r = Synthesize(Short(0.5), {}, o);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.trace.size(), 101u);  // t = 0, 0.005, ..., 0.5
  EXPECT_EQ(r.trace.t[100], 0.5);
  for (size_t i = 0; i < r.trace.size(); ++i) {
    EXPECT_EQ(r.trace.current[i], r.simulation.trajectory[i].c);
    EXPECT_EQ(r.trace.angle[i], r.simulation.trajectory[i].alpha);
    EXPECT_EQ(r.trace.voltage[i], r.simulation.trajectory[i].v);
  }
}

TEST(Synthesize, SameSeedSameTraceAndNoiseHasTheRequestedLevel) {
  SynthesisOptions o;
  o.sample_rate = 2000;
  o.sigma_current = 0.1;
  o.sigma_angle = 0.01;
  o.seed = 99;
  const SynthesisResult a = Synthesize(Short(1.0), {}, o);
  const SynthesisResult b = Synthesize(Short(1.0), {}, o);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ(a.trace.current, b.trace.current);
  EXPECT_EQ(a.trace.angle, b.trace.angle);
  // 2001 samples: the sample sd of the noise is within ~1.6% (1 sd) of the
  // truth; 6% is a margin of almost 4 sd.
  double sc = 0.0, sa = 0.0;
  const size_t n = a.trace.size();
  for (size_t i = 0; i < n; ++i) {
    sc += std::pow(a.trace.current[i] - a.simulation.trajectory[i].c, 2);
    sa += std::pow(a.trace.angle[i] - a.simulation.trajectory[i].alpha, 2);
  }
  EXPECT_NEAR(std::sqrt(sc / n), 0.1, 6e-3);
  EXPECT_NEAR(std::sqrt(sa / n), 0.01, 6e-4);
  o.seed = 100;
  const SynthesisResult c = Synthesize(Short(1.0), {}, o);
  EXPECT_NE(a.trace.current, c.trace.current);
}

TEST(Synthesize, ARoundingEncoderGivesWholeCountsWithinHalfACount) {
  SynthesisOptions o;
  o.sample_rate = 500;
  o.sensors.counts_per_rev = 1000;
  o.sensors.quantizer = Quantizer::kRound;
  const SynthesisResult r = Synthesize(Short(1.0), {}, o);
  ASSERT_TRUE(r.ok) << r.message;
  const double q = 2.0 * M_PI / 1000.0;
  for (size_t i = 0; i < r.trace.size(); ++i) {
    const double counts = r.trace.angle[i] / q;
    // A whole number of counts, up to the rounding of q * k (|k| < 1e5).
    EXPECT_NEAR(counts, std::round(counts), 1e-9);
    EXPECT_LE(std::fabs(r.trace.angle[i] - r.simulation.trajectory[i].alpha), 0.5 * q + 1e-12);
  }
}

TEST(Synthesize, TheDefaultEncoderIsTheFitsCounter) {
  // Unless told otherwise an encoder floors (a counter, reading <= the
  // angle), in synthesize as in the fit (sensors.h, SensorModel): whole counts
  // at most one count below the angle, and the fit's prediction of the
  // reading (SensedAngle: the mean over a count, alpha - q/2) centred on
  // them. A trace read with the other quantizer would be q/2 off on average.
  SynthesisOptions o;
  o.sample_rate = 500;
  o.sensors.counts_per_rev = 1000;
  Scenario s = Short(2.0);
  s.model.mu = 0.6;  // slipping 98% of the time: the angle sweeps across the counts
  const SynthesisResult r = Synthesize(s, {}, o);
  ASSERT_TRUE(r.ok) << r.message;
  SensorModel fit;
  fit.counts_per_rev = 1000;
  const double q = fit.quantum();
  double bias = 0.0;
  for (size_t i = 0; i < r.trace.size(); ++i) {
    const double alpha = r.simulation.trajectory[i].alpha;
    const double counts = r.trace.angle[i] / q;
    EXPECT_NEAR(counts, std::round(counts), 1e-9);
    EXPECT_LE(r.trace.angle[i], alpha + 1e-12);
    EXPECT_GE(r.trace.angle[i], alpha - q - 1e-12);
    bias += r.trace.angle[i] - internal::SensedAngle(fit, alpha);
  }
  // Uniform errors over a count have sd q / sqrt(12); over 1001 samples the
  // mean's sd is 0.009 q, so a tenth of a count is > 10 sd yet 1/5 of the
  // q/2 a mismatched quantizer gives.
  EXPECT_LT(std::fabs(bias / static_cast<double>(r.trace.size())), 0.1 * q);
}

TEST(Synthesize, ReadingsAreTheFitsSensorModel) {
  // Gain, offsets and encoder as the fit models them: a noise-free trace is
  // exactly SensedCurrent of the simulated current and the encoder's
  // RecordedAngle of the simulated angle.
  SynthesisOptions o;
  o.sample_rate = 200;
  // counts_per_rev, quantizer, current_gain, current_offset, angle_offset
  o.sensors = SensorModel{2048, Quantizer::kRound, 1.02, 0.03, 0.1};
  const SynthesisResult r = Synthesize(Short(1.0), {}, o);
  ASSERT_TRUE(r.ok) << r.message;
  for (size_t i = 0; i < r.trace.size(); ++i) {
    const Sample& x = r.simulation.trajectory[i];
    EXPECT_EQ(r.trace.current[i], internal::SensedCurrent(o.sensors, x.c));
    EXPECT_EQ(r.trace.angle[i], internal::RecordedAngle(o.sensors, x.alpha, 0.0));
  }
}

TEST(Synthesize, BadOptionsAreAResultNotACrash) {
  SynthesisOptions o;
  o.sample_rate = 0;
  const SynthesisResult r = Synthesize(Short(1.0), {}, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("sample_rate = 0"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace stickslip::identify
