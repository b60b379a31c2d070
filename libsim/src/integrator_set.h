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
  // Chooses the slip integrator for a run of `scenario` (the method's own,
  // or DOP853 for a Stribeck model under kTaylor). Before BeginRun.
  void Select(const Scenario& scenario);
  // What the run's slip integrator can do.
  Capabilities capabilities() const { return slip_->capabilities(); }
  // The integrator for a location of `mode`: the closed-form stick arc in
  // stick when the method has one (Capabilities::closed_form_stick), else
  // the method's own.
  Integrator* For(Mode mode) {
    return mode == Mode::kStick && stick_ ? stick_.get() : slip_;
  }
  void BeginRun(const Scenario& scenario, const SimulatorOptions& options);
  // The run's statistics, summed over the integrators.
  IntegratorStats Stats();

 private:
  Method method_;
  const HybridSystem* system_;
  std::unique_ptr<Integrator> main_;
  std::unique_ptr<Integrator> fallback_;  // DOP853 for Stribeck runs of kTaylor
  std::unique_ptr<Integrator> stick_;     // null unless closed_form_stick
  Integrator* slip_{nullptr};             // main_ or fallback_ (Select)
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATOR_SET_H_
