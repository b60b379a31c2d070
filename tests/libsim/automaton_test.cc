// The hybrid automaton's table without an integrator (libsim/src/automaton.h):
// the decision at omega = 0, every reset, and the witnesses' values and
// rates against hand-computed values and a finite difference along the flow.
#include "automaton.h"

#include <cmath>

#include <gtest/gtest.h>

#include "flow.h"
#include "rig.h"
#include "state.h"
#include "stickslip/scenario.h"

namespace stickslip {
namespace {

using internal::Automaton;
using internal::Crossing;
using internal::kAlpha;
using internal::kCurrent;
using internal::kMaxWitnesses;
using internal::kOmega;
using internal::kStateSize;
using internal::Location;
using internal::Transition;
using internal::WitnessKind;

constexpr double kHalfPi = 1.5707963267948966;

using test::Rig;

// k_e = 0.0533 N m/A; mu m g d = 1 * 5 * 9.81 * 0.01 = 0.4905 N m.
constexpr double kKe = 0.0533;
constexpr double kMgdMu = 0.4905;

TEST(DecideAtRest, TorqueBelowCapacitySticksEitherSign) {
  EXPECT_EQ(internal::DecideAtRest(0.3, 0.49, 5.0), Mode::kStick);
  EXPECT_EQ(internal::DecideAtRest(-0.3, 0.49, -5.0), Mode::kStick);
  EXPECT_EQ(internal::DecideAtRest(0.0, 0.49, 0.0), Mode::kStick);
}

TEST(DecideAtRest, TorqueAboveCapacitySlipsInItsDirectionWhateverItsRate) {
  EXPECT_EQ(internal::DecideAtRest(0.7, 0.49, -100.0), Mode::kSlipPositive);
  EXPECT_EQ(internal::DecideAtRest(-0.7, 0.49, 100.0), Mode::kSlipNegative);
}

TEST(DecideAtRest, TorqueAtCapacitySlipsOnlyIfItsMagnitudeRises) {
  EXPECT_EQ(internal::DecideAtRest(0.49, 0.49, 1.0), Mode::kSlipPositive);  // zero-length stick
  EXPECT_EQ(internal::DecideAtRest(0.49, 0.49, -1.0), Mode::kStick);
  EXPECT_EQ(internal::DecideAtRest(0.49, 0.49, 0.0), Mode::kStick);
  EXPECT_EQ(internal::DecideAtRest(-0.49, 0.49, -1.0), Mode::kSlipNegative);
  EXPECT_EQ(internal::DecideAtRest(-0.49, 0.49, 1.0), Mode::kStick);
}

TEST(DecideAtRest, ZeroTorqueAtADeadCentreFollowsItsRate) {
  // sin(alpha) = 0: no holding capacity, T = F = 0; the drive's rate decides.
  EXPECT_EQ(internal::DecideAtRest(0.0, 0.0, 2.0), Mode::kSlipPositive);
  EXPECT_EQ(internal::DecideAtRest(0.0, 0.0, -2.0), Mode::kSlipNegative);
  EXPECT_EQ(internal::DecideAtRest(0.0, 0.0, 0.0), Mode::kStick);  // no drive: stays at rest
}

TEST(Automaton, DecideTakesTorqueCapacityAndRateFromTheModel) {
  Rig rig;
  // alpha = pi/2: F = 0.4905 N m. c = 10 A: T = 0.533 > F. c = 5 A: 0.2665 < F.
  double y[kStateSize] = {kHalfPi, 0.0, 10.0};
  EXPECT_EQ(rig.automaton.Decide(0.0, y), Mode::kSlipPositive);
  y[kCurrent] = -10.0;
  EXPECT_EQ(rig.automaton.Decide(0.0, y), Mode::kSlipNegative);
  y[kCurrent] = 5.0;
  EXPECT_EQ(rig.automaton.Decide(0.0, y), Mode::kStick);
  // Static friction holds what kinetic would not: mu_s = 1.8, F = 0.8829 N m.
  rig.scenario.model.mu_static = 1.8;
  rig.Configure(true);
  y[kCurrent] = 10.0;
  EXPECT_EQ(rig.automaton.Decide(0.0, y), Mode::kStick);
  // At a dead centre (alpha = 0, F = 0) with c = 0: T = 0 and dT/dt =
  // k_e v(0) / l > 0 (v(0) = 4 V): slip+.
  double at_rest[kStateSize] = {0.0, 0.0, 0.0};
  EXPECT_EQ(rig.automaton.Decide(0.0, at_rest), Mode::kSlipPositive);
}

TEST(Automaton, InitialModeIsTheSignOfOmegaElseTheDecision) {
  Rig rig;
  double y[kStateSize] = {kHalfPi, 1e-300, 0.0};  // T = 0 would stick at rest
  EXPECT_EQ(rig.automaton.InitialMode(0.0, y), Mode::kSlipPositive);
  y[kOmega] = -1e-300;
  EXPECT_EQ(rig.automaton.InitialMode(0.0, y), Mode::kSlipNegative);
  y[kOmega] = 0.0;
  EXPECT_EQ(rig.automaton.InitialMode(0.0, y), Mode::kStick);
}

TEST(Automaton, TableGivesEachModeItsWitnessesInSlotOrder) {
  Rig split(true), plain(false);
  const auto& stick = split.automaton.Witnesses(Mode::kStick);
  ASSERT_EQ(stick.size, 2);
  EXPECT_EQ(stick.at[0].kind, WitnessKind::kBreakawayPositive);
  EXPECT_EQ(stick.at[0].crossing, Crossing::kRising);
  EXPECT_EQ(stick.at[1].kind, WitnessKind::kBreakawayNegative);
  EXPECT_EQ(stick.at[1].crossing, Crossing::kFalling);
  for (Mode m : {Mode::kSlipPositive, Mode::kSlipNegative}) {
    const auto& slip = split.automaton.Witnesses(m);
    ASSERT_EQ(slip.size, 2);
    EXPECT_EQ(slip.at[0].kind, WitnessKind::kSpeedZero);
    // omega reaches 0 against the direction of motion.
    EXPECT_EQ(slip.at[0].crossing,
              m == Mode::kSlipPositive ? Crossing::kFalling : Crossing::kRising);
    EXPECT_EQ(slip.at[1].kind, WitnessKind::kDeadCentre);
    EXPECT_EQ(slip.at[1].crossing, Crossing::kFalling);
    // Without the half-turn split slip has only the speed-zero witness.
    ASSERT_EQ(plain.automaton.Witnesses(m).size, 1);
    EXPECT_EQ(plain.automaton.Witnesses(m).at[0].kind, WitnessKind::kSpeedZero);
  }
  EXPECT_EQ(plain.automaton.Witnesses(Mode::kStick).size, 2);
}

TEST(Automaton, EnterSetsWhatEachModeNeeds) {
  Rig rig;
  double y[kStateSize] = {2.0, 3.0, 1.0};
  const Location stick = rig.automaton.Enter(Mode::kStick, y);
  EXPECT_EQ(y[kOmega], 0.0);  // stick holds omega at 0
  EXPECT_EQ(stick.sigma, 0.0);
  // F = mu m g d |sin 2| = 0.4905 * 0.9092974268256817; a few roundings.
  EXPECT_NEAR(stick.capacity, kMgdMu * 0.9092974268256817, 1e-15);
  double z[kStateSize] = {4.0, -1.0, 1.0};  // sin 4 < 0
  const Location slip = rig.automaton.Enter(Mode::kSlipNegative, z);
  EXPECT_EQ(slip.sigma, -1.0);
  EXPECT_EQ(slip.s_sign, -1.0);
  EXPECT_EQ(z[kOmega], -1.0);  // slip leaves the state alone
}

TEST(Automaton, EnteringSlipAtADeadCentreTakesTheHalfTurnAhead) {
  // alpha = 0 exactly: sin = 0; moving with sigma, sin(alpha) ~ sigma dt.
  Rig rig;
  double y[kStateSize] = {0.0, 0.0, 0.0};
  EXPECT_EQ(rig.automaton.Enter(Mode::kSlipPositive, y).s_sign, 1.0);
  EXPECT_EQ(rig.automaton.Enter(Mode::kSlipNegative, y).s_sign, -1.0);
}

TEST(Reset, SlipReachingRestWithTorqueBelowCapacitySticks) {
  Rig rig;
  double y[kStateSize] = {kHalfPi, -1e-13, 5.0};  // just past omega = 0; T = 0.2665 < F
  const Location q = rig.At(Mode::kSlipPositive, y);
  const Transition tr = rig.automaton.Reset(q, 0, 0.0, y);
  EXPECT_TRUE(tr.event);
  EXPECT_EQ(tr.kind, EventKind::kStickOnset);
  EXPECT_EQ(tr.next.mode, Mode::kStick);
  EXPECT_EQ(y[kOmega], 0.0);  // the reset omega := 0
  EXPECT_EQ(y[kAlpha], kHalfPi);
  EXPECT_EQ(y[kCurrent], 5.0);
  EXPECT_EQ(tr.next.capacity, HoldingCapacity(rig.scenario.model, kHalfPi));
  EXPECT_EQ(tr.next.witnesses.size, 2);
}

TEST(Reset, SlipReachingRestWithTorqueBeyondCapacityAgainstItReverses) {
  Rig rig;
  double y[kStateSize] = {kHalfPi, -1e-13, -10.0};  // T = -0.533, |T| > F
  const Transition tr = rig.automaton.Reset(rig.At(Mode::kSlipPositive, y), 0, 0.0, y);
  EXPECT_TRUE(tr.event);
  EXPECT_EQ(tr.kind, EventKind::kReversal);
  EXPECT_EQ(tr.next.mode, Mode::kSlipNegative);
  EXPECT_EQ(tr.next.sigma, -1.0);
  EXPECT_EQ(tr.next.witnesses.at[0].crossing, Crossing::kRising);
  EXPECT_EQ(y[kOmega], 0.0);
}

TEST(Reset, SlipReachingRestWithTorqueBeyondCapacityAlongItRestarts) {
  Rig rig;
  double y[kStateSize] = {kHalfPi, 1e-13, -10.0};
  const Transition tr = rig.automaton.Reset(rig.At(Mode::kSlipNegative, y), 0, 0.0, y);
  EXPECT_TRUE(tr.event);
  EXPECT_EQ(tr.kind, EventKind::kSameDirectionRestart);
  EXPECT_EQ(tr.next.mode, Mode::kSlipNegative);
  EXPECT_EQ(y[kOmega], 0.0);
}

TEST(Reset, BreakawayStartsSlipInTheDrivesDirection) {
  Rig rig;
  for (int slot : {0, 1}) {
    double y[kStateSize] = {2.0, 0.0, slot == 0 ? 9.0 : -9.0};
    const Transition tr = rig.automaton.Reset(rig.At(Mode::kStick, y), slot, 0.0, y);
    EXPECT_TRUE(tr.event);
    EXPECT_EQ(tr.kind, EventKind::kStickExit);
    EXPECT_EQ(tr.next.mode, slot == 0 ? Mode::kSlipPositive : Mode::kSlipNegative);
    EXPECT_EQ(tr.next.sigma, slot == 0 ? 1.0 : -1.0);
    EXPECT_EQ(tr.next.s_sign, 1.0);  // sin 2 > 0
    // alpha stays alpha*, omega stays 0, the current is continuous.
    EXPECT_EQ(y[kAlpha], 2.0);
    EXPECT_EQ(y[kOmega], 0.0);
    EXPECT_EQ(y[kCurrent], slot == 0 ? 9.0 : -9.0);
  }
}

TEST(Reset, DeadCentreFlipsTheHalfTurnWithoutAnEvent) {
  Rig rig;
  // Slip+ just past alpha = pi: sin < 0, so s_sign sin(alpha) fell through 0.
  double y[kStateSize] = {3.1415926535897936, 20.0, 5.0};
  Location q = rig.At(Mode::kSlipPositive, y);
  q.s_sign = 1.0;  // the half turn (0, pi) that has just ended
  double g[kMaxWitnesses];
  rig.automaton.Values(q, 0.0, y, g);
  ASSERT_LT(g[1], 0.0);
  const Transition tr = rig.automaton.Reset(q, 1, 0.0, y);
  EXPECT_FALSE(tr.event);
  EXPECT_EQ(tr.next.mode, Mode::kSlipPositive);
  EXPECT_EQ(tr.next.sigma, 1.0);
  EXPECT_EQ(tr.next.s_sign, -1.0);
  EXPECT_EQ(y[kOmega], 20.0);  // the state is untouched
  // On the new half turn the witness is positive again: no second crossing.
  rig.automaton.Values(tr.next, 0.0, y, g);
  EXPECT_GT(g[1], 0.0);
  // ...and the field of the new half turn is the |sin alpha| field: s_sign
  // sin(alpha) = -sin(alpha) = |sin(alpha)| to the bit, where the ended
  // half turn's s_sign would turn the friction around.
  Rig plain(false);
  double dy_new[kStateSize], dy_plain[kStateSize], dy_old[kStateSize];
  rig.Rhs(tr.next, 0.0, y, dy_new);
  plain.Rhs(plain.At(Mode::kSlipPositive, y), 0.0, y, dy_plain);
  rig.Rhs(q, 0.0, y, dy_old);
  for (int i = 0; i < kStateSize; ++i) EXPECT_EQ(dy_new[i], dy_plain[i]) << i;
  EXPECT_NE(dy_old[kOmega], dy_plain[kOmega]);
}

TEST(Witnesses, ValuesAreTheHandComputedOnes) {
  Rig rig;
  double y[kStateSize] = {kHalfPi, 0.0, 10.0};
  double g[kMaxWitnesses];
  // Stick at pi/2 (sin = 1 exactly), c = 10 A: k_e c -+ F = 0.533 -+ 0.4905.
  // Each value is two roundings of numbers < 1: 1e-15 is a few ulp.
  rig.automaton.Values(rig.At(Mode::kStick, y), 0.0, y, g);
  EXPECT_NEAR(g[0], 0.533 - kMgdMu, 1e-15);
  EXPECT_NEAR(g[1], 0.533 + kMgdMu, 1e-15);
  // Slip- at alpha = 4 rad (sin 4 = -0.7568024953079282), omega = -2.5.
  double z[kStateSize] = {4.0, -2.5, 1.0};
  rig.automaton.Values(rig.At(Mode::kSlipNegative, z), 0.0, z, g);
  EXPECT_EQ(g[0], -2.5);
  // s_sign = -1 on this half turn: -sin 4 > 0. The fast kernel is < 1 ulp.
  EXPECT_NEAR(g[1], 0.7568024953079282, 2e-16);
  // A location with fewer witnesses than slots reads 1 in the rest.
  Rig plain(false);
  plain.automaton.Values(plain.At(Mode::kSlipNegative, z), 0.0, z, g);
  EXPECT_EQ(g[1], 1.0);
}

TEST(Witnesses, RatesAreTheHandComputedOnes) {
  Rig rig;
  // Stick at t = 0 (v = 4 V), c = 10 A: dc/dt = (4 - 0.307 * 10) / 1.88e-4
  // = 4946.808510638299 A/s, times k_e = 263.66489361702133 N m/s.
  double y[kStateSize] = {kHalfPi, 0.0, 10.0}, dy[kStateSize];
  const Location stick = rig.At(Mode::kStick, y);
  rig.Rhs(stick, 0.0, y, dy);
  double g, rate;
  rig.automaton.ValueAndRate(stick, 0, y, dy, &g, &rate);
  // Relative 1e-14: ~10 roundings, and the cancellation 4 - 3.07 loses 2 bits.
  EXPECT_NEAR(rate, 263.66489361702133, 263.7 * 1e-14);
  EXPECT_NEAR(g, 0.533 - kMgdMu, 1e-15);
  // Slip+ at rest at pi/2: J omega' = k_e c - mu m g d = 0.533 - 0.4905 =
  // 0.0425 N m, J = j_m + m d^2 = 6.21e-4 kg m^2: omega' = 68.43800322061198.
  const Location slip = rig.At(Mode::kSlipPositive, y);
  rig.Rhs(slip, 0.0, y, dy);
  rig.automaton.ValueAndRate(slip, 0, y, dy, &g, &rate);
  EXPECT_EQ(g, 0.0);
  // 0.0425 is the difference of two values ~0.5: its rounding (~1e-16 of
  // 0.5) is 1.3e-15 of 0.0425; 1e-13 relative covers that and the rest.
  EXPECT_NEAR(rate, 68.43800322061198, 68.44 * 1e-13);
  // Dead centre: d/dt (s_sign sin alpha) = s_sign cos(alpha) omega; at
  // alpha = 3, omega = 7: cos 3 = -0.9899924966004454.
  double z[kStateSize] = {3.0, 7.0, 1.0};
  const Location turn = rig.At(Mode::kSlipPositive, z);
  rig.Rhs(turn, 0.0, z, dy);
  rig.automaton.ValueAndRate(turn, 1, z, dy, &g, &rate);
  EXPECT_NEAR(g, 0.1411200080598672, 1e-16);  // sin 3, libm
  EXPECT_NEAR(rate, 7.0 * -0.9899924966004454, 1e-15);
}

TEST(Witnesses, RatesAreTheDerivativeAlongTheFlow) {
  // (g(y + h f) - g(y - h f)) / 2h = grad g . f + O(h^2): for every witness
  // of every location at a generic state.
  Rig rig;
  const double h = 1e-6;
  for (Mode m : {Mode::kStick, Mode::kSlipPositive, Mode::kSlipNegative}) {
    double y[kStateSize] = {2.0, m == Mode::kStick ? 0.0 : (m == Mode::kSlipPositive ? 5.0 : -5.0),
                            8.0};
    const Location q = rig.At(m, y);
    double dy[kStateSize];
    rig.Rhs(q, 0.3, y, dy);
    for (int slot = 0; slot < q.witnesses.size; ++slot) {
      SCOPED_TRACE(std::string(ModeName(m)) + " " + q.witnesses.at[slot].name);
      double yp[kStateSize], ym[kStateSize], gp[kMaxWitnesses], gm[kMaxWitnesses];
      for (int i = 0; i < kStateSize; ++i) {
        yp[i] = y[i] + h * dy[i];
        ym[i] = y[i] - h * dy[i];
      }
      rig.automaton.Values(q, 0.3, yp, gp);
      rig.automaton.Values(q, 0.3, ym, gm);
      double g, rate;
      rig.automaton.ValueAndRate(q, slot, y, dy, &g, &rate);
      const double fd = (gp[slot] - gm[slot]) / (2 * h);
      // Truncation: the witnesses are linear in y except the dead centre,
      // h^2 |omega|^3 / 6 ~ 2e-11; rounding: ~1e-16 |g| / h <= 5e-10 for the
      // largest |g| here (|omega| = 5). Bound 1e-8 absolute plus 1e-12 of
      // the rate (the stick rates are ~500 N m/s).
      EXPECT_NEAR(rate, fd, 1e-8 + 1e-12 * std::fabs(rate));
    }
  }
}

}  // namespace
}  // namespace stickslip
