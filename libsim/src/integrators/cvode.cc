// CVODE (Adams-Moulton 1-12 or BDF 1-5) behind the Integrator seam.
#include <cvode/cvode.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "integrators/sundials.h"
#include "integrators/sundials_base.h"

namespace stickslip {
namespace internal {
namespace {

class CvodeIntegrator : public SundialsIntegrator {
 public:
  using SundialsIntegrator::SundialsIntegrator;
  ~CvodeIntegrator() override {
    if (mem_ != nullptr) CVodeFree(&mem_);
    if (ls_ != nullptr) SUNLinSolFree(ls_);
    if (jac_ != nullptr) SUNMatDestroy(jac_);
  }

  Capabilities capabilities() const override {
    Capabilities c;
    c.restart_at_kinks = true;
    return c;
  }
  void SetStopTime(double t_stop) override { CVodeSetStopTime(mem_, t_stop); }
  void SetWitnesses(int count, const int* crossings) override {
    int dir[kMaxWitnesses];
    Directions(count, crossings, dir);
    CVodeSetRootDirection(mem_, dir);
  }
  double LastStepStart() override {
    sunrealtype h = 0.0, tc = 0.0;
    CVodeGetLastStep(mem_, &h);
    CVodeGetCurrentTime(mem_, &tc);
    return tc - h;
  }
  int RootIndex() override {
    int info[kMaxWitnesses] = {};
    CVodeGetRootInfo(mem_, info);
    return FirstRoot(info);
  }

 private:
  bool created() const override { return mem_ != nullptr; }
  bool Create(double t0) override {
    mem_ = CVodeCreate(method_ == Method::kCvodeAdams ? CV_ADAMS : CV_BDF, ctx_);
    if (mem_ == nullptr) return Fail("CVodeCreate failed");
    CVodeSetErrHandlerFn(mem_, CaptureError, &error_);
    if (CVodeInit(mem_, Rhs, t0, y_) != CV_SUCCESS) return Fail("CVodeInit failed");
    CVodeWFtolerances(mem_, ErrorWeights);
    jac_ = SUNDenseMatrix(kStateSize, kStateSize, ctx_);
    ls_ = SUNLinSol_Dense(y_, jac_, ctx_);
    CVodeSetLinearSolver(mem_, ls_, jac_);  // difference-quotient Jacobian
    ApplyRunOptions();
    CVodeSetMaxNumSteps(mem_, -1);  // the hybrid loop bounds the steps
    CVodeRootInit(mem_, kMaxWitnesses, Roots);
    CVodeSetNoInactiveRootWarn(mem_);
    CVodeSetUserData(mem_, this);
    return true;
  }
  // max_step 0 is "no limit" to CVODE too; max_order 0 is the method's
  // maximum, which the memory was allocated for.
  void ApplyRunOptions() override {
    CVodeSetMaxStep(mem_, options_.max_step);
    const int maximum = method_ == Method::kCvodeAdams ? 12 : 5;
    CVodeSetMaxOrd(mem_, options_.max_order > 0 ? options_.max_order : maximum);
  }
  bool Reinit(double t0) override {
    if (CVodeReInit(mem_, t0, y_) != CV_SUCCESS) return Fail("CVodeReInit failed: " + error_);
    return true;
  }
  int Evolve(double t_out, double* t) override { return CVode(mem_, t_out, y_, t, CV_ONE_STEP); }
  bool Dky(double t, N_Vector out) override { return CVodeGetDky(mem_, t, 0, out) == CV_SUCCESS; }
  StepStatus Status(int flag) override {
    if (flag == CV_ROOT_RETURN) return StepStatus::kRoot;
    if (flag == CV_TSTOP_RETURN) return StepStatus::kStopTime;
    if (flag >= 0) return StepStatus::kStep;
    if (error_.empty()) error_ = "CVode failed with flag " + std::to_string(flag);
    return StepStatus::kError;
  }
  // Counters since the last (re-)initialisation: SUNDIALS resets them there.
  void Harvest(IntegratorStats* s) override {
    long nst = 0, nfe = 0, netf = 0, nge = 0, nfels = 0;
    CVodeGetNumSteps(mem_, &nst);
    CVodeGetNumRhsEvals(mem_, &nfe);
    CVodeGetNumLinRhsEvals(mem_, &nfels);
    CVodeGetNumErrTestFails(mem_, &netf);
    CVodeGetNumGEvals(mem_, &nge);
    s->steps += nst;
    s->rhs_evaluations += nfe + nfels;
    s->failed_steps += netf;
    s->root_evaluations += nge;
  }

  void* mem_{nullptr};
  SUNMatrix jac_{nullptr};
  SUNLinearSolver ls_{nullptr};
};

}  // namespace

std::unique_ptr<Integrator> MakeCvodeIntegrator(Method method, SystemCallbacks system) {
  return std::make_unique<CvodeIntegrator>(method, system);
}

}  // namespace internal
}  // namespace stickslip
