// CVODE (Adams-Moulton 1-12 or BDF 1-5) behind the Integrator seam.
#include <cvode/cvode.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "integrators/sundials.h"
#include "integrators/sundials_base.h"

namespace stickslip {
namespace internal {
namespace {

const SundialsCalls kCvode = {
    "CVode",          CVodeFree,           CVodeSetMaxStep,
    CVodeSetMaxNumSteps, CVodeRootInit,    CVodeSetNoInactiveRootWarn, CVodeSetUserData,
    CVodeSetStopTime, CVodeSetRootDirection, CVode,                  CVodeGetDky,
    CVodeGetLastStep, CVodeGetCurrentTime, CVodeGetRootInfo,
    CVodeGetNumSteps, CVodeGetNumErrTestFails, CVodeGetNumGEvals,
    CV_ONE_STEP,      CV_TSTOP_RETURN,     CV_ROOT_RETURN,
};

class CvodeIntegrator : public SundialsIntegrator {
 public:
  CvodeIntegrator(Method method, SystemCallbacks system)
      : SundialsIntegrator(Capabilities{/*closed_form_stick=*/false, /*splits_half_turns=*/false,
                                        /*restep_to_root=*/false, /*restart_at_kinks=*/true},
                           kCvode, method, system) {}
  ~CvodeIntegrator() override {
    FreeMemory();
    if (ls_ != nullptr) SUNLinSolFree(ls_);
    if (jac_ != nullptr) SUNMatDestroy(jac_);
  }

 private:
  bool Create(double t0) override {
    mem_ = CVodeCreate(method_ == Method::kCvodeAdams ? CV_ADAMS : CV_BDF, ctx_);
    if (mem_ == nullptr) return Fail("CVodeCreate failed");
    CVodeSetErrHandlerFn(mem_, CaptureError, &error_);
    if (CVodeInit(mem_, Rhs, t0, y_) != CV_SUCCESS) return Fail("CVodeInit failed");
    CVodeWFtolerances(mem_, ErrorWeights);
    jac_ = SUNDenseMatrix(kStateSize, kStateSize, ctx_);
    ls_ = SUNLinSol_Dense(y_, jac_, ctx_);
    CVodeSetLinearSolver(mem_, ls_, jac_);  // difference-quotient Jacobian
    CommonOptions();
    return true;
  }
  // max_order 0 is the method's maximum, which the memory was allocated for.
  void ApplyMoreRunOptions() override {
    const int maximum = method_ == Method::kCvodeAdams ? 12 : 5;
    CVodeSetMaxOrd(mem_, options_.max_order > 0 ? options_.max_order : maximum);
  }
  bool Reinit(double t0) override {
    if (CVodeReInit(mem_, t0, y_) != CV_SUCCESS) return Fail("CVodeReInit failed: " + error_);
    return true;
  }
  long RhsEvaluations() override {
    long nfe = 0, nfels = 0;
    CVodeGetNumRhsEvals(mem_, &nfe);
    CVodeGetNumLinRhsEvals(mem_, &nfels);  // the Jacobian's difference quotients
    return nfe + nfels;
  }

  SUNMatrix jac_{nullptr};
  SUNLinearSolver ls_{nullptr};
};

}  // namespace

std::unique_ptr<Integrator> MakeCvodeIntegrator(Method method, SystemCallbacks system) {
  return std::make_unique<CvodeIntegrator>(method, system);
}

}  // namespace internal
}  // namespace stickslip
