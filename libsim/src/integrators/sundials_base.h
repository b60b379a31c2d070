// Internal: what the CVODE and ARKODE adapters share: the SUNDIALS context,
// the state vectors, and the callbacks that forward SUNDIALS' N_Vector calls
// to the system's plain arrays.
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

class SundialsIntegrator : public Integrator {
 public:
  SundialsIntegrator(Method method, SystemCallbacks system);
  ~SundialsIntegrator() override;
  SundialsIntegrator(const SundialsIntegrator&) = delete;
  SundialsIntegrator& operator=(const SundialsIntegrator&) = delete;

  void BeginRun(const Scenario& scenario, const SimulatorOptions& options) override;
  // Creates the memory on the first call, re-initialises it on later ones.
  bool Start(double t0, const double* y0) override;
  StepStatus Step(double t_out, double* y, double* t) override;
  bool Interpolate(double t, double* y) override;

 protected:
  // The SUNDIALS package's calls, on the memory the derived class owns.
  virtual bool Create(double t0) = 0;      // memory from (t0, y_) with all options
  virtual bool Reinit(double t0) = 0;      // re-initialise at (t0, y_)
  virtual bool created() const = 0;
  virtual void ApplyRunOptions() = 0;      // max_step, max_order of options_
  virtual int Evolve(double t_out, double* t) = 0;  // one step into y_
  virtual bool Dky(double t, N_Vector out) = 0;
  // Maps a step flag: root, stop time, success (>= 0) or failure.
  virtual StepStatus Status(int flag) = 0;

  // SUNDIALS callbacks; user data is the adapter.
  static int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self);
  static int Roots(sunrealtype t, N_Vector y, sunrealtype* g, void* self);
  static int ErrorWeights(N_Vector y, N_Vector ewt, void* self);
  static void CaptureError(int error_code, const char* module, const char* function,
                           char* msg, void* error);
  // Root directions for SetWitnesses: the location's, 0 for unused slots.
  static void Directions(int count, const int* crossings, int* dir);
  // First slot whose root flag is set, or -1.
  static int FirstRoot(const int* info);

  const Method method_;
  SimulatorOptions options_;
  double current_scale_{1.0};  // options_.CurrentToleranceScale()
  SUNContext ctx_{nullptr};
  N_Vector y_{nullptr}, out_{nullptr};

 private:
  SystemCallbacks system_;
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_SUNDIALS_BASE_H_
