// The friction models' building blocks without a simulation: the slip field
// and the energy ledger's powers against hand computation, the breakpoint
// witnesses of the automaton (libsim/src/automaton.h), validation and named
// access of ModelParameters' friction parameters (stickslip/friction.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "automaton.h"
#include "energy_ledger.h"
#include "flow.h"
#include "rig.h"
#include "state.h"
#include "stickslip/scenario.h"

namespace stickslip {
namespace {

using internal::Crossing;
using internal::kAlpha;
using internal::kCurrent;
using internal::kMaxWitnesses;
using internal::kOmega;
using internal::kStateSize;
using internal::Location;
using internal::ResetKind;
using internal::Transition;
using internal::WitnessKind;

using test::Rig;

// J omega' of the paper's slip field at y (sigma = sign of omega), by hand
// (docs/model.md section 3), for a kinetic coefficient mu_k and c_v.
double HandTorque(const ModelParameters& p, const double* y, double mu_k, double c_v) {
  const double s = std::sin(y[kAlpha]), co = std::cos(y[kAlpha]), w = y[kOmega];
  return p.k_e * y[kCurrent] - p.b_m * w - p.m * p.d * p.d * s * co * w * w -
         (w > 0 ? 1.0 : -1.0) * mu_k * p.m * p.g * p.d * std::fabs(s) - c_v * p.d * p.d * s * s * w;
}

// ---- The slip field ----------------------------------------------------------------

TEST(FrictionFlow, ViscousCartFrictionAddsTheTorqueOfTheCartForce) {
  Scenario s;
  s.model.c_v = 40.0;
  for (bool split : {true, false}) {
    Rig rig(s, split);
    for (double alpha : {0.7, 2.0, 4.0}) {
      for (double w : {12.0, -7.0}) {
        const double y[kStateSize] = {alpha, w, 9.0};
        const Location q = rig.At(w > 0 ? Mode::kSlipPositive : Mode::kSlipNegative, y);
        double dy[kStateSize];
        rig.Rhs(q, 0.1, y, dy);
        const double inertia = Inertia(s.model, alpha);
        // The terms are < 1 N m and J ~ 5e-4 kg m^2: a few roundings of
        // terms of 1e3 rad/s^2 are < 1e-12 of the largest.
        EXPECT_NEAR(dy[kOmega], HandTorque(s.model, y, 1.0, 40.0) / inertia, 1e-12 * 2e3)
            << "alpha = " << alpha << ", omega = " << w;
      }
    }
    // In stick the cart is at rest: no viscous force.
    const double y[kStateSize] = {2.0, 0.0, 9.0};
    double dy[kStateSize];
    rig.Rhs(rig.At(Mode::kStick, y), 0.1, y, dy);
    EXPECT_EQ(dy[kOmega], 0.0);
  }
}

TEST(FrictionFlow, StribeckCoefficientIsThatOfTheCartSpeed) {
  Scenario s;
  s.model.mu = 1.2;
  s.model.mu_static = 1.8;
  s.model.v_stribeck = 0.05;
  for (double delta : {2.0, 1.0, 0.6}) {
    s.model.stribeck_exponent = delta;
    Rig rig(s, true);
    for (double alpha : {0.4, 2.5, 4.0}) {
      const double w = alpha < 3.0 ? 3.0 : -3.0;
      const double y[kStateSize] = {alpha, w, 9.0};
      const Location q = rig.At(w > 0 ? Mode::kSlipPositive : Mode::kSlipNegative, y);
      double dy[kStateSize];
      rig.Rhs(q, 0.0, y, dy);
      // |xdot| = d |sin alpha| |omega|; mu_k = mu + (mu_s - mu) e^(-(|v|/v_s)^delta).
      const double speed = s.model.d * std::fabs(std::sin(alpha) * w);
      const double mu_k = 1.2 + 0.6 * std::exp(-std::pow(speed / 0.05, delta));
      EXPECT_NEAR(dy[kOmega], HandTorque(s.model, y, mu_k, 0.0) / Inertia(s.model, alpha),
                  1e-12 * 2e3)
          << "delta = " << delta << ", alpha = " << alpha;
    }
  }
}

TEST(FrictionLedger, PowersAreTheViscousAndStribeckTermsTimesTheSpeed) {
  Scenario s;
  s.model.mu = 1.2;
  s.model.mu_static = 1.8;
  s.model.v_stribeck = 0.05;
  s.model.c_v = 25.0;
  Rig rig(s, true);
  const double y[kStateSize] = {2.0, 6.0, 9.0};
  const Location q = rig.At(Mode::kSlipPositive, y);
  rig.flow.SetMode(q.mode, q.sigma, q.s_sign, q.mu_kinetic, q.mu_static);
  EnergyLedger e;
  internal::AddPowers(rig.flow, 0.0, y, 1.0, &e);
  const double xdot = -s.model.d * std::sin(2.0) * 6.0;
  const double mu_k = 1.2 + 0.6 * std::exp(-(xdot / 0.05) * (xdot / 0.05));
  // c_v xdot^2 = 0.07 W and mu_k m g |xdot| = 3.5 W: a few roundings.
  EXPECT_NEAR(e.viscous_cart, 25.0 * xdot * xdot, 1e-15);
  EXPECT_NEAR(e.friction, mu_k * s.model.m * s.model.g * std::fabs(xdot), 1e-13);
}

// ---- Breakpoint witnesses ----------------------------------------------------------

// Breakpoints at x = -4, 1, 5 mm (segments 0..3), mu 1.2, 1.6, 0.9, 2.0.
Scenario Field() {
  Scenario s;
  s.model.friction_field.x = {-0.004, 0.001, 0.005};
  s.model.friction_field.mu = {1.2, 1.6, 0.9, 2.0};
  s.model.friction_field.mu_static = {1.3, 1.7, 1.0, 2.1};
  return s;
}

// alpha with d cos(alpha) = x [m] on the half turn (0, pi).
double AngleAt(double x) { return std::acos(x / 0.01); }

bool Watches(const Location& q, WitnessKind kind) {
  for (int i = 0; i < q.witnesses.size; ++i)
    if (q.witnesses.at[i].kind == kind) return true;
  return false;
}

TEST(FrictionWitnesses, ASlipLocationWatchesTheBreakpointAheadOfTheCart) {
  Rig rig(Field(), /*split=*/true);
  // Segment 1 (-4 mm < x < 1 mm) on the half turn (0, pi): sin > 0, so in
  // slip+ xdot = -d sin(alpha) omega < 0 (the cart heads down), in slip- up.
  const double y[kStateSize] = {AngleAt(-0.001), 0.0, 5.0};
  const Location down = rig.At(Mode::kSlipPositive, y);
  EXPECT_EQ(down.segment, 1);
  EXPECT_EQ(down.mu_kinetic, 1.6);
  EXPECT_EQ(down.mu_static, 1.7);
  EXPECT_EQ(down.x_below, -0.004);
  EXPECT_EQ(down.x_above, 0.001);
  ASSERT_EQ(down.witnesses.size, 3);  // speed zero, dead centre, breakpoint ahead
  EXPECT_EQ(down.witnesses.at[2].kind, WitnessKind::kBreakpointBelow);
  EXPECT_EQ(down.witnesses.at[2].crossing, Crossing::kFalling);
  const Location up = rig.At(Mode::kSlipNegative, y);
  ASSERT_EQ(up.witnesses.size, 3);
  EXPECT_EQ(up.witnesses.at[2].kind, WitnessKind::kBreakpointAbove);
  EXPECT_EQ(up.witnesses.at[2].crossing, Crossing::kRising);
  // The end segment heading to its dead centre has no breakpoint ahead.
  const double end[kStateSize] = {AngleAt(-0.007), 0.0, 5.0};
  const Location out = rig.At(Mode::kSlipPositive, end);
  EXPECT_EQ(out.segment, 0);
  EXPECT_FALSE(Watches(out, WitnessKind::kBreakpointBelow));
  EXPECT_FALSE(Watches(out, WitnessKind::kBreakpointAbove));
  // Without the half-turn split: a middle segment (where the cart cannot
  // turn without stopping) watches the breakpoint ahead; an end segment
  // crossed towards its dead centre watches the dead centre, where the cart
  // turns, and after the turn its breakpoint.
  Rig plain(Field(), /*split=*/false);
  const Location middle = plain.At(Mode::kSlipPositive, y);
  ASSERT_EQ(middle.witnesses.size, 2);
  EXPECT_EQ(middle.witnesses.at[1].kind, WitnessKind::kBreakpointBelow);
  const Location outward = plain.At(Mode::kSlipPositive, end);
  ASSERT_EQ(outward.witnesses.size, 2);
  EXPECT_EQ(outward.witnesses.at[1].kind, WitnessKind::kDeadCentre);
  double turned[kStateSize] = {3.1415926535897936, 5.0, 5.0};  // just past alpha = pi
  const Transition turn = plain.automaton.Reset(outward, 1, 0.0, turned);
  EXPECT_FALSE(turn.event);
  ASSERT_EQ(turn.next.witnesses.size, 2);
  EXPECT_EQ(turn.next.witnesses.at[1].kind, WitnessKind::kBreakpointAbove);
  EXPECT_EQ(turn.next.x_above, -0.004);
  // Stick watches no breakpoint: the cart does not move.
  EXPECT_EQ(rig.At(Mode::kStick, y).witnesses.size, 2);
  // No field, or a field without breakpoints: the witnesses of the paper's
  // model, slot for slot.
  Scenario one;
  one.model.friction_field.mu = {0.8};
  for (const Scenario& s : {Scenario{}, one}) {
    Rig r(s, true);
    const Location q = r.At(Mode::kSlipPositive, y);
    ASSERT_EQ(q.witnesses.size, 2);
    EXPECT_EQ(q.witnesses.at[0].kind, WitnessKind::kSpeedZero);
    EXPECT_EQ(q.witnesses.at[1].kind, WitnessKind::kDeadCentre);
  }
}

TEST(FrictionWitnesses, ACartOnABreakpointEntersTheSegmentItHeadsFor) {
  Rig rig(Field(), true);
  double y[kStateSize] = {AngleAt(0.001), 0.0, 5.0};
  rig.scenario.model.friction_field.x[1] = 0.01 * std::cos(y[kAlpha]);  // exactly on it
  Rig on(rig.scenario, true);
  EXPECT_EQ(on.At(Mode::kSlipPositive, y).segment, 1);  // heading down
  EXPECT_EQ(on.At(Mode::kSlipNegative, y).segment, 2);  // heading up
}

TEST(FrictionWitnesses, ValuesAndRatesAreTheCartPositionsDistanceAndSpeed) {
  Rig rig(Field(), true);
  const double alpha = AngleAt(-0.001) + 0.01, w = -4.0;  // slip-: the cart heads up
  const double y[kStateSize] = {alpha, w, 5.0};
  const Location q = rig.At(Mode::kSlipNegative, y);
  double g[kMaxWitnesses];
  rig.automaton.Values(q, 0.0, y, g);
  const double x = 0.01 * std::cos(alpha);
  // The fast cosine is < 1 ulp: d cos(alpha) to 2e-18 m.
  EXPECT_NEAR(g[2], x - 0.001, 1e-17);
  EXPECT_EQ(g[3], 1.0);  // an unused slot
  double dy[kStateSize], value, rate;
  rig.Rhs(q, 0.0, y, dy);
  rig.automaton.ValueAndRate(q, 2, y, dy, &value, &rate);
  EXPECT_NEAR(value, x - 0.001, 1e-17);
  // d/dt (d cos alpha) = -d sin(alpha) omega = xdot, exactly as computed.
  EXPECT_EQ(rate, -0.01 * std::sin(alpha) * w);
  // Within the resolution of x it reads 0, so that no Newton step is taken
  // on rounding noise (a slow cart would be moved far by it).
  rig.scenario.model.friction_field.x[1] = x + 1e-18;
  Rig near(rig.scenario, true);
  near.automaton.ValueAndRate(near.At(Mode::kSlipNegative, y), 2, y, dy, &value, &rate);
  EXPECT_EQ(value, 0.0);
}

TEST(FrictionWitnesses, CrossingABreakpointSwitchesTheSegmentWithoutAnEvent) {
  Rig rig(Field(), true);
  double y[kStateSize] = {AngleAt(0.001) - 1e-9, 6.0, 5.0};  // just above 1 mm, heading down
  const Location q = rig.At(Mode::kSlipPositive, y);
  ASSERT_EQ(q.segment, 2);
  const Transition tr = rig.automaton.Reset(q, 2, 0.0, y);
  EXPECT_FALSE(tr.event);
  EXPECT_EQ(tr.next.mode, Mode::kSlipPositive);
  EXPECT_EQ(tr.next.segment, 1);
  EXPECT_EQ(tr.next.mu_kinetic, 1.6);
  EXPECT_EQ(tr.next.mu_static, 1.7);
  EXPECT_EQ(tr.next.witnesses.at[2].kind, WitnessKind::kBreakpointBelow);
  EXPECT_EQ(tr.next.x_below, -0.004);
  EXPECT_EQ(y[kOmega], 6.0);  // the state is untouched
  // The field of the new location uses its coefficient: omega' changes by
  // (mu_1 - mu_2) m g d |s| / J.
  double dy_before[kStateSize], dy_after[kStateSize];
  rig.Rhs(q, 0.0, y, dy_before);
  rig.Rhs(tr.next, 0.0, y, dy_after);
  const ModelParameters& p = rig.scenario.model;
  EXPECT_NEAR(dy_before[kOmega] - dy_after[kOmega],
              (1.6 - 0.9) * p.m * p.g * p.d * std::sin(y[kAlpha]) / Inertia(p, y[kAlpha]), 1e-9);
}

TEST(FrictionWitnesses, AtADeadCentreTheBreakpointAheadTurnsAround) {
  Rig rig(Field(), true);
  // Segment 3 (x > 5 mm), slip+ on the half turn (-pi, 0): heading up to
  // the dead centre x = d, no breakpoint ahead; after it, down to 5 mm.
  double y[kStateSize] = {-0.1, 8.0, 5.0};
  Location q = rig.At(Mode::kSlipPositive, y);
  ASSERT_EQ(q.segment, 3);
  EXPECT_FALSE(Watches(q, WitnessKind::kBreakpointBelow));
  y[kAlpha] = 1e-12;  // just past the dead centre
  const Transition tr = rig.automaton.Reset(q, 1, 0.0, y);
  EXPECT_FALSE(tr.event);
  EXPECT_EQ(tr.next.s_sign, 1.0);
  EXPECT_TRUE(Watches(tr.next, WitnessKind::kBreakpointBelow));
  EXPECT_EQ(tr.next.x_below, 0.005);
}

TEST(FrictionWitnesses, RatesAreTheDerivativeAlongTheFlow) {
  // As the automaton test of the paper's witnesses: a central difference
  // along the flow, (g(y + h f) - g(y - h f)) / 2h, error h^2 |x'''| / 6 ~
  // 1e-12 * 0.01 * 10^3 m/s and rounding 1e-18 m / 1e-6 s.
  Rig rig(Field(), false);
  const double h = 1e-6;
  for (Mode m : {Mode::kSlipPositive, Mode::kSlipNegative}) {
    const double y[kStateSize] = {AngleAt(-0.002), m == Mode::kSlipPositive ? 9.0 : -9.0, 6.0};
    const Location q = rig.At(m, y);
    double dy[kStateSize];
    rig.Rhs(q, 0.2, y, dy);
    for (int slot = 0; slot < q.witnesses.size; ++slot) {
      double yp[kStateSize], ym[kStateSize], gp[kMaxWitnesses], gm[kMaxWitnesses];
      for (int i = 0; i < kStateSize; ++i) {
        yp[i] = y[i] + h * dy[i];
        ym[i] = y[i] - h * dy[i];
      }
      rig.automaton.Values(q, 0.2, yp, gp);
      rig.automaton.Values(q, 0.2, ym, gm);
      double g, rate;
      rig.automaton.ValueAndRate(q, slot, y, dy, &g, &rate);
      EXPECT_NEAR(rate, (gp[slot] - gm[slot]) / (2 * h), 1e-8 + 1e-9 * std::fabs(rate))
          << ModeName(m) << " " << q.witnesses.at[slot].name;
    }
  }
}

TEST(FrictionWitnesses, RestAfterASlipIsDecidedOnTheSideTheCartSlidIn) {
  // The slip in segment 2 (mu_s = 1.0 above 1 mm) ends at omega = 0 a hair
  // below the breakpoint (x rounded past it): the decision and the stick use
  // segment 2's capacity, not segment 1's (mu_s = 1.7).
  Rig rig(Field(), true);
  const ModelParameters& p = rig.scenario.model;
  const double alpha = AngleAt(0.001) + 1e-13;  // x = 1 mm - 1e-15 m
  double y[kStateSize] = {alpha, 2.0, 0.0};
  Location q = rig.At(Mode::kSlipPositive, y);
  q.segment = 2;
  q.mu_kinetic = 0.9;
  q.mu_static = 1.0;
  // T between segment 2's and segment 1's capacities: it slips on.
  y[kCurrent] = 1.3 * p.m * p.g * p.d * std::sin(alpha) / p.k_e;
  y[kOmega] = -1e-13;
  const Transition tr = rig.automaton.Reset(q, 0, 0.0, y);
  EXPECT_TRUE(tr.event);
  EXPECT_EQ(tr.kind, EventKind::kSameDirectionRestart);
  // ... and below segment 2's capacity it sticks with it.
  y[kCurrent] = 0.9 * p.m * p.g * p.d * std::sin(alpha) / p.k_e;
  y[kOmega] = -1e-13;
  const Transition stop = rig.automaton.Reset(q, 0, 0.0, y);
  EXPECT_EQ(stop.kind, EventKind::kStickOnset);
  EXPECT_EQ(stop.next.segment, 2);
  EXPECT_EQ(stop.next.capacity, FrictionCapacity(p, 1.0, alpha));
}

// ---- Parameters ------------------------------------------------------------------

TEST(FrictionParameters, DefaultsAreOffAndValid) {
  const ModelParameters p;
  EXPECT_EQ(p.c_v, 0.0);
  EXPECT_EQ(p.v_stribeck, 0.0);
  EXPECT_EQ(p.stribeck_exponent, 2.0);
  EXPECT_FALSE(p.friction_field.active());
  std::string error;
  EXPECT_TRUE(Field().IsValid(&error)) << error;
}

void ExpectInvalid(const ModelParameters& p, const std::string& expected) {
  std::string error;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find(expected), std::string::npos) << error;
}

TEST(FrictionParameters, BadValuesAreRejectedNamingTheFieldAndValue) {
  ModelParameters p;
  p.c_v = -1.0;
  ExpectInvalid(p, "c_v = -1");
  p = ModelParameters{};
  p.v_stribeck = -0.1;
  ExpectInvalid(p, "v_stribeck = -0.1");
  p = ModelParameters{};
  p.stribeck_exponent = 0.0;
  ExpectInvalid(p, "stribeck_exponent = 0: must be > 0");
  p = Field().model;
  p.friction_field.x = {0.002, 0.001, 0.005};
  ExpectInvalid(p, "friction_field.x[1] = 0.001: breakpoints must be strictly increasing");
  p.friction_field.x = {-0.004, 0.001, 0.01};
  ExpectInvalid(p, "friction_field.x[2] = 0.01: must be inside (-d, d)");
  p = Field().model;
  p.friction_field.mu = {1.0, 1.0};
  ExpectInvalid(p, "friction_field.mu has 2 values: must have 4");
  p = Field().model;
  p.friction_field.mu_static = {1.0, -1.0, 1.0, 1.0};
  ExpectInvalid(p, "friction_field.mu_static[1] = -1: must be a finite number >= 0");
  p = ModelParameters{};
  p.friction_field.x = {0.0};
  ExpectInvalid(p, "friction_field.mu is empty");
}

TEST(FrictionParameters, AFieldReplacesMuAndMuStaticByItsSegmentsNames) {
  Scenario s = Field();
  double v = 0.0;
  EXPECT_FALSE(s.Get("mu", &v));
  EXPECT_FALSE(s.Set("mu_static", 1.0));
  ASSERT_TRUE(s.Get("mu_2", &v));
  EXPECT_EQ(v, 1.6);
  ASSERT_TRUE(s.Get("mu_static_4", &v));
  EXPECT_EQ(v, 2.1);
  EXPECT_FALSE(s.Get("mu_5", &v));
  EXPECT_FALSE(s.Get("mu_0", &v));
  EXPECT_FALSE(s.Get("mu_02", &v));
  ASSERT_TRUE(s.Set("mu_3", 0.4));
  EXPECT_EQ(s.model.friction_field.mu[2], 0.4);
  // Static values not given: setting one first copies the kinetic ones.
  s.model.friction_field.mu_static.clear();
  ASSERT_TRUE(s.Set("mu_static_1", 2.5));
  EXPECT_EQ(s.model.friction_field.mu_static, (std::vector<double>{2.5, 1.6, 0.4, 2.0}));
  const std::vector<std::string> names = s.ScalarNames();
  for (const char* n : {"mu_1", "mu_4", "mu_static_1", "mu_static_4", "c_v", "v_stribeck"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_EQ(std::find(names.begin(), names.end(), "mu"), names.end());
  // Every name reads back what it was set to (as the paper model's names).
  for (const std::string& name : names) {
    ASSERT_TRUE(s.Set(name, 0.25)) << name;
    ASSERT_TRUE(s.Get(name, &v)) << name;
    EXPECT_EQ(v, 0.25) << name;
  }
  // The table's row of a segment's name is its coefficient's.
  ASSERT_NE(FindParameterInfo("mu_3"), nullptr);
  EXPECT_EQ(std::string(FindParameterInfo("mu_3")->name), "mu");
  EXPECT_EQ(std::string(FindParameterInfo("mu_static_12")->name), "mu_static");
  EXPECT_EQ(FindParameterInfo("mu_x"), nullptr);
}

}  // namespace
}  // namespace stickslip
