// Internal: a thin RAII wrapper that gives ARKODE (explicit RK) and CVODE
// (BDF / Adams) one interface for the hybrid loop: one step at a time, stop
// times, two root functions with directions, re-initialisation at switches,
// dense output, and statistics accumulated across re-initialisations.
#ifndef STICKSLIP_SRC_INTEGRATORS_INTEGRATOR_H_
#define STICKSLIP_SRC_INTEGRATORS_INTEGRATOR_H_

#include <memory>
#include <string>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace internal {

// Signatures as SUNDIALS wants them; user_data is passed through.
using RhsFn = int (*)(sunrealtype t, N_Vector y, N_Vector ydot, void* data);
using RootFn = int (*)(sunrealtype t, N_Vector y, sunrealtype* g, void* data);
using EwtFn = int (*)(N_Vector y, N_Vector ewt, void* data);

enum class StepStatus { kStep, kRoot, kStopTime, kError };

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Creates or re-initialises the integrator memory at (t0, y0). The first
  // call allocates; later calls only re-initialise (statistics accumulate).
  virtual bool Start(double t0, N_Vector y0) = 0;
  virtual void SetStopTime(double t_stop) = 0;
  virtual void SetRootDirection(int dir0, int dir1) = 0;
  // One internal step (or up to a root / the stop time). On return *t and y
  // hold the new time and state.
  virtual StepStatus Step(double t_out, N_Vector y, double* t) = 0;
  // Dense output inside the last step.
  virtual bool Interpolate(double t, N_Vector y) = 0;
  // A trajectory sample inside the last step: the dense output, unless the
  // integrator has a more accurate way (Dop853Integrator with a relaxed
  // current tolerance steps to t).
  virtual bool Sample(double t, N_Vector y) { return Interpolate(t, y); }
  // Start of the last step taken (t_n - h_last).
  virtual double LastStepStart() = 0;
  // Which guard a kRoot return found (0 or 1).
  virtual int RootIndex() = 0;
  // Statistics of the whole run so far, across re-initialisations.
  IntegratorStats Stats() {
    IntegratorStats s = accumulated_;
    if (started()) Harvest(&s);
    return s;
  }
  const std::string& error() const { return error_; }

 protected:
  virtual bool started() const = 0;
  // Adds the counters since the last (re-)initialisation to *stats.
  virtual void Harvest(IntegratorStats* stats) = 0;
  std::string error_;
  IntegratorStats accumulated_;
};

// Creates the integrator for options.method. `n` is the state dimension and
// `ewt` computes the error weights (it replaces rtol/atol).
std::unique_ptr<Integrator> MakeIntegrator(SUNContext ctx,
                                           const SimulatorOptions& options,
                                           int n, EwtFn ewt, RhsFn rhs,
                                           RootFn root, void* user_data);

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_INTEGRATOR_H_
