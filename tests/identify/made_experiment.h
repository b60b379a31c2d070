// tests/identify/made_experiment.h — a synthesised experiment of the
// paper's set-up, shared by the identify tests (fit_test.cc,
// shooting_test.cc).
#ifndef STICKSLIP_TESTS_IDENTIFY_MADE_EXPERIMENT_H_
#define STICKSLIP_TESTS_IDENTIFY_MADE_EXPERIMENT_H_

#include <cstdint>

#include <gtest/gtest.h>

#include "stickslip/identify/fit.h"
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

}  // namespace stickslip::identify

#endif  // STICKSLIP_TESTS_IDENTIFY_MADE_EXPERIMENT_H_
