// tests/identify/made_experiment.h — a synthesised experiment of the
// paper's set-up, shared by the identify tests (fit_test.cc,
// shooting_test.cc), and the comparison of two fits' reports.
#ifndef STICKSLIP_TESTS_IDENTIFY_MADE_EXPERIMENT_H_
#define STICKSLIP_TESTS_IDENTIFY_MADE_EXPERIMENT_H_

#include <cstdint>

#include <gtest/gtest.h>

#include "stickslip/identify/experiment.h"
#include "stickslip/identify/fit_report.h"
#include "stickslip/identify/multi_start.h"
#include "stickslip/identify/synthesize.h"

namespace stickslip::identify {

struct Made {
  Experiment experiment;
  SimulationResult simulation;
};

inline Made MakeExperiment(double mu, double t_a, double rate, double sigma_current,
                           double sigma_angle, std::uint64_t seed,
                           VoltageProfile voltage = VoltageProfile::Sine(4, 4, 30)) {
  Scenario s;
  s.model.mu = mu;
  s.voltage = voltage;
  s.t_a = t_a;
  SynthesisOptions o;
  o.sample_rate = rate;
  o.sigma_current = sigma_current;
  o.sigma_angle = sigma_angle;
  o.seed = seed;
  const SynthesisResult r = Synthesize(s, {}, o);
  EXPECT_TRUE(r.ok) << r.message;
  Made m;
  m.experiment.scenario = s;
  m.experiment.trace = r.trace;
  // The weights: the true noise levels, or (noise-free data) a fixed scale
  // that makes both channels count.
  m.experiment.sigma_current = sigma_current > 0 ? sigma_current : 1e-2;
  m.experiment.sigma_angle = sigma_angle > 0 ? sigma_angle : 1e-3;
  m.simulation = r.simulation;
  return m;
}

// The report of a fit without what a run may change: wall times.
inline void ExpectSameFit(const FitReport& a, const FitReport& b) {
  ASSERT_EQ(a.ok, b.ok) << a.message << " / " << b.message;
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.best_start, b.best_start);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.simulations, b.simulations);
  EXPECT_EQ(a.termination, b.termination);
  EXPECT_EQ(a.covariance, b.covariance);
  ASSERT_EQ(a.parameters.size(), b.parameters.size());
  for (size_t k = 0; k < a.parameters.size(); ++k) {
    EXPECT_EQ(a.parameters[k].estimate, b.parameters[k].estimate) << a.parameters[k].name;
    EXPECT_EQ(a.parameters[k].std_error, b.parameters[k].std_error) << a.parameters[k].name;
    EXPECT_EQ(a.parameters[k].initial, b.parameters[k].initial) << a.parameters[k].name;
  }
  ASSERT_EQ(a.starts.size(), b.starts.size());
  for (size_t i = 0; i < a.starts.size(); ++i) {
    const StartReport &x = a.starts[i], &y = b.starts[i];
    EXPECT_EQ(x.index, y.index);
    EXPECT_EQ(x.initial, y.initial) << i;
    EXPECT_EQ(x.estimate, y.estimate) << i;
    EXPECT_EQ(x.cost, y.cost) << i;
    EXPECT_EQ(x.ok, y.ok) << i;
    EXPECT_EQ(x.message, y.message) << i;
    EXPECT_EQ(x.iterations, y.iterations) << i;
    EXPECT_EQ(x.simulations, y.simulations) << i;
    ASSERT_EQ(x.stages.size(), y.stages.size()) << i;
    for (size_t st = 0; st < x.stages.size(); ++st) {
      EXPECT_EQ(x.stages[st].cost, y.stages[st].cost) << i << " " << st;
      EXPECT_EQ(x.stages[st].simulations, y.stages[st].simulations) << i << " " << st;
    }
  }
  ASSERT_EQ(a.fitted.size(), b.fitted.size());
  for (size_t e = 0; e < a.fitted.size(); ++e) EXPECT_EQ(a.fitted[e].current, b.fitted[e].current);
}

}  // namespace stickslip::identify

#endif  // STICKSLIP_TESTS_IDENTIFY_MADE_EXPERIMENT_H_
