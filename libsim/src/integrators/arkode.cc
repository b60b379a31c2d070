// ARKODE's explicit Runge-Kutta stepper (ERK tables Verner 6(5),
// Dormand-Prince 5(4), Fehlberg 7(8)) behind the Integrator seam.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_erk.h>

#include "integrators/sundials.h"
#include "integrators/sundials_base.h"

namespace stickslip {
namespace internal {
namespace {

const SundialsCalls kArkStep = {
    "ARKStep",            ARKStepFree,          ARKStepSetMaxStep,
    ARKStepSetMaxNumSteps, ARKStepRootInit,     ARKStepSetNoInactiveRootWarn, ARKStepSetUserData,
    ARKStepSetStopTime,   ARKStepSetRootDirection, ARKStepEvolve,             ARKStepGetDky,
    ARKStepGetLastStep,   ARKStepGetCurrentTime, ARKStepGetRootInfo,
    ARKStepGetNumSteps,   ARKStepGetNumErrTestFails, ARKStepGetNumGEvals,
    ARK_ONE_STEP,         ARK_TSTOP_RETURN,     ARK_ROOT_RETURN,
};

class ArkodeIntegrator : public SundialsIntegrator {
 public:
  ArkodeIntegrator(Method method, SystemCallbacks system)
      : SundialsIntegrator(Capabilities{/*closed_form_stick=*/false, /*splits_half_turns=*/false,
                                        /*restep_to_root=*/true, /*restart_at_kinks=*/false},
                           kArkStep, method, system) {}

  // ARKODE keeps root-finding state across ARKStepReInit, which changes the
  // evaluation counts of the next run on the same memory (docs/performance.md,
  // "Why a native integrator"). The memory is therefore made anew at each run's first start, so that a
  // run's statistics never depend on the runs before it; within a run it is
  // re-initialised as usual. (CVODE's statistics do not depend on the runs
  // before, so its memory is kept.)
  void BeginRun(const Scenario& scenario, const SimulatorOptions& options) override {
    FreeMemory();
    SundialsIntegrator::BeginRun(scenario, options);
  }

 private:
  bool Create(double t0) override {
    mem_ = ARKStepCreate(Rhs, nullptr, t0, y_, ctx_);
    if (mem_ == nullptr) return Fail("ARKStepCreate failed");
    ARKStepSetErrHandlerFn(mem_, CaptureError, &error_);
    ARKODE_ERKTableID table = ARKODE_FEHLBERG_13_7_8;
    if (method_ == Method::kArkodeVerner65) table = ARKODE_VERNER_8_5_6;
    if (method_ == Method::kArkodeDormandPrince54) table = ARKODE_DORMAND_PRINCE_7_4_5;
    if (ARKStepSetTableNum(mem_, ARKODE_DIRK_NONE, table) != ARK_SUCCESS)
      return Fail("ARKStepSetTableNum failed");
    ARKStepWFtolerances(mem_, ErrorWeights);
    CommonOptions();
    return true;
  }
  bool Reinit(double t0) override {
    if (ARKStepReInit(mem_, Rhs, nullptr, t0, y_) != ARK_SUCCESS)
      return Fail("ARKStepReInit failed: " + error_);
    return true;
  }
  long RhsEvaluations() override {
    long nfe = 0, nfi = 0;  // explicit and (unused) implicit part
    ARKStepGetNumRhsEvals(mem_, &nfe, &nfi);
    return nfe + nfi;
  }
};

}  // namespace

std::unique_ptr<Integrator> MakeArkodeIntegrator(Method method, SystemCallbacks system) {
  return std::make_unique<ArkodeIntegrator>(method, system);
}

}  // namespace internal
}  // namespace stickslip
