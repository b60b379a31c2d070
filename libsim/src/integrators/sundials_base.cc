#include "integrators/sundials_base.h"

#include <algorithm>
#include <cmath>

namespace stickslip {
namespace internal {

SundialsIntegrator::SundialsIntegrator(Method method, SystemCallbacks system)
    : method_(method), system_(system) {
  SUNContext_Create(nullptr, &ctx_);
  y_ = N_VNew_Serial(kStateSize, ctx_);
  N_VEnableFusedOps_Serial(y_, SUNTRUE);
  out_ = N_VNew_Serial(kStateSize, ctx_);
  N_VConst(0.0, y_);
  N_VConst(0.0, out_);
}

// The derived class has freed its memory by now; vectors, then the context.
SundialsIntegrator::~SundialsIntegrator() {
  N_VDestroy(out_);
  N_VDestroy(y_);
  SUNContext_Free(&ctx_);
}

void SundialsIntegrator::BeginRun(const Scenario&, const SimulatorOptions& options) {
  ForgetRun();
  options_ = options;
  current_scale_ = options.CurrentToleranceScale();
  if (created()) ApplyRunOptions();
}

bool SundialsIntegrator::Start(double t0, const double* y0) {
  std::copy(y0, y0 + kStateSize, N_VGetArrayPointer(y_));
  CountStart();
  return created() ? Reinit(t0) : Create(t0);
}

StepStatus SundialsIntegrator::Step(double t_out, double* y, double* t) {
  const int flag = Evolve(t_out, t);
  const double* yc = N_VGetArrayPointer(y_);
  std::copy(yc, yc + kStateSize, y);
  return Status(flag);
}

bool SundialsIntegrator::Interpolate(double t, double* y) {
  const bool ok = Dky(t, out_);
  const double* yc = N_VGetArrayPointer(out_);
  std::copy(yc, yc + kStateSize, y);
  return ok;
}

int SundialsIntegrator::Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self) {
  const SystemCallbacks& s = static_cast<SundialsIntegrator*>(self)->system_;
  s.rhs(s.system, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  return 0;
}

int SundialsIntegrator::Roots(sunrealtype t, N_Vector y, sunrealtype* g, void* self) {
  const SystemCallbacks& s = static_cast<SundialsIntegrator*>(self)->system_;
  s.witnesses(s.system, t, N_VGetArrayPointer(y), g);
  return 0;
}

int SundialsIntegrator::ErrorWeights(N_Vector yv, N_Vector ewtv, void* self) {
  const SundialsIntegrator& s = *static_cast<SundialsIntegrator*>(self);
  const double* y = N_VGetArrayPointer(yv);
  double* w = N_VGetArrayPointer(ewtv);
  for (int i = 0; i < kStateSize; ++i)
    w[i] = 1.0 / (s.options_.rtol * std::fabs(y[i]) + s.options_.atol);
  w[kCurrent] /= s.current_scale_;
  return 0;
}

// Keeps SUNDIALS' message for the result instead of printing it.
void SundialsIntegrator::CaptureError(int error_code, const char* module, const char* function,
                                      char* msg, void* error) {
  *static_cast<std::string*>(error) = std::string(module) + "::" + function + " (" +
                                      std::to_string(error_code) + "): " + msg;
}

void SundialsIntegrator::Directions(int count, const int* crossings, int* dir) {
  for (int i = 0; i < kMaxWitnesses; ++i) dir[i] = i < count ? crossings[i] : 0;
}

int SundialsIntegrator::FirstRoot(const int* info) {
  for (int i = 0; i < kMaxWitnesses; ++i)
    if (info[i] != 0) return i;
  return -1;
}

}  // namespace internal
}  // namespace stickslip
