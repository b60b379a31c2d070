// Input distributions: the moments of 200 000 inverse-CDF draws against
// their closed forms, a Kolmogorov–Smirnov test of 20 000 draws against a
// CDF written here independently of the sampler, the truncated normal far
// in a tail, and the validation messages.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <boost/math/special_functions/gamma.hpp>
#include <gtest/gtest.h>

#include "stickslip/uq/distribution.h"
#include "stickslip/uq/random_stream.h"

namespace stickslip::uq {
namespace {

double StdNormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }
double StdNormalPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); }

struct Case {
  std::string name;
  Distribution dist;
  double mean, variance, kurtosis;  // closed forms
  std::function<double(double)> cdf;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  cases.push_back({"uniform", Distribution::Uniform(0.6, 2.2), 1.4, 1.6 * 1.6 / 12.0, 1.8,
                   [](double x) { return std::clamp((x - 0.6) / 1.6, 0.0, 1.0); }});
  cases.push_back({"normal", Distribution::Normal(1.2, 0.15), 1.2, 0.0225, 3.0,
                   [](double x) { return StdNormalCdf((x - 1.2) / 0.15); }});
  {
    const double m = 1.1, s = 0.3, s2 = s * s;
    cases.push_back({"lognormal", Distribution::Lognormal(m, s), m * std::exp(s2 / 2),
                     m * m * std::exp(s2) * (std::exp(s2) - 1),
                     std::exp(4 * s2) + 2 * std::exp(3 * s2) + 3 * std::exp(2 * s2) - 3,
                     [=](double x) { return StdNormalCdf(std::log(x / m) / s); }});
  }
  {
    // Shape k = 1/cv^2 = 4, scale = mean cv^2 = 0.3: mean k scale, variance
    // k scale^2, excess kurtosis 6/k.
    const double k = 4.0, theta = 0.3;
    cases.push_back({"gamma", Distribution::Gamma(1.2, 0.5), k * theta, k * theta * theta,
                     3.0 + 6.0 / k,
                     [=](double x) { return x <= 0 ? 0.0 : boost::math::gamma_p(k, x / theta); }});
  }
  {
    const double mu = 1.0, sd = 0.5, a = (0.5 - mu) / sd, b = (2.0 - mu) / sd;
    const double z = StdNormalCdf(b) - StdNormalCdf(a);
    const double r = (StdNormalPdf(a) - StdNormalPdf(b)) / z;
    const double var = sd * sd * (1 + (a * StdNormalPdf(a) - b * StdNormalPdf(b)) / z - r * r);
    cases.push_back({"truncated_normal", Distribution::TruncatedNormal(mu, sd, 0.5, 2.0),
                     mu + sd * r, var, 3.0 /* platykurtic: 3 bounds it */,
                     [=](double x) {
                       return std::clamp((StdNormalCdf((x - mu) / sd) - StdNormalCdf(a)) / z, 0.0,
                                         1.0);
                     }});
  }
  return cases;
}

std::vector<double> Draws(const Distribution& d, int n) {
  CounterStream stream(2024, 0, 1);
  std::vector<double> x(static_cast<size_t>(n));
  for (double& v : x) v = d.Quantile(stream.NextUniform());
  return x;
}

TEST(Distribution, SampleMomentsMatchTheClosedForms) {
  const int n = 200000;
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    ASSERT_TRUE(c.dist.IsValid(nullptr));
    const std::vector<double> x = Draws(c.dist, n);
    double mean = 0;
    for (double v : x) mean += v;
    mean /= n;
    double var = 0;
    for (double v : x) var += (v - mean) * (v - mean);
    var /= n - 1;
    // Five standard errors: a correct sampler is outside with probability
    // 6e-7. SE(mean) = sd / sqrt(n); SE(variance) = variance sqrt((kurtosis - 1) / n).
    EXPECT_NEAR(mean, c.mean, 5 * std::sqrt(c.variance / n));
    EXPECT_NEAR(var, c.variance, 5 * c.variance * std::sqrt((c.kurtosis - 1) / n));
  }
}

TEST(Distribution, KolmogorovSmirnovAgainstAnIndependentCdf) {
  const int n = 20000;
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    std::vector<double> x = Draws(c.dist, n);
    std::sort(x.begin(), x.end());
    double d = 0;
    for (int i = 0; i < n; ++i) {
      const double f = c.cdf(x[static_cast<size_t>(i)]);
      d = std::max({d, (i + 1.0) / n - f, f - static_cast<double>(i) / n});
    }
    // 1.628 is the 1% critical value of sqrt(n) D_n (Kolmogorov's limit law).
    EXPECT_LT(std::sqrt(n) * d, 1.628);
  }
}

TEST(Distribution, QuantileIsTheInverseOfTheCdf) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    for (double u : {1e-6, 0.01, 0.3, 0.5, 0.77, 0.999, 1 - 1e-6}) {
      // The CDFs here are erfc / gamma_p in double: 1e-9 absolute in u.
      EXPECT_NEAR(c.cdf(c.dist.Quantile(u)), u, 1e-9) << u;
    }
  }
}

TEST(Distribution, TruncatedNormalFarInTheUpperTail) {
  // [5, 6] sd above the mean: 1 - Phi would be 1 - 2.9e-7 and lose 7 digits;
  // the sampler works with the upper tail instead.
  const Distribution d = Distribution::TruncatedNormal(0.0, 1.0, 5.0, 6.0);
  ASSERT_TRUE(d.IsValid(nullptr));
  const double q5 = 0.5 * std::erfc(5 / std::sqrt(2.0)), q6 = 0.5 * std::erfc(6 / std::sqrt(2.0));
  const double mean = (StdNormalPdf(5) - StdNormalPdf(6)) / (q5 - q6);  // 5.1865
  const std::vector<double> x = Draws(d, 100000);
  double sum = 0;
  for (double v : x) {
    ASSERT_GE(v, 5.0);
    ASSERT_LE(v, 6.0);
    sum += v;
  }
  // The truncated sd is about 0.18: 5 SE = 0.003.
  EXPECT_NEAR(sum / x.size(), mean, 0.003);
  // And the tail's median: Q(x) = (q5 + q6) / 2, to the sampler's precision.
  const double median = d.Quantile(0.5);
  EXPECT_NEAR(0.5 * std::erfc(median / std::sqrt(2.0)), 0.5 * (q5 + q6), 1e-12 * q5);
}

TEST(Distribution, InvalidParametersAreNamedWithTheirValue) {
  auto message = [](const Distribution& d) {
    std::string e;
    EXPECT_FALSE(d.IsValid(&e));
    return e;
  };
  EXPECT_EQ(message(Distribution::Uniform(2, 1)), "lower = 2 >= upper = 1: lower must be < upper");
  EXPECT_EQ(message(Distribution::Normal(1, 0)), "sd = 0: must be > 0");
  EXPECT_EQ(message(Distribution::Normal(1, -0.1)), "sd = -0.1: must be > 0");
  EXPECT_EQ(message(Distribution::Lognormal(-1, 0.1)), "median = -1: must be > 0");
  EXPECT_EQ(message(Distribution::Gamma(1, 0)), "cv = 0: must be > 0");
  EXPECT_EQ(message(Distribution::TruncatedNormal(0, 1, 1, 1)),
            "lower = 1 >= upper = 1: lower must be < upper");
  EXPECT_NE(message(Distribution::TruncatedNormal(0, 1, 50, 60)).find("no probability mass"),
            std::string::npos);
  EXPECT_EQ(message(Distribution::Normal(std::nan(""), 1)), "mean = nan: must be finite");
}

TEST(Distribution, TheDrawsNearestZeroAreTheQuantilesBesideItsCrossing) {
  // Quantile is monotone: across 0 the draws nearest it are the quantiles
  // of the doubles u either side of the u it crosses at (the median of a
  // centred normal, a quarter of uniform(-1, 3)); on one side of 0 there is
  // none on the other, and the nearest is an extreme draw.
  const Distribution normal = Distribution::Normal(0, 1);
  ASSERT_EQ(normal.Quantile(0.5), 0.0);
  EXPECT_EQ(normal.SmallestPositiveDraw(), normal.Quantile(std::nextafter(0.5, 1.0)));
  EXPECT_EQ(normal.LargestNegativeDraw(), normal.Quantile(std::nextafter(0.5, 0.0)));
  EXPECT_GT(normal.SmallestPositiveDraw(), 0.0);
  EXPECT_LT(normal.SmallestPositiveDraw(), 1e-15);
  const Distribution uniform = Distribution::Uniform(-1, 3);
  ASSERT_EQ(uniform.Quantile(0.25), 0.0);
  EXPECT_EQ(uniform.SmallestPositiveDraw(), uniform.Quantile(std::nextafter(0.25, 1.0)));
  EXPECT_EQ(uniform.LargestNegativeDraw(), uniform.Quantile(std::nextafter(0.25, 0.0)));
  const Distribution lognormal = Distribution::Lognormal(1, 0.5);
  EXPECT_TRUE(std::isnan(lognormal.LargestNegativeDraw()));
  EXPECT_EQ(lognormal.SmallestPositiveDraw(), lognormal.Quantile(kSmallestU));
  const Distribution negative = Distribution::Uniform(-3, -1);
  EXPECT_TRUE(std::isnan(negative.SmallestPositiveDraw()));
  EXPECT_EQ(negative.LargestNegativeDraw(), negative.Quantile(kLargestU));
}

TEST(Distribution, NamesRoundTrip) {
  for (DistributionKind k : {DistributionKind::kUniform, DistributionKind::kNormal,
                             DistributionKind::kLognormal, DistributionKind::kGamma,
                             DistributionKind::kTruncatedNormal}) {
    DistributionKind back = DistributionKind::kUniform;
    EXPECT_TRUE(ParseDistributionKind(DistributionKindName(k), &back));
    EXPECT_EQ(back, k);
  }
  DistributionKind unused;
  EXPECT_FALSE(ParseDistributionKind("weibull", &unused));
}

}  // namespace
}  // namespace stickslip::uq
