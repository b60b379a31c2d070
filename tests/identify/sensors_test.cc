// The measurement model, the unknown start, the smoothed recorded voltage,
// outliers, adequacy and model comparison on traces made by Synthesize with
// every lab effect (the independent recordings of tests/reference are used
// in tests/cli/lab_corpus_test.cc).
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "stickslip/identify/compare.h"
#include "stickslip/identify/fit.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/synthesize.h"

namespace stickslip::identify {
namespace {

// 2 s at 1 kHz, mu = 1.5 (regular stick-slip), 0.05 A current noise.
Experiment Make(const SynthesisOptions& effects, const Scenario& s, double sigma_angle) {
  const SynthesisResult syn = Synthesize(s, {}, effects);
  EXPECT_TRUE(syn.ok) << syn.message;
  Experiment x;
  x.scenario = s;
  x.trace = syn.trace;
  x.sigma_current = effects.sigma_current;
  x.sigma_angle = sigma_angle;
  x.sensors.counts_per_rev = effects.sensors.counts_per_rev;
  x.sensors.quantizer = effects.sensors.quantizer;
  return x;
}

Scenario Rig(double t_a) {
  Scenario s;
  s.model.mu = 1.5;
  s.t_a = t_a;
  return s;
}

// Guesses 20-30% off, as a user's.
FitOptions Guesses() {
  FitOptions o;
  o.parameters.resize(3);
  o.parameters[0].name = "mu", o.parameters[0].initial = 1.2;
  o.parameters[1].name = "b_m", o.parameters[1].initial = 1.2e-4;
  o.parameters[2].name = "k_e", o.parameters[2].initial = 0.065;
  return o;
}

const ParameterEstimate& Get(const FitReport& r, const std::string& name) {
  for (const ParameterEstimate& p : r.parameters) {
    if (p.name == name) return p;
  }
  ADD_FAILURE() << name << " not fitted:\n" << r.BriefReport();
  static ParameterEstimate none;
  return none;
}

// 3 SE: a correct model's estimate misses by more with probability 0.003.
void ExpectWithin3SE(const FitReport& r, const std::string& name, double truth) {
  const ParameterEstimate& p = Get(r, name);
  EXPECT_LE(std::fabs(p.estimate - truth), 3.0 * p.std_error)
      << name << " = " << p.estimate << " +- " << p.std_error << " (truth " << truth << ")\n"
      << r.BriefReport();
}

// The default fit from Guesses(): adequate, mu, b_m, k_e within 3 SE.
FitReport FitAdequately(const Experiment& x, const Scenario& rig) {
  const FitReport r = Fit({x}, Guesses());
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.adequate) << r.BriefReport();
  ExpectWithin3SE(r, "mu", rig.model.mu);
  ExpectWithin3SE(r, "b_m", rig.model.b_m);
  ExpectWithin3SE(r, "k_e", rig.model.k_e);
  return r;
}

TEST(Sensors, FloorEncoderOffsetGainDelayAndAShiftedStartAreFittedByDefault) {
  // Recorded from 0.7 s of the motion (mid-slip), with a time column that
  // starts at 100 s; a floor encoder, a current offset of 0.03 A, a gain of
  // 1.02 and a 2.5 ms delay, none of which the job states.
  SynthesisOptions e;
  e.sigma_current = 0.05;
  e.sensors.counts_per_rev = 1000;
  e.sensors.quantizer = Quantizer::kFloor;
  e.sensors.current_offset = 0.03;
  e.sensors.current_gain = 1.02;
  e.sensors.delay = 0.0025;
  e.record_start = 0.7;
  e.time_origin = 100.0;
  e.voltage = true;
  const Scenario rig = Rig(2.7);
  Experiment x = Make(e, rig, 0.0);
  // The user knows the voltage from the first sample on: the sine shifted
  // by 0.7 s, as a Fourier series.
  x.scenario.voltage = VoltageProfile::Fourier(
      4.0, 30.0, {4.0 * std::sin(30.0 * 0.7)}, {4.0 * std::cos(30.0 * 0.7)});
  const FitReport r = FitAdequately(x, rig);
  ExpectWithin3SE(r, "current_offset", 0.03);
  ExpectWithin3SE(r, "current_gain", 1.02);
  ExpectWithin3SE(r, "delay", 0.0025);
  Get(r, "alpha0");  // the start is estimated: the record starts moving
  Get(r, "omega0");
}

TEST(Sensors, NoisyRecordedVoltageAndSpikesDoNotBiasTheFit) {
  SynthesisOptions e;
  e.sigma_current = 0.05;
  e.sigma_angle = 2e-3;
  e.voltage = true;
  e.sigma_voltage = 0.05;
  e.spike_rate = 0.003;
  const Scenario rig = Rig(2.0);
  Experiment x = Make(e, rig, 2e-3);
  x.use_recorded_voltage = true;
  const FitReport r = FitAdequately(x, rig);
  std::string notes;
  for (const std::string& n : r.notes) notes += n + "\n";
  EXPECT_NE(notes.find("recorded voltage smoothed"), std::string::npos) << notes;
  EXPECT_NE(notes.find("outliers dropped"), std::string::npos) << notes;
}

TEST(Sensors, MissingStaticFrictionIsInadequateAndTheComparisonAddsIt) {
  // mu_s = 1.3 mu_k: the Coulomb model (mu alone) misses the stick exits.
  SynthesisOptions e;
  e.sigma_current = 0.05;
  e.sigma_angle = 2e-3;
  Scenario rig = Rig(2.0);
  rig.model.mu_static = 1.95;
  Experiment x = Make(e, rig, 2e-3);
  x.scenario.model.mu_static.reset();  // the job states mu only
  const Comparison c =
      CompareModels({x}, Guesses(), {{"coulomb", {}, {}}, {"static", {"mu_static"}, {}}});
  ASSERT_TRUE(c.ok) << c.message;
  ASSERT_EQ(c.candidates.size(), 2u);
  EXPECT_FALSE(c.candidates[0].report.adequate) << c.candidates[0].report.BriefReport();
  EXPECT_EQ(c.chosen, 1) << c.reason;
  const FitReport& r = c.candidates[1].report;
  EXPECT_TRUE(r.adequate) << r.BriefReport();
  ExpectWithin3SE(r, "mu", 1.5);
  ExpectWithin3SE(r, "mu_static", 1.95);
  ASSERT_EQ(c.tests.size(), 1u);
  EXPECT_LT(c.tests[0].p_value, 1e-6);
  // An unknown term is refused.
  EXPECT_FALSE(CompareModels({x}, Guesses(), {{"bad", {"c_vv"}, {}}}).ok);

  // The same comparison on one thread: the candidates are fitted side by
  // side on the threads, each fit's numbers independent of its thread count,
  // so every number is the same bit for bit.
  FitOptions one = Guesses();
  one.threads = 1;
  const Comparison c1 =
      CompareModels({x}, one, {{"coulomb", {}, {}}, {"static", {"mu_static"}, {}}});
  ASSERT_TRUE(c1.ok) << c1.message;
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(c1.candidates[i].bic, c.candidates[i].bic);
    EXPECT_EQ(c1.candidates[i].report.simulations, c.candidates[i].report.simulations);
  }
  // The candidates in the other order: each is fitted on its own from the
  // guesses, so every number is the same bit for bit, and so is the decision.
  const Comparison rev =
      CompareModels({x}, Guesses(), {{"static", {"mu_static"}, {}}, {"coulomb", {}, {}}});
  ASSERT_TRUE(rev.ok) << rev.message;
  EXPECT_EQ(rev.candidates[0].bic, c.candidates[1].bic);
  EXPECT_EQ(rev.candidates[1].bic, c.candidates[0].bic);
  EXPECT_EQ(rev.chosen, 0) << rev.reason;
  EXPECT_FALSE(rev.candidates[1].report.adequate);
  ASSERT_EQ(rev.tests.size(), 1u);
  EXPECT_LT(rev.tests[0].p_value, 1e-6);
}

}  // namespace
}  // namespace stickslip::identify
