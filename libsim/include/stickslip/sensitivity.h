// stickslip/sensitivity.h — how far a simulated stick time can be trusted.
//
// The stick/slip flow of this system is chaotic over much of the parameter
// range: a 30 s stick time can change in its first digits between rtol 1e-9
// and 1e-10 while the first stick episodes agree to 1e-10 s. Two estimates
// tell a user which case a number is:
//   1. tolerance sensitivity: |T_stick(rtol) - T_stick(rtol / tight_factor)|;
//   2. the largest Lyapunov exponent lambda [1/s] of the hybrid flow, from
//      two trajectories started delta0 apart in alpha0: the slope of
//      ln(separation) against t, fitted (least squares) while the separation
//      grows from delta0 to saturation_separation. Errors of size e at t
//      become about e exp(lambda (t_a - t)) at the horizon.
#ifndef STICKSLIP_SENSITIVITY_H_
#define STICKSLIP_SENSITIVITY_H_

#include <string>

#include "stickslip/hybrid_simulator.h"

namespace stickslip {

struct SensitivityOptions {
  double tight_factor{100.0};  // the reference run uses rtol / tight_factor
  // |difference| above this marks the stick time as not converged [s].
  double converged_threshold{1e-6};
  bool estimate_lyapunov{true};
  double delta0{1e-8};                  // initial separation in alpha0 [rad]
  double saturation_separation{1e-2};   // fit only below this separation
  double sample_interval{0.01};         // trajectory sampling for the fit [s]

  bool IsValid(std::string* error) const;
};

struct SensitivityEstimate {
  bool ok{false};
  std::string message{"not run"};
  double stick_time{0.0};        // at the given options
  double stick_time_tight{0.0};  // at rtol / tight_factor
  double stick_time_difference{0.0};  // |stick_time - stick_time_tight|
  bool converged{false};  // difference <= converged_threshold
  // Number of leading stick episodes whose start and end agree to 1e-9 s
  // between the two tolerances.
  int leading_episodes_agreeing{0};
  int episodes{0};
  double lyapunov_exponent{0.0};  // [1/s]; 0 when not estimated
  double lyapunov_fit_start{0.0}, lyapunov_fit_end{0.0};  // fitted window [s]
  bool lyapunov_estimated{false};
};

// Runs the tight-tolerance and (optionally) the perturbed simulations. `base`
// may hold the result of `Run(scenario, options)` to avoid recomputing it.
// `simulator` (may be nullptr: a fresh one) runs them, e.g. the simulator of
// the calling thread in a SimulatorPool; the numbers do not depend on it.
SensitivityEstimate EstimateSensitivity(const Scenario& scenario,
                                        const SimulatorOptions& options,
                                        const SensitivityOptions& sensitivity,
                                        const SimulationResult* base = nullptr,
                                        HybridSimulator* simulator = nullptr);

}  // namespace stickslip

#endif  // STICKSLIP_SENSITIVITY_H_
