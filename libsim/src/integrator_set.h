// Internal: the integrators of one method for a HybridSystem, made once and
// reused across runs (integrators/integrator.h).
#ifndef STICKSLIP_SRC_INTEGRATOR_SET_H_
#define STICKSLIP_SRC_INTEGRATOR_SET_H_

#include <memory>

#include "hybrid_system.h"
#include "integrators/integrator.h"

namespace stickslip {
namespace internal {

class IntegratorSet {
 public:
  IntegratorSet(Method method, const HybridSystem* system);

  Method method() const { return method_; }
  // What the method's integrator can do (it integrates slip).
  Capabilities capabilities() const { return main_->capabilities(); }
  // The integrator for a location of `mode`: the closed-form stick arc in
  // stick when the method has one (Capabilities::closed_form_stick), else
  // the method's own.
  Integrator* For(Mode mode) {
    return mode == Mode::kStick && stick_ ? stick_.get() : main_.get();
  }
  void BeginRun(const Scenario& scenario, const SimulatorOptions& options);
  // The run's statistics, summed over the integrators.
  IntegratorStats Stats();

 private:
  Method method_;
  std::unique_ptr<Integrator> main_;
  std::unique_ptr<Integrator> stick_;  // null unless closed_form_stick
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATOR_SET_H_
