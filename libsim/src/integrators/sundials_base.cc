#include "integrators/sundials_base.h"

#include <algorithm>
#include <cmath>

namespace stickslip {
namespace internal {

SundialsIntegrator::SundialsIntegrator(const Capabilities& capabilities,
                                       const SundialsCalls& calls, Method method,
                                       SystemCallbacks system)
    : Integrator(capabilities), calls_(calls), method_(method), system_(system) {
  SUNContext_Create(nullptr, &ctx_);
  y_ = N_VNew_Serial(kStateSize, ctx_);
  N_VEnableFusedOps_Serial(y_, SUNTRUE);
  out_ = N_VNew_Serial(kStateSize, ctx_);
  N_VConst(0.0, y_);
  N_VConst(0.0, out_);
}

// The memory first (a derived class frees what it attached after that),
// then the vectors, then the context.
SundialsIntegrator::~SundialsIntegrator() {
  FreeMemory();
  N_VDestroy(out_);
  N_VDestroy(y_);
  SUNContext_Free(&ctx_);
}

void SundialsIntegrator::FreeMemory() {
  if (mem_ != nullptr) calls_.free(&mem_);
  mem_ = nullptr;
}

void SundialsIntegrator::BeginRun(const Scenario&, const SimulatorOptions& options) {
  ForgetRun();
  options_ = options;
  current_scale_ = options.CurrentToleranceScale();
  if (mem_ != nullptr) ApplyRunOptions();
}

// max_step 0 is "no limit" to SUNDIALS too.
void SundialsIntegrator::ApplyRunOptions() {
  calls_.set_max_step(mem_, options_.max_step);
  ApplyMoreRunOptions();
}

void SundialsIntegrator::CommonOptions() {
  ApplyRunOptions();
  calls_.set_max_num_steps(mem_, -1);  // the hybrid loop bounds the steps
  calls_.root_init(mem_, kMaxWitnesses, Roots);
  calls_.set_no_inactive_root_warn(mem_);
  calls_.set_user_data(mem_, this);
}

bool SundialsIntegrator::Start(double t0, const double* y0) {
  std::copy(y0, y0 + kStateSize, N_VGetArrayPointer(y_));
  CountStart();
  return mem_ != nullptr ? Reinit(t0) : Create(t0);
}

void SundialsIntegrator::SetStopTime(double t_stop) { calls_.set_stop_time(mem_, t_stop); }

// Unused slots get direction 0; they read 1 and never cross.
void SundialsIntegrator::SetWitnesses(int count, const int* crossings) {
  int dir[kMaxWitnesses];
  for (int i = 0; i < kMaxWitnesses; ++i) dir[i] = i < count ? crossings[i] : 0;
  calls_.set_root_direction(mem_, dir);
}

StepStatus SundialsIntegrator::Step(double t_out, double* y, double* t) {
  const int flag = calls_.evolve(mem_, t_out, y_, t, calls_.one_step);
  const double* yc = N_VGetArrayPointer(y_);
  std::copy(yc, yc + kStateSize, y);
  if (flag == calls_.root_return) return StepStatus::kRoot;
  if (flag == calls_.tstop_return) return StepStatus::kStopTime;
  if (flag >= 0) return StepStatus::kStep;
  if (error_.empty())
    error_ = std::string(calls_.package) + " step failed with flag " + std::to_string(flag);
  return StepStatus::kError;
}

bool SundialsIntegrator::Interpolate(double t, double* y) {
  const bool ok = calls_.get_dky(mem_, t, 0, out_) == 0;
  const double* yc = N_VGetArrayPointer(out_);
  std::copy(yc, yc + kStateSize, y);
  return ok;
}

double SundialsIntegrator::LastStepStart() {
  sunrealtype h = 0.0, tc = 0.0;
  calls_.get_last_step(mem_, &h);
  calls_.get_current_time(mem_, &tc);
  return tc - h;
}

int SundialsIntegrator::RootIndex() {
  int info[kMaxWitnesses] = {};
  calls_.get_root_info(mem_, info);
  for (int i = 0; i < kMaxWitnesses; ++i)
    if (info[i] != 0) return i;
  return -1;
}

// Counters since the last (re-)initialisation: SUNDIALS resets them there.
void SundialsIntegrator::Harvest(IntegratorStats* s) {
  long nst = 0, netf = 0, nge = 0;
  calls_.get_num_steps(mem_, &nst);
  calls_.get_num_err_test_fails(mem_, &netf);
  calls_.get_num_g_evals(mem_, &nge);
  s->steps += nst;
  s->rhs_evaluations += RhsEvaluations();
  s->failed_steps += netf;
  s->root_evaluations += nge;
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

}  // namespace internal
}  // namespace stickslip
