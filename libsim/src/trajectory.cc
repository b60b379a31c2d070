#include "stickslip/trajectory.h"

#include <sstream>

namespace stickslip {

const char* ModeName(Mode mode) {
  switch (mode) {
    case Mode::kSlipPositive: return "slip+";
    case Mode::kSlipNegative: return "slip-";
    case Mode::kStick: return "stick";
  }
  return "?";
}

const char* EventKindName(EventKind kind) {
  switch (kind) {
    case EventKind::kStart: return "start";
    case EventKind::kStickOnset: return "stick_onset";
    case EventKind::kStickExit: return "stick_exit";
    case EventKind::kReversal: return "reversal";
    case EventKind::kSameDirectionRestart: return "same_direction_restart";
  }
  return "?";
}

std::string SimulationResult::BriefReport() const {
  std::ostringstream os;
  os.precision(10);
  os << (ok ? "ok" : "FAILED") << ": " << message << "; t_end = " << t_end
     << " s, stick time = " << stick_time << " s in " << stick_episodes.size()
     << " episodes, " << reversal_times.size() << " reversals, " << num_events
     << " events, " << stats.steps << " steps, " << stats.rhs_evaluations
     << " RHS evaluations";
  if (energy_tracked)
    os << ", energy closure " << energy.relative_residual << " (relative)";
  return os.str();
}

}  // namespace stickslip
