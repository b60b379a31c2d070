// Identification of the friction models beyond one Coulomb coefficient
// (stickslip/friction.h): the Stribeck velocity, the viscous cart friction
// and a friction field's coefficients recovered from noisy synthesised
// traces within 3 standard errors (docs/identification.md, "What holds").
// Short traces (1 s at 1 kHz) keep each fit to a few seconds.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/synthesize.h"

namespace stickslip::identify {
namespace {

// Gaussian noise 0.05 A and 2e-3 rad (the fit's noise model is then exact),
// 1 s at 1 kHz of the scenario `truth`; the experiment starts from `truth`
// too except for the fitted parameters.
Experiment Noisy(const Scenario& truth, std::uint64_t seed) {
  SynthesisOptions o;
  o.sample_rate = 1000;
  o.sigma_current = 0.05;
  o.sigma_angle = 2e-3;
  o.seed = seed;
  const SynthesisResult r = Synthesize(truth, {}, o);
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.simulation.stick_time, 0.0);  // stick and slip: friction is seen
  Experiment x;
  x.scenario = truth;
  x.trace = r.trace;
  x.sigma_current = o.sigma_current;
  x.sigma_angle = o.sigma_angle;
  return x;
}

FitParameter Param(const std::string& name, double initial) {
  FitParameter p;
  p.name = name;
  p.initial = initial;
  return p;
}

// Fits `guesses` (name -> initial) to a noisy trace of `truth` for each
// seed: every estimate within 3 SE of the truth. With the right SEs a 3-SE
// miss has probability 0.27% per estimate; the seeds are fixed.
void ExpectRecovered(const Scenario& truth, const std::vector<FitParameter>& guesses,
                     const std::vector<std::uint64_t>& seeds) {
  for (std::uint64_t seed : seeds) {
    FitOptions o;
    // Stop when a step changes the cost by < 1e-8 relative or z by < 1e-8:
    // the estimate is then within ~1e-3 SE of the minimum (fit_test.cc).
    o.function_tolerance = 1e-8;
    o.parameter_tolerance = 1e-8;
    o.parameters = guesses;
    // The traces carry no sensor effect: the nuisance parameters a fit adds
    // by default are tested in sensors_test.cc, not here.
    o.sensor_parameters = false;
    const FitReport r = Fit({Noisy(truth, seed)}, o);
    ASSERT_TRUE(r.ok) << "seed " << seed << ": " << r.message;
    for (const ParameterEstimate& p : r.parameters) {
      double value = 0.0;
      ASSERT_TRUE(truth.Get(p.name, &value)) << p.name;
      EXPECT_LE(std::fabs(p.estimate - value), 3.0 * p.std_error)
          << "seed " << seed << ": " << p.name << "\n" << r.BriefReport();
      // ... and the data pin it down: the SEs are 0.05-0.1% of the values
      // (measured); 1% fails a parameter the trace barely constrains.
      EXPECT_LT(p.std_error, 0.01 * value) << p.name << "\n" << r.BriefReport();
    }
  }
}

TEST(FrictionFit, StribeckVelocityAndKineticCoefficientFromANoisyTrace) {
  Scenario truth;
  truth.t_a = 1.0;
  truth.model.mu = 1.5;
  truth.model.mu_static = 2.0;
  truth.model.v_stribeck = 0.02;
  // Guesses 40% and 10% off.
  ExpectRecovered(truth, {Param("v_stribeck", 0.012), Param("mu", 1.35)}, {11, 12});
}

TEST(FrictionFit, ViscousCartFrictionAndKineticCoefficientFromANoisyTrace) {
  Scenario truth;
  truth.t_a = 1.0;
  truth.model.mu = 2.0;
  truth.model.c_v = 30.0;
  ExpectRecovered(truth, {Param("c_v", 20.0), Param("mu", 1.8)}, {21, 22});
}

TEST(FrictionFit, BothSegmentsOfAFrictionStepFromANoisyTrace) {
  Scenario truth;
  truth.t_a = 1.0;
  truth.model.friction_field.x = {0.003};
  truth.model.friction_field.mu = {0.8, 2.0};
  ExpectRecovered(truth, {Param("mu_1", 0.6), Param("mu_2", 1.7)}, {31, 32});
}

}  // namespace
}  // namespace stickslip::identify
