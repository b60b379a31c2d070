// Internal: what the CVODE and ARKODE adapters share: the SUNDIALS context,
// the state vectors, the memory and the package calls that CVODE and ARKODE
// spell differently but define alike (SundialsCalls), and the callbacks that
// forward SUNDIALS' N_Vector calls to the system's plain arrays.
//
// y_ is the vector the memory is created from, steps into, and (re-)starts
// from; its fused vector kernels are on (an ERK stage is then one linear
// combination instead of a chain of axpy calls: the vectors are tiny, so
// call overhead dominates), and the memory's own vectors are cloned from it.
// out_ receives continuous output. The error weights are
// w_i = 1 / (rtol |y_i| + atol), the current's divided by the options'
// current tolerance scale.
#ifndef STICKSLIP_SRC_INTEGRATORS_SUNDIALS_BASE_H_
#define STICKSLIP_SRC_INTEGRATORS_SUNDIALS_BASE_H_

#include <string>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "integrators/integrator.h"

namespace stickslip {
namespace internal {

// CVODE's CVodeX and ARKODE's ARKStepX for the calls both have, with the
// same signatures and meanings.
struct SundialsCalls {
  const char* package;  // "CVode", "ARKStep": prefix of error messages
  void (*free)(void** mem);
  int (*set_max_step)(void* mem, sunrealtype h);
  int (*set_max_num_steps)(void* mem, long n);
  int (*root_init)(void* mem, int n, int (*)(sunrealtype, N_Vector, sunrealtype*, void*));
  int (*set_no_inactive_root_warn)(void* mem);
  int (*set_user_data)(void* mem, void* data);
  int (*set_stop_time)(void* mem, sunrealtype t);
  int (*set_root_direction)(void* mem, int* dir);
  int (*evolve)(void* mem, sunrealtype t_out, N_Vector y, sunrealtype* t, int task);
  int (*get_dky)(void* mem, sunrealtype t, int k, N_Vector dky);
  int (*get_last_step)(void* mem, sunrealtype* h);
  int (*get_current_time)(void* mem, sunrealtype* t);
  int (*get_root_info)(void* mem, int* info);
  int (*get_num_steps)(void* mem, long* n);
  int (*get_num_err_test_fails)(void* mem, long* n);
  int (*get_num_g_evals)(void* mem, long* n);
  int one_step, tstop_return, root_return;  // the task and flags of evolve
};

class SundialsIntegrator : public Integrator {
 public:
  SundialsIntegrator(const Capabilities& capabilities, const SundialsCalls& calls, Method method,
                     SystemCallbacks system);
  ~SundialsIntegrator() override;
  SundialsIntegrator(const SundialsIntegrator&) = delete;
  SundialsIntegrator& operator=(const SundialsIntegrator&) = delete;

  void BeginRun(const Scenario& scenario, const SimulatorOptions& options) override;
  // Creates the memory on the first call, re-initialises it on later ones.
  bool Start(double t0, const double* y0) override;
  void SetStopTime(double t_stop) override;
  void SetWitnesses(int count, const int* crossings) override;
  StepStatus Step(double t_out, double* y, double* t) override;
  bool Interpolate(double t, double* y) override;
  double LastStepStart() override;
  int RootIndex() override;

 protected:
  // The package's own part of creating the memory from (t0, y_) (mem_ set,
  // error handler and tolerances on); CommonOptions() does the rest.
  virtual bool Create(double t0) = 0;
  virtual bool Reinit(double t0) = 0;  // re-initialise at (t0, y_)
  // Options of the run beyond max_step (set by the base).
  virtual void ApplyMoreRunOptions() {}
  // Right-hand-side evaluations since the last (re-)initialisation,
  // including those for difference-quotient Jacobians.
  virtual long RhsEvaluations() = 0;
  // For Create: the run's options, no step bound (the hybrid loop bounds
  // the steps), the witnesses as root functions, user data.
  void CommonOptions();
  void FreeMemory();

  // SUNDIALS callbacks; user data is the adapter.
  static int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self);
  static int Roots(sunrealtype t, N_Vector y, sunrealtype* g, void* self);
  static int ErrorWeights(N_Vector y, N_Vector ewt, void* self);
  static void CaptureError(int error_code, const char* module, const char* function,
                           char* msg, void* error);

  const SundialsCalls& calls_;
  const Method method_;
  SimulatorOptions options_;
  double current_scale_{1.0};  // options_.CurrentToleranceScale()
  SUNContext ctx_{nullptr};
  N_Vector y_{nullptr}, out_{nullptr};
  void* mem_{nullptr};

 private:
  void ApplyRunOptions();
  void Harvest(IntegratorStats* stats) override;
  SystemCallbacks system_;
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_SUNDIALS_BASE_H_
