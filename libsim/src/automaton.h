// Internal: the hybrid automaton of the stick-slip model, as data
// (docs/model.md "The hybrid automaton"; the public statement is the top of
// stickslip/hybrid_simulator.h).
//
// A location is a mode with what the mode's field and witnesses need: the
// direction sigma = +-1 in slip, the half turn s_sign = sign of sin(alpha)
// when the integrator splits slip at dead centres, the holding capacity
// F = HoldingCapacity(alpha*) in stick. A witness (Drake's term, after
// systems/analysis/witness_function.h) is a scalar function of (t, y) whose
// zero crossing in its direction triggers its reset. The table
// (automaton.cc), in slot order per mode:
//
//   mode     witness      value             crossing  reset
//   stick    breakaway+   k_e c - F         rising    slip+, event kStickExit
//   stick    breakaway-   k_e c + F         falling   slip-, event kStickExit
//   slip+    speed zero   omega             falling   omega := 0, Decide
//   slip+    dead centre  s_sign sin alpha  falling   s_sign := -s_sign, restart
//   slip-    speed zero   omega             rising    omega := 0, Decide
//   slip-    dead centre  s_sign sin alpha  falling   s_sign := -s_sign, restart
//
// "Decide" picks stick (event kStickOnset), slip in the same direction
// (kSameDirectionRestart) or the other (kReversal). A restart records no
// event: the mode stays, only the integrator starts again. The dead-centre
// rows exist only for integrators that split half turns.
//
// Decide at omega = 0 (and at t = 0 when omega0 = 0), with T = k_e c and F
// the holding capacity at alpha: |T| < F stick; |T| > F slip in the
// direction of T; |T| = F slip in the direction of T (of dT/dt if T = 0)
// when |T| is rising, else stick (a zero-length stick when it rises).
//
// Adding a witness is one row of the table, one case in Value/ValueAndRate
// and, if its reset is new, one case in Reset.
#ifndef STICKSLIP_SRC_AUTOMATON_H_
#define STICKSLIP_SRC_AUTOMATON_H_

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
};

// What a witness's crossing does to the location.
enum class ResetKind : unsigned char {
  kSlipPositive,  // stick -> slip+ (event kStickExit)
  kSlipNegative,  // stick -> slip- (event kStickExit)
  kDecide,        // omega := 0, then Decide (event)
  kNextHalfTurn,  // s_sign := -s_sign, same mode (no event)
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

  // The witnesses of `mode` (slot order as in the table).
  const WitnessSet& Witnesses(Mode mode) const { return sets_[static_cast<int>(mode)]; }
  // The location of `mode` entered at state y: in stick sets y's omega to 0
  // and takes F at y's alpha; in slip takes the half turn from sin(alpha),
  // or at a dead centre the side the motion heads for (sigma cos alpha).
  Location Enter(Mode mode, double* y) const;
  // The mode of a run that starts at (t, y): the sign of omega, else Decide.
  Mode InitialMode(double t, const double* y) const;
  // Decide at (t, y), omega = 0: DecideAtRest with T = k_e c, F at alpha and
  // dT/dt = k_e (v(t) - r c) / l.
  Mode Decide(double t, const double* y) const;

  // Witness values in location q: g[i] for the location's slots, 1 for the
  // others (never crossing). Evaluated by root location on every step: no
  // indirect call, one switch per witness.
  void Values(const Location& q, double t, const double* y, double* g) const {
    for (int i = 0; i < kMaxWitnesses; ++i)  // unrolled: kMaxWitnesses is a constant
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
    }
    return 1.0;
  }

  ModelParameters model_;
  const Flow* flow_{nullptr};
  double k_e_{0.0};
  WitnessSet sets_[3];  // by Mode
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_AUTOMATON_H_
