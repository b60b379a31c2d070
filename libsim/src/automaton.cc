#include "automaton.h"

#include <cmath>

namespace stickslip {
namespace internal {
namespace {

// The automaton's witnesses (the table at the top of automaton.h), in slot
// order per mode.
// When a row exists in a location.
enum class Requires : unsigned char {
  kAlways,
  kDeadCentre,       // the half-turn split, or a turn ahead in an end segment
  kBreakpointBelow,  // a friction segment with the breakpoint below ahead
  kBreakpointAbove,  // ... above
};

struct TableRow {
  Mode mode;
  Witness witness;
  Requires when;
};

constexpr Witness kBreakpointBelowRow = {WitnessKind::kBreakpointBelow, Crossing::kFalling,
                                          ResetKind::kSegmentBelow, "breakpoint-"};
constexpr Witness kBreakpointAboveRow = {WitnessKind::kBreakpointAbove, Crossing::kRising,
                                          ResetKind::kSegmentAbove, "breakpoint+"};

constexpr TableRow kTable[] = {
    {Mode::kStick,
     {WitnessKind::kBreakawayPositive, Crossing::kRising, ResetKind::kSlipPositive, "breakaway+"},
     Requires::kAlways},
    {Mode::kStick,
     {WitnessKind::kBreakawayNegative, Crossing::kFalling, ResetKind::kSlipNegative, "breakaway-"},
     Requires::kAlways},
    {Mode::kSlipPositive,
     {WitnessKind::kSpeedZero, Crossing::kFalling, ResetKind::kDecide, "speed zero"},
     Requires::kAlways},
    {Mode::kSlipPositive,
     {WitnessKind::kDeadCentre, Crossing::kFalling, ResetKind::kNextHalfTurn, "dead centre"},
     Requires::kDeadCentre},
    {Mode::kSlipPositive, kBreakpointBelowRow, Requires::kBreakpointBelow},
    {Mode::kSlipPositive, kBreakpointAboveRow, Requires::kBreakpointAbove},
    {Mode::kSlipNegative,
     {WitnessKind::kSpeedZero, Crossing::kRising, ResetKind::kDecide, "speed zero"},
     Requires::kAlways},
    {Mode::kSlipNegative,
     {WitnessKind::kDeadCentre, Crossing::kFalling, ResetKind::kNextHalfTurn, "dead centre"},
     Requires::kDeadCentre},
    {Mode::kSlipNegative, kBreakpointBelowRow, Requires::kBreakpointBelow},
    {Mode::kSlipNegative, kBreakpointAboveRow, Requires::kBreakpointAbove},
};

constexpr int MostWitnessesOfAMode() {
  int most = 0;
  for (Mode m : {Mode::kStick, Mode::kSlipPositive, Mode::kSlipNegative}) {
    int n = 0;
    for (const TableRow& row : kTable) n += row.mode == m ? 1 : 0;
    most = n > most ? n : most;
  }
  return most;
}
static_assert(MostWitnessesOfAMode() == kMaxWitnesses,
              "kMaxWitnesses (state.h) must be the largest witness count of a mode");

Mode SlipMode(double direction) {
  return direction > 0 ? Mode::kSlipPositive : Mode::kSlipNegative;
}

bool Present(Requires r, bool dead_centre, bool below, bool above) {
  switch (r) {
    case Requires::kAlways: return true;
    case Requires::kDeadCentre: return dead_centre;
    case Requires::kBreakpointBelow: return below;
    case Requires::kBreakpointAbove: return above;
  }
  return false;
}

}  // namespace

Mode DecideAtRest(double torque, double capacity, double torque_rate) {
  if (std::fabs(torque) < capacity) return Mode::kStick;
  if (std::fabs(torque) > capacity) return SlipMode(torque > 0 ? 1.0 : -1.0);
  // |T| == F exactly: a zero-length stick if |T| is rising, else stick.
  const double direction = torque != 0.0 ? (torque > 0 ? 1.0 : -1.0)
                                         : (torque_rate > 0 ? 1.0 : -1.0);
  if (direction * torque_rate > 0.0) return SlipMode(direction);
  return Mode::kStick;
}

void Automaton::Configure(const ModelParameters& p, const Flow* flow, bool split_half_turns) {
  model_ = p;
  flow_ = flow;
  k_e_ = p.k_e;
  d_ = p.d;
  split_ = split_half_turns;
  for (int m = 0; m < 3; ++m) {
    for (int variant = 0; variant < 8; ++variant) {
      const bool dead_centre = variant & 4, below = variant & 2, above = variant & 1;
      WitnessSet& set = sets_[m][dead_centre][below][above];
      set = WitnessSet{};
      for (const TableRow& row : kTable) {
        if (static_cast<int>(row.mode) == m && Present(row.when, dead_centre, below, above))
          set.at[set.size++] = row.witness;
      }
    }
  }
}

Location Automaton::Enter(Mode mode, double* y, int stick_segment) const {
  Location q;
  q.mode = mode;
  q.witnesses = Witnesses(mode);
  q.mu_kinetic = model_.mu;
  q.mu_static = model_.EffectiveMuStatic();
  if (mode == Mode::kStick) {
    y[kOmega] = 0.0;
    q.capacity = Capacity(y[kAlpha], stick_segment);
    if (model_.friction_field.active()) {
      q.segment = stick_segment != kSegmentOfX
                      ? stick_segment
                      : model_.friction_field.Segment(d_ * std::cos(y[kAlpha]), -1.0);
    }
    return q;
  }
  q.sigma = mode == Mode::kSlipPositive ? 1.0 : -1.0;
  // sin(alpha) ~ sigma cos(alpha) dt just after a dead centre.
  const double s = std::sin(y[kAlpha]);
  q.s_sign = s > 0 ? 1.0 : (s < 0 ? -1.0 : (q.sigma * std::cos(y[kAlpha]) > 0 ? 1.0 : -1.0));
  if (model_.friction_field.active()) {
    // xdot = -d sin(alpha) omega heads for -sigma s_sign.
    SetSegment(model_.friction_field.Segment(d_ * std::cos(y[kAlpha]), -q.sigma * q.s_sign), &q);
  }
  return q;
}

void Automaton::SetSegment(int k, Location* q) const {
  const FrictionField& f = model_.friction_field;
  const int n = static_cast<int>(f.x.size());
  q->segment = k;
  q->mu_kinetic = f.Kinetic(k);
  q->mu_static = f.Static(k);
  q->x_below = k > 0 ? f.x[static_cast<size_t>(k - 1)] : -d_;
  q->x_above = k < n ? f.x[static_cast<size_t>(k)] : d_;
  // The breakpoint ahead of the cart (xdot has the sign of -sigma s_sign);
  // without the half-turn split, the dead centre ahead in an end segment
  // (the automaton's table, automaton.h).
  const bool up = -q->sigma * q->s_sign > 0;
  const bool below = k > 0 && !up, above = k < n && up;
  const bool turn = n > 0 && ((k == 0 && !up) || (k == n && up));
  q->witnesses = Witnesses(q->mode, split_ || turn, below, above);
}

Mode Automaton::InitialMode(double t, const double* y) const {
  if (y[kOmega] > 0) return Mode::kSlipPositive;
  if (y[kOmega] < 0) return Mode::kSlipNegative;
  return Decide(t, y);
}

Mode Automaton::Decide(double t, const double* y, int segment) const {
  const Flow& f = *flow_;
  const double torque = k_e_ * y[kCurrent];
  const double torque_rate = k_e_ * (f.Voltage(t) - f.r * y[kCurrent]) / f.l;
  return DecideAtRest(torque, Capacity(y[kAlpha], segment), torque_rate);
}

double Automaton::Capacity(double alpha, int segment) const {
  const FrictionField& f = model_.friction_field;
  if (!f.active() || segment == kSegmentOfX) return HoldingCapacity(model_, alpha);
  const double x = d_ * std::cos(alpha);
  if (f.Segment(x, -1.0) != f.Segment(x, 1.0)) return HoldingCapacity(model_, alpha);
  return FrictionCapacity(model_, HoldingCoefficient(model_, f.Static(segment), f.Kinetic(segment)),
                          alpha);
}

void Automaton::ValueAndRate(const Location& q, int slot, const double* y, const double* dy,
                             double* value, double* rate) const {
  switch (q.witnesses.at[slot].kind) {
    case WitnessKind::kBreakawayPositive:
    case WitnessKind::kBreakawayNegative:
      *value = Value(q, q.witnesses.at[slot].kind, 0.0, y);
      *rate = k_e_ * dy[kCurrent];
      return;
    case WitnessKind::kSpeedZero:
      *value = y[kOmega];
      *rate = dy[kOmega];
      return;
    case WitnessKind::kDeadCentre:
      *value = q.s_sign * std::sin(y[kAlpha]);
      *rate = q.s_sign * std::cos(y[kAlpha]) * dy[kAlpha];
      return;
    case WitnessKind::kBreakpointBelow:
    case WitnessKind::kBreakpointAbove: {
      const bool below = q.witnesses.at[slot].kind == WitnessKind::kBreakpointBelow;
      *value = d_ * std::cos(y[kAlpha]) - (below ? q.x_below : q.x_above);
      *rate = -d_ * std::sin(y[kAlpha]) * dy[kAlpha];
      // A value within the resolution of x is zero; a Newton step on it would
      // move the event by noise (far, while the cart is slow).
      if (std::fabs(*value) <= BreakpointResolution(y[kAlpha])) *value = 0.0;
      return;
    }
  }
}

Transition Automaton::Reset(const Location& q, int slot, double t, double* y) const {
  Transition tr;
  switch (q.witnesses.at[slot].reset) {
    case ResetKind::kSlipPositive:
    case ResetKind::kSlipNegative:
      // alpha stays alpha*, omega stays 0: slip in the drive's direction.
      tr.event = true;
      tr.kind = EventKind::kStickExit;
      tr.next = Enter(q.witnesses.at[slot].reset == ResetKind::kSlipPositive
                          ? Mode::kSlipPositive
                          : Mode::kSlipNegative,
                      y, q.segment);
      return tr;
    case ResetKind::kDecide: {
      y[kOmega] = 0.0;
      const Mode next = Decide(t, y, q.segment);
      tr.event = true;
      tr.kind = next == Mode::kStick  ? EventKind::kStickOnset
                : next == q.mode      ? EventKind::kSameDirectionRestart
                                      : EventKind::kReversal;
      tr.next = Enter(next, y, q.segment);
      return tr;
    }
    case ResetKind::kNextHalfTurn:
      tr.event = false;
      tr.next = q;
      tr.next.s_sign = -q.s_sign;
      // The cart turns: the breakpoint ahead is now on the other side.
      if (model_.friction_field.active()) SetSegment(q.segment, &tr.next);
      return tr;
    case ResetKind::kSegmentBelow:
    case ResetKind::kSegmentAbove:
      tr.event = false;
      tr.next = q;
      // Without the split s_sign follows the half turns only in the end
      // segments: take the side of alpha here, never near a dead centre
      // (|sin(alpha)| = sqrt(1 - (x_b / d)^2) > 0 on a breakpoint).
      if (!split_) tr.next.s_sign = std::sin(y[kAlpha]) > 0 ? 1.0 : -1.0;
      SetSegment(q.segment + (q.witnesses.at[slot].reset == ResetKind::kSegmentAbove ? 1 : -1),
                 &tr.next);
      return tr;
  }
  return tr;
}

}  // namespace internal
}  // namespace stickslip
