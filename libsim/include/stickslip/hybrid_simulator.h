// stickslip/hybrid_simulator.h — the exact hybrid (stick/slip) simulator.
//
// The model (docs/model.md) is executed as a hybrid automaton (docs/model.md
// section 4; libsim/src/automaton.h holds it as one table):
//
//   modes: slip+ (omega > 0) and slip- (omega < 0), direction sigma = +-1,
//     with alpha' = omega and the friction torque -sigma mu_k m g d |sin alpha|
//     (mu_k = mu, or Stribeck's coefficient of the cart speed) plus the
//     viscous cart friction's -c_v d^2 sin^2(alpha) omega; with a friction
//     field (friction.h) slip is also located in a segment k of the cart
//     position, whose mu and mu_s apply; stick (omega = 0, alpha frozen at
//     alpha*), where only the circuit moves.
//   witnesses (guards): signed functions of (t, y); a zero crossing in the
//     stated direction ends the arc and triggers the reset. F is the holding
//     capacity max(mu_s, mu) m g d |sin alpha*| (of the segment the cart
//     slid in; with Stribeck friction mu_s m g d |sin alpha*|).
//       stick:       k_e c - F          rising   -> slip+  (event: stick exit)
//                    k_e c + F          falling  -> slip-  (event: stick exit)
//       slip sigma:  omega              against sigma (falling in slip+,
//                                       rising in slip-) -> omega := 0, Decide
//       slip sigma:  s_sign sin alpha   falling  -> s_sign := -s_sign, restart
//                                                   in the same mode, no event
//       slip, field: d cos alpha - x_b   falling (x_b below) or rising (x_b
//                                        above) -> k := k -+ 1, restart in the
//                                        same mode, no event
//     The dead centre is the native method's dead-centre split (docs/model.md
//     5.3): it writes |sin alpha| as s_sign sin alpha (s_sign = sign of sin
//     alpha on the half turn) and ends each half turn there. The SUNDIALS
//     methods integrate |sin alpha| with its kink and have no dead-centre
//     witness, except in an end segment of a friction field that the cart
//     crosses towards its dead centre (docs/model.md section 4: only the
//     breakpoint ahead of the cart is watched).
//   decision at omega = 0 (Decide: after omega := 0, and at t = 0 when
//     omega0 = 0), with T = k_e c and F at alpha:
//       |T| < F -> stick with alpha* = alpha       (event: stick onset)
//       |T| > F -> slip sgn(T)   (event: reversal, or same-direction restart)
//       |T| = F -> slip sgn(T) (sgn(dT/dt) when T = 0) if |T| is rising, a
//                  stick of zero length; else stick
//     A run with omega0 > 0 starts in slip+, with omega0 < 0 in slip-.
//   resets: omega := 0 when slip reaches rest; alpha and c are continuous
//     across every switch. The integrator restarts at the switch in the new
//     mode (at a dead centre: in the same mode).
//
// Crossings are located on the integrator's continuous solution, never by
// sign tests on a grid (docs/model.md 5.1), with SUNDIALS' semantics (a
// witness exactly 0 at the start of an arc takes its sign just after it):
//   dop853: on its 7th-order continuous extension, and in stick on the
//     closed-form current, by Illinois regula falsi to a few ulp;
//   CVODE, ARKODE: by SUNDIALS' root finding on their interpolants.
// The explicit Runge-Kutta methods (dop853, ARKODE) then re-step from the
// start of the last step exactly to the root; every method then takes one
// Newton step on the witness along the flow when that step is of the size
// of the integration error (|dt| < 1e-6 (1 + |t|)).
//
// The integrators are made once per HybridSimulator and method and reused
// across runs (one simulator per thread in a sweep); a run's numbers and
// statistics never depend on the runs before it.
#ifndef STICKSLIP_HYBRID_SIMULATOR_H_
#define STICKSLIP_HYBRID_SIMULATOR_H_

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "stickslip/scenario.h"
#include "stickslip/trajectory.h"

namespace stickslip {

// Integrators (the measurements: docs/performance.md). On the paper's set-up
// the l/r = 0.6 ms electrical time constant makes the flow mildly stiff
// (coupled eigenvalue about -1550 1/s); for every explicit Runge-Kutta method
// here it is that eigenvalue, not the 30 rad/s forcing, that limits the step.
// The default is a native Taylor-series method, whose polynomial carries the
// electrical mode exactly up to its truncation, so its steps are longer
// than DOP853's at the same accuracy. The SUNDIALS methods, slowed by their
// per-step bookkeeping on this 3-state system, stay for cross-checks,
// DOP853 as the native Runge-Kutta alternative.
enum class Method {
  kDop853,                // native Dormand-Prince 8(5,3) (Hairer's dop853)
                          // outside SUNDIALS: witnesses located on its 7th-order
                          // continuous extension; stick arcs in closed form
                          // (per step for a piecewise-linear voltage)
  kCvodeAdams,            // CVODE Adams-Moulton 1-12, Newton, dense Jacobian
  kCvodeBdf,              // CVODE BDF 1-5, Newton with dense Jacobian
  kArkodeVerner65,        // ARKODE ERK, Verner 8-stage 6(5)
  kArkodeDormandPrince54, // ARKODE ERK, Dormand-Prince 7-stage 5(4) (= ode45)
  kArkodeFehlberg78,      // ARKODE ERK, Fehlberg 13-stage 7(8); its error
                          // estimate is known to be unreliable: converges
                          // visibly worse than the others, kept to compare
  kTaylor,                // native Taylor series of order 8-24 (18 at rtol
                          // 1e-10; integrators/taylor.h), witnesses located
                          // on its polynomial, stick arcs as dop853; a model
                          // with Stribeck friction is integrated by dop853:
                          // default
};
// "adams", "bdf", "verner65", "dopri54", "fehlberg78", "dop853", "taylor"
const char* MethodName(Method m);
bool ParseMethod(const std::string& name, Method* m);

// A budget shared by many runs: the runs of one job (the points of a sweep,
// the residual evaluations of a fit, the candidates of a design), so that the
// job as a whole can be bounded in time or in work. Each run adds the
// integrator steps it takes to `steps` (every 1024 steps and at its end);
// the run whose addition brings `steps` to `max_steps` or beyond sets `stop`
// itself. Once `stop` is set (by that run or by the owner, e.g. on a wall
// clock or an interrupt), every run using the budget fails with the message
// "stopped: the job's budget is exhausted": a running one within 1024
// steps, one started later before its first step. A run that is not
// stopped takes the same steps, and gives the same numbers, as without a
// budget.
struct RunBudget {
  std::atomic<bool> stop{false};
  std::atomic<long> steps{0};
  long max_steps{0};  // total steps of all runs that set `stop`; 0 = no limit
};

struct SimulatorOptions {
  Method method{Method::kTaylor};
  // Relative tolerance. With the default method it makes 30 s stick times
  // agree with an rtol = 1e-12 run to better than 1e-6 s at all points of
  // the paper's curve where the flow is not chaotic (docs/accuracy.md;
  // tests/libsim/closed_form_test.cc).
  double rtol{1e-10};
  // Absolute tolerance on (alpha [rad], omega [rad/s], c [A]); one value for all.
  double atol{1e-12};
  // The current's rtol and atol are this multiple of rtol and atol; 0 = the
  // method's default: 10 for dop853 and taylor, 1 for the SUNDIALS methods
  // (as they are measured and used as references). The current is the stiff
  // component (l/r = 0.6 ms) and its error estimate limits the step; a
  // current error dc moves omega by ~k_e dc / (J r/l) = 0.05-0.27 rad/s per A,
  // so x10 is as strict on the motion as omega's own tolerance, for fewer
  // evaluations (docs/accuracy.md, "The current's tolerance"). Trajectory
  // samples are then exact steps to the sample times.
  double current_tol_scale{0.0};
  double CurrentToleranceScale() const {
    if (current_tol_scale > 0.0) return current_tol_scale;
    return method == Method::kDop853 || method == Method::kTaylor ? 10.0 : 1.0;
  }
  double max_step{0.0};    // largest step [s]; 0 = no limit
  int max_order{0};        // CVODE only: highest order used; 0 = method's maximum
  long max_steps{20000000};  // bound on integrator steps over the run, >= 1
  long max_events{1000000};  // bound on mode switches over the run, >= 1
  // Shared budget of the job this run belongs to (not owned; must outlive
  // the run); nullptr = none.
  RunBudget* budget{nullptr};

  bool IsValid(std::string* error) const;
};

// What a run records besides the stick episodes, reversal times, event
// count, statistics and final state (always kept). Recording never changes
// the steps or the numbers of a run.
struct RecordOptions {
  // Integrate the energy ledger (Gauss quadrature of the powers on the dense
  // output of every step). Costly (docs/performance.md, "Measured"), hence
  // off unless asked for.
  bool energy{false};
  // Keep the event list (SimulationResult::events).
  bool events{true};
  // Trajectory samples at these times [s] (sorted, finite; those outside
  // [0, t_a] are skipped), by dense output or exact side steps.
  std::vector<double> sample_times;
  // A trajectory sample after every internal step (and at every event).
  bool every_step{false};

  // Stick episodes, counts and final state only: what sweeps and repeated
  // runs need.
  static RecordOptions None() {
    RecordOptions r;
    r.events = false;
    return r;
  }
  bool IsValid(std::string* error) const;
};

// The paper's setting: Dormand-Prince 5(4), max step 1e-4 s, rtol = atol = 1e-4.
SimulatorOptions PaperSimulatorOptions();

// Holds the integrators between runs; one simulator per thread (Run is not
// safe to call concurrently on one simulator).
class HybridSimulator {
 public:
  HybridSimulator();
  ~HybridSimulator();
  HybridSimulator(const HybridSimulator&) = delete;
  HybridSimulator& operator=(const HybridSimulator&) = delete;

  // Runs one simulation over [0, scenario.t_a], integrated as `options`
  // says, recording what `record` asks for. Invalid input or an integrator
  // failure is reported in the result (ok == false, message), never thrown.
  SimulationResult Run(const Scenario& scenario,
                       const SimulatorOptions& options,
                       const RecordOptions& record = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: one run with a fresh simulator.
SimulationResult Simulate(const Scenario& scenario,
                          const SimulatorOptions& options = {},
                          const RecordOptions& record = {});

}  // namespace stickslip

#endif  // STICKSLIP_HYBRID_SIMULATOR_H_
