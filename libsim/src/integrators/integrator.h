// Internal: the seam between the hybrid loop and its integrators.
//
// An integrator advances y = (alpha, omega, c) (plain arrays, state.h) in the
// current location of the automaton, one step per Step() call, and stops at
// the first zero crossing (in its direction) of the location's witnesses.
// The loop restarts it (Start) after every reset. It states what it can do
// (Capabilities), so that the loop asks instead of naming methods.
//
// What it integrates, the "system", provides on plain arrays
//   void Rhs(double t, const double* y, double* dy) const;       // the flow
//   void Witnesses(double t, const double* y, double* g) const;  // g[kMaxWitnesses]
// The native steppers are templates on the system (its calls inline: no
// indirect call per evaluation); the SUNDIALS adapters take SystemCallbacks,
// and keep N_Vector, SUNContext and their callbacks inside (sundials.h).
//
// An integrator is made once per HybridSimulator and method and reused
// across runs: BeginRun forgets the last run (state, step-size history,
// statistics) and keeps the memory, so that a run's numbers and statistics
// do not depend on what the simulator ran before (ARKODE's own memory is
// made anew per run for that reason: arkode.cc).
#ifndef STICKSLIP_SRC_INTEGRATORS_INTEGRATOR_H_
#define STICKSLIP_SRC_INTEGRATORS_INTEGRATOR_H_

#include <algorithm>
#include <limits>
#include <string>

#include "state.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace internal {

enum class StepStatus { kStep, kRoot, kStopTime, kError };

struct Capabilities {
  // Stick arcs are solved in closed form by a StickArcIntegrator paired with
  // this one (stick_arc.h) instead of being integrated.
  bool closed_form_stick{false};
  // Slip is split at dead centres: the friction's |sin alpha| is written
  // s_sign sin alpha inside a half turn (flow.h) and the automaton's
  // dead-centre witness ends the half turn, which keeps the kink out of the
  // steps (its cost: docs/performance.md, "Dead centres split").
  bool splits_half_turns{false};
  // A located root is reached by re-stepping from the start of the step
  // exactly to it: the state there is then a step's end, not the continuous
  // output (which for an explicit Runge-Kutta method is of lower order than
  // its steps).
  bool restep_to_root{false};
  // Multistep: the step history is not valid across a kink of the voltage,
  // so the integrator is restarted at every kink.
  bool restart_at_kinks{false};
};

// The system as function pointers, for integrators that are not templates.
struct SystemCallbacks {
  void (*rhs)(const void* system, double t, const double* y, double* dy){nullptr};
  void (*witnesses)(const void* system, double t, const double* y, double* g){nullptr};
  const void* system{nullptr};

  template <class System>
  static SystemCallbacks Of(const System* s) {
    SystemCallbacks c;
    c.rhs = [](const void* p, double t, const double* y, double* dy) {
      static_cast<const System*>(p)->Rhs(t, y, dy);
    };
    c.witnesses = [](const void* p, double t, const double* y, double* g) {
      static_cast<const System*>(p)->Witnesses(t, y, g);
    };
    c.system = s;
    return c;
  }
};

class Integrator {
 public:
  explicit Integrator(const Capabilities& capabilities) : capabilities_(capabilities) {}
  virtual ~Integrator() = default;
  const Capabilities& capabilities() const { return capabilities_; }

  // Prepares a run of `scenario` integrated as `options` say (tolerances,
  // max_step, max_order; the voltage for closed-form stick arcs).
  virtual void BeginRun(const Scenario& scenario, const SimulatorOptions& options) = 0;
  // Starts at (t0, y0) in the system's current location: the first start of
  // a run, or a re-initialisation (counted in IntegratorStats::reinits).
  virtual bool Start(double t0, const double* y0) = 0;
  virtual void SetStopTime(double t_stop) = 0;
  // The location's witnesses: slots 0..count-1 of the system's g, each
  // counted only when it crosses 0 in its direction (+1 rising, -1 falling,
  // 0 either). Set after every Start.
  virtual void SetWitnesses(int count, const int* crossings) = 0;
  // One internal step, or up to a witness's crossing or the stop time. On
  // return *t and y hold the new time and state (y[kStateSize]).
  virtual StepStatus Step(double t_out, double* y, double* t) = 0;
  // Continuous output inside the last step.
  virtual bool Interpolate(double t, double* y) = 0;
  // A trajectory sample inside the last step: the continuous output unless
  // the integrator has a more accurate way.
  virtual bool Sample(double t, double* y) { return Interpolate(t, y); }
  // Start of the last step taken.
  virtual double LastStepStart() = 0;
  // Gauss-Legendre points per step for integrals over the continuous output
  // (the energy ledger): 3 (exact to degree 5) or 8 (degree 15, for
  // integrators whose steps are long).
  virtual int QuadratureNodes() const { return 3; }
  // The longest piece of the last step one such rule may cover [s] (the
  // rule is then applied piece by piece): infinite, or shorter where the
  // continuous output holds a fast transient.
  virtual double QuadratureSpan() const { return std::numeric_limits<double>::infinity(); }
  // The witness slot of a kRoot return.
  virtual int RootIndex() = 0;

  // Statistics of the run so far, across its starts.
  IntegratorStats Stats() {
    IntegratorStats s = accumulated_;
    if (started_in_run_) Harvest(&s);
    return s;
  }
  const std::string& error() const { return error_; }

 protected:
  // For BeginRun: no statistics, no error, no start yet in this run.
  void ForgetRun() {
    accumulated_ = IntegratorStats{};
    started_in_run_ = false;
    error_.clear();
  }
  // For Start, before the integrator's own counters are reset: banks the
  // counters of the arc that ends and counts the re-initialisation.
  void CountStart() {
    if (started_in_run_) {
      Harvest(&accumulated_);
      ++accumulated_.reinits;
    }
    started_in_run_ = true;
  }
  // Adds the counters since the last start to *stats.
  virtual void Harvest(IntegratorStats* stats) = 0;
  // Interpolate of a one-step method whose last step is [t_old, t_now],
  // h_last long (have_step false: no step since the start), the state y_now
  // at t_now: false outside the step beyond 1e-12 h_last (rounding of t),
  // y_now at t_now before any step, otherwise dense(t, y).
  template <class Dense>
  static bool InterpolateInStep(bool have_step, double t_old, double t_now, double h_last,
                                const double* y_now, double t, double* y, Dense&& dense) {
    if (!have_step) {
      if (t != t_now) return false;
      std::copy(y_now, y_now + kStateSize, y);
      return true;
    }
    const double slack = 1e-12 * h_last;
    if (t < t_old - slack || t > t_now + slack) return false;
    dense(t, y);
    return true;
  }
  bool Fail(const std::string& what) {
    error_ = what;
    return false;
  }

  std::string error_;

 private:
  const Capabilities capabilities_;
  IntegratorStats accumulated_;
  bool started_in_run_{false};
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_INTEGRATOR_H_
