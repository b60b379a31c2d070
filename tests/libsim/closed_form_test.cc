// The closed-form and conservation checks of docs/checks.md (1-5).
#include <gtest/gtest.h>

#include <cmath>

#include "closed_form.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace {

using testing::FirstRoot;
using testing::LinearMotor;
using testing::StickCurrent;

Scenario Paper(double mu) {
  Scenario s;
  s.model.mu = mu;
  return s;
}

// mu_upper = k_e (v0/r + v1 / sqrt(r^2 + (l w)^2)) / (m g d): the largest
// friction the stick-phase current can overcome when starting at alpha = pi/2.
double UpperThreshold(const Scenario& s) {
  const ModelParameters& p = s.model;
  const VoltageProfile& v = s.voltage;
  const double cmax = v.v0 / p.r + v.v1 / std::hypot(p.r, p.l * v.omega_v);
  return p.k_e * cmax / (p.m * p.g * p.d);
}

// ---- Check 1: energy balance ------------------------------------------------
RecordOptions WithEnergy() {
  RecordOptions o;
  o.energy = true;
  return o;
}

TEST(EnergyBalance, ClosesForTheQuadraticForm) {
  for (double mu : {0.3, 1.0, 2.0}) {
    const SimulationResult r = Simulate(Paper(mu), {}, WithEnergy());
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_TRUE(r.energy_tracked);
    // The ledger integrates the powers by Gauss quadrature on the dense
    // output of each step (rtol 1e-10); the interpolant's error, ~rtol per
    // step, sets the closure: measured ~1e-9 relative. 1e-8 leaves room
    // without hiding a missing term: the smallest term, damping, is ~1e-3 of
    // the input, and the printed form's imbalance is > 1e-5 (next test).
    EXPECT_LT(r.energy.relative_residual, 1e-8) << "mu = " << mu;
    EXPECT_GT(r.energy.input, 0.0);
    EXPECT_GT(r.energy.damping, 1e-4 * r.energy.input);
    if (mu > 0.5) {
      EXPECT_GT(r.energy.friction, 0.0);
    }
  }
}

TEST(EnergyBalance, VisiblyFailsForThePrintedForm) {
  Scenario s = Paper(0.3);
  s.model.centripetal = Centripetal::kAsPrinted;
  const SimulationResult r = Simulate(s, {}, WithEnergy());
  ASSERT_TRUE(r.ok) << r.message;
  // The printed term m d^2 sin cos omega does work that no ledger entry books:
  // its power m d^2 s co omega^2 is of the order of the damping power, so
  // the imbalance is orders of magnitude above the 1e-8 closure above.
  EXPECT_GT(r.energy.relative_residual, 1e-5);
}

// ---- Check 2: upper threshold in closed form --------------------------------
TEST(UpperThreshold, Is2831ForThePapersValues) {
  // 2.8314 for the paper's values (docs/model.md, section 7); the paper reads
  // 2.84 off its figure.
  EXPECT_NEAR(UpperThreshold(Paper(1.0)), 2.831, 5e-4);
}

TEST(UpperThreshold, StickTimeIsExactlyTheHorizonJustAbove) {
  Scenario s = Paper(1.0);
  s.model.mu = UpperThreshold(s) * (1 + 1e-6);
  const SimulationResult r = Simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.stick_episodes.size(), 1u);
  EXPECT_EQ(r.stick_time, s.t_a);  // one episode [0, t_a]: exact
}

TEST(UpperThreshold, StickTimeIsSmallerJustBelowAndFirstExitIsAtTheCurrentPeak) {
  Scenario s = Paper(1.0);
  s.model.mu = UpperThreshold(s) * (1 - 1e-4);
  const SimulationResult r = Simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LT(r.stick_time, s.t_a);
  ASSERT_GE(r.stick_episodes.size(), 1u);
  // The first exit is where k_e c(t) first reaches mu m g d, c in closed form.
  const ModelParameters& p = s.model;
  const double c0 = s.voltage.v0 / p.r;
  const double cap = p.mu * p.m * p.g * p.d;
  const double t_exit = FirstRoot(
      [&](double t) { return p.k_e * StickCurrent(p, s.voltage, 0.0, c0, t) - cap; },
      0.0, s.t_a, 1e-4);
  ASSERT_FALSE(std::isnan(t_exit));
  // Root location to ~1e-15 s relative; the stick current is integrated at
  // rtol 1e-10 (error ~3e-9 A against |c'| ~ 1 A/s near the near-grazing
  // peak, so ~1e-8 s allowed... measured well below).
  EXPECT_NEAR(r.stick_episodes[0].end, t_exit, 1e-6);
  EXPECT_EQ(r.stick_episodes[0].start, 0.0);
}

// ---- Check 3: every stick exit against the closed-form current --------------
TEST(StickPhase, EveryExitTimeMatchesTheAnalyticRoot) {
  for (double mu : {1.0, 1.5, 2.0}) {
    const Scenario s = Paper(mu);
    const SimulationResult r = Simulate(s);
    ASSERT_TRUE(r.ok) << r.message;
    const ModelParameters& p = s.model;
    // Walk the events: each stick onset gives (t_on, c_on, alpha*); the next
    // event must be the exit at the first root of |k_e c(t)| = F(alpha*).
    int checked = 0;
    for (size_t i = 0; i + 1 < r.events.size(); ++i) {
      const Event& on = r.events[i];
      if (on.to != Mode::kStick) continue;
      const Event& off = r.events[i + 1];
      ASSERT_EQ(off.kind, EventKind::kStickExit);
      const double cap = HoldingCapacity(p, on.alpha);
      auto g = [&](double t) {
        return std::fabs(p.k_e * StickCurrent(p, s.voltage, on.t, on.c, t)) - cap;
      };
      const double t_exit = FirstRoot(g, on.t, s.t_a, 1e-4);
      ASSERT_FALSE(std::isnan(t_exit));
      // The stick current is integrated at rtol 1e-10 from c_on; the guard
      // crosses with |d(k_e c)/dt| of order 1..10 N m/s, so the exit time
      // error is ~1e-10 s. 1e-8 s still catches any mistake in the
      // guard, the capacity or the reset (those move exits by >= 1e-4 s).
      EXPECT_NEAR(off.t, t_exit, 1e-8) << "mu = " << mu << ", onset at " << on.t;
      // alpha is frozen during stick.
      EXPECT_EQ(off.alpha, on.alpha);
      ++checked;
    }
    EXPECT_GT(checked, 100) << "mu = " << mu;  // ~140 episodes in 30 s
  }
}

// ---- Check 4: decoupled linear limit ------------------------------------------
TEST(LinearLimit, MatchesTheClosedFormWithAndWithoutReversals) {
  // d = 0 removes the cart: J = j_m, no friction torque, no centripetal term.
  // v1 > v0 drives the motor backwards part of the time (reversals through
  // omega = 0 with zero holding capacity).
  for (double v0 : {4.0, 1.0}) {
    Scenario s;
    s.model.d = 0.0;
    s.model.mu = 1.0;
    s.voltage = VoltageProfile::Sine(v0, 4.0, 30.0);
    s.t_a = 3.0;
    RecordOptions rec;
    for (double t = 0.0; t <= s.t_a; t += 0.01) rec.sample_times.push_back(t);
    const SimulationResult r = Simulate(s, {}, rec);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.stick_time, 0.0);
    if (v0 < 4.0) {
      EXPECT_GT(r.reversal_times.size(), 10u);
    }
    const double c0 = v0 / s.model.r;
    for (const Sample& x : r.trajectory) {
      const testing::LinearMotorState e =
          LinearMotor(s.model, s.voltage, s.initial.alpha0, c0, 0.0, x.t);
      // rtol 1e-10 on states of size ~10..100, accumulated over ~1e4 steps:
      // 1e-7 absolute for c, omega and 1e-6 for alpha (which reaches ~200 rad).
      EXPECT_NEAR(x.c, e.c, 1e-7) << "t = " << x.t;
      EXPECT_NEAR(x.omega, e.omega, 1e-7) << "t = " << x.t;
      EXPECT_NEAR(x.alpha, e.alpha, 1e-6) << "t = " << x.t;
    }
  }
}

// ---- Check 5: tolerance convergence ------------------------------------------
TEST(ToleranceConvergence, DefaultToleranceAgreesWithTightRunWhereConverged) {
  // mu = 0.8, 1.5 and 2.0 are in the non-chaotic part of the curve (their
  // tight-tolerance runs agree across methods to ~1e-8 s; docs/accuracy.md).
  // There the default tolerance must agree with rtol 1e-12 to 1e-6 s, the
  // accuracy stated for a 30 s stick time.
  for (double mu : {0.8, 1.5, 2.0}) {
    const Scenario s = Paper(mu);
    SimulatorOptions tight;
    tight.rtol = 1e-12;
    tight.atol = 1e-14;
    const SimulationResult ref = Simulate(s, tight);
    const SimulationResult def = Simulate(s);
    SimulatorOptions loose;
    loose.rtol = 1e-7;
    loose.atol = 1e-9;
    const SimulationResult lo = Simulate(s, loose);
    ASSERT_TRUE(ref.ok && def.ok && lo.ok);
    const double err_default = std::fabs(def.stick_time - ref.stick_time);
    const double err_loose = std::fabs(lo.stick_time - ref.stick_time);
    EXPECT_LT(err_default, 1e-6) << "mu = " << mu;
    EXPECT_LT(err_default, err_loose) << "mu = " << mu;
    // The first stick episodes agree closely whatever the later dynamics:
    // measured 5e-11 .. 2e-9 s at rtol 1e-10 for Adams, BDF, Verner and
    // Dormand-Prince alike (the mu = 0.8 onset is approached with small
    // |d omega/dt|, which turns a state error into a larger time error).
    ASSERT_GE(def.stick_episodes.size(), 5u);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(def.stick_episodes[i].start, ref.stick_episodes[i].start, 1e-8);
      EXPECT_NEAR(def.stick_episodes[i].end, ref.stick_episodes[i].end, 1e-8);
    }
  }
}

// ---- CVODE and ARKODE agree ---------------------------------------------------
TEST(EnergyBalance, TrackingTheLedgerDoesNotChangeTheRun) {
  // The ledger is quadrature on the dense output, outside the error test.
  const SimulationResult a = Simulate(Paper(1.0)), b = Simulate(Paper(1.0), {}, WithEnergy());
  EXPECT_EQ(a.stick_time, b.stick_time);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_FALSE(a.energy_tracked);
  EXPECT_TRUE(b.energy_tracked);
}

TEST(Integrators, CvodeAndArkodeAgreeOnStickTime) {
  const Scenario s = Paper(2.0);
  SimulatorOptions ref_options;
  ref_options.rtol = 1e-12;
  ref_options.atol = 1e-14;
  const SimulationResult ref = Simulate(s, ref_options);
  ASSERT_TRUE(ref.ok);
  for (Method m : {Method::kCvodeAdams, Method::kCvodeBdf, Method::kArkodeVerner65,
                   Method::kArkodeDormandPrince54}) {
    SimulatorOptions o;
    o.method = m;
    o.rtol = 1e-11;
    o.atol = 1e-13;
    const SimulationResult r = Simulate(s, o);
    ASSERT_TRUE(r.ok) << MethodName(m) << ": " << r.message;
    // mu = 2 is converged (previous test); the SUNDIALS methods at 1e-11
    // agree with the native methods at 1e-12 to ~1e-8 s (measured; taylor
    // and dop853 at 1e-12 agree to 2e-12 s here), 1e-6 s is the accuracy
    // stated for a stick time (docs/accuracy.md).
    EXPECT_NEAR(r.stick_time, ref.stick_time, 1e-6) << MethodName(m);
    EXPECT_EQ(r.stick_episodes.size(), ref.stick_episodes.size()) << MethodName(m);
  }
}

}  // namespace
}  // namespace stickslip
