#include "integrator_set.h"

#include "integrators/dop853.h"
#include "integrators/stick_arc.h"
#include "integrators/sundials.h"

namespace stickslip {
namespace internal {

IntegratorSet::IntegratorSet(Method method, const HybridSystem* system) : method_(method) {
  switch (method) {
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
}

void IntegratorSet::BeginRun(const Scenario& scenario, const SimulatorOptions& options) {
  main_->BeginRun(scenario, options);
  if (stick_) stick_->BeginRun(scenario, options);
}

IntegratorStats IntegratorSet::Stats() {
  IntegratorStats sum;
  for (Integrator* in : {main_.get(), stick_.get()}) {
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
