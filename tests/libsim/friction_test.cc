// The friction models beyond constant Coulomb friction (stickslip/friction.h,
// docs/model.md section 3 "Friction laws"; docs/checks.md, check 9), run by
// the simulator: viscous cart friction c_v, Stribeck's speed-dependent
// kinetic coefficient and a position-dependent friction field. Limits that
// must reproduce known runs, energy conservation, the cross-check of DOP853
// with CVODE Adams, and the exactness of the breakpoint events.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "closed_form.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

Scenario Paper(double mu, double t_a) {
  Scenario s;
  s.model.mu = mu;
  s.t_a = t_a;
  return s;
}

SimulationResult Simulated(const Scenario& s, Method method = Method::kDop853, RecordOptions rec = {}) {
  SimulatorOptions o;
  o.method = method;
  SimulationResult r = Simulate(s, o, rec);
  EXPECT_TRUE(r.ok) << r.message;
  return r;
}

RecordOptions WithEnergy() {
  RecordOptions r;
  r.energy = true;
  return r;
}

// Largest difference of the episodes' starts and ends [s]; infinite if the
// counts differ.
double EpisodeDifference(const SimulationResult& a, const SimulationResult& b) {
  if (a.stick_episodes.size() != b.stick_episodes.size())
    return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (size_t i = 0; i < a.stick_episodes.size(); ++i) {
    worst = std::max(worst, std::fabs(a.stick_episodes[i].start - b.stick_episodes[i].start));
    worst = std::max(worst, std::fabs(a.stick_episodes[i].end - b.stick_episodes[i].end));
  }
  return worst;
}

// Runs of the two methods, at their default tolerances, agree episode by
// episode. Both are accurate to ~1e-9 s on these non-chaotic 2-5 s runs
// (measured against dop853 at rtol 1e-13: dop853 <= 1e-10 s, Adams <= 5e-9
// s); 1e-8 s is the agreement the constant-friction model is held to
// (docs/accuracy.md), while a wrong term in either method's field or a
// missed event moves episodes by >= 1e-5 s.
void ExpectAdamsAgreesWithDop853(const Scenario& s) {
  const SimulationResult d = Simulated(s), a = Simulated(s, Method::kCvodeAdams);
  ASSERT_GE(d.stick_episodes.size(), 8u);
  EXPECT_LT(EpisodeDifference(d, a), 1e-8);
}

// The energy ledger closes: rtol 1e-10 and the 3-point Gauss rule per step
// give ~1e-10 relative (closed_form_test.cc, EnergyBalance); 1e-8 is the
// bound held there. `term`, the work of the part of the model under test,
// must exceed 1e3 times that bound, so that booking it wrongly or not at all
// would be noticed.
void ExpectLedgerCloses(const SimulationResult& r, double term) {
  ASSERT_TRUE(r.energy_tracked);
  EXPECT_LT(r.energy.relative_residual, 1e-8);
  EXPECT_GT(std::fabs(term), 1e3 * 1e-8 * r.energy.input);
}

// ---- Viscous cart friction ----------------------------------------------------

// mu = 2, c_v = 30 N s/m (torque up to c_v d^2 omega = 0.09 N m at 30 rad/s,
// a fifth of the Coulomb capacity): stick and slip alternate, not chaotic
// over 5 s (dop853 at rtol 1e-10 and 1e-13 agree to 3e-14 s).
Scenario Viscous() {
  Scenario s = Paper(2.0, 5.0);
  s.model.c_v = 30.0;
  return s;
}

TEST(ViscousCart, EnergyLedgerClosesWithItsTerm) {
  const SimulationResult r = Simulated(Viscous(), Method::kDop853, WithEnergy());
  ExpectLedgerCloses(r, r.energy.viscous_cart);
  // It is a loss, and it changes the motion.
  EXPECT_GT(r.energy.viscous_cart, 0.0);
  EXPECT_GT(std::fabs(r.stick_time - Simulated(Paper(2.0, 5.0)).stick_time), 1e-3);
}

TEST(ViscousCart, AdamsAgreesWithDop853OnStickTimes) { ExpectAdamsAgreesWithDop853(Viscous()); }

TEST(ViscousCart, OffByDefaultAndZeroIsTheModelWithoutIt) {
  EXPECT_EQ(ModelParameters{}.c_v, 0.0);
  const SimulationResult r = Simulated(Paper(1.5, 2.0), Method::kDop853, WithEnergy());
  EXPECT_EQ(r.energy.viscous_cart, 0.0);
}

// ---- Stribeck friction --------------------------------------------------------

// mu = 1.5, mu_s = 2.0: the paper's rig with a static peak. Not chaotic
// over 5 s (dop853 at rtol 1e-10 and 1e-13 agree to 1e-12 s).
Scenario Stribeck(double v_s) {
  Scenario s = Paper(1.5, 5.0);
  s.model.mu_static = 2.0;
  s.model.v_stribeck = v_s;
  return s;
}

TEST(Stribeck, WithStaticEqualToKineticItIsCoulombBitForBit) {
  // mu_s = mu: the Stribeck term (mu_s - mu) exp(...) is exactly 0.
  Scenario s = Paper(1.5, 5.0);
  const SimulationResult coulomb = Simulated(s);
  s.model.v_stribeck = 0.01;
  const SimulationResult stribeck = Simulated(s);
  EXPECT_EQ(stribeck.stick_time, coulomb.stick_time);
  ASSERT_EQ(stribeck.events.size(), coulomb.events.size());
  for (size_t i = 0; i < coulomb.events.size(); ++i) {
    EXPECT_EQ(stribeck.events[i].t, coulomb.events[i].t) << i;
    EXPECT_EQ(stribeck.events[i].alpha, coulomb.events[i].alpha) << i;
  }
}

TEST(Stribeck, ConvergesToCoulombMuAsTheStribeckVelocityVanishes) {
  // v_s -> 0: mu_k = mu except at cart speeds below ~v_s. After a stick exit
  // (drive T = F_s + T' tau, tau the time since the exit) the cart creeps:
  // J omega' = T' tau + (mu_s - mu) m g d (1 - exp(-(v / v_s)^2)), and the
  // friction drops to mu once (d T' tau^2 / 2 J v_s)^2 (mu_s - mu) m g d ~
  // T' tau, i.e. after tau ~ v_s^(2/3). Each stick episode is shifted by
  // that delay: the difference to the Coulomb run (mu_k = mu, holding with
  // mu_s) shrinks by 10^(2/3) = 4.6 per decade of v_s (measured 4.5-4.8).
  // The band [3.5, 6] fails a first-order (10x) or square-root (3.2x) law.
  const double coulomb = Simulated(Stribeck(0.0)).stick_time;
  double previous = 0.0;
  for (double v_s : {1e-3, 1e-4, 1e-5, 1e-6}) {
    const double difference = std::fabs(Simulated(Stribeck(v_s)).stick_time - coulomb);
    if (previous > 0.0) {
      EXPECT_GT(previous / difference, 3.5) << "v_s = " << v_s;
      EXPECT_LT(previous / difference, 6.0) << "v_s = " << v_s;
    }
    previous = difference;
  }
  // At 1e-6 m/s the runs differ by < 1e-3 s of the 0.96 s of stick.
  EXPECT_LT(previous, 1e-3);
}

TEST(Stribeck, ConvergesToCoulombMuStaticAsTheStribeckVelocityGrows) {
  // v_s -> infinity: mu_k = mu_s - (mu_s - mu)(|v| / v_s)^2 + O(v_s^-4), so
  // the difference to the Coulomb run with mu = mu_s = 2 falls as v_s^-2:
  // 100 per decade (measured 93 from 1 to 10 m/s, 100 from 10 to 100).
  Scenario coulomb = Paper(2.0, 5.0);
  const double reference = Simulated(coulomb).stick_time;
  double previous = 0.0;
  for (double v_s : {1.0, 10.0, 100.0}) {
    const double difference = std::fabs(Simulated(Stribeck(v_s)).stick_time - reference);
    if (previous > 0.0) {
      EXPECT_GT(previous / difference, 80.0) << "v_s = " << v_s;
      EXPECT_LT(previous / difference, 120.0) << "v_s = " << v_s;
    }
    previous = difference;
  }
}

TEST(Stribeck, EnergyLedgerClosesWithTheSpeedDependentFrictionPower) {
  // mu = 0: all the friction work is the Stribeck term's,
  // mu_s m g |xdot| exp(-(|xdot| / v_s)^2).
  Scenario s = Stribeck(0.05);
  s.model.mu = 0.0;
  const SimulationResult r = Simulated(s, Method::kDop853, WithEnergy());
  ExpectLedgerCloses(r, r.energy.friction);
}

TEST(Stribeck, AdamsAgreesWithDop853OnStickTimes) {
  // v_s = 0.01 m/s: the friction falls from mu_s to mu over ~1 ms of each
  // slip start. (At v_s = 1e-3 the fall is a runaway with a growth rate of
  // ~(mu_s - mu) m g d^2 / (J v_s) ~ 4e3 1/s that amplifies local errors
  // ~50 times: both methods then need tighter tolerances for 1e-8 s.)
  ExpectAdamsAgreesWithDop853(Stribeck(0.01));
}

// ---- Friction field -------------------------------------------------------------

// A step at x = 3 mm: mu = mu_s = 0.3 below (never sticks there: no stick
// below mu ~ 0.57 on the paper's rig), mu = 2.0, mu_s = 2.4 above. Not
// chaotic over 5 s (dop853 at rtol 1e-10 and 1e-13 agree to 1e-11 s).
Scenario Step(double t_a = 5.0) {
  Scenario s = Paper(1.0, t_a);
  s.model.friction_field.x = {0.003};
  s.model.friction_field.mu = {0.3, 2.0};
  s.model.friction_field.mu_static = {0.3, 2.4};
  return s;
}

void ExpectSameRun(const SimulationResult& a, const SimulationResult& b) {
  EXPECT_EQ(a.stick_time, b.stick_time);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].kind, b.events[i].kind) << i;
    EXPECT_EQ(a.events[i].t, b.events[i].t) << i;
    EXPECT_EQ(a.events[i].alpha, b.events[i].alpha) << i;
    EXPECT_EQ(a.events[i].omega, b.events[i].omega) << i;
    EXPECT_EQ(a.events[i].c, b.events[i].c) << i;
  }
  EXPECT_EQ(a.energy.friction, b.energy.friction);
  EXPECT_EQ(a.energy.residual, b.energy.residual);
}

TEST(FrictionField, OneValueEverywhereIsTheConstantRunBitForBit) {
  for (Method m : {Method::kDop853, Method::kCvodeAdams}) {
    SCOPED_TRACE(MethodName(m));
    Scenario constant = Paper(1.3, 3.0);
    constant.model.mu_static = 1.6;
    Scenario field = Paper(1.0, 3.0);  // its mu is replaced by the field's
    field.model.friction_field.mu = {1.3};
    field.model.friction_field.mu_static = {1.6};
    ExpectSameRun(Simulated(constant, m, WithEnergy()), Simulated(field, m, WithEnergy()));
  }
}

TEST(FrictionField, EveryCrossingLiesOnTheBreakpointAndAtTheRootOfTheMotion) {
  // Three breakpoints: the cart crosses each ~2 times per revolution.
  Scenario s = Paper(1.0, 2.0);
  FrictionField& f = s.model.friction_field;
  f.x = {-0.004, 0.001, 0.005};
  f.mu = {1.2, 1.6, 0.9, 2.0};
  const double d = s.model.d;
  // The crossings are restarts, which record a sample with every_step.
  RecordOptions steps;
  steps.every_step = true;
  const SimulationResult r = Simulated(s, Method::kDop853, steps);
  // A dense grid of the same run (recording never changes the steps).
  RecordOptions grid;
  const double h = 1e-5;
  for (int i = 0; i * h <= s.t_a; ++i) grid.sample_times.push_back(i * h);
  const SimulationResult g = Simulated(s, Method::kDop853, grid);
  int crossings = 0;
  for (double x_b : f.x) {
    // On the grid: the roots of x(t) - x_b. x'' jumps at the crossing (the
    // coefficient changes), so each root is found on the cubic Hermite
    // interpolant of (x, xdot = -d sin(alpha) omega) on the grid interval
    // before the bracketing one, extrapolated by at most h: error <= h^4 / 6
    // max|x''''| ~ 1e-20 / 6 * 4e5 m/s^4 (x'''' ~ d (omega^4 + 6 omega^2
    // omega')) = 7e-16 m, over |xdot| >= 1e-3 m/s (asserted) < 1e-12 s.
    std::vector<double> roots;
    auto offset = [&](const Sample& p) { return d * std::cos(p.alpha) - x_b; };
    auto speed = [&](const Sample& p) { return -d * std::sin(p.alpha) * p.omega; };
    for (size_t i = 1; i + 1 < g.trajectory.size(); ++i) {
      const Sample& a = g.trajectory[i - 1];
      const Sample& b = g.trajectory[i];
      if ((offset(b) < 0) == (offset(g.trajectory[i + 1]) < 0)) continue;
      ASSERT_EQ((offset(a) < 0), (offset(b) < 0)) << "two crossings within 2 h at " << b.t;
      ASSERT_GT(std::fabs(speed(b)), 1e-3) << "a creeping crossing at " << b.t;
      auto hermite = [&](double u) {  // u = (t - a.t) / h, in [1, 2]
        const double u2 = u * u, u3 = u2 * u;
        return (2 * u3 - 3 * u2 + 1) * offset(a) + (u3 - 2 * u2 + u) * h * speed(a) +
               (-2 * u3 + 3 * u2) * offset(b) + (u3 - u2) * h * speed(b);
      };
      roots.push_back(a.t + h * testing::FirstRoot(hermite, 1.0, 2.0, 0.125));
    }
    // In the run: the samples on the breakpoint. d cos(alpha) = x_b to the
    // resolution of x, 4 eps d (1 + |alpha|) (automaton.h), twice for the
    // sampled state's own rounding: < 1e-13 d here (|alpha| < 100 rad).
    std::vector<double> events;
    for (const Sample& p : r.trajectory) {
      if (std::fabs(d * std::cos(p.alpha) - x_b) <= 8 * kEps * d * (1 + std::fabs(p.alpha)))
        events.push_back(p.t);
    }
    // A crossing's re-step and restart record it once, the polish can add a
    // second sample at the same state: keep distinct times.
    events.erase(std::unique(events.begin(), events.end(),
                             [](double a, double b) { return std::fabs(a - b) < 1e-12; }),
                 events.end());
    ASSERT_EQ(events.size(), roots.size()) << "breakpoint " << x_b;
    // 1e-10 s: the interpolation's 1e-12 s and the grid's rounding.
    for (size_t i = 0; i < roots.size(); ++i) EXPECT_NEAR(events[i], roots[i], 1e-10) << x_b;
    crossings += static_cast<int>(roots.size());
  }
  EXPECT_GT(crossings, 30);  // ~5 revolutions in 2 s, 6 crossings each
}

TEST(FrictionField, StickHoldsWithTheStaticCoefficientOfTheStickPosition) {
  const Scenario s = Step();
  const SimulationResult r = Simulated(s);
  const ModelParameters& p = s.model;
  ASSERT_GE(r.stick_episodes.size(), 8u);
  // Every stick is on the high side (mu = 0.3 below x = 3 mm cannot hold).
  for (const StickEpisode& e : r.stick_episodes)
    EXPECT_GT(p.d * std::cos(e.alpha), 0.003) << "stick at t = " << e.start;
  // Every exit is where the drive reaches mu_s(x*) m g d |sin alpha*| with
  // the high side's mu_s = 2.4 (the low side's would be 8 times smaller).
  // The breakaway witness is located to a few ulp in t on the closed-form
  // current and polished: |k_e c| = F to ~1e-15 relative; 1e-12 allows for
  // the rounding of F itself.
  int exits = 0;
  for (const Event& e : r.events) {
    if (e.kind != EventKind::kStickExit) continue;
    const double capacity = 2.4 * p.m * p.g * p.d * std::fabs(std::sin(e.alpha));
    EXPECT_NEAR(std::fabs(p.k_e * e.c), capacity, 1e-12 * capacity) << "exit at t = " << e.t;
    ++exits;
  }
  EXPECT_GE(exits, 8);
}

TEST(FrictionField, ACartStoppedAtAStepBySlidingIntoItsHighSideIsHeldThere) {
  // Breakpoint at x = 0, the start alpha0 = pi/2 (x0 = d cos(pi/2) = 6e-19 m,
  // on the low side mu = 0.9 whose capacity 0.44 N m the drive 0.694 N m
  // exceeds). The cart moves down into mu = 1.6 (capacity 0.785 N m) and
  // stops at once: a stick at the breakpoint (within 1e-8 s of t = 0) with
  // the high side's capacity, until k_e c(t) reaches 1.6 m g d: a root of
  // the closed-form stick current (docs/checks.md, check 3).
  Scenario s = Paper(1.0, 0.02);
  s.model.friction_field.x = {0.0};
  s.model.friction_field.mu = {1.6, 0.9};
  const ModelParameters& p = s.model;
  const double c0 = s.voltage.v0 / p.r;
  const double capacity = 1.6 * p.m * p.g * p.d;
  const double t_exit = testing::FirstRoot(
      [&](double t) { return p.k_e * testing::StickCurrent(p, s.voltage, 0.0, c0, t) - capacity; },
      0.0, s.t_a, 1e-4);
  for (Method m : {Method::kDop853, Method::kCvodeAdams}) {
    SCOPED_TRACE(MethodName(m));
    const SimulationResult r = Simulated(s, m);
    ASSERT_GE(r.stick_episodes.size(), 1u);
    // The slip before the stick lasts ~1e-9 s: the current moves by
    // k_e omega / l dt ~ 1e-12 A, the exit by < 1e-12 s. 1e-8 s as in
    // check 3 (the stick current integrated at rtol 1e-10).
    EXPECT_LT(r.stick_episodes[0].start, 1e-8);
    EXPECT_NEAR(r.stick_episodes[0].end, t_exit, 1e-8);
    // Not a chatter of restarts: a handful of integrator starts.
    EXPECT_LT(r.stats.reinits, 20);
  }
}

TEST(FrictionField, HoldingCapacityOnABreakpointExactlyIsTheLargerSidesAndElseItsSegments) {
  ModelParameters p;
  const double alpha = 1.2;
  const double x = p.d * std::cos(alpha);  // as HoldingCapacity computes it
  p.friction_field.mu = {0.5, 1.5};
  p.friction_field.mu_static = {2.0, 1.7};
  // The capacity of a coefficient mu is FrictionCapacity(p, mu, alpha).
  auto capacity = [&](double mu) { return FrictionCapacity(p, mu, alpha); };
  p.friction_field.x = {x};
  EXPECT_EQ(HoldingCapacity(p, alpha), capacity(2.0));
  p.friction_field.x = {std::nextafter(x, 1.0)};  // x just below: segment 0
  EXPECT_EQ(HoldingCapacity(p, alpha), capacity(2.0));
  p.friction_field.mu_static = {1.0, 1.7};
  EXPECT_EQ(HoldingCapacity(p, alpha), capacity(1.0));
  p.friction_field.x = {std::nextafter(x, -1.0)};  // x just above: segment 1
  EXPECT_EQ(HoldingCapacity(p, alpha), capacity(1.7));
  p.friction_field.x = {x};
  EXPECT_EQ(HoldingCapacity(p, alpha), capacity(1.7));
  // With mu_s below mu the Filippov hold max(mu_s, mu) applies per side.
  p.friction_field.mu = {0.5, 1.9};
  EXPECT_EQ(HoldingCapacity(p, alpha), capacity(1.9));
}

TEST(FrictionField, EnergyLedgerCloses) {
  // Booking the work of one side with the other's coefficient (0.3 or 2.0)
  // would miss most of it.
  const SimulationResult r = Simulated(Step(), Method::kDop853, WithEnergy());
  ExpectLedgerCloses(r, r.energy.friction);
}

TEST(FrictionField, AdamsAgreesWithDop853OnStickTimes) { ExpectAdamsAgreesWithDop853(Step()); }

TEST(FrictionField, AllThreeModelsTogetherCloseTheLedgerAndAgreeAcrossMethods) {
  Scenario s = Step(2.0);
  s.model.c_v = 10.0;
  s.model.v_stribeck = 0.01;
  const SimulationResult r = Simulated(s, Method::kDop853, WithEnergy());
  ExpectLedgerCloses(r, r.energy.viscous_cart);
  ExpectAdamsAgreesWithDop853(s);
}

}  // namespace
}  // namespace stickslip
