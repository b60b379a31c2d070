#include "integrators/integrator.h"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_erk.h>
#include <cvode/cvode.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace stickslip {
namespace internal {
namespace {

// SUNDIALS error handler: keep the message for the result instead of printing.
void CaptureError(int error_code, const char* module, const char* function,
                  char* msg, void* data) {
  auto* out = static_cast<std::string*>(data);
  *out = std::string(module) + "::" + function + " (" +
         std::to_string(error_code) + "): " + msg;
}

class ArkodeIntegrator : public Integrator {
 public:
  ArkodeIntegrator(SUNContext ctx, const SimulatorOptions& o, EwtFn ewt,
                   RhsFn rhs, RootFn root, void* data)
      : ctx_(ctx), options_(o), ewt_(ewt), rhs_(rhs), root_(root), data_(data) {}
  ~ArkodeIntegrator() override {
    if (mem_ != nullptr) ARKStepFree(&mem_);
  }

  bool Start(double t0, N_Vector y0) override {
    if (mem_ == nullptr) {
      mem_ = ARKStepCreate(rhs_, nullptr, t0, y0, ctx_);
      if (mem_ == nullptr) return Fail("ARKStepCreate failed");
      ARKStepSetErrHandlerFn(mem_, CaptureError, &error_);
      ARKODE_ERKTableID table = ARKODE_FEHLBERG_13_7_8;
      if (options_.method == Method::kArkodeVerner65) table = ARKODE_VERNER_8_5_6;
      if (options_.method == Method::kArkodeDormandPrince54)
        table = ARKODE_DORMAND_PRINCE_7_4_5;
      if (ARKStepSetTableNum(mem_, ARKODE_DIRK_NONE, table) != ARK_SUCCESS)
        return Fail("ARKStepSetTableNum failed");
      ARKStepWFtolerances(mem_, ewt_);
      if (options_.max_step > 0.0) ARKStepSetMaxStep(mem_, options_.max_step);
      ARKStepSetMaxNumSteps(mem_, -1);  // the hybrid loop bounds the steps
      ARKStepRootInit(mem_, 2, root_);
      ARKStepSetNoInactiveRootWarn(mem_);
      ARKStepSetUserData(mem_, data_);
      return true;
    }
    Harvest(&accumulated_);
    ++accumulated_.reinits;
    if (ARKStepReInit(mem_, rhs_, nullptr, t0, y0) != ARK_SUCCESS)
      return Fail("ARKStepReInit failed: " + error_);
    return true;
  }
  void SetStopTime(double t_stop) override { ARKStepSetStopTime(mem_, t_stop); }
  void SetRootDirection(int dir0, int dir1) override {
    int dir[2] = {dir0, dir1};
    ARKStepSetRootDirection(mem_, dir);
  }
  StepStatus Step(double t_out, N_Vector y, double* t) override {
    const int flag = ARKStepEvolve(mem_, t_out, y, t, ARK_ONE_STEP);
    if (flag == ARK_ROOT_RETURN) return StepStatus::kRoot;
    if (flag == ARK_TSTOP_RETURN) return StepStatus::kStopTime;
    if (flag >= 0) return StepStatus::kStep;
    if (error_.empty()) error_ = "ARKStepEvolve failed with flag " + std::to_string(flag);
    return StepStatus::kError;
  }
  bool Interpolate(double t, N_Vector y) override {
    return ARKStepGetDky(mem_, t, 0, y) == ARK_SUCCESS;
  }
  double LastStepStart() override {
    sunrealtype h = 0.0, tc = 0.0;
    ARKStepGetLastStep(mem_, &h);
    ARKStepGetCurrentTime(mem_, &tc);
    return tc - h;
  }
  int RootIndex() override {
    int info[2] = {0, 0};
    ARKStepGetRootInfo(mem_, info);
    return info[0] != 0 ? 0 : (info[1] != 0 ? 1 : -1);
  }
  // Counters since the last (re-)initialisation: SUNDIALS resets them there.
  void Harvest(IntegratorStats* s) override {
    long nst = 0, nfe = 0, nfi = 0, netf = 0, nge = 0;
    ARKStepGetNumSteps(mem_, &nst);
    ARKStepGetNumRhsEvals(mem_, &nfe, &nfi);
    ARKStepGetNumErrTestFails(mem_, &netf);
    ARKStepGetNumGEvals(mem_, &nge);
    s->steps += nst;
    s->rhs_evaluations += nfe + nfi;
    s->failed_steps += netf;
    s->root_evaluations += nge;
  }

 private:
  bool Fail(const std::string& what) {
    error_ = what;
    return false;
  }
  SUNContext ctx_;
  SimulatorOptions options_;
  EwtFn ewt_;
  RhsFn rhs_;
  RootFn root_;
  void* data_;
  void* mem_{nullptr};
  bool started() const override { return mem_ != nullptr; }
};

class CvodeIntegrator : public Integrator {
 public:
  CvodeIntegrator(SUNContext ctx, const SimulatorOptions& o, int n,
                  EwtFn ewt, RhsFn rhs, RootFn root, void* data)
      : ctx_(ctx), options_(o), n_(n), ewt_(ewt), rhs_(rhs), root_(root),
        data_(data) {}
  ~CvodeIntegrator() override {
    if (mem_ != nullptr) CVodeFree(&mem_);
    if (ls_ != nullptr) SUNLinSolFree(ls_);
    if (jac_ != nullptr) SUNMatDestroy(jac_);
  }

  bool Start(double t0, N_Vector y0) override {
    if (mem_ == nullptr) {
      const int lmm = options_.method == Method::kCvodeAdams ? CV_ADAMS : CV_BDF;
      mem_ = CVodeCreate(lmm, ctx_);
      if (mem_ == nullptr) return Fail("CVodeCreate failed");
      CVodeSetErrHandlerFn(mem_, CaptureError, &error_);
      if (CVodeInit(mem_, rhs_, t0, y0) != CV_SUCCESS) return Fail("CVodeInit failed");
      CVodeWFtolerances(mem_, ewt_);
      jac_ = SUNDenseMatrix(n_, n_, ctx_);
      ls_ = SUNLinSol_Dense(y0, jac_, ctx_);
      CVodeSetLinearSolver(mem_, ls_, jac_);  // difference-quotient Jacobian
      if (options_.max_step > 0.0) CVodeSetMaxStep(mem_, options_.max_step);
      if (options_.max_order > 0) CVodeSetMaxOrd(mem_, options_.max_order);
      CVodeSetMaxNumSteps(mem_, -1);
      CVodeRootInit(mem_, 2, root_);
      CVodeSetNoInactiveRootWarn(mem_);
      CVodeSetUserData(mem_, data_);
      return true;
    }
    Harvest(&accumulated_);
    ++accumulated_.reinits;
    if (CVodeReInit(mem_, t0, y0) != CV_SUCCESS)
      return Fail("CVodeReInit failed: " + error_);
    return true;
  }
  void SetStopTime(double t_stop) override { CVodeSetStopTime(mem_, t_stop); }
  void SetRootDirection(int dir0, int dir1) override {
    int dir[2] = {dir0, dir1};
    CVodeSetRootDirection(mem_, dir);
  }
  StepStatus Step(double t_out, N_Vector y, double* t) override {
    const int flag = CVode(mem_, t_out, y, t, CV_ONE_STEP);
    if (flag == CV_ROOT_RETURN) return StepStatus::kRoot;
    if (flag == CV_TSTOP_RETURN) return StepStatus::kStopTime;
    if (flag >= 0) return StepStatus::kStep;
    if (error_.empty()) error_ = "CVode failed with flag " + std::to_string(flag);
    return StepStatus::kError;
  }
  bool Interpolate(double t, N_Vector y) override {
    return CVodeGetDky(mem_, t, 0, y) == CV_SUCCESS;
  }
  double LastStepStart() override {
    sunrealtype h = 0.0, tc = 0.0;
    CVodeGetLastStep(mem_, &h);
    CVodeGetCurrentTime(mem_, &tc);
    return tc - h;
  }
  int RootIndex() override {
    int info[2] = {0, 0};
    CVodeGetRootInfo(mem_, info);
    return info[0] != 0 ? 0 : (info[1] != 0 ? 1 : -1);
  }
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

 private:
  bool Fail(const std::string& what) {
    error_ = what;
    return false;
  }
  SUNContext ctx_;
  SimulatorOptions options_;
  int n_;
  EwtFn ewt_;
  RhsFn rhs_;
  RootFn root_;
  void* data_;
  void* mem_{nullptr};
  SUNMatrix jac_{nullptr};
  SUNLinearSolver ls_{nullptr};
  bool started() const override { return mem_ != nullptr; }
};

}  // namespace

std::unique_ptr<Integrator> MakeIntegrator(SUNContext ctx,
                                           const SimulatorOptions& options,
                                           int n, EwtFn ewt, RhsFn rhs,
                                           RootFn root, void* user_data) {
  if (options.method == Method::kCvodeBdf || options.method == Method::kCvodeAdams)
    return std::make_unique<CvodeIntegrator>(ctx, options, n, ewt, rhs, root,
                                             user_data);
  return std::make_unique<ArkodeIntegrator>(ctx, options, ewt, rhs, root,
                                            user_data);
}

}  // namespace internal
}  // namespace stickslip
