// Parameter identification: recovery, coverage and identifiability
// (docs/identification.md, "What holds") on short traces (0.5-1.5 s, so
// that the whole file runs in well under a minute on 2 cores). Data are synthesised with the same simulator and tolerance as the
// fit, with explicit seeds.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "made_experiment.h"
#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/multi_start.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/synthesize.h"

namespace stickslip::identify {
namespace {

const ModelParameters kTruth;  // the paper's values: b_m 1.545e-4, k_e 5.33e-2

FitParameter Param(const std::string& name, double initial) {
  FitParameter p;
  p.name = name;
  p.initial = initial;
  return p;
}

double Truth(const std::string& name, double mu) {
  if (name == "mu") return mu;
  double v = 0.0;
  GetModelParameter(kTruth, name, &v);
  return v;
}

// The traces of this file carry no sensor effect (no offset, gain or
// delay), and these tests measure the solver and the uncertainty on the
// physical parameters alone: the nuisance parameters a fit adds by default
// (FitOptions::sensor_parameters) are switched off here and tested in
// sensors_test.cc.
// The tests of this file check single shooting's own properties (growing
// horizon, progress, starts, the information of two experiments); the
// automatic method has its tests in method_choice_test.cc.
FitOptions PhysicsOnly() {
  FitOptions o;
  o.method = FitMethod::kSingleShooting;
  o.sensor_parameters = false;
  return o;
}

// Solver tolerances for noisy data: stop when a step changes the cost by
// < 1e-8 relative or z by < 1e-8. With noise, cost ~ N/2 ~ 500 and the
// standard errors are ~1e-4 relative, so the estimate is then within
// ~1e-3 SE of the minimum (measured: z-scores agree to 2 decimals with the
// default tolerances) at a third of the simulations.
FitOptions NoisyOptions() {
  FitOptions o = PhysicsOnly();
  o.function_tolerance = 1e-8;
  o.parameter_tolerance = 1e-8;
  o.horizon_start = 0.0;
  return o;
}

// Digits of agreement with the truth, as Ceres' examples/nist.cc scores them.
double Digits(double estimate, double truth) {
  const double rel = std::fabs(estimate - truth) / std::fabs(truth);
  return rel == 0.0 ? 17.0 : -std::log10(rel);
}

// ---- Zero noise: 6 significant digits from guesses a factor 2 off --------

class ZeroNoiseRecovery : public ::testing::TestWithParam<double> {};

TEST_P(ZeroNoiseRecovery, SixDigitsFromGuessesAFactorTwoOff) {
  const double factor = GetParam();
  const double mu = 1.0;
  const Made m = MakeExperiment(mu, 1.5, 1000, 0.0, 0.0, 1);
  ASSERT_GT(m.simulation.stick_time, 0.0);  // the trace has stick and slip
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", mu * factor), Param("b_m", kTruth.b_m * factor),
                  Param("k_e", kTruth.k_e * factor)};
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  for (const ParameterEstimate& p : r.parameters) {
    // The data are the simulator's own output at the truth, so the cost
    // there is exactly 0; what limits the digits is the finite-difference
    // Jacobian (rtol-level integration noise of the perturbed runs) and the
    // solver tolerances. b_m, the weakest (its torque is ~1% of the
    // friction's and strongly correlated with it), reaches ~6.5-8 digits,
    // mu and k_e 8-9.
    EXPECT_GE(Digits(p.estimate, Truth(p.name, mu)), 6.0)
        << p.name << " = " << p.estimate << "\n" << r.BriefReport();
  }
  EXPECT_TRUE(r.identifiable) << r.BriefReport();
}

INSTANTIATE_TEST_SUITE_P(GuessesHalfAndTwice, ZeroNoiseRecovery, ::testing::Values(0.5, 2.0));

// ---- Noisy data: within 3 SE, and 95% intervals cover 85-100% -----------

TEST(NoisyData, EstimatesWithin3SEAnd95PercentIntervalsCoverOver20Seeds) {
  // 20 fixed seeds, 0.5 s at 500 Hz, Gaussian noise 0.05 A and 2e-3 rad (the
  // noise model of the fit is then exact). Started at the truth: coverage is
  // a property of the estimator at its minimum, and the growing horizon is
  // tested above. Over 20 seeds the count of covering intervals is
  // binomial(20, 0.95): P(< 17) = 1.6% per parameter if the SEs are right;
  // far too narrow SEs (say half) would cover ~68%, 13-14 of 20.
  const double mu = 1.0;
  const std::vector<std::string> names = {"mu", "b_m", "k_e"};
  std::vector<int> covered(names.size(), 0);
  const int seeds = 20;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Made m = MakeExperiment(mu, 0.5, 500, 0.05, 2e-3, 1000 + seed);
    FitOptions o = NoisyOptions();
    o.parameters = {Param("mu", mu), Param("b_m", kTruth.b_m), Param("k_e", kTruth.k_e)};
    const FitReport r = Fit({m.experiment}, o);
    ASSERT_TRUE(r.ok) << "seed " << seed << ": " << r.message;
    for (size_t k = 0; k < names.size(); ++k) {
      const ParameterEstimate& p = r.parameters[k];
      const double truth = Truth(names[k], mu);
      EXPECT_LE(std::fabs(p.estimate - truth), 3.0 * p.std_error)
          << "seed " << seed << ": " << p.name << "\n" << r.BriefReport();
      if (p.ci95_low <= truth && truth <= p.ci95_high) ++covered[k];
    }
  }
  for (size_t k = 0; k < names.size(); ++k) {
    const double coverage = static_cast<double>(covered[k]) / seeds;
    EXPECT_GE(coverage, 0.85) << names[k];
    EXPECT_LE(coverage, 1.0) << names[k];
  }
}

// ---- Two experiments beat either alone ------------------------------------

TEST(TwoExperiments, GiveSmallerStandardErrorsThanEitherAlone) {
  const double mu = 1.0;
  const Made a = MakeExperiment(mu, 0.5, 500, 0.05, 2e-3, 11);
  const Made b = MakeExperiment(mu, 0.5, 500, 0.05, 2e-3, 12, VoltageProfile::Sine(6, 3, 20));
  FitOptions o = NoisyOptions();
  o.parameters = {Param("mu", mu), Param("b_m", kTruth.b_m), Param("k_e", kTruth.k_e)};
  const FitReport ra = Fit({a.experiment}, o);
  const FitReport rb = Fit({b.experiment}, o);
  const FitReport rab = Fit({a.experiment, b.experiment}, o);
  ASSERT_TRUE(ra.ok && rb.ok && rab.ok) << ra.message << rb.message << rab.message;
  EXPECT_EQ(rab.residuals, ra.residuals + rb.residuals);
  for (size_t k = 0; k < 3; ++k) {
    // Strictly smaller: the information matrices add, J^T J = J_a^T J_a +
    // J_b^T J_b, so each variance can only shrink (and does: the voltages
    // differ, so the experiments see the parameters differently).
    EXPECT_LT(rab.parameters[k].std_error, ra.parameters[k].std_error) << rab.parameters[k].name;
    EXPECT_LT(rab.parameters[k].std_error, rb.parameters[k].std_error) << rab.parameters[k].name;
  }
}

// ---- What the data cannot determine is reported, not given a number -----

TEST(PoorIdentifiability, StaticFrictionWithoutStickIsNotIdentifiable) {
  // At mu = 0.3 (below the stick onset near 0.57) the motor never stops: mu_s
  // only enters the decision at omega = 0 (docs/model.md), so the traces do not
  // depend on it at all and its Jacobian column is exactly zero. mu, the
  // kinetic coefficient, acts in slip through mu m g d |sin alpha| and is
  // still well determined: a trace without stick does identify mu.
  const Made m = MakeExperiment(0.3, 1.0, 500, 0.05, 2e-3, 5);
  ASSERT_EQ(m.simulation.stick_time, 0.0);
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", 0.3), Param("mu_static", 0.3)};
  o.horizon_start = 0.0;
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_FALSE(r.identifiable);
  EXPECT_FALSE(r.IsUsable());
  EXPECT_EQ(r.parameters[0].identifiability, "ok") << r.BriefReport();
  EXPECT_LT(r.parameters[0].std_error, 1e-3);
  EXPECT_EQ(r.parameters[1].identifiability, "not identifiable");
  EXPECT_TRUE(std::isinf(r.parameters[1].std_error));
  bool named = false;
  for (const std::string& w : r.warnings) named = named || w.find("mu_static") != std::string::npos;
  EXPECT_TRUE(named) << r.BriefReport();
}

TEST(PoorIdentifiability, FrictionAndGravityEnterOnlyAsAProduct) {
  // g appears in the model only in the friction torque mu m g d |sin alpha|:
  // the data fix mu g, not mu and g. The Jacobian has a null direction
  // ln-wise mu/|mu| - g/|g|; the warning names both. Their two weights are
  // equal (0.707 each), so which is named first is decided by rounding.
  const Made m = MakeExperiment(1.0, 0.5, 500, 0.05, 2e-3, 6);
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", 1.0), Param("g", 9.81)};
  o.horizon_start = 0.0;
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_FALSE(r.identifiable);
  EXPECT_EQ(r.parameters[0].identifiability, "not identifiable");
  EXPECT_EQ(r.parameters[1].identifiability, "not identifiable");
  bool named = false;
  for (const std::string& w : r.warnings) {
    named = named || (w.find("rank-deficient") != std::string::npos &&
                      (w.find("mu and g") != std::string::npos ||
                       w.find("g and mu") != std::string::npos));
  }
  EXPECT_TRUE(named) << r.BriefReport();
}

TEST(PoorIdentifiability, ChaoticTraceGetsNoTrustedStandardErrors) {
  // mu = 1 is next to the chaotic band 1.05-1.2 of the paper's sine. Over
  // 10 s (1 kHz, 0.05 A, 1000-count encoder) the cost has many narrow minima
  // that fit the data equally well (residual variance ~1): the fit lands on
  // one 7e-5 from the truth with SE(mu) ~ 9e-9, i.e. 7900 "standard errors"
  // off. The horizon check sees the SEs shrink 1e4 times faster than the
  // amount of data explains and reports them as untrustworthy instead of
  // handing out a number. (The same check stays silent at mu = 1.5 and 2.0
  // over 10 s, and on the 2 s example at mu = 1: tests/cli, bench_identify.)
  Scenario s;
  s.t_a = 10.0;
  SynthesisOptions so;
  so.sample_rate = 1000;
  so.sigma_current = 0.05;
  so.sensors.counts_per_rev = 1000;
  so.sensors.quantizer = Quantizer::kRound;
  so.seed = 7;
  const SynthesisResult syn = Synthesize(s, {}, so);
  ASSERT_TRUE(syn.ok);
  Experiment x;
  x.scenario = s;
  x.trace = syn.trace;
  x.sigma_current = 0.05;
  // The encoder declared (Synthesize rounds to the nearest count): its
  // runs of identical readings in stick are then one observation each,
  // the fit is adequate, and the shrinking standard errors are the flow's
  // sensitivity.
  x.sensors.counts_per_rev = 1000;
  x.sensors.quantizer = Quantizer::kRound;
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", 2.0), Param("b_m", kTruth.b_m * 2), Param("k_e", kTruth.k_e * 2)};
  const FitReport r = Fit({x}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_FALSE(r.identifiable);
  EXPECT_EQ(r.parameters[0].identifiability, "poor") << r.BriefReport();
  bool warned = false;
  for (const std::string& w : r.warnings) warned = warned || w.find("not trustworthy for mu") != std::string::npos;
  EXPECT_TRUE(warned) << r.BriefReport();
}

TEST(PoorIdentifiability, AStartUpTransientIsNotChaos) {
  // 0.5 s from rest under a slow sine (3.865 + 2.438 sin(8.518 t) V, a
  // design of examples/lab_workflow.py) at mu = 1: the cart never sticks
  // and perturbations grow at most e^4 over the record, but the start-up
  // takes most of the information of its first 0.1 s, so the SEs of that
  // stage exceed sqrt(N / N_stage) several times over. The stage check
  // compares only stages of 0.5 s and more: the SEs are vouched for, and
  // they cover (|z| <= 3 on each of three noise seeds).
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    SCOPED_TRACE(seed);
    const Made m = MakeExperiment(1.0, 0.5, 500, 0.05, 2e-3, seed,
                                  VoltageProfile::Sine(3.865, 2.438, 8.518));
    FitOptions o = PhysicsOnly();
    o.parameters = {Param("mu", 1.1), Param("b_m", kTruth.b_m / 1.1),
                    Param("k_e", kTruth.k_e * 1.1)};
    const FitReport r = Fit({m.experiment}, o);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_TRUE(r.identifiable) << r.BriefReport();
    for (const std::string& w : r.warnings) {
      EXPECT_EQ(w.find("not trustworthy"), std::string::npos) << w;
    }
    for (const ParameterEstimate& p : r.parameters) {
      EXPECT_EQ(p.identifiability, "ok") << p.name;
      EXPECT_LE(std::fabs(p.estimate - Truth(p.name, 1.0)), 3.0 * p.std_error) << p.name;
    }
  }
}

// ---- Options ------------------------------------------------------------

TEST(Derivatives, RiddersAndForwardRecoverTheTruthToo) {
  const double mu = 2.0;
  const Made m = MakeExperiment(mu, 1.0, 500, 0.0, 0.0, 1);
  for (Derivative d : {Derivative::kRidders, Derivative::kForward}) {
    FitOptions o = PhysicsOnly();
    o.derivative = d;
    o.parameters = {Param("mu", mu * 1.1), Param("b_m", kTruth.b_m * 0.9),
                    Param("k_e", kTruth.k_e * 1.1)};
    const FitReport r = Fit({m.experiment}, o);
    ASSERT_TRUE(r.ok) << DerivativeName(d) << ": " << r.message;
    for (const ParameterEstimate& p : r.parameters) {
      // Forward differences are first order: their Jacobian error (~h) slows
      // the last iterations but the minimum is the same; 5 digits is what
      // both reach comfortably at zero noise.
      EXPECT_GE(Digits(p.estimate, Truth(p.name, mu)), 5.0)
          << DerivativeName(d) << " " << p.name << " = " << p.estimate;
    }
  }
}

TEST(Threads, OneAndTwoThreadsGiveBitIdenticalFits) {
  const Made m = MakeExperiment(1.5, 0.5, 500, 0.05, 2e-3, 21);
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", 1.6), Param("b_m", 1.4e-4), Param("k_e", 0.05)};
  o.threads = 1;
  const FitReport r1 = Fit({m.experiment}, o);
  o.threads = 2;
  const FitReport r2 = Fit({m.experiment}, o);
  ASSERT_TRUE(r1.ok && r2.ok);
  for (size_t k = 0; k < r1.parameters.size(); ++k) {
    EXPECT_EQ(r1.parameters[k].estimate, r2.parameters[k].estimate);
    EXPECT_EQ(r1.parameters[k].std_error, r2.parameters[k].std_error);
  }
  EXPECT_EQ(r1.simulations, r2.simulations);
}

TEST(Progress, OneCallPerCeresIterationAndTheFitUnchanged) {
  const Made m = MakeExperiment(1.5, 0.5, 500, 0.05, 2e-3, 21);
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", 1.6), Param("b_m", 1.4e-4), Param("k_e", 0.05)};
  o.horizon_start = 0.1;  // 0.1, 0.2, 0.5 s: three stages
  const FitReport quiet = Fit({m.experiment}, o);
  std::vector<FitProgress> calls;
  o.progress = [&](const FitProgress& p) { calls.push_back(p); };
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(quiet.ok && r.ok) << r.message;
  // A report only: the same numbers bit for bit.
  for (size_t k = 0; k < r.parameters.size(); ++k) {
    EXPECT_EQ(r.parameters[k].estimate, quiet.parameters[k].estimate);
  }
  EXPECT_EQ(r.simulations, quiet.simulations);
  // Ceres calls back at iteration 0 (the start point) and after each
  // iteration: stage s gets iterations + 1 calls, numbered 0, 1, ...,
  // the last one at the point the stage ends with (Ceres' final cost).
  ASSERT_EQ(r.starts.size(), 1u);
  const std::vector<StageReport>& stages = r.starts[0].stages;
  ASSERT_EQ(stages.size(), 3u);
  size_t i = 0;
  for (size_t s = 0; s < stages.size(); ++s) {
    for (int it = 0; it <= stages[s].iterations; ++it, ++i) {
      ASSERT_LT(i, calls.size());
      EXPECT_EQ(calls[i].start, 0);
      EXPECT_EQ(calls[i].stage, static_cast<int>(s));
      EXPECT_EQ(calls[i].horizon, stages[s].horizon);
      EXPECT_EQ(calls[i].iteration, it);
    }
    EXPECT_EQ(calls[i - 1].cost, stages[s].cost);
  }
  // Then the re-weighted solve (stage -1) only if the weights moved; its
  // calls, if any, are at the full horizon.
  for (; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].stage, -1);
    EXPECT_EQ(calls[i].horizon, 0.5);
  }
}

// Four starts over a box of mu and k_e.
FitOptions FourStarts() {
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", 1.0), Param("k_e", kTruth.k_e)};
  o.parameters[0].lower = 0.5, o.parameters[0].upper = 2.0;
  o.parameters[1].lower = 0.03, o.parameters[1].upper = 0.1;
  o.starts = 4;
  o.seed = 3;
  return o;
}

TEST(MultiStart, ReportsEveryStartAndKeepsTheBest) {
  const Made m = MakeExperiment(1.0, 0.5, 500, 0.0, 0.0, 1);
  FitOptions o = FourStarts();
  o.include_initial_guess = false;
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.starts.size(), 4u);
  for (const StartReport& s : r.starts) {
    EXPECT_FALSE(s.from_initial_guess);
    ASSERT_EQ(s.initial.size(), 2u);
    // Inside the box.
    EXPECT_GE(s.initial[0], 0.5);
    EXPECT_LE(s.initial[0], 2.0);
    if (s.ok) EXPECT_GE(s.cost, r.starts[static_cast<size_t>(r.best_start)].cost);
  }
  EXPECT_GE(Digits(r.parameters[0].estimate, 1.0), 6.0) << r.BriefReport();
  // The same seed gives the same starts.
  const FitReport again = Fit({m.experiment}, o);
  for (size_t i = 0; i < r.starts.size(); ++i) EXPECT_EQ(again.starts[i].initial, r.starts[i].initial);
}

// FitOptions::run_starts, the seam a distributed run uses: a runner that
// fits the starts last to first gives bit for bit the report of the
// default loop (first to last). Each start is a pure function of its index
// (its own start point; every horizon stage resets the problem's caches
// and finite-difference steps), so neither the order nor the starts run
// before it on the shared problem may change it.
TEST(MultiStart, StartsRunInReverseThroughTheRunnerGiveTheDefaultReport) {
  const Made m = MakeExperiment(1.0, 0.5, 500, 0.0, 0.0, 1);
  const FitOptions o = FourStarts();
  const FitReport serial = Fit({m.experiment}, o);
  ASSERT_TRUE(serial.ok) << serial.message;
  int calls = 0;
  FitOptions reversed = o;
  reversed.run_starts = [&](int n, const StartFitter& fit_one, std::vector<StartOutcome>* out) {
    EXPECT_EQ(n, 4);
    EXPECT_EQ(out->size(), 4u);
    for (int i = n - 1; i >= 0; --i, ++calls) (*out)[static_cast<size_t>(i)] = fit_one(i);
    return true;
  };
  ExpectSameFit(Fit({m.experiment}, reversed), serial);
  EXPECT_EQ(calls, 4);

  // A runner that does not return the outcomes stops the fit.
  FitOptions stopping = o;
  stopping.run_starts = [](int, const StartFitter&, std::vector<StartOutcome>*) { return false; };
  const FitReport stopped = Fit({m.experiment}, stopping);
  EXPECT_FALSE(stopped.ok);
  EXPECT_EQ(stopped.message, "stopped: the starts' outcomes were not returned");
  // One that puts start 2's outcome in start 1's place fails it.
  FitOptions misplacing = o;
  misplacing.run_starts = [](int n, const StartFitter& fit_one, std::vector<StartOutcome>* out) {
    for (int i = 0; i < n; ++i) (*out)[static_cast<size_t>(i)] = fit_one(i == 1 ? 2 : i);
    return true;
  };
  const FitReport misplaced = Fit({m.experiment}, misplacing);
  EXPECT_FALSE(misplaced.ok);
  EXPECT_EQ(misplaced.message, "run_starts returned no outcome of start 1");
}

TEST(MultiStart, FailedStartsAreRecordedNotFatal) {
  // A step budget no run can meet: every start fails, each with the
  // simulator's message, and the report says so instead of crashing.
  const Made m = MakeExperiment(1.0, 0.5, 500, 0.0, 0.0, 1);
  FitOptions o = PhysicsOnly();
  o.simulator.max_steps = 5;
  o.starts = 2;
  const FitReport r = Fit({m.experiment}, o);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.starts.size(), 2u);
  for (const StartReport& s : r.starts) {
    EXPECT_FALSE(s.ok);
    EXPECT_NE(s.message.find("simulation failed"), std::string::npos) << s.message;
  }
  EXPECT_NE(r.message.find("every start failed"), std::string::npos) << r.message;
}

TEST(RobustLoss, HuberResistsOutliersThatPullPlainLeastSquares) {
  Made m = MakeExperiment(1.0, 0.5, 500, 0.05, 2e-3, 31);
  // Ten gross outliers (+1 A = 20 sigma) in the current.
  for (size_t i = 12; i < m.experiment.trace.size(); i += 25) m.experiment.trace.current[i] += 1.0;
  FitOptions o = NoisyOptions();
  o.parameters = {Param("mu", 1.0), Param("b_m", kTruth.b_m), Param("k_e", kTruth.k_e)};
  const FitReport plain = Fit({m.experiment}, o);
  o.loss = Loss::kHuber;
  const FitReport huber = Fit({m.experiment}, o);
  ASSERT_TRUE(plain.ok && huber.ok);
  // k_e (the parameter the current sees most directly): Huber's error is
  // smaller than plain least squares'.
  EXPECT_LT(std::fabs(huber.parameters[2].estimate - kTruth.k_e),
            std::fabs(plain.parameters[2].estimate - kTruth.k_e));
}

TEST(RecordedVoltage, DrivesTheSimulationThroughTheSamples) {
  // A trace recorded with its voltage, fitted with the voltage replayed
  // piecewise-linearly (the scenario's own voltage replaced by a wrong one
  // to prove it is not used). The replayed voltage differs from the sine
  // between samples (~1e-3 V at 1 kHz), so recovery is to ~3 digits.
  Scenario s;
  s.t_a = 0.5;
  SynthesisOptions so;
  so.sample_rate = 1000;
  so.voltage = true;
  const SynthesisResult syn = Synthesize(s, {}, so);
  ASSERT_TRUE(syn.ok);
  Experiment x;
  x.scenario = s;
  x.scenario.voltage = VoltageProfile::Constant(1.0);
  x.trace = syn.trace;
  x.use_recorded_voltage = true;
  x.sigma_current = 1e-2, x.sigma_angle = 1e-3;
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", 1.1)};
  const FitReport r = Fit({x}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_GE(Digits(r.parameters[0].estimate, 1.0), 3.0) << r.BriefReport();
}

TEST(InitialState, EncoderOriginIsFittedPerExperiment) {
  // An encoder whose zero is unknown: alpha0 fitted with mu. Noise-free
  // data, alpha0 guessed 0.05 rad off, mu 10% off; both come back to 6
  // digits (same reasoning as the zero-noise test above).
  const Made m = MakeExperiment(1.0, 0.5, 500, 0.0, 0.0, 1);
  FitOptions o = PhysicsOnly();
  o.parameters = {Param("mu", 1.1), Param("alpha0", M_PI / 2 + 0.05)};
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.parameters[1].name, "alpha0");
  EXPECT_GE(Digits(r.parameters[0].estimate, 1.0), 6.0) << r.BriefReport();
  EXPECT_GE(Digits(r.parameters[1].estimate, M_PI / 2), 6.0) << r.BriefReport();
  // With two experiments each gets its own copy, named by index.
  const FitReport two = Fit({m.experiment, m.experiment}, o);
  ASSERT_TRUE(two.ok) << two.message;
  ASSERT_EQ(two.parameters.size(), 3u);
  EXPECT_EQ(two.parameters[1].name, "alpha0[0]");
  EXPECT_EQ(two.parameters[2].name, "alpha0[1]");
}

TEST(NoiseLevels, EstimatedFromTheFitWhenNotGiven) {
  // sigma = 0 means "estimate": the final weights are the channels' RMS
  // residuals (corrected for P degrees of freedom). With 251 samples per
  // channel the sample sd is within ~4.5% (1 sd) of the truth; 15% is >3 sd.
  Made m = MakeExperiment(1.0, 0.5, 500, 0.05, 2e-3, 41);
  m.experiment.sigma_current = 0.0;
  m.experiment.sigma_angle = 0.0;
  FitOptions o = NoisyOptions();
  o.parameters = {Param("mu", 1.0), Param("b_m", kTruth.b_m), Param("k_e", kTruth.k_e)};
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_TRUE(r.channels[0].sigma_estimated);
  EXPECT_NEAR(r.channels[0].sigma, 0.05, 0.15 * 0.05);
  EXPECT_NEAR(r.channels[1].sigma, 2e-3, 0.15 * 2e-3);
  EXPECT_NEAR(r.residual_variance, 1.0, 0.05);  // the weights are the RMS residuals
}

TEST(BadInput, IsAReportWithAMessage) {
  const Made m = MakeExperiment(1.0, 0.1, 100, 0.0, 0.0, 1);
  FitOptions o = PhysicsOnly();
  EXPECT_NE(Fit({}, o).message.find("no experiments"), std::string::npos);
  o.parameters = {Param("muu", 1.0)};
  EXPECT_NE(Fit({m.experiment}, o).message.find("muu is not a scalar"), std::string::npos);
  o.parameters = {Param("t_a", 1.0)};
  EXPECT_NE(Fit({m.experiment}, o).message.find("t_a cannot be fitted"), std::string::npos);
  // 3 samples of one channel for 3 parameters.
  Experiment tiny = m.experiment;
  tiny.trace.t.resize(3);
  tiny.trace.current.resize(3);
  tiny.trace.angle.clear();
  o.parameters.clear();
  const FitReport r = Fit({tiny}, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("fewer samples than parameters"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace stickslip::identify
