// Streaming statistics: exact quantiles against sorting (an independent
// implementation of the same definition), Welford's moments against the
// two-pass formulas, the coverage of the 95% intervals, histograms and the
// convergence trace.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "stickslip/uq/distribution.h"
#include "stickslip/uq/random_stream.h"
#include "stickslip/uq/statistics.h"

namespace stickslip::uq {
namespace {

ColumnReplay ReplayOf(const std::vector<double>& x) {
  return [&x](const std::function<void(double)>& visit) {
    for (double v : x) visit(v);
  };
}

// Type 7 by sorting.
double SortedQuantile(std::vector<double> x, double p) {
  std::sort(x.begin(), x.end());
  const double h = (x.size() - 1) * p;
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (h - lo) * (x[hi] - x[lo]);
}

TEST(ExactQuantiles, EqualSortingOnMixedData) {
  CounterStream s(3, 0, 1);
  std::vector<double> x;
  for (int i = 0; i < 5000; ++i) {
    const double u = s.NextUniform();
    // Negative and positive values, exact zeros, repeats, a huge and a tiny one.
    x.push_back(i % 7 == 0 ? 0.0 : i % 11 == 0 ? 2.5 : Distribution::Normal(0.3, 2).Quantile(u));
  }
  x.push_back(1e300);
  x.push_back(-1e-300);
  const std::vector<double> p = {0, 0.001, 0.1, 0.25, 0.5, 0.5001, 0.9, 0.99, 1};
  const std::vector<double> q = ExactQuantiles(ReplayOf(x), static_cast<long>(x.size()), p);
  for (size_t i = 0; i < p.size(); ++i) {
    // The same order statistics and the same interpolation formula: equal to the bit.
    EXPECT_EQ(q[i], SortedQuantile(x, p[i])) << p[i];
  }
}

TEST(ExactQuantiles, SmallColumns) {
  EXPECT_EQ(ExactQuantiles(ReplayOf({4.0}), 1, {0, 0.5, 1}), (std::vector<double>{4, 4, 4}));
  // Two values: the median is their midpoint, p = 0.25 a quarter of the way.
  EXPECT_EQ(ExactQuantiles(ReplayOf({3.0, 1.0}), 2, {0.25, 0.5}), (std::vector<double>{1.5, 2}));
  // All equal (a stick time of exactly t_a in every sample).
  const std::vector<double> same(100, 30.0);
  EXPECT_EQ(ExactQuantiles(ReplayOf(same), 100, {0.1, 0.9}), (std::vector<double>{30, 30}));
}

TEST(RunningMoments, MatchTwoPassFormulas) {
  CounterStream s(4, 0, 1);
  std::vector<double> x;
  RunningMoments m;
  for (int i = 0; i < 10000; ++i) {
    x.push_back(1e3 + s.NextUniform());  // a large offset: naive sums would cancel
    m.Add(x.back());
  }
  double mean = 0;
  for (double v : x) mean += v;
  mean /= x.size();
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= x.size() - 1;
  // Welford's update is accurate to a few ulp of the mean and ~1e-12 relative
  // in the variance here (the two-pass sum is the reference).
  EXPECT_NEAR(m.mean(), mean, 1e-12 * mean);
  EXPECT_NEAR(m.variance(), var, 1e-9 * var);
  EXPECT_EQ(m.count(), 10000);
  EXPECT_EQ(m.min(), *std::min_element(x.begin(), x.end()));
  EXPECT_EQ(m.max(), *std::max_element(x.begin(), x.end()));
}

TEST(MeanInterval, NinetyFivePercentIntervalsCoverTheMeanNinetyFivePercentOfTheTime) {
  // 1000 ensembles of 50 exponential(1) values (a skewed output like a stick
  // time): the normal-approximation interval covers the true mean 1 in about
  // 94% of them (its known slight undercoverage for skewed data at n = 50);
  // binomial sd of the rate: 0.7%.
  CounterStream s(5, 0, 1);
  int covered = 0;
  const int trials = 1000;
  for (int t = 0; t < trials; ++t) {
    RunningMoments m;
    for (int i = 0; i < 50; ++i) m.Add(-std::log(s.NextUniform()));
    const MeanInterval ci = MonteCarloInterval(m);
    covered += ci.low() <= 1.0 && 1.0 <= ci.high();
  }
  EXPECT_GT(covered, 0.91 * trials);
  EXPECT_LT(covered, 0.975 * trials);
}

TEST(MeanInterval, ReplicateIntervalUsesStudentT) {
  // Replicate means 1 and 3: mean 2, sd sqrt(2), t_{1, 0.975} = 12.7062.
  std::vector<RunningMoments> r(2);
  r[0].Add(1.0);
  r[1].Add(2.0);
  r[1].Add(4.0);
  const MeanInterval ci = ReplicateInterval(r);
  EXPECT_DOUBLE_EQ(ci.mean, 2.0);
  EXPECT_NEAR(ci.half_width, 12.7062047 * std::sqrt(2.0) / std::sqrt(2.0), 1e-6);
  // z_{0.975} = 1.959964 for Monte Carlo: values 0 and 2 have sd sqrt(2).
  RunningMoments m;
  m.Add(0);
  m.Add(2);
  EXPECT_NEAR(MonteCarloInterval(m).half_width, 1.959964 * std::sqrt(2.0) / std::sqrt(2.0), 1e-6);
  EXPECT_TRUE(std::isnan(MonteCarloInterval(RunningMoments()).half_width));
}

TEST(Histogram, DensityIntegratesToTheFractionInRange) {
  Histogram h(0, 2, 8);
  for (double x : {0.0, 0.1, 0.5, 1.9, 2.0, 2.5, -1.0, 1.0}) h.Add(x);
  double integral = 0;
  long counted = 0;
  for (int i = 0; i < h.bins(); ++i) {
    integral += h.Density(i) * h.BinWidth();
    counted += h.count(i);
  }
  EXPECT_EQ(counted, 6);  // 2.5 and -1 are outside; 2.0 is in the last bin
  EXPECT_EQ(h.count(7), 2);
  EXPECT_NEAR(integral, 6.0 / 8.0, 1e-15);
  Histogram2D h2(0, 1, 4, 0, 1, 2);
  h2.Add(0.1, 0.9);
  h2.Add(0.9, 0.1);
  EXPECT_EQ(h2.count(0, 1), 1);
  EXPECT_EQ(h2.count(3, 0), 1);
  EXPECT_NEAR(h2.Density(0, 1), 1.0 / (2 * 0.25 * 0.5), 1e-12);
}

TEST(ConvergenceTrace, EndsWithTheIntervalOfAllValues) {
  ConvergenceTrace mc;
  RunningMoments all;
  CounterStream s(6, 0, 1);
  for (int i = 0; i < 1000; ++i) {
    const double x = s.NextUniform();
    mc.Add(x, 0);
    all.Add(x);
  }
  mc.Finish();
  ASSERT_GE(mc.points().size(), 50u);  // growth 1.05 from 2 to 1000: ~110 points
  for (size_t i = 1; i < mc.points().size(); ++i) EXPECT_GT(mc.points()[i].n, mc.points()[i - 1].n);
  EXPECT_EQ(mc.points().back().n, 1000);
  EXPECT_EQ(mc.points().back().interval.mean, MonteCarloInterval(all).mean);
  EXPECT_EQ(mc.points().back().interval.half_width, MonteCarloInterval(all).half_width);

  // Four replicates: points only after complete rounds of 4.
  ConvergenceTrace qmc(4);
  for (int i = 0; i < 400; ++i) qmc.Add(static_cast<double>(i % 4), i % 4);
  qmc.Finish();
  for (const ConvergenceTrace::Point& p : qmc.points()) {
    EXPECT_EQ(p.n % 4, 0) << p.n;
    EXPECT_DOUBLE_EQ(p.interval.mean, 1.5);  // replicate means 0, 1, 2, 3
  }
}

}  // namespace
}  // namespace stickslip::uq
