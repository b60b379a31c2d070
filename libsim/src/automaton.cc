#include "automaton.h"

#include <cmath>

namespace stickslip {
namespace internal {
namespace {

// The automaton's witnesses (the table at the top of automaton.h), in slot
// order per mode.
struct TableRow {
  Mode mode;
  Witness witness;
  bool only_with_split;  // exists only for integrators that split half turns
};

constexpr TableRow kTable[] = {
    {Mode::kStick,
     {WitnessKind::kBreakawayPositive, Crossing::kRising, ResetKind::kSlipPositive, "breakaway+"},
     false},
    {Mode::kStick,
     {WitnessKind::kBreakawayNegative, Crossing::kFalling, ResetKind::kSlipNegative, "breakaway-"},
     false},
    {Mode::kSlipPositive,
     {WitnessKind::kSpeedZero, Crossing::kFalling, ResetKind::kDecide, "speed zero"}, false},
    {Mode::kSlipPositive,
     {WitnessKind::kDeadCentre, Crossing::kFalling, ResetKind::kNextHalfTurn, "dead centre"},
     true},
    {Mode::kSlipNegative,
     {WitnessKind::kSpeedZero, Crossing::kRising, ResetKind::kDecide, "speed zero"}, false},
    {Mode::kSlipNegative,
     {WitnessKind::kDeadCentre, Crossing::kFalling, ResetKind::kNextHalfTurn, "dead centre"},
     true},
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
  for (WitnessSet& set : sets_) set = WitnessSet{};
  for (const TableRow& row : kTable) {
    if (row.only_with_split && !split_half_turns) continue;
    WitnessSet& set = sets_[static_cast<int>(row.mode)];
    set.at[set.size++] = row.witness;
  }
}

Location Automaton::Enter(Mode mode, double* y) const {
  Location q;
  q.mode = mode;
  q.witnesses = Witnesses(mode);
  if (mode == Mode::kStick) {
    y[kOmega] = 0.0;
    q.capacity = HoldingCapacity(model_, y[kAlpha]);
    return q;
  }
  q.sigma = mode == Mode::kSlipPositive ? 1.0 : -1.0;
  // sin(alpha) ~ sigma cos(alpha) dt just after a dead centre.
  const double s = std::sin(y[kAlpha]);
  q.s_sign = s > 0 ? 1.0 : (s < 0 ? -1.0 : (q.sigma * std::cos(y[kAlpha]) > 0 ? 1.0 : -1.0));
  return q;
}

Mode Automaton::InitialMode(double t, const double* y) const {
  if (y[kOmega] > 0) return Mode::kSlipPositive;
  if (y[kOmega] < 0) return Mode::kSlipNegative;
  return Decide(t, y);
}

Mode Automaton::Decide(double t, const double* y) const {
  const Flow& f = *flow_;
  const double torque = k_e_ * y[kCurrent];
  const double torque_rate = k_e_ * (f.Voltage(t) - f.r * y[kCurrent]) / f.l;
  return DecideAtRest(torque, HoldingCapacity(model_, y[kAlpha]), torque_rate);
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
                      y);
      return tr;
    case ResetKind::kDecide: {
      y[kOmega] = 0.0;
      const Mode next = Decide(t, y);
      tr.event = true;
      tr.kind = next == Mode::kStick  ? EventKind::kStickOnset
                : next == q.mode      ? EventKind::kSameDirectionRestart
                                      : EventKind::kReversal;
      tr.next = Enter(next, y);
      return tr;
    }
    case ResetKind::kNextHalfTurn:
      tr.event = false;
      tr.next = q;
      tr.next.s_sign = -q.s_sign;
      return tr;
  }
  return tr;
}

}  // namespace internal
}  // namespace stickslip
