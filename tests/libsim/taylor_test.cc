// The Taylor-series integrator (integrators/taylor.h) against independent
// facts: its voltage coefficients against the voltage, its solution
// coefficients against an independent integration (the local error must
// fall as tau^(p+1)), its stiffness bound against the truncated exponential,
// its rough power against libm; whole runs against CVODE Adams, run to run
// and against DOP853 where it falls back to it. The whole-run checks it
// shares with DOP853 are the NativeMethod tests of dop853_test.cc.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "hybrid_system.h"
#include "integrators/taylor.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace {

using internal::TaylorIntegrator;
using internal::HybridSystem;

double Series(const double* c, int p, double tau) {
  double s = c[p];
  for (int k = p - 1; k >= 0; --k) s = s * tau + c[k];
  return s;
}

TEST(TaylorSeries, VoltageCoefficientsAreTheVoltagesTaylorPolynomial) {
  // Sine and Fourier: over tau <= 2 ms the degree-16 polynomial's truncation
  // is (W tau)^17 / 17! ~ 1e-30 of the amplitude for the highest harmonic
  // here (W = 60 rad/s), so what is left is rounding: 1e-13 V for voltages
  // of ~10 V, plus that of the arguments W t of both sides' sines, ~eps W t
  // rad (1e-15 A W t with A the sum of the amplitudes).
  VoltageProfile sine;  // the paper's 4 + 4 sin 30t
  VoltageProfile fourier = VoltageProfile::Fourier(5.0, 20.0, {1.0, 0.0, -0.5}, {3.0, 1.5, 0.25});
  VoltageProfile constant = VoltageProfile::Constant(3.5);
  const struct {
    const VoltageProfile* v;
    double amplitudes, top_frequency;
  } kinds[] = {{&sine, 4.0, 30.0}, {&fourier, 6.25, 60.0}, {&constant, 0.0, 0.0}};
  const int p = 16;
  for (const auto& k : kinds) {
    SCOPED_TRACE(k.v->KindName());
    for (double t0 : {0.0, 0.37, 12.9}) {
      double c[internal::taylor::kMaxOrder + 1];
      internal::taylor::VoltageSeries(*k.v, t0, 1e300, p, c);
      for (double tau : {0.0, 1e-4, 7e-4, 2e-3}) {
        const double tol = 1e-13 + 1e-15 * k.amplitudes * k.top_frequency * (t0 + tau);
        EXPECT_NEAR(Series(c, p, tau), (*k.v)(t0 + tau), tol) << t0 << " + " << tau;
      }
    }
  }
  // The sine's table of W^k / k! (SineFactors) gives the same bits as the
  // products taken without it.
  double factors[internal::taylor::kMaxOrder + 1];
  internal::taylor::SineFactors(sine.omega_v, factors);
  for (double t0 : {0.0, 0.37, 12.9}) {
    double plain[internal::taylor::kMaxOrder + 1], tabled[internal::taylor::kMaxOrder + 1];
    internal::taylor::VoltageSeries(sine, t0, 1e300, p, plain);
    internal::taylor::VoltageSeries(sine, t0, 1e300, p, tabled, nullptr, factors);
    for (int k = 0; k <= p; ++k) EXPECT_EQ(plain[k], tabled[k]) << t0 << ", k = " << k;
  }
  // A periodic table is linear between knots. A knot time reached as
  // times[i] + period may round to just below the knot; the slope must still
  // be the segment's that starts there (a regression: the derivative at t0
  // took the segment before). Within a segment the line is exact to rounding.
  VoltageProfile table;
  table.kind = VoltageKind::kPiecewiseLinear;
  table.periodic = true;
  table.times = {0.0, 0.1, 0.3, 0.7};
  table.values = {1.0, -2.0, 5.0, 1.0};
  const double t_knot = 0.3 + 3.0 * 0.7;              // a knot, three periods on
  const double t_below = std::nextafter(t_knot, 0.0);  // rounded down
  const double t_next = 0.7 + 3.0 * 0.7;               // the next knot
  for (double t0 : {t_knot, t_below}) {
    double c[internal::taylor::kMaxOrder + 1];
    internal::taylor::VoltageSeries(table, t0, t_next, p, c);
    EXPECT_NEAR(c[1], (1.0 - 5.0) / (0.7 - 0.3), 1e-12);  // the right segment's slope
    for (int k = 2; k <= p; ++k) EXPECT_EQ(c[k], 0.0);
    for (double tau : {0.05, 0.2, 0.4 - 1e-9})
      EXPECT_NEAR(Series(c, p, tau), table(t0 + tau), 1e-12) << tau;
  }
}

// A slip state of the paper's set-up, off the slow manifold so that the
// electrical transient is in the series too.
struct SlipCase {
  const char* name;
  Centripetal centripetal;
  double c_v;
};

TEST(TaylorSeries, LocalErrorFallsAsTauToThePPlusOne) {
  // The degree-p polynomial through (0, y0) against CVODE Adams from the same
  // state at rtol 1e-13 (it integrates |sin alpha| and the plain field, an
  // independent code): the error at tau, tau/2, tau/4 must shrink by
  // 2^(p+1) per halving; asserted within a factor 2^1.5 of that (the
  // leading term's constant varies between the points). p = 8 (rtol 1e-6)
  // keeps the errors above the reference's own ~1e-13 floor; the quadratic
  // and the printed centripetal term, with and without viscous cart
  // friction.
  const std::vector<SlipCase> cases = {{"quadratic", Centripetal::kQuadratic, 0.0},
                                       {"printed", Centripetal::kAsPrinted, 0.0},
                                       {"viscous", Centripetal::kQuadratic, 4.0}};
  for (const SlipCase& k : cases) {
    SCOPED_TRACE(k.name);
    Scenario sc;
    sc.model.mu = 0.3;
    sc.model.centripetal = k.centripetal;
    sc.model.c_v = k.c_v;
    sc.initial.alpha0 = 1.0;  // sin > 0 on the half turn up to pi
    sc.initial.omega0 = 50.0;
    sc.initial.c0 = 5.0;
    HybridSystem system;
    system.Configure(sc, /*split_half_turns=*/true);
    double y0[3] = {sc.initial.alpha0, sc.initial.omega0, *sc.initial.c0};
    system.Enter(system.automaton().Enter(Mode::kSlipPositive, y0));
    TaylorIntegrator<HybridSystem> taylor(&system);
    SimulatorOptions o;
    o.rtol = 1e-6;
    taylor.BeginRun(sc, o);
    ASSERT_EQ(taylor.order(), 8);
    taylor.ExpandAt(0.0, y0);
    const int p = taylor.order();
    std::vector<double> errors;
    for (double tau : {1.6e-3, 0.8e-3, 0.4e-3}) {
      Scenario short_run = sc;
      short_run.t_a = tau;
      SimulatorOptions ref_o;
      ref_o.method = Method::kCvodeAdams;
      ref_o.rtol = 1e-13;
      ref_o.atol = 1e-15;
      const SimulationResult ref = Simulate(short_run, ref_o, RecordOptions::None());
      ASSERT_TRUE(ref.ok) << ref.message;
      ASSERT_EQ(ref.num_events, 0);  // one slip arc
      double c[3][internal::taylor::kMaxOrder + 1];
      for (int m = 0; m < 3; ++m)
        for (int j = 0; j <= p; ++j) c[m][j] = taylor.coefficient(m, j);
      const double e = std::fabs(Series(c[1], p, tau) - ref.final_omega) / 50.0 +
                       std::fabs(Series(c[2], p, tau) - ref.final_c) / 5.0 +
                       std::fabs(Series(c[0], p, tau) - ref.final_alpha);
      errors.push_back(e);
    }
    for (size_t i = 0; i + 1 < errors.size(); ++i) {
      const double order = std::log2(errors[i] / errors[i + 1]);
      EXPECT_GT(order, p + 1 - 1.5) << errors[i] << " -> " << errors[i + 1];
      EXPECT_LT(order, p + 1 + 1.5) << errors[i] << " -> " << errors[i + 1];
    }
  }
}

TEST(TaylorSeries, EveryOrderHasTheSameLeadingCoefficients) {
  // The recurrences are one template per order p: the coefficients of
  // orders 0..8 must agree between p = 8, 12, 18, 20 and 24 up to rounding
  // (relative 1e-13: the recurrences are the same arithmetic, but the
  // compiler may schedule each unrolled order differently).
  Scenario sc;
  sc.model.mu = 1.3;
  sc.initial.alpha0 = 2.5;
  sc.initial.omega0 = -20.0;
  sc.initial.c0 = -3.0;
  HybridSystem system;
  system.Configure(sc, true);
  double y0[3] = {2.5, -20.0, -3.0};
  system.Enter(system.automaton().Enter(Mode::kSlipNegative, y0));
  TaylorIntegrator<HybridSystem> taylor(&system);
  double lead[3][9];
  for (double rtol : {1e-6, 1e-8, 1e-10, 1e-12, 1e-14}) {
    SimulatorOptions o;
    o.rtol = rtol;
    taylor.BeginRun(sc, o);
    taylor.ExpandAt(0.2, y0);
    SCOPED_TRACE(taylor.order());
    for (int m = 0; m < 3; ++m) {
      for (int k = 0; k <= 8; ++k) {
        if (rtol == 1e-6) {
          lead[m][k] = taylor.coefficient(m, k);
        } else {
          EXPECT_NEAR(taylor.coefficient(m, k), lead[m][k], 1e-13 * std::fabs(lead[m][k]))
              << m << ", " << k;
        }
      }
    }
  }
}

TEST(TaylorStep, StiffBoundIsTheTruncatedExponentialsStabilityLimit) {
  // |sum_{k<=p} (-z)^k / k!| <= 1 on [0, z_max / 0.9] and > 1 just beyond:
  // evaluated here in long double, independently of the integrator's scan.
  for (int p : {8, 12, 18, 20, 24}) {
    SCOPED_TRACE(p);
    const double bound = internal::taylor::StiffBound(p) / 0.9;
    auto r = [p](long double z) {
      long double term = 1.0L, sum = 1.0L;
      for (int k = 1; k <= p; ++k) {
        term *= -z / k;
        sum += term;
      }
      return std::fabs(sum);
    };
    for (int i = 0; i <= 1000; ++i) EXPECT_LE(r(bound * i / 1000.0L), 1.0L) << i;
    EXPECT_GT(r(bound + 0.01L), 1.0L);
    // Known values of the bound grow about linearly with p (~0.37 p + 1.3).
    EXPECT_GT(bound, 0.3 * p);
  }
}

TEST(TaylorStep, RoughPowIsWithin1e5OfPow) {
  // The step size needs few digits: a step 1e-5 too long raises the local
  // error, ~h^(p+1), by (p+1) 1e-5 <= 3e-4 relative. Bound from the
  // contracts: |e| ln 2 1.7e-5 (log2) + 3.6e-6 (2^y) <= 5.3e-6 for the
  // step rule's exponents 1/7 .. 1/24 (orders 8 .. 24).
  for (double e : {-1.0 / 7, -1.0 / 11, -1.0 / 12, -1.0 / 17, -1.0 / 18, -1.0 / 19, -1.0 / 20,
                   -1.0 / 23, -1.0 / 24}) {
    for (double x = 1e-30; x < 1e30; x *= 3.7) {
      EXPECT_NEAR(internal::taylor::RoughPow(x, e) / std::pow(x, e), 1.0, 1e-5) << x << "^" << e;
    }
  }
}

Scenario Paper(double mu) {
  Scenario s;
  s.model.mu = mu;
  return s;
}

TEST(TaylorRuns, AgreesWithCvodeAdamsAtTightTolerance) {
  // The 30 s paper run at mu = 2.0, converged (docs/accuracy.md): at rtol
  // 1e-12 both methods' stick times must agree to 1e-8 s (the agreement of
  // the tight-tolerance methods stated there), event by event too.
  const Scenario s = Paper(2.0);
  SimulatorOptions adams;
  adams.method = Method::kCvodeAdams;
  adams.rtol = 1e-12;
  adams.atol = 1e-14;
  SimulatorOptions taylor;
  taylor.rtol = 1e-12;
  taylor.atol = 1e-14;
  ASSERT_EQ(taylor.method, Method::kTaylor);  // the default
  const SimulationResult ref = Simulate(s, adams), r = Simulate(s, taylor);
  ASSERT_TRUE(ref.ok && r.ok) << r.message;
  ASSERT_EQ(r.events.size(), ref.events.size());
  EXPECT_NEAR(r.stick_time, ref.stick_time, 1e-8);
  for (size_t k = 0; k < r.events.size(); ++k) {
    EXPECT_EQ(r.events[k].kind, ref.events[k].kind) << k;
    EXPECT_NEAR(r.events[k].t, ref.events[k].t, 1e-8) << k;
  }
}

TEST(TaylorRuns, TheSameRunGivesTheSameBits) {
  // Deterministic: a run does not depend on the process's history, so a
  // fresh simulator and a reused one give identical numbers.
  const Scenario s = Paper(1.0), other = Paper(0.4);
  HybridSimulator reused;
  reused.Run(other, SimulatorOptions{});
  const SimulationResult a = Simulate(s), b = reused.Run(s, SimulatorOptions{});
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ(a.stick_time, b.stick_time);
  EXPECT_EQ(a.final_alpha, b.final_alpha);
  EXPECT_EQ(a.final_omega, b.final_omega);
  EXPECT_EQ(a.final_c, b.final_c);
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t k = 0; k < a.events.size(); ++k) EXPECT_EQ(a.events[k].t, b.events[k].t);
}

TEST(TaylorRuns, AStribeckModelIsIntegratedByDop853) {
  // (|xdot| / v_s)^delta is not analytic where slip starts from rest, so
  // the Taylor method hands such runs to DOP853: the same numbers.
  Scenario s = Paper(1.2);
  s.t_a = 3.0;
  s.model.mu_static = 1.5;
  s.model.v_stribeck = 0.02;
  SimulatorOptions dop;
  dop.method = Method::kDop853;
  const SimulationResult a = Simulate(s), b = Simulate(s, dop);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ(a.stick_time, b.stick_time);
  EXPECT_EQ(a.final_alpha, b.final_alpha);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
}

}  // namespace
}  // namespace stickslip
