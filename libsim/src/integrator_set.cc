#include "integrator_set.h"

#include "integrators/dop853.h"
#include "integrators/stick_arc.h"
#include "integrators/taylor.h"
#include "integrators/sundials.h"

namespace stickslip {
namespace internal {

IntegratorSet::IntegratorSet(Method method, const HybridSystem* system)
    : method_(method), system_(system) {
  switch (method) {
    case Method::kTaylor:
      main_ = std::make_unique<TaylorIntegrator<HybridSystem>>(system);
      break;
    case Method::kDop853:
      main_ = std::make_unique<Dop853Integrator<HybridSystem>>(system);
      break;
    case Method::kCvodeAdams:
    case Method::kCvodeBdf:
      main_ = MakeCvodeIntegrator(method, SystemCallbacks::Of(system));
      break;
    case Method::kArkodeVerner65:
    case Method::kArkodeDormandPrince54:
    case Method::kArkodeFehlberg78:
      main_ = MakeArkodeIntegrator(method, SystemCallbacks::Of(system));
      break;
  }
  if (main_->capabilities().closed_form_stick)
    stick_ = std::make_unique<StickArcIntegrator<HybridSystem>>(system);
  slip_ = main_.get();
}

void IntegratorSet::Select(const Scenario& scenario) {
  slip_ = main_.get();
  // The Taylor recurrences have no Stribeck term (its (|xdot|/v_s)^delta is
  // not analytic where slip starts from rest): DOP853 integrates such runs.
  if (method_ == Method::kTaylor && scenario.model.stribeck()) {
    if (!fallback_) fallback_ = std::make_unique<Dop853Integrator<HybridSystem>>(system_);
    slip_ = fallback_.get();
  }
}

void IntegratorSet::BeginRun(const Scenario& scenario, const SimulatorOptions& options) {
  slip_->BeginRun(scenario, options);
  if (stick_) stick_->BeginRun(scenario, options);
}

IntegratorStats IntegratorSet::Stats() {
  IntegratorStats sum;
  for (Integrator* in : {slip_, stick_.get()}) {
    if (in == nullptr) continue;
    const IntegratorStats s = in->Stats();
    sum.steps += s.steps;
    sum.rhs_evaluations += s.rhs_evaluations;
    sum.failed_steps += s.failed_steps;
    sum.root_evaluations += s.root_evaluations;
    sum.reinits += s.reinits;
  }
  return sum;
}

}  // namespace internal
}  // namespace stickslip
