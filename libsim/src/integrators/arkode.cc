// ARKODE's explicit Runge-Kutta stepper (ERK tables Verner 6(5),
// Dormand-Prince 5(4), Fehlberg 7(8)) behind the Integrator seam.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_butcher_erk.h>

#include "integrators/sundials.h"
#include "integrators/sundials_base.h"

namespace stickslip {
namespace internal {
namespace {

class ArkodeIntegrator : public SundialsIntegrator {
 public:
  using SundialsIntegrator::SundialsIntegrator;
  ~ArkodeIntegrator() override {
    if (mem_ != nullptr) ARKStepFree(&mem_);
  }

  Capabilities capabilities() const override {
    Capabilities c;
    c.restep_to_root = true;
    return c;
  }
  // ARKODE keeps root-finding state across ARKStepReInit: after a run that
  // found a root, the first arc of the next run on the same memory cost one
  // more witness and 1-4 more right-hand-side evaluations per step than on
  // a fresh memory (measured; the steps themselves were the same). The
  // memory is therefore made anew at each run's first start, so that a
  // run's statistics never depend on the runs before it; within a run it is
  // re-initialised as usual. (CVODE's statistics do not depend on the runs
  // before, so its memory is kept.)
  void BeginRun(const Scenario& scenario, const SimulatorOptions& options) override {
    if (mem_ != nullptr) ARKStepFree(&mem_);
    SundialsIntegrator::BeginRun(scenario, options);
  }
  void SetStopTime(double t_stop) override { ARKStepSetStopTime(mem_, t_stop); }
  void SetWitnesses(int count, const int* crossings) override {
    int dir[kMaxWitnesses];
    Directions(count, crossings, dir);
    ARKStepSetRootDirection(mem_, dir);
  }
  double LastStepStart() override {
    sunrealtype h = 0.0, tc = 0.0;
    ARKStepGetLastStep(mem_, &h);
    ARKStepGetCurrentTime(mem_, &tc);
    return tc - h;
  }
  int RootIndex() override {
    int info[kMaxWitnesses] = {};
    ARKStepGetRootInfo(mem_, info);
    return FirstRoot(info);
  }

 private:
  bool created() const override { return mem_ != nullptr; }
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
    ApplyRunOptions();
    ARKStepSetMaxNumSteps(mem_, -1);  // the hybrid loop bounds the steps
    ARKStepRootInit(mem_, kMaxWitnesses, Roots);
    ARKStepSetNoInactiveRootWarn(mem_);
    ARKStepSetUserData(mem_, this);
    return true;
  }
  // max_step 0 is "no limit" to ARKODE too.
  void ApplyRunOptions() override { ARKStepSetMaxStep(mem_, options_.max_step); }
  bool Reinit(double t0) override {
    if (ARKStepReInit(mem_, Rhs, nullptr, t0, y_) != ARK_SUCCESS)
      return Fail("ARKStepReInit failed: " + error_);
    return true;
  }
  int Evolve(double t_out, double* t) override {
    return ARKStepEvolve(mem_, t_out, y_, t, ARK_ONE_STEP);
  }
  bool Dky(double t, N_Vector out) override {
    return ARKStepGetDky(mem_, t, 0, out) == ARK_SUCCESS;
  }
  StepStatus Status(int flag) override {
    if (flag == ARK_ROOT_RETURN) return StepStatus::kRoot;
    if (flag == ARK_TSTOP_RETURN) return StepStatus::kStopTime;
    if (flag >= 0) return StepStatus::kStep;
    if (error_.empty()) error_ = "ARKStepEvolve failed with flag " + std::to_string(flag);
    return StepStatus::kError;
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

  void* mem_{nullptr};
};

}  // namespace

std::unique_ptr<Integrator> MakeArkodeIntegrator(Method method, SystemCallbacks system) {
  return std::make_unique<ArkodeIntegrator>(method, system);
}

}  // namespace internal
}  // namespace stickslip
