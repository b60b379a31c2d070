// Random friction fields of an ensemble (stickslip/uq/random_field.h): the
// breakpoints are a Poisson process (count with the Poisson mean and
// variance, positions uniform), the values have their distribution's
// moments, a rate of 0 is the constant-mu ensemble bit for bit, the field is
// a pure function of (seed, index) for any thread count, and bad fields are
// rejected.
#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "run_all.h"
#include "stickslip/uq/ensemble.h"
#include "stickslip/uq/random_field.h"

namespace stickslip::uq {
namespace {

// The paper's rig (d = 0.01 m) with a field of `rate` [1/m], mu uniform on
// [0.5, 1.5] per segment.
EnsembleProblem FieldProblem(double rate, long n) {
  EnsembleProblem p;
  p.base.t_a = 1.0;
  p.design.samples = n;
  p.design.seed = 7;
  p.friction_field.active = true;
  p.friction_field.rate = rate;
  p.friction_field.mu = Distribution::Uniform(0.5, 1.5);
  return p;
}

using testing::RunAll;

// With rate 0 each sample has one segment: its run is the constant-mu run
// with mu (and mu_static) the drawn value, bit for bit (a field without
// breakpoints adds no witness), and a random scalar beside the field draws
// the same values as without it (the field has streams of its own).
TEST(RandomField, RateZeroIsTheConstantMuEnsembleBitForBit) {
  EnsembleProblem p = FieldProblem(0.0, 12);
  p.base.t_a = 3.0;
  p.parameters = {{"v1", Distribution::Uniform(3.5, 4.5)}};
  ASSERT_TRUE(p.IsValid(nullptr));
  EnsembleProblem plain = p;
  plain.friction_field.active = false;
  HybridSimulator sim;
  for (long k = 0; k < p.design.samples; ++k) {
    std::vector<double> values, plain_values;
    const Scenario s = SampleScenario(p, k, &values);
    Scenario constant = SampleScenario(plain, k, &plain_values);
    ASSERT_EQ(values.size(), 3u);  // v1, breakpoints, mu_mean
    EXPECT_EQ(values[0], plain_values[0]);
    EXPECT_EQ(values[1], 0.0);
    ASSERT_EQ(s.model.friction_field.segments(), 1);
    EXPECT_EQ(values[2], s.model.friction_field.mu[0]);
    constant.model.mu = s.model.friction_field.mu[0];
    constant.model.mu_static = s.model.friction_field.mu[0];
    const SampleRecord r = RunSample(p, k, sim);
    const SimulationResult c = sim.Run(constant, p.solver, RecordOptions::None());
    ASSERT_TRUE(r.ok && c.ok) << r.message << c.message;
    EXPECT_EQ(r.stick_time, c.stick_time) << k;
    ASSERT_EQ(r.episode_list.size(), c.stick_episodes.size()) << k;
    for (size_t i = 0; i < c.stick_episodes.size(); ++i) {
      EXPECT_EQ(r.episode_list[i].start, c.stick_episodes[i].start);
      EXPECT_EQ(r.episode_list[i].end, c.stick_episodes[i].end);
    }
    EXPECT_EQ(r.reversals, static_cast<int>(c.reversal_times.size()));
    EXPECT_EQ(r.steps, c.stats.steps);
  }
}

// 4000 fields at rate 250/m on the 0.02 m rail: lambda = 5 breakpoints. The
// count's sample mean has SE sqrt(5 / 4000) = 0.035 and its sample variance
// SE sqrt((mu4 - sigma^4) / n) = sqrt((lambda (1 + 3 lambda) - lambda^2) /
// 4000) = 0.117; the positions, uniform on (-d, d) given the count, have
// mean 0 with SE (0.02 / sqrt 12) / sqrt(20000) = 4.1e-5 m. Tolerances are
// 4 SE (a correct sampler fails one with probability 6e-5; the seed is fixed).
TEST(RandomField, BreakpointsAreAPoissonProcess) {
  const EnsembleProblem p = FieldProblem(250.0, 4000);
  ASSERT_TRUE(p.IsValid(nullptr));
  const double d = p.base.model.d, lambda = 250.0 * 2.0 * d;
  double sum = 0.0, sum2 = 0.0, xsum = 0.0, xcount = 0.0;
  for (long k = 0; k < p.design.samples; ++k) {
    std::vector<double> values;
    const FrictionField f = SampleScenario(p, k, &values).model.friction_field;
    std::string why;
    ASSERT_TRUE(f.IsValid(d, &why)) << why;  // increasing, inside (-d, d)
    const double n = static_cast<double>(f.x.size());
    EXPECT_EQ(values[0], n);
    sum += n;
    sum2 += n * n;
    for (double x : f.x) xsum += x;
    xcount += n;
  }
  const double N = static_cast<double>(p.design.samples);
  const double mean = sum / N, var = (sum2 - N * mean * mean) / (N - 1.0);
  EXPECT_NEAR(mean, lambda, 4.0 * std::sqrt(lambda / N));
  EXPECT_NEAR(var, lambda, 4.0 * std::sqrt((lambda * (1 + 3 * lambda) - lambda * lambda) / N));
  EXPECT_NEAR(xsum / xcount, 0.0, 4.0 * (2.0 * d / std::sqrt(12.0)) / std::sqrt(xcount));
}

// Segment values: mu uniform on [0.5, 1.5] (mean 1, variance 1/12) and
// mu_static gamma(mean 2, cv 0.25) (variance 0.25). Over ~20000 segments the
// SE of the mean is sd / sqrt(n), of the variance sqrt((mu4 - sigma^4) / n)
// with mu4 = 1/80 (uniform of width 1) and, for the gamma (shape k = 16,
// scale 0.125), mu4 = 3 k (k + 2) scale^4; tolerances 4 SE. The two are
// drawn independently: their sample correlation is within 4 / sqrt(n).
TEST(RandomField, ValuesHaveTheirDistributionsMoments) {
  EnsembleProblem p = FieldProblem(200.0, 5000);
  p.friction_field.has_mu_static = true;
  p.friction_field.mu_static = Distribution::Gamma(2.0, 0.25);
  ASSERT_TRUE(p.IsValid(nullptr));
  std::vector<double> mu, ms;
  for (long k = 0; k < p.design.samples; ++k) {
    std::vector<double> values;
    const FrictionField f = SampleScenario(p, k, &values).model.friction_field;
    ASSERT_EQ(f.mu_static.size(), f.mu.size());
    mu.insert(mu.end(), f.mu.begin(), f.mu.end());
    ms.insert(ms.end(), f.mu_static.begin(), f.mu_static.end());
  }
  const double n = static_cast<double>(mu.size());
  auto moments = [n](const std::vector<double>& v, double* m, double* var) {
    double s = 0.0, s2 = 0.0;
    for (double x : v) s += x;
    *m = s / n;
    for (double x : v) s2 += (x - *m) * (x - *m);
    *var = s2 / (n - 1.0);
  };
  double m1, v1, m2, v2;
  moments(mu, &m1, &v1);
  moments(ms, &m2, &v2);
  EXPECT_NEAR(m1, 1.0, 4.0 * std::sqrt(1.0 / 12.0 / n));
  EXPECT_NEAR(v1, 1.0 / 12.0, 4.0 * std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / n));
  const double k = 16.0, scale = 0.125, g4 = 3.0 * k * (k + 2.0) * std::pow(scale, 4);
  EXPECT_NEAR(m2, 2.0, 4.0 * std::sqrt(0.25 / n));
  EXPECT_NEAR(v2, 0.25, 4.0 * std::sqrt((g4 - 0.25 * 0.25) / n));
  double cov = 0.0;
  for (size_t i = 0; i < mu.size(); ++i) cov += (mu[i] - m1) * (ms[i] - m2);
  EXPECT_NEAR(cov / (n - 1.0) / std::sqrt(v1 * v2), 0.0, 4.0 / std::sqrt(n));
}

// Sample k gets the same field, and so the same record, on 1 and 2 threads;
// the breakpoints sit in the span asked for.
TEST(RandomField, SameFieldAndRecordForAnyThreadCount) {
  EnsembleProblem p = FieldProblem(300.0, 24);
  p.friction_field.from = -0.004;
  p.friction_field.to = 0.006;
  ASSERT_TRUE(p.IsValid(nullptr));
  for (long k = 0; k < p.design.samples; ++k) {
    std::vector<double> values;
    for (double x : SampleScenario(p, k, &values).model.friction_field.x) {
      EXPECT_GT(x, -0.004);
      EXPECT_LT(x, 0.006);
    }
  }
  const auto one = RunAll(p, 1), two = RunAll(p, 2);
  ASSERT_EQ(one.size(), 24u);
  ASSERT_EQ(two.size(), 24u);
  for (const auto& [k, r] : one) {
    const SampleRecord& q = two.at(k);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.inputs, q.inputs) << k;
    EXPECT_EQ(r.stick_time, q.stick_time) << k;
    EXPECT_EQ(r.steps, q.steps) << k;
  }
}

TEST(RandomField, BadFieldsAreRejectedWithTheKeyAndValue) {
  std::string error;
  EnsembleProblem p = FieldProblem(-1.0, 4);
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_EQ(error, "friction_field.rate = -1: must be a finite number >= 0 (breakpoints per metre)");
  p = FieldProblem(10.0, 4);
  p.friction_field.from = -0.02;
  p.friction_field.to = 0.005;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("friction_field.x_range = [-0.02, 0.005]: must be an interval inside the rail"),
            std::string::npos) << error;
  p = FieldProblem(10.0, 4);
  p.friction_field.mu = Distribution::Normal(1.0, 0.2);  // draws below 0
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("friction_field.mu: normal(mean 1, sd 0.2) draws values down to"),
            std::string::npos) << error;
  p = FieldProblem(10.0, 4);
  p.parameters = {{"mu", Distribution::Uniform(0.5, 1.0)}};
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("parameters.mu: the random friction_field draws"), std::string::npos)
      << error;
  // A random d: the span must fit the smallest rail.
  p = FieldProblem(10.0, 4);
  p.parameters = {{"d", Distribution::Uniform(0.008, 0.012)}};
  p.friction_field.from = -0.009;
  p.friction_field.to = 0.009;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("x_range"), std::string::npos) << error;
}

}  // namespace
}  // namespace stickslip::uq
