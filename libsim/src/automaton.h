// Internal: the hybrid automaton of the stick-slip model, as data
// (docs/model.md "The hybrid automaton"; the public statement is the top of
// stickslip/hybrid_simulator.h).
//
// A location is a mode with what the mode's field and witnesses need: the
// direction sigma = +-1 in slip, the half turn s_sign = sign of sin(alpha)
// when the integrator splits slip at dead centres, the segment k of a
// friction field in slip (its coefficients and the breakpoints x_below <
// x < x_above around it), the holding capacity F = HoldingCapacity(alpha*)
// in stick. A witness (Drake's term, after
// systems/analysis/witness_function.h) is a scalar function of (t, y) whose
// zero crossing in its direction triggers its reset. The table
// (automaton.cc), in slot order per mode:
//
//   mode     witness      value                 crossing  reset
//   stick    breakaway+   k_e c - F             rising    slip+, event kStickExit
//   stick    breakaway-   k_e c + F             falling   slip-, event kStickExit
//   slip+    speed zero   omega                 falling   omega := 0, Decide
//   slip+    dead centre  s_sign sin alpha      falling   s_sign := -s_sign, restart
//   slip+    breakpoint-  d cos alpha - x_below falling   k := k - 1, restart
//   slip+    breakpoint+  d cos alpha - x_above rising    k := k + 1, restart
//   slip-    (the same four rows; speed zero rising)
//
// "Decide" picks stick (event kStickOnset), slip in the same direction
// (kSameDirectionRestart) or the other (kReversal). A restart records no
// event: the mode stays, only the integrator starts again. The dead-centre
// rows exist for integrators that split half turns (and see below). A
// breakpoint row exists only where the segment has that neighbour (none
// without breakpoints), and only ahead of the cart: inside a slip location
// the cart moves one way, xdot = -d sin(alpha) omega of sign -sigma s_sign,
// until a dead centre, and the dead centres (x = +-d) lie in the end
// segments. A breakpoint behind the cart could only be crossed by
// integration noise (a cart creeping from rest across a breakpoint would
// flip segments back and forth). So an integrator that does not split half
// turns gets the dead-centre row in an end segment that the cart crosses
// heading for the dead centre: there the cart turns, s_sign flips, and the
// breakpoint is ahead. With a field without breakpoints that never happens:
// the table is then the paper model's, slot for slot.
//
// Decide at omega = 0 (and at t = 0 when omega0 = 0), with T = k_e c and F
// the holding capacity at alpha: |T| < F stick; |T| > F slip in the
// direction of T; |T| = F slip in the direction of T (of dT/dt if T = 0)
// when |T| is rising, else stick (a zero-length stick when it rises).
//
// Adding a witness is one row of the table, one case in Value/ValueAndRate
// and, if its reset is new, one case in Reset.
//
// Bit for bit: without a friction field the slip locations have exactly the
// rows above them without breakpoints, and a field with one segment is the
// constant coefficient (same witnesses, same numbers).
#ifndef STICKSLIP_SRC_AUTOMATON_H_
#define STICKSLIP_SRC_AUTOMATON_H_

#include <cmath>
#include <limits>

#include "fast_trig.h"
#include "flow.h"
#include "state.h"
#include "stickslip/model.h"
#include "stickslip/trajectory.h"

namespace stickslip {
namespace internal {

// Direction of a zero crossing that counts, as SUNDIALS' root directions.
enum class Crossing : int { kFalling = -1, kEither = 0, kRising = +1 };

enum class WitnessKind : unsigned char {
  kBreakawayPositive,  // stick: k_e c - F
  kBreakawayNegative,  // stick: k_e c + F
  kSpeedZero,          // slip: omega
  kDeadCentre,         // slip, half-turn split: s_sign sin(alpha)
  kBreakpointBelow,    // slip, friction field: d cos(alpha) - x_below
  kBreakpointAbove,    // slip, friction field: d cos(alpha) - x_above
};

// What a witness's crossing does to the location.
enum class ResetKind : unsigned char {
  kSlipPositive,  // stick -> slip+ (event kStickExit)
  kSlipNegative,  // stick -> slip- (event kStickExit)
  kDecide,        // omega := 0, then Decide (event)
  kNextHalfTurn,  // s_sign := -s_sign, same mode (no event)
  kSegmentBelow,  // k := k - 1, same mode (no event)
  kSegmentAbove,  // k := k + 1, same mode (no event)
};

struct Witness {
  WitnessKind kind;
  Crossing crossing;
  ResetKind reset;
  const char* name;
};

// The witnesses of one location, in slot order (an integrator reports a
// crossing by slot).
struct WitnessSet {
  int size{0};
  Witness at[kMaxWitnesses]{};
};

struct Location {
  Mode mode{Mode::kStick};
  double sigma{0.0};     // +1 in slip+, -1 in slip-, 0 in stick
  double s_sign{1.0};    // slip: sign of sin(alpha) on this half turn
  double capacity{0.0};  // stick: holding capacity F at alpha* [N m]
  // Slip: the friction segment (0 without a field), its kinetic and static
  // coefficients, and the breakpoints around it [m] (read only by the
  // breakpoint witnesses the segment has).
  int segment{0};
  double mu_kinetic{0.0}, mu_static{0.0};
  double x_below{0.0}, x_above{0.0};
  WitnessSet witnesses;
};

// The outcome of a witness's crossing.
struct Transition {
  bool event{false};  // a mode switch, recorded as an Event of `kind`;
                      // false: a restart in the same mode, no event
  EventKind kind{EventKind::kStart};
  Location next;
};

// The decision at omega = 0 from the drive torque T = k_e c [N m], the
// holding capacity F >= 0 [N m] and dT/dt along the stick flow [N m/s].
Mode DecideAtRest(double torque, double capacity, double torque_rate);

class Automaton {
 public:
  // For a run of the model p whose field is *flow (kept by pointer);
  // split_half_turns adds the dead-centre witnesses to slip.
  void Configure(const ModelParameters& p, const Flow* flow, bool split_half_turns);

  // The witnesses of `mode` in a segment without breakpoints around it
  // (slot order as in the table).
  const WitnessSet& Witnesses(Mode mode) const {
    return Witnesses(mode, split_, false, false);
  }
  // ... with or without the dead centre and the breakpoint below / above.
  const WitnessSet& Witnesses(Mode mode, bool dead_centre, bool below, bool above) const {
    return sets_[static_cast<int>(mode)][dead_centre ? 1 : 0][below ? 1 : 0][above ? 1 : 0];
  }
  // The location of `mode` entered at state y at the start of a run: in
  // stick sets y's omega to 0 and takes F at y's alpha (HoldingCapacity: of
  // the friction segment of x = d cos(alpha), on a breakpoint exactly the
  // larger of the two sides'); in slip takes the half turn from sin(alpha),
  // or at a dead centre the side the motion heads for (sigma cos alpha), and
  // the friction segment of x, or on a breakpoint the one the cart heads for
  // (the sign of xdot = -d sin(alpha) omega, omega ~ sigma).
  Location Enter(Mode mode, double* y) const { return Enter(mode, y, kSegmentOfX); }
  // The mode of a run that starts at (t, y): the sign of omega, else Decide.
  Mode InitialMode(double t, const double* y) const;
  // Decide at (t, y), omega = 0: DecideAtRest with T = k_e c, F at alpha and
  // dT/dt = k_e (v(t) - r c) / l.
  Mode Decide(double t, const double* y) const { return Decide(t, y, kSegmentOfX); }

  // Witness values in location q: g[i] for the location's slots, 1 for the
  // others (never crossing). Evaluated by root location on every step: no
  // indirect call, one switch per witness.
  void Values(const Location& q, double t, const double* y, double* g) const {
    // Unrolled: GCC leaves a 4-slot loop rolled (docs/performance.md).
#pragma GCC unroll 4
    for (int i = 0; i < kMaxWitnesses; ++i)
      g[i] = i < q.witnesses.size ? Value(q, q.witnesses.at[i].kind, t, y) : 1.0;
  }
  // Value of witness `slot` of q and its rate (time derivative along the
  // flow, dy = f(t, y)) for the Newton polish of a located crossing. The
  // dead centre is evaluated with libm's sin/cos here (once per event) and
  // with the fast kernel (fast_trig.h, < 1 ulp) in Values.
  void ValueAndRate(const Location& q, int slot, const double* y, const double* dy,
                    double* value, double* rate) const;
  // The reset of witness `slot` of q crossing at (t, y): updates y (omega
  // := 0 when slip reaches omega = 0) and returns the transition.
  Transition Reset(const Location& q, int slot, double t, double* y) const;

 private:
  double Value(const Location& q, WitnessKind kind, double, const double* y) const {
    switch (kind) {
      case WitnessKind::kBreakawayPositive: return k_e_ * y[kCurrent] - q.capacity;
      case WitnessKind::kBreakawayNegative: return k_e_ * y[kCurrent] + q.capacity;
      case WitnessKind::kSpeedZero: return y[kOmega];
      case WitnessKind::kDeadCentre: return q.s_sign * internal::Sin(y[kAlpha]);
      case WitnessKind::kBreakpointBelow: return d_ * internal::Cos(y[kAlpha]) - q.x_below;
      case WitnessKind::kBreakpointAbove: return d_ * internal::Cos(y[kAlpha]) - q.x_above;
    }
    return 1.0;
  }
  // x = d cos(alpha) is resolved to about d ulp(alpha) at best (ulp(alpha)
  // <= eps |alpha|): a breakpoint witness within 4 eps d (1 + |alpha|) [m]
  // of 0 (< 1e-12 d while |alpha| < 1000 rad) is 0 for the Newton polish.
  double BreakpointResolution(double alpha) const {
    return 4.0 * std::numeric_limits<double>::epsilon() * d_ * (1.0 + std::fabs(alpha));
  }
  // A friction segment, or the one of x = d cos(alpha).
  static constexpr int kSegmentOfX = -1;
  // Enter and Decide after a reset, which keep the segment of the slip that
  // ended: a stick holds with the capacity of the segment the cart slid in
  // (Capacity), so that a stop within rounding of a breakpoint is decided on
  // the side it came from. A slip entered takes its segment from x and the
  // heading (the breakpoint witnesses then see the crossing ahead of it).
  Location Enter(Mode mode, double* y, int stick_segment) const;
  Mode Decide(double t, const double* y, int segment) const;
  // Holding capacity at alpha in `segment` (kSegmentOfX: HoldingCapacity);
  // on a breakpoint exactly, the larger of the two sides' whatever segment.
  double Capacity(double alpha, int segment) const;
  // q (slip, its sigma and s_sign set) moved to friction segment k:
  // coefficients, breakpoints, witnesses (the table above: the breakpoint,
  // or without the split the dead centre, ahead of the cart).
  void SetSegment(int k, Location* q) const;

  ModelParameters model_;
  const Flow* flow_{nullptr};
  double k_e_{0.0}, d_{0.0};
  bool split_{false};
  WitnessSet sets_[3][2][2][2];  // by Mode, dead centre, breakpoint below, above
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_AUTOMATON_H_
