// Voltage design: known answers, constraints re-checked by simulation,
// robustness of the optimum, determinism across thread counts.
#include <cmath>

#include <gtest/gtest.h>

#include "dopt_problem.h"
#include "stickslip/optimize/design.h"

namespace stickslip::optimize {
namespace {

TEST(SearchOptions, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(SearchOptions{}.IsValid(&error)) << error;
}

TEST(DesignProblem, WithoutABudgetIsRefusedWithAnExplanation) {
  DesignProblem p;
  std::string error;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("no budget"), std::string::npos) << error;
  EXPECT_NE(error.find("full voltage"), std::string::npos) << error;
  const DesignResult r = Optimize(p, SearchOptions{});
  EXPECT_FALSE(r.ok);
}

TEST(DesignProblem, BudgetMeasurementsBeyondTheEvaluationLimitAreRefused) {
  // The paper's design: 64 t_a K max(omega_v) / 2 pi = 64 * 30 * 4 * 100 /
  // 2 pi = 1.2e5 samples per budget check, each a sum of K = 4 harmonics:
  // 4.9e5 term evaluations, far inside the 1e7 limit.
  DesignProblem p;
  p.family = ProfileFamily::Default(FamilyKind::kFourier, 8.0, 4);
  p.budget.v_peak = 6.0;
  p.scenario.t_a = 30.0;
  std::string error;
  ASSERT_TRUE(p.IsValid(&error)) << error;
  // t_a = 3000 s with omega_v up to 3000 rad/s: 64 * 3000 * 4 * 3000 / 2 pi
  // = 3.7e8 samples (1.5e9 evaluations), far beyond the limit (a validation
  // that took > 60 s and 1.4 GB without it).
  p.scenario.t_a = 3000.0;
  p.family.upper[static_cast<size_t>(p.family.IndexOf("omega_v"))] = 3000.0;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("t_a = 3000 s and omega_v up to 3000 rad/s with 4 harmonics"),
            std::string::npos) << error;
  // 41 harmonics up to 200 rad/s over 30 s: 2.5e6 samples, each a sum of
  // 41 terms, 1.0e8 evaluations (found by the job parser's fuzzer: its
  // validation took 6.2 s in a Release build).
  p.scenario.t_a = 30.0;
  p.family = ProfileFamily::Default(FamilyKind::kFourier, 8.0, 41);
  p.family.upper[static_cast<size_t>(p.family.IndexOf("omega_v"))] = 200.0;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("with 41 harmonics"), std::string::npos) << error;
  p.scenario.t_a = 3000.0;
  // The piecewise-linear family: one sample per knot, t_a N / min(period) =
  // 3000 * 8 / 1e-3 = 2.4e7 > 1e7; a period down to 1e-2 s gives 2.4e6.
  p.family = ProfileFamily::Default(FamilyKind::kPiecewiseLinear, 8.0, 8);
  p.family.lower[0] = 1e-3;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("a period down to 0.001 s with 8 knots"), std::string::npos) << error;
  p.family.lower[0] = 1e-2;
  EXPECT_TRUE(p.IsValid(&error)) << error;
}

TEST(DesignProblem, BudgetBelowTheFamilysReachIsDetected) {
  DesignProblem p;
  p.family = ProfileFamily::Default(FamilyKind::kSine, 8.0);
  p.family.lower[0] = 3.0;  // v0 >= 3 V: every profile has a peak >= 3 V
  p.budget.v_peak = 2.0;
  std::string error;
  ASSERT_TRUE(p.IsValid(&error)) << error;
  EXPECT_FALSE(CheckBudgetReachable(p, &error));
  EXPECT_NE(error.find("v_peak = 2"), std::string::npos) << error;
  EXPECT_NE(error.find("lowest peak is 3 V"), std::string::npos) << error;
  p.budget.v_peak = 3.5;
  EXPECT_TRUE(CheckBudgetReachable(p, &error)) << error;
}

// Known answer. With a constant voltage v the stall torque is k_e v / r; a
// slip arc can end (omega -> 0) only where the drive falls below the friction
// capacity mu m g d |sin alpha| <= mu m g d, and at omega = 0 the current is
// at most v / r. So v > v_break = mu m g d r / k_e never sticks: for mu = 1
// and the paper's values v_break = 1 * 5 * 9.81 * 0.01 * 0.307 / 0.0533 =
// 2.826 V. With V_peak = 6 V a sine v0 + v1 sin(w t) with v0 - v1 > v_break
// (plus a margin for the inertia) is inside the budget and never stops, so
// the optimum is exactly zero stick time.
DesignProblem KnownAnswerProblem() {
  DesignProblem p;
  p.scenario.model.mu = 1.0;
  p.scenario.t_a = 5.0;
  p.family = ProfileFamily::Default(FamilyKind::kSine, 6.0);
  p.family.lower[2] = 5.0;
  p.family.upper[2] = 60.0;
  p.budget.v_peak = 6.0;
  return p;
}

TEST(Design, ConstantAboveBreakawayIsTheKnownZeroStickAnswer) {
  const DesignProblem p = KnownAnswerProblem();
  const ModelParameters& m = p.scenario.model;
  const double v_break = m.mu * m.m * m.g * m.d * m.r / m.k_e;
  ASSERT_NEAR(v_break, 2.826, 1e-3);
  // The witness: a constant 6 V never sticks (exactly zero, no episode).
  Scenario constant = p.scenario;
  constant.voltage = VoltageProfile::Constant(6.0);
  const SimulationResult witness = Simulate(constant);
  ASSERT_TRUE(witness.ok) << witness.message;
  ASSERT_EQ(witness.stick_time, 0.0);

  SearchOptions s;
  s.global_samples = 16;
  s.local_starts = 1;
  s.max_iterations = 2;
  s.threads = 2;
  const DesignResult r = Optimize(p, s);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.best.stick_time, 0.0) << r.BriefReport();
  EXPECT_TRUE(r.best.constraints.feasible);
  EXPECT_GT(r.baseline.stick_time, 0.1);  // the paper's sine does stick at mu = 1
  // Independent re-simulation of the returned profile: no stick at all.
  Scenario check = p.scenario;
  check.voltage = r.profile;
  const SimulationResult again = Simulate(check);
  ASSERT_TRUE(again.ok);
  EXPECT_EQ(again.stick_time, 0.0);
  EXPECT_TRUE(again.stick_episodes.empty());
  EXPECT_TRUE(r.robustness.passed);
}

// A short, cheap stick-time problem at mu = 2 for the properties below.
DesignProblem ShortMu2Problem(FamilyKind kind) {
  DesignProblem p;
  p.scenario.model.mu = 2.0;
  p.scenario.t_a = 3.0;
  p.family = ProfileFamily::Default(kind, 8.0, kind == FamilyKind::kFourier ? 2 : 4);
  p.budget.v_peak = 8.0;
  p.budget.v_rms = std::sqrt(24.0);
  return p;
}

SearchOptions SmallSearch(int threads) {
  SearchOptions s;
  s.global_samples = 8;
  s.local_starts = 1;
  s.max_iterations = 2;
  s.max_evaluations = 40;
  s.robust_candidates = 3;
  s.threads = threads;
  return s;
}

TEST(Design, SameSeedSameAnswerForAnyThreadCount) {
  const DesignProblem p = ShortMu2Problem(FamilyKind::kSine);
  const DesignResult one = Optimize(p, SmallSearch(1));
  const DesignResult two = Optimize(p, SmallSearch(2));
  const DesignResult three = Optimize(p, SmallSearch(3));
  ASSERT_TRUE(one.ok && two.ok && three.ok) << one.message << two.message;
  // Bit-identical: every evaluation is a pure function of its point.
  EXPECT_EQ(one.best_parameters, two.best_parameters);
  EXPECT_EQ(one.best_parameters, three.best_parameters);
  EXPECT_EQ(one.best.objective, two.best.objective);
  EXPECT_EQ(one.evaluations, two.evaluations);
  EXPECT_EQ(one.evaluations, three.evaluations);
  ASSERT_EQ(one.history.size(), two.history.size());
  for (size_t i = 0; i < one.history.size(); ++i)
    EXPECT_EQ(one.history[i].objective, two.history[i].objective) << i;
  // A different seed explores different points.
  SearchOptions other = SmallSearch(2);
  other.seed = 7;
  const DesignResult seven = Optimize(p, other);
  ASSERT_TRUE(seven.ok);
  EXPECT_NE(seven.history[1].objective, one.history[1].objective);
}

// SearchOptions::run_global, the seam a distributed run uses: a runner that
// evaluates the global points last to first, on one simulator of its own,
// gives the result of the default threaded loop bit for bit (each
// evaluation is a pure function of its point). Both on one thread: the
// robustness stage re-simulates its candidates a block of `threads` at a
// time, so its simulation count depends on the thread count.
TEST(Design, GlobalPointsInReverseThroughTheRunnerGiveTheDefaultResult) {
  const DesignProblem p = ShortMu2Problem(FamilyKind::kSine);
  const DesignResult threaded = Optimize(p, SmallSearch(1));
  ASSERT_TRUE(threaded.ok) << threaded.message;
  SearchOptions s = SmallSearch(1);
  long asked = 0;
  s.run_global = [&](long n, const PointEvaluator& evaluate, std::vector<PointEvaluation>* out) {
    EXPECT_EQ(static_cast<long>(out->size()), n);
    HybridSimulator simulator;
    for (long i = n - 1; i >= 0; --i) (*out)[static_cast<size_t>(i)] = evaluate(i, simulator);
    asked = n;
    return true;
  };
  const DesignResult r = Optimize(p, s);
  ASSERT_TRUE(r.ok) << r.message;
  // The baseline (inside the sine family's bounds) and 7 Halton points.
  EXPECT_EQ(asked, 8);
  EXPECT_EQ(r.best_parameters, threaded.best_parameters);
  EXPECT_EQ(r.best.objective, threaded.best.objective);
  EXPECT_EQ(r.baseline.objective, threaded.baseline.objective);
  EXPECT_EQ(r.evaluations, threaded.evaluations);
  EXPECT_EQ(r.simulations, threaded.simulations);
  EXPECT_EQ(r.robustness.objective_tight, threaded.robustness.objective_tight);
  ASSERT_EQ(r.history.size(), threaded.history.size());
  for (size_t i = 0; i < r.history.size(); ++i) {
    EXPECT_EQ(r.history[i].stage, threaded.history[i].stage) << i;
    EXPECT_EQ(r.history[i].objective, threaded.history[i].objective) << i;
    EXPECT_EQ(r.history[i].best, threaded.history[i].best) << i;
  }
  ASSERT_EQ(r.local_runs.size(), threaded.local_runs.size());
  for (size_t i = 0; i < r.local_runs.size(); ++i) {
    EXPECT_EQ(r.local_runs[i].start, threaded.local_runs[i].start);
    EXPECT_EQ(r.local_runs[i].end_objective, threaded.local_runs[i].end_objective);
  }

  // A runner that does not return the evaluations stops the design; one
  // that returns another point's evaluation fails it.
  s.run_global = [](long, const PointEvaluator&, std::vector<PointEvaluation>*) { return false; };
  const DesignResult stopped = Optimize(p, s);
  EXPECT_FALSE(stopped.ok);
  EXPECT_EQ(stopped.message, "stopped: the global stage's evaluations were not returned");
  s.run_global = [](long n, const PointEvaluator& evaluate, std::vector<PointEvaluation>* out) {
    HybridSimulator simulator;
    for (long i = 0; i < n; ++i) (*out)[static_cast<size_t>(i)] = evaluate(n - 1 - i, simulator);
    return true;
  };
  const DesignResult swapped = Optimize(p, s);
  EXPECT_FALSE(swapped.ok);
  EXPECT_EQ(swapped.message, "design failed: run_global returned no evaluation of point 0");
}

// Re-measures the returned profile from scratch: peak and RMS of v(t) over
// the horizon, the mean power from a fresh simulation's energy ledger, and
// the bounds. Nothing may exceed its limit by more than rounding (1e-12
// relative: the projection lands exactly on the active limit).
void ExpectWithinBudget(const DesignProblem& p, const DesignResult& r) {
  ASSERT_TRUE(r.ok) << r.message;
  const VoltageMeasures m = MeasureVoltage(r.profile, p.scenario.t_a);
  EXPECT_LE(m.peak, p.budget.v_peak * (1.0 + 1e-12));
  EXPECT_LE(m.rms, p.budget.v_rms * (1.0 + 1e-12));
  if (std::isfinite(p.budget.p_mean)) {
    Scenario sc = p.scenario;
    sc.voltage = r.profile;
    RecordOptions rec;
    rec.energy = true;
    const SimulationResult s = Simulate(sc, p.simulator, rec);
    ASSERT_TRUE(s.ok);
    EXPECT_LE(s.energy.input / sc.t_a, p.budget.p_mean * (1.0 + 1e-12));
  }
  for (size_t i = 0; i < r.best_parameters.size(); ++i) {
    EXPECT_GE(r.best_parameters[i], p.family.lower[i]) << r.names[i];
    EXPECT_LE(r.best_parameters[i], p.family.upper[i]) << r.names[i];
  }
}

TEST(Design, NoReturnedProfileViolatesPeakOrRms) {
  for (FamilyKind k : {FamilyKind::kSine, FamilyKind::kFourier, FamilyKind::kPiecewiseLinear}) {
    SCOPED_TRACE(FamilyKindName(k));
    const DesignProblem p = ShortMu2Problem(k);
    ExpectWithinBudget(p, Optimize(p, SmallSearch(2)));
  }
}

TEST(Design, NoReturnedProfileViolatesAMeanPowerLimit) {
  DesignProblem p = ShortMu2Problem(FamilyKind::kSine);
  // The paper's sine draws about 10 W at mu = 2 over 3 s (measured below);
  // half of it is binding for most of the box.
  Scenario sc = p.scenario;
  RecordOptions rec;
  rec.energy = true;
  const double paper_power = Simulate(sc, {}, rec).energy.input / sc.t_a;
  p.budget.p_mean = 0.5 * paper_power;
  const DesignResult r = Optimize(p, SmallSearch(2));
  ExpectWithinBudget(p, r);
  EXPECT_FALSE(r.baseline.constraints.feasible);
}

}  // namespace
}  // namespace stickslip::optimize

namespace stickslip::optimize {
namespace {

// D-optimal design, on predicted (Cramer-Rao) standard errors from
// optimize/fisher.h: the paper's sine and the designed voltage scored on the
// same measurement model (1 kHz current and angle, sigma_c = 10 mA,
// sigma_a = 1 mrad) for 0.5 s at mu = 2.0, V_peak = 8 V, V_rms = sqrt(24) V.
// The designed one must give a larger ln det F and a smaller standard error
// on every one of mu, b_m, k_e. (At mu = 1 over 1 s the paper's sine is
// already close to D-optimal in the sine family: designs there raise ln det
// but not every marginal SE.) The end-to-end version through identify's
// synthesize + fit is dopt_identify_test.cc.
TEST(Design, DOptimalBeatsThePaperSineOnPredictedStandardErrors) {
  const DesignProblem p = testing::DOptimalMu2Problem();
  const SearchOptions s = testing::DOptimalMu2Search();
  const DesignResult r = Optimize(p, s);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.best.relative_std_errors.size(), 3u);
  ASSERT_EQ(r.baseline.relative_std_errors.size(), 3u);
  EXPECT_GT(r.best.log_det, r.baseline.log_det);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_LT(r.best.relative_std_errors[i], r.baseline.relative_std_errors[i])
        << p.fisher.parameters[i] << ": " << r.BriefReport();
  }
  EXPECT_TRUE(r.robustness.passed) << r.robustness.relative_change;
}

}  // namespace
}  // namespace stickslip::optimize

namespace stickslip::optimize {
namespace {

// t_skip: only stick inside [t_skip, t_a] counts; episodes straddling
// t_skip are clipped. Checked against the episode list of a plain run.
TEST(ScoreProfile, StickTimeAfterTSkipClipsTheEpisodes) {
  DesignProblem p;
  p.scenario.model.mu = 2.0;
  p.scenario.t_a = 3.0;
  p.family = ProfileFamily::Default(FamilyKind::kSine, 8.0);
  p.budget.v_peak = 8.0;
  p.t_skip = 1.234;
  const Score s = ScoreProfile(p, p.scenario.voltage, p.simulator);
  ASSERT_TRUE(s.ok) << s.message;
  const SimulationResult r = Simulate(p.scenario);
  double expected = 0.0;
  for (const StickEpisode& e : r.stick_episodes)
    expected += std::max(0.0, e.end - std::max(e.start, p.t_skip));
  EXPECT_NEAR(s.stick_time, expected, 1e-12);
  EXPECT_NEAR(s.stick_time_total, r.stick_time, 1e-12);
  EXPECT_LT(s.stick_time, s.stick_time_total);
  EXPECT_EQ(s.objective, s.stick_time);
}

}  // namespace
}  // namespace stickslip::optimize
