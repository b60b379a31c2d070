// stickslip/trajectory.h — what a hybrid simulation returns.
//
// Times in [s], angles in [rad], speeds in [rad/s], currents in [A],
// voltages in [V], energies in [J].
#ifndef STICKSLIP_TRAJECTORY_H_
#define STICKSLIP_TRAJECTORY_H_

#include <string>
#include <vector>

namespace stickslip {

enum class Mode { kSlipPositive, kSlipNegative, kStick };
const char* ModeName(Mode mode);  // "slip+", "slip-", "stick"

// A maximal interval in stick mode, clipped to [0, t_a].
struct StickEpisode {
  double start{0.0};
  double end{0.0};
  double alpha{0.0};  // the frozen angle alpha* [rad]
};

enum class EventKind {
  kStart,        // initial mode decision at t = 0
  kStickOnset,   // slip -> stick (omega reached 0, |k_e c| <= holding capacity)
  kStickExit,    // stick -> slip (|k_e c| reached the holding capacity)
  kReversal,     // slip -> slip in the opposite direction through omega = 0
  kSameDirectionRestart,  // omega touched 0 and slip resumed in the same direction
};
const char* EventKindName(EventKind kind);

struct Event {
  double t{0.0};
  EventKind kind{EventKind::kStart};
  Mode from{Mode::kStick};
  Mode to{Mode::kStick};
  double alpha{0.0};
  double omega{0.0};
  double c{0.0};
};

// One sample of the trajectory.
struct Sample {
  double t{0.0};
  double alpha{0.0};
  double omega{0.0};
  double c{0.0};
  double v{0.0};
  Mode mode{Mode::kStick};
};

// Energy ledger over [0, t_a]. Power balance of the model (quadratic
// centripetal form) gives
//   input = resistive + damping + friction + viscous_cart + delta_kinetic
//           + delta_magnetic.
struct EnergyLedger {
  double input{0.0};           // integral of v c dt
  double resistive{0.0};       // integral of r c^2 dt
  double damping{0.0};         // integral of b_m omega^2 dt
  double friction{0.0};        // integral of mu_k m g d |sin a| |omega| dt
                               // (mu_k of the position and, with Stribeck,
                               // of the cart speed)
  double viscous_cart{0.0};    // integral of c_v xdot^2 dt (0 when c_v = 0)
  double delta_kinetic{0.0};   // change of 1/2 J(alpha) omega^2
  double delta_magnetic{0.0};  // change of 1/2 l c^2
  // input - (all the rest); zero up to integration error for the physical model.
  double residual{0.0};
  // |residual| / max(|input|, tiny).
  double relative_residual{0.0};
};

struct IntegratorStats {
  long steps{0};
  long rhs_evaluations{0};
  long failed_steps{0};   // error-test failures
  long root_evaluations{0};
  long reinits{0};        // integrator restarts (events and voltage kinks)
};

struct SimulationResult {
  bool ok{false};                // false: the run stopped early, see message
  std::string message{"not run"};
  double t_end{0.0};             // time actually reached [s]
  double stick_time{0.0};        // total stick duration inside [0, t_end]
  std::vector<StickEpisode> stick_episodes;
  std::vector<double> reversal_times;
  std::vector<Event> events;     // every mode decision, in time order
  // Mode switches after t = 0 (the start decision is listed in `events` but
  // not counted); bounded by SimulatorOptions::max_events.
  long num_events{0};
  std::vector<Sample> trajectory;
  EnergyLedger energy;
  bool energy_tracked{false};
  IntegratorStats stats;
  Mode final_mode{Mode::kStick};
  double final_alpha{0.0}, final_omega{0.0}, final_c{0.0};

  // A short human-readable summary.
  std::string BriefReport() const;
};

}  // namespace stickslip

#endif  // STICKSLIP_TRAJECTORY_H_
