// Multiple shooting, profile likelihood and the start search on the
// project's own synthesised traces (short, so that the file runs in well
// under a minute on 2 cores): the building blocks (shifted voltage, window
// planning), thread-count invariance, profile intervals against covariance
// intervals and their coverage, and a guess that never moves. The long
// chaotic records of the independent corpus are in corpus_shooting_test.cc.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "made_experiment.h"
#include "shooting_windows.h"
#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/multi_start.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/synthesize.h"

namespace stickslip::identify {
namespace {

const ModelParameters kTruth;  // the paper's values

// A record of the paper's set-up at mu, weighted with its true noise levels.
Experiment Synthesized(double mu, double t_a, double rate, double sigma_current,
                       double sigma_angle, std::uint64_t seed) {
  return MakeExperiment(mu, t_a, rate, sigma_current, sigma_angle, seed).experiment;
}

std::vector<FitParameter> Guesses(double mu, double factor) {
  std::vector<FitParameter> p = DefaultFitParameters();
  p[0].initial = mu * factor;
  p[1].initial = kTruth.b_m * factor;
  p[2].initial = kTruth.k_e * factor;
  return p;
}

// The synthesised records' truth: the paper's parameters and ideal sensors
// (SynthesisOptions' defaults: gain 1, no offsets, no delay).
double Truth(const std::string& name, double mu) {
  if (name == "mu") return mu;
  double v = 0.0;
  if (SensorModel{}.Get(name, &v)) return v;
  GetModelParameter(kTruth, name, &v);
  return v;
}

// ---- Building blocks ----------------------------------------------------------

TEST(ShiftedVoltage, IsTheProfileSeenFromTheWindowStart) {
  // v_shift(t) = v(t + t0) is an identity of trigonometry (sine and Fourier)
  // or of the table (piecewise linear): equal to rounding, 1e-12 V on
  // voltages of a few volts and phases up to k omega (t0 + t) ~ 400 rad.
  const std::vector<VoltageProfile> profiles = {
      VoltageProfile::Constant(3.0), VoltageProfile::Sine(4, 4, 30),
      VoltageProfile::Fourier(2, 30, {1.0, 0.5}, {0.3, -0.2, 0.1}),
      VoltageProfile::PiecewiseLinear({0, 1, 2.5, 4}, {0, 5, -1, 2}),
      VoltageProfile::PiecewiseLinear({0, 0.3, 1}, {1, 4, 1}, true)};
  for (const VoltageProfile& v : profiles) {
    for (double t0 : {0.0, 0.37, 1.9, 3.2}) {
      const VoltageProfile s = internal::ShiftedVoltage(v, t0, t0 + 0.8);
      for (double t = 0.0; t <= 0.8; t += 0.05) {
        EXPECT_NEAR(s(t), v(t + t0), 1e-12) << v.KindName() << " t0 = " << t0 << " t = " << t;
      }
    }
  }
}

TEST(WindowPlan, StartsInsideStickRunsWithTheirMeanAngle) {
  // A hand-made angle: stuck at 1.0 on [0, 0.1) s, moving, stuck at 2.0 on
  // [0.3, 0.5) s, moving. Every sample is exact (noise-free), so the stick
  // runs are exact constants and a boundary near 0.4 s must land inside the
  // second run, start in stick, and take its angle 2.0 exactly.
  Trace t;
  for (int i = 0; i <= 800; ++i) {
    const double s = i * 1e-3;
    double a = 1.0;
    if (s >= 0.1 && s < 0.3) a = 1.0 + (s - 0.1) / 0.2;
    if (s >= 0.3 && s < 0.5) a = 2.0;
    if (s >= 0.5) a = 2.0 + 3.0 * (s - 0.5);
    t.t.push_back(s);
    t.angle.push_back(a);
    t.current.push_back(1.0 + s);
  }
  internal::WindowPlanOptions o;
  o.window = 0.4;
  o.stuck.min_samples = 10;
  o.margin = 10;
  const std::vector<internal::WindowPlan> w = internal::PlanWindows(t, o, {});
  ASSERT_EQ(w.size(), 2u);
  EXPECT_TRUE(w[0].stick);
  EXPECT_EQ(w[0].alpha, 1.0);
  EXPECT_EQ(w[0].omega, 0.0);
  // The run [300, 500) shrunk by a quarter of its length from each end.
  EXPECT_GE(w[1].first, 350);
  EXPECT_LE(w[1].first, 449);
  EXPECT_TRUE(w[1].stick);
  EXPECT_EQ(w[1].alpha, 2.0);
  // The current is linear: a local quadratic reproduces it to rounding.
  EXPECT_NEAR(w[1].c, 1.0 + t.t[static_cast<size_t>(w[1].first)], 1e-12);
  EXPECT_EQ(w[0].end, w[1].first);
  EXPECT_EQ(w[1].end, 801);
}

TEST(WindowPlan, StickTestAtOneHundredHertzUsesTheStatedNoise) {
  // mu = 0.8 at 100 Hz: the angle's second differences are the motion's
  // (its sampling is coarse against the 0.2 s voltage period), many times
  // the angle noise. A stuck run is constant within 6 sd of the noise the
  // fit states, not of that estimate, or a fast slip reads as stick.
  const double sigma = 2e-3;
  const Experiment e = Synthesized(0.8, 4.0, 100, 0.05, sigma, 7);
  EXPECT_GT(EstimateNoiseSigma(e.trace.angle), 10.0 * sigma);
  const double noise = internal::StuckNoiseSigma(e.trace.angle, sigma);
  EXPECT_EQ(noise, sigma);
  // Without a stated sd the data's estimate stays (exact data, encoders).
  EXPECT_EQ(internal::StuckNoiseSigma(e.trace.angle, 0.0), EstimateNoiseSigma(e.trace.angle));
  // Stick at mu = 0.8 lasts 6-19 ms: with that range only the stops and
  // their slow neighbours are stuck (13% of the corpus' 100 Hz record; 43%
  // with the estimate's range).
  internal::StuckOptions o;
  o.min_samples = 2;  // 10 ms (MultipleShootingOptions::stick_min_duration)
  o.range = internal::StuckRange(noise, 1e3);
  const std::vector<char> stuck = internal::StuckSamples(e.trace, o);
  long n = 0;
  for (char c : stuck) n += c;
  EXPECT_LT(static_cast<double>(n) / static_cast<double>(stuck.size()), 0.25);
}

// ---- Multiple shooting on a synthesised record --------------------------------

// Multiple shooting with 0.5 s windows from guesses 10% off at mu = 1.5.
FitOptions HalfSecondWindows() {
  FitOptions o;
  o.method = FitMethod::kMultipleShooting;
  o.shooting.window = 0.5;
  o.parameters = Guesses(1.5, 1.1);
  return o;
}

TEST(MultipleShooting, OneAndTwoThreadsGiveBitIdenticalFits) {
  // Each window's runs write their own outputs and Ceres runs in one
  // thread, so the thread count must not change a single bit.
  const Experiment x = Synthesized(1.5, 1.5, 500, 0.05, 2e-3, 3);
  FitOptions o = HalfSecondWindows();
  o.threads = 1;
  const FitReport a = Fit({x}, o);
  o.threads = 2;
  const FitReport b = Fit({x}, o);
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  for (size_t k = 0; k < a.parameters.size(); ++k) {
    EXPECT_EQ(a.parameters[k].estimate, b.parameters[k].estimate) << a.parameters[k].name;
    EXPECT_EQ(a.parameters[k].std_error, b.parameters[k].std_error) << a.parameters[k].name;
  }
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.simulations, b.simulations);
  EXPECT_GT(a.shooting.windows, 1);
}

// FitOptions::run_starts with multiple shooting, as on rank 0 of an MPI
// run: the outcomes come from another Fit() call (another process; here
// with the starts in reverse), none fitted by this call's fit_one. The fit
// then fits the best start once more to continue from its windows, and the
// report must be the default loop's, bit for bit: each start is a pure
// function of its index.
TEST(MultipleShooting, StartsFittedElsewhereGiveTheDefaultReport) {
  const Experiment x = Synthesized(1.5, 1.5, 500, 0.05, 2e-3, 3);
  FitOptions o = HalfSecondWindows();
  o.starts = 3;
  const FitReport serial = Fit({x}, o);
  ASSERT_TRUE(serial.ok) << serial.message;
  std::vector<StartOutcome> elsewhere;
  FitOptions worker = o;
  worker.run_starts = [&](int n, const StartFitter& fit_one, std::vector<StartOutcome>* out) {
    elsewhere = *out;
    for (int i = n - 1; i >= 0; --i) elsewhere[static_cast<size_t>(i)] = fit_one(i);
    return false;  // a worker keeps nothing
  };
  EXPECT_FALSE(Fit({x}, worker).ok);
  ASSERT_EQ(elsewhere.size(), 3u);
  FitOptions root = o;
  root.run_starts = [&](int, const StartFitter&, std::vector<StartOutcome>* out) {
    *out = elsewhere;
    return true;
  };
  const FitReport r = Fit({x}, root);
  ExpectSameFit(r, serial);
  EXPECT_EQ(r.shooting.windows, serial.shooting.windows);
  EXPECT_EQ(r.shooting.max_defect, serial.shooting.max_defect);
}

TEST(MultipleShooting, RecoversARegularRecordLikeSingleShooting) {
  // Both estimators are consistent, so on the same data both must land
  // within 3 of their SEs of the truth; the windows join into one
  // trajectory (the largest continuity defect a small fraction of a noise
  // sd), and their start states are reported.
  const double mu = 1.5;
  const Experiment x = Synthesized(mu, 2.0, 500, 0.05, 2e-3, 21);
  FitOptions o;
  o.parameters = Guesses(mu, 1.0);
  o.method = FitMethod::kMultipleShooting;
  const FitReport r = Fit({x}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.identifiable) << r.BriefReport();
  for (const ParameterEstimate& p : r.parameters) {
    EXPECT_LE(std::fabs(p.estimate - Truth(p.name, mu)), 3.0 * p.std_error) << r.BriefReport();
  }
  // kappa = 0.01 weighs a defect of 1% of a noise sd like one sample's
  // residual: a defect of 0.1 sd would cost 50, far above what the data pull.
  EXPECT_LT(r.shooting.max_defect, 0.1);
  EXPECT_EQ(r.shooting.windows, static_cast<int>(r.shooting.window_list.size()));
  EXPECT_EQ(r.method, FitMethod::kMultipleShooting);
}

TEST(MultipleShooting, InitialStateParametersAreRejected) {
  const Experiment x = Synthesized(1.5, 0.5, 500, 0.05, 2e-3, 1);
  FitOptions o;
  o.method = FitMethod::kMultipleShooting;
  o.parameters = DefaultFitParameters();
  o.parameters.push_back(FitParameter{});
  o.parameters.back().name = "c0";
  const FitReport r = Fit({x}, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("c0"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("multiple shooting"), std::string::npos) << r.message;
}

// ---- Profile likelihood -------------------------------------------------------

TEST(Profile, AgreesWithTheCovarianceIntervalOnARegularRecord) {
  // On a regular record the cost is close to quadratic over +-2 SE, so the
  // profile interval (re-optimised) and the covariance interval
  // (linearised) must agree: each bound within 10% of the covariance
  // half-width.
  const double mu = 1.5;
  const Experiment x = Synthesized(mu, 1.0, 500, 0.05, 2e-3, 31);
  FitOptions o;
  o.parameters = Guesses(mu, 1.0);
  o.horizon_start = 0.0;
  o.profile.parameters = {"mu", "b_m", "k_e"};
  const FitReport r = Fit({x}, o);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.profiles.size(), 3u);
  for (const ParameterProfile& p : r.profiles) {
    EXPECT_TRUE(p.ok) << p.name << ": " << p.message;
    EXPECT_FALSE(p.low_open || p.high_open) << p.name;
    EXPECT_LE(p.disagreement, 0.1) << p.name << " profile [" << p.ci95_low << ", "
                                   << p.ci95_high << "] covariance [" << p.covariance_low
                                   << ", " << p.covariance_high << "]";
    EXPECT_TRUE(p.agrees) << p.name;
    // The path crosses the threshold, so its outermost points lie beyond it.
    EXPECT_GT(p.points.front().delta_cost, 1.92) << p.name;
    EXPECT_GT(p.points.back().delta_cost, 1.92) << p.name;
  }
}

TEST(Profile, IntervalsCoverTheTruthIn17To20Of20Seeds) {
  // 20 fixed seeds, 0.4 s at 500 Hz, Gaussian noise (the fit's noise model
  // exactly). The count of covering 95% intervals is binomial(20, 0.95):
  // P(< 17) = 1.6% per parameter if the intervals are right, while
  // intervals half as wide as they should be would cover ~68% (13-14 of 20).
  const double mu = 1.0;
  const std::vector<std::string> names = {"mu", "b_m", "k_e"};
  std::vector<int> covered(names.size(), 0);
  for (int seed = 1; seed <= 20; ++seed) {
    const Experiment x = Synthesized(mu, 0.4, 500, 0.05, 2e-3, 2000 + seed);
    FitOptions o;
    o.parameters = Guesses(mu, 1.0);
    o.horizon_start = 0.0;
    o.function_tolerance = 1e-8;
    o.parameter_tolerance = 1e-8;
    o.profile.parameters = names;
    o.profile.step = 1.0;
    const FitReport r = Fit({x}, o);
    ASSERT_TRUE(r.ok) << "seed " << seed << ": " << r.message;
    ASSERT_EQ(r.profiles.size(), names.size());
    for (size_t k = 0; k < names.size(); ++k) {
      const ParameterProfile& p = r.profiles[k];
      const double truth = Truth(names[k], mu);
      if (!p.low_open && !p.high_open && p.ci95_low <= truth && truth <= p.ci95_high) {
        ++covered[k];
      }
    }
  }
  for (size_t k = 0; k < names.size(); ++k) {
    EXPECT_GE(covered[k], 17) << names[k];
    std::printf("coverage %s: %d of 20\n", names[k].c_str(), covered[k]);
    EXPECT_LE(covered[k], 20) << names[k];
  }
}

// ---- Start search ----------------------------------------------------------------

TEST(StartSearch, AGuessThatNeverMovesIsReplacedAndTheFitRecovers) {
  // mu = 3.5 is above the breakaway threshold of the paper's set-up
  // (k_e (v0/r + v1/|z|) / (m g d) = 2.83): from rest the rig never moves,
  // every Jacobian column of mu is zero, and a local fit would return the
  // guess. The search must see that, scan, and start the fit in the data's
  // regime; the fit then lands within 3 SE of the truth.
  const double mu = 1.0;
  const Experiment x = Synthesized(mu, 1.0, 500, 0.05, 2e-3, 41);
  FitOptions o;
  o.parameters = Guesses(mu, 1.0);
  o.parameters[0].initial = 3.5;
  const FitReport r = Fit({x}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.start_search.checked);
  EXPECT_TRUE(r.start_search.triggered) << r.start_search.reason;
  EXPECT_EQ(r.start_search.guess_moving, 0.0);
  EXPECT_GT(r.start_search.data_moving, 0.05);
  // Its note (beside the method's, when the fit chose multiple shooting).
  int searched = 0;
  for (const std::string& n : r.notes) searched += n.find("never moves") != std::string::npos;
  EXPECT_EQ(searched, 1) << r.BriefReport();
  EXPECT_TRUE(r.identifiable) << r.BriefReport();
  for (const ParameterEstimate& p : r.parameters) {
    EXPECT_LE(std::fabs(p.estimate - Truth(p.name, mu)), 3.0 * p.std_error) << r.BriefReport();
  }
}

TEST(StartSearch, AGuessInTheDataRegimeIsLeftAlone) {
  // Guesses 10% off move like the data: the check runs (one simulation),
  // the search does not.
  const Experiment x = Synthesized(1.0, 1.0, 500, 0.05, 2e-3, 42);
  FitOptions o;
  o.parameters = Guesses(1.0, 1.1);
  const FitReport r = Fit({x}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.start_search.checked);
  EXPECT_FALSE(r.start_search.triggered) << r.start_search.reason;
  for (const std::string& n : r.notes) {
    EXPECT_EQ(n.find("start search"), std::string::npos) << n;
    EXPECT_EQ(n.find("never moves"), std::string::npos) << n;
  }
  EXPECT_EQ(r.start_search.simulations, 1);
}

}  // namespace
}  // namespace stickslip::identify
