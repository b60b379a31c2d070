// The hybrid automaton's transitions, bookkeeping and edge cases
// (stickslip/hybrid_simulator.h; docs/model.md, "Special states";
// docs/checks.md, check 7).
#include "stickslip/hybrid_simulator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "closed_form.h"

namespace stickslip {
namespace {

Scenario Short(double mu, double t_a = 3.0) {
  Scenario s;
  s.model.mu = mu;
  s.t_a = t_a;
  return s;
}

// Holds for every result: the stick time is the sum of its episodes, which are
// ordered, disjoint and inside [0, t_end].
void ExpectConsistentBookkeeping(const SimulationResult& r) {
  double sum = 0.0, last_end = 0.0;
  for (const StickEpisode& e : r.stick_episodes) {
    EXPECT_GE(e.start, last_end);
    EXPECT_GE(e.end, e.start);
    EXPECT_LE(e.end, r.t_end);
    sum += e.end - e.start;
    last_end = e.end;
  }
  // Summation order is the same as the simulator's: exact equality up to
  // the rounding of one addition per episode.
  EXPECT_NEAR(r.stick_time, sum, 1e-12 * (1 + r.stick_episodes.size()));
}

TEST(HybridSimulator, NoFrictionMeansNoStickEver) {
  const SimulationResult r = Simulate(Short(0.0, 30.0));
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.stick_time, 0.0);
  EXPECT_TRUE(r.stick_episodes.empty());
  EXPECT_EQ(r.t_end, 30.0);
}

TEST(HybridSimulator, BookkeepingIsConsistentAndDeterministic) {
  HybridSimulator sim;
  const Scenario s = Short(1.2, 10.0);
  const SimulationResult a = sim.Run(s, {});
  const SimulationResult b = sim.Run(s, {});  // reused workspace
  const SimulationResult c = Simulate(s);     // fresh workspace
  ASSERT_TRUE(a.ok) << a.message;
  ExpectConsistentBookkeeping(a);
  EXPECT_GT(a.stick_episodes.size(), 10u);
  EXPECT_EQ(a.stick_time, b.stick_time);
  EXPECT_EQ(a.stick_time, c.stick_time);
  EXPECT_EQ(a.stats.steps, c.stats.steps);
  // Each onset is followed by an exit (or the horizon); events alternate.
  for (size_t i = 1; i < a.events.size(); ++i)
    EXPECT_EQ(a.events[i].from, a.events[i - 1].to);
}

// Every number of two results, bit for bit.
void ExpectSameRun(const SimulationResult& a, const SimulationResult& b) {
  ASSERT_EQ(a.ok, b.ok) << a.message << " / " << b.message;
  EXPECT_EQ(a.stick_time, b.stick_time);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t k = 0; k < a.events.size(); ++k) {
    EXPECT_EQ(a.events[k].t, b.events[k].t) << k;
    EXPECT_EQ(a.events[k].c, b.events[k].c) << k;
  }
  EXPECT_EQ(a.final_alpha, b.final_alpha);
  EXPECT_EQ(a.final_omega, b.final_omega);
  EXPECT_EQ(a.final_c, b.final_c);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_EQ(a.stats.rhs_evaluations, b.stats.rhs_evaluations);
  EXPECT_EQ(a.stats.failed_steps, b.stats.failed_steps);
  EXPECT_EQ(a.stats.root_evaluations, b.stats.root_evaluations);
  EXPECT_EQ(a.stats.reinits, b.stats.reinits);
}

TEST(HybridSimulator, AReusedSimulatorGivesTheNumbersOfAFreshOne) {
  // The integrators are made once per simulator and method and reused: a
  // run must not depend on the runs before it (other options of the same
  // method, another scenario), for every method.
  const Scenario x = Short(1.5, 1.0), y = Short(0.8, 0.7);
  for (Method m : {Method::kTaylor, Method::kDop853, Method::kCvodeAdams, Method::kCvodeBdf,
                   Method::kArkodeVerner65, Method::kArkodeDormandPrince54,
                   Method::kArkodeFehlberg78}) {
    SCOPED_TRACE(MethodName(m));
    SimulatorOptions a;
    a.method = m;
    SimulatorOptions b = a;
    b.rtol = 1e-8;
    b.max_step = 1e-3;
    b.max_order = 3;  // CVODE only
    HybridSimulator sim;
    const SimulationResult first = sim.Run(x, a);
    sim.Run(x, b);
    sim.Run(y, a);
    const SimulationResult again = sim.Run(x, a);
    const SimulationResult fresh = Simulate(x, a);
    ExpectSameRun(first, fresh);
    ExpectSameRun(again, fresh);
    ExpectSameRun(sim.Run(y, b), Simulate(y, b));
  }
}

TEST(HybridSimulator, SamplesAreAtTheRequestedTimesAndFrozenInStick) {
  Scenario s = Short(2.0, 2.0);
  RecordOptions rec;
  for (int i = 0; i <= 2000; ++i) rec.sample_times.push_back(i * 1e-3);
  const SimulationResult r = Simulate(s, {}, rec);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.trajectory.size(), 2001u);
  for (size_t i = 0; i < r.trajectory.size(); ++i) {
    const Sample& x = r.trajectory[i];
    EXPECT_EQ(x.t, i * 1e-3);
    EXPECT_DOUBLE_EQ(x.v, s.voltage(x.t));
    if (x.mode == Mode::kStick) {
      EXPECT_EQ(x.omega, 0.0);
      // alpha equals alpha* of the episode containing t.
      bool found = false;
      for (const StickEpisode& e : r.stick_episodes)
        if (x.t >= e.start && x.t <= e.end) {
          EXPECT_EQ(x.alpha, e.alpha);
          found = true;
        }
      EXPECT_TRUE(found) << "t = " << x.t;
    } else {
      EXPECT_GT(x.mode == Mode::kSlipPositive ? x.omega : -x.omega, -1e-9);
    }
  }
}

TEST(HybridSimulator, EveryStepRecordingIsMonotoneInTime) {
  RecordOptions rec;
  rec.every_step = true;
  const SimulationResult r = Simulate(Short(1.0, 1.0), {}, rec);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_GT(r.trajectory.size(), 100u);
  for (size_t i = 1; i < r.trajectory.size(); ++i)
    EXPECT_GE(r.trajectory[i].t, r.trajectory[i - 1].t);
  EXPECT_EQ(r.trajectory.back().t, 1.0);
}

TEST(HybridSimulator, DeadCentreHasNoHoldingCapacity) {
  // sin(alpha0) = 0: the rail cannot hold the motor, so it slips at once.
  Scenario s = Short(2.0, 1.0);
  s.initial.alpha0 = 0.0;
  const SimulationResult r = Simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events[0].to, Mode::kSlipPositive);
  ExpectConsistentBookkeeping(r);
}

TEST(HybridSimulator, DeadCentreWithoutDriveStaysAtRest) {
  // Zero voltage, zero current, zero capacity: T = F = 0 and T does not
  // rise, so stick holds for the whole horizon (and nothing hangs).
  Scenario s = Short(1.0, 1.0);
  s.initial.alpha0 = 0.0;
  s.voltage = VoltageProfile::Constant(0.0);
  const SimulationResult r = Simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.stick_time, 1.0);
}

TEST(HybridSimulator, ZeroLengthStickWhenTorqueEqualsCapacityAndRises) {
  // |T| == F exactly at t = 0 with T rising (v(0) > r c0): no stick episode.
  Scenario s = Short(1.0, 0.5);
  const ModelParameters& p = s.model;
  s.initial.c0 = p.mu * p.m * p.g * p.d / p.k_e;  // T = F at alpha = pi/2
  ASSERT_GT(s.voltage(0.0), p.r * *s.initial.c0);
  const SimulationResult rising = Simulate(s);
  ASSERT_TRUE(rising.ok) << rising.message;
  EXPECT_EQ(rising.events[0].to, Mode::kSlipPositive);
  // Same state with T falling (a voltage below r c0) sticks.
  s.voltage = VoltageProfile::Constant(0.5 * p.r * *s.initial.c0);
  const SimulationResult falling = Simulate(s);
  ASSERT_TRUE(falling.ok) << falling.message;
  EXPECT_EQ(falling.events[0].to, Mode::kStick);
  EXPECT_EQ(falling.stick_time, 0.5);  // the current only decays
}

TEST(HybridSimulator, NegativeVoltageReversesTheMotor) {
  Scenario s = Short(0.3, 5.0);
  s.voltage = VoltageProfile::Sine(1.0, 6.0, 30.0);  // v1 > v0
  const SimulationResult r = Simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.reversal_times.size(), 5u);
  bool saw_negative = false;
  for (const Event& e : r.events) saw_negative |= e.to == Mode::kSlipNegative;
  EXPECT_TRUE(saw_negative);
  ExpectConsistentBookkeeping(r);
}

TEST(HybridSimulator, StaticFrictionAboveKineticHoldsTheStartAndSetsTheExit) {
  // At alpha = pi/2, T(0) = k_e v0 / r = 0.694 N m. Kinetic mu = 1 (F = 0.49)
  // cannot hold it; static mu_s = 1.8 (F = 0.883) can, until k_e c reaches
  // mu_s m g d, a root of the closed-form stick current.
  Scenario s = Short(1.0, 2.0);
  const SimulationResult plain = Simulate(s);
  ASSERT_TRUE(plain.ok);
  EXPECT_EQ(plain.events[0].to, Mode::kSlipPositive);
  s.model.mu_static = 1.8;
  const SimulationResult held = Simulate(s);
  ASSERT_TRUE(held.ok) << held.message;
  ASSERT_FALSE(held.stick_episodes.empty());
  EXPECT_EQ(held.stick_episodes[0].start, 0.0);
  const ModelParameters& p = s.model;
  const double cap = 1.8 * p.m * p.g * p.d;
  const double t_exit = testing::FirstRoot(
      [&](double t) {
        return p.k_e * testing::StickCurrent(p, s.voltage, 0.0, p.r > 0 ? 4.0 / p.r : 0, t) - cap;
      },
      0.0, 2.0, 1e-4);
  // See StickPhase.EveryExitTimeMatchesTheAnalyticRoot for the tolerance.
  EXPECT_NEAR(held.stick_episodes[0].end, t_exit, 1e-8);
}

TEST(HybridSimulator, StaticBelowKineticFrictionDoesNotHang) {
  // mu_s < mu_k: drives between the two capacities can neither stick nor
  // slip; the simulator takes the Filippov solution (stay at omega = 0).
  Scenario s = Short(1.5, 5.0);
  s.model.mu_static = 0.5;
  const SimulationResult r = Simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  ExpectConsistentBookkeeping(r);
}

TEST(HybridSimulator, EventAndStepLimitsEndTheRunWithAMessage) {
  SimulatorOptions o;
  o.max_events = 5;
  const SimulationResult r = Simulate(Short(1.0, 30.0), o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("event limit"), std::string::npos) << r.message;
  EXPECT_LT(r.t_end, 30.0);
  o = SimulatorOptions{};
  o.max_steps = 100;
  const SimulationResult s = Simulate(Short(1.0, 30.0), o);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("step limit"), std::string::npos) << s.message;
}

TEST(HybridSimulator, InvalidInputIsAResultNotACrash) {
  Scenario s;
  s.model.l = -1.0;
  const SimulationResult r = Simulate(s);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("l = -1"), std::string::npos) << r.message;
}

TEST(HybridSimulator, PiecewiseLinearVoltageMatchesTheEquivalentConstant) {
  // A table that is constant in value but has knots every 0.1 s must give the
  // same motion as the constant profile: the kinks (stop times) are harmless.
  Scenario a = Short(1.0, 2.0);
  a.voltage = VoltageProfile::Constant(5.0);
  Scenario b = a;
  std::vector<double> t, v;
  for (int i = 0; i <= 20; ++i) {
    t.push_back(0.1 * i);
    v.push_back(5.0);
  }
  b.voltage = VoltageProfile::PiecewiseLinear(t, v);
  const SimulationResult ra = Simulate(a), rb = Simulate(b);
  ASSERT_TRUE(ra.ok && rb.ok) << rb.message;
  // Both runs are accurate to ~1e-9 in the final angle (~200 rad, rtol 1e-10).
  EXPECT_NEAR(ra.final_alpha, rb.final_alpha, 1e-6);
  EXPECT_NEAR(ra.stick_time, rb.stick_time, 1e-8);
}

TEST(HybridSimulator, PaperPresetIsDormandPrinceWithSmallMaxStep) {
  const SimulatorOptions o = PaperSimulatorOptions();
  EXPECT_EQ(o.method, Method::kArkodeDormandPrince54);
  EXPECT_EQ(o.max_step, 1e-4);
  EXPECT_EQ(o.rtol, 1e-4);
  EXPECT_EQ(o.atol, 1e-4);
  const SimulationResult r = Simulate(Short(2.0, 1.0), o);
  ASSERT_TRUE(r.ok) << r.message;
  // max step 1e-4 s over 1 s: at least 1e4 steps.
  EXPECT_GE(r.stats.steps, 10000);
}

}  // namespace
}  // namespace stickslip
