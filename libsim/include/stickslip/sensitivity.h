// stickslip/sensitivity.h — how far a simulated stick time can be trusted,
// and how fast nearby trajectories separate.
//
// The stick/slip flow of this system is chaotic over much of the parameter
// range: a 30 s stick time can change in its first digits between rtol 1e-9
// and 1e-10 while the first stick episodes agree to 1e-10 s. Two estimates
// tell a user which case a number is:
//   1. tolerance sensitivity: |T_stick(rtol) - T_stick(rtol / tight_factor)|;
//   2. the largest Lyapunov exponent lambda [1/s] of the hybrid flow
//      (EstimateLyapunov): errors of size e at t become about
//      e exp(lambda (t_a - t)) at the horizon.
//
// Largest Lyapunov exponent by Benettin's renormalised two-trajectory method.
// A reference trajectory x(t) and a displaced one x(t) + delta are advanced
// together over intervals [t_k, t_k + tau]; at the end of each the scaled
// displacement d_k = |S^-1 (x'(t_k+tau) - x(t_k+tau))| is measured, and the
// displaced trajectory restarts delta0 away along the displacement's
// direction. With g_k = d_k / delta0,
//
//   lambda = 1 / (K tau) sum_{k in window} ln g_k
//
// over the K intervals of the averaging window after the transient. S = diag(1 rad, 10 rad/s, 1 A)
// makes the state's components comparable (the exponent does not depend on
// the norm; finite-time estimates do, a little). delta0 is small enough that
// the displacement stays in the linear regime over an interval (at lambda = 5
// 1/s and tau = 0.1 s it grows 1.6-fold) and large enough that the
// integration error (rtol / tight_factor) is far below it. The hybrid
// flow's non-smooth switches (stick onset and exit, reversals) enter as
// they are: both trajectories cross each switch, displaced in time by
// O(delta0), which is what the saltation matrix of a tangent-linear method
// linearises. Both trajectories restart from their own states at every t_k
// with the angle reduced modulo 2 pi (the flow is 2 pi-periodic in alpha;
// the relative tolerance then acts on a bounded angle) and the voltage's
// clock moved to t_k (TimeShifted), so their integration errors are alike.
//
// Error bar: the window's intervals in `batches` consecutive batches; the
// standard error is the standard deviation of the batch means over
// sqrt(batches) (batch means, which allow for the correlation of successive
// g_k). The decade time ln(10) / lambda is the time over which an error
// grows tenfold: a model can follow a record for about
// (decade time) x log10(noise / simulation error).
#ifndef STICKSLIP_SENSITIVITY_H_
#define STICKSLIP_SENSITIVITY_H_

#include <limits>
#include <string>

#include "stickslip/hybrid_simulator.h"

namespace stickslip {

struct LyapunovOptions {
  // Time [s] not averaged (the approach to the attractor), >= 0.
  double transient{10.0};
  // Averaging time [s] after the transient, >= 0; 0 = automatic:
  // max(t_a - transient, 50 s). The estimate describes the attractor, not
  // the run: a horizon too short to average over is extended (the voltage
  // and model as they are), and the window is reported.
  double duration{0.0};
  double interval{0.1};  // renormalisation interval tau [s], > 0
  double delta0{1e-7};   // separation after each renormalisation (scaled units), in (0, 1e-3]
  int batches{10};       // batch means for the standard error, >= 2
  // Both trajectories are integrated at the run's rtol and atol divided by
  // this (>= 1), so that integration error stays far below delta0.
  double tight_factor{100.0};

  // The averaging time in effect for a horizon t_a.
  double DurationFor(double t_a) const;
  bool IsValid(std::string* error) const;
};

struct LyapunovEstimate {
  bool ok{false};
  std::string message{"not run"};
  double exponent{0.0};   // lambda [1/s]
  double std_error{std::numeric_limits<double>::infinity()};  // [1/s], batch means
  double from{0.0}, to{0.0};  // the averaging window [s]
  int intervals{0};           // renormalisations in the window
  long simulations{0};        // runs made (two per interval of [0, t_a])
  // ln(10) / lambda [s] for lambda > 0: an error grows tenfold over it;
  // infinity when lambda <= 0.
  double decade_time{std::numeric_limits<double>::infinity()};
};

// Estimates the largest Lyapunov exponent of `scenario` (see above) over
// [transient, transient + DurationFor(t_a)]. `simulator` (may be nullptr: a
// fresh one) runs the simulations; the numbers do not depend on it. A
// failed simulation gives ok == false and a message; so does a window of
// fewer than 2 * batches intervals.
LyapunovEstimate EstimateLyapunov(const Scenario& scenario, const SimulatorOptions& options,
                                  const LyapunovOptions& lyapunov,
                                  HybridSimulator* simulator = nullptr);

struct SensitivityOptions {
  double tight_factor{100.0};  // the reference run uses rtol / tight_factor
  // |difference| above this marks the stick time as not converged [s].
  double converged_threshold{1e-6};
  bool estimate_lyapunov{true};
  LyapunovOptions lyapunov;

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
  LyapunovEstimate lyapunov;  // when estimate_lyapunov (else "not run")
};

// Runs the tight-tolerance simulation and (optionally) the Lyapunov
// estimate. `base` may hold the result of `Run(scenario, options)` to avoid
// recomputing it. `simulator` (may be nullptr: a fresh one) runs them, e.g.
// the simulator of the calling thread in a SimulatorPool; the numbers do not
// depend on it. A failed Lyapunov estimate leaves ok true (the convergence
// check stands) with lyapunov.ok false and its message.
SensitivityEstimate EstimateSensitivity(const Scenario& scenario,
                                        const SimulatorOptions& options,
                                        const SensitivityOptions& sensitivity,
                                        const SimulationResult* base = nullptr,
                                        HybridSimulator* simulator = nullptr);

}  // namespace stickslip

#endif  // STICKSLIP_SENSITIVITY_H_
