// Internal: what the integrators integrate: the flow of the automaton's
// current location and that location's witnesses (the "system" of
// integrators/integrator.h). One per HybridSimulator, configured per run,
// its location changed by the hybrid loop at every reset.
#ifndef STICKSLIP_SRC_HYBRID_SYSTEM_H_
#define STICKSLIP_SRC_HYBRID_SYSTEM_H_

#include "automaton.h"
#include "flow.h"
#include "state.h"
#include "stickslip/scenario.h"

namespace stickslip {
namespace internal {

class HybridSystem {
 public:
  // For a run of `scenario` (kept by reference through the flow's voltage);
  // split_half_turns as the slip integrator states it.
  void Configure(const Scenario& scenario, bool split_half_turns) {
    flow_.Configure(scenario.model, &scenario.voltage, split_half_turns);
    automaton_.Configure(scenario.model, &flow_, split_half_turns);
    suspended_ = false;
  }
  // Makes q the current location: its field (with its friction
  // coefficients) and its witnesses.
  void Enter(const Location& q) {
    location_ = q;
    flow_.SetMode(q.mode, q.sigma, q.s_sign, q.mu_kinetic, q.mu_static);
  }
  // While the loop re-steps to a located crossing, every witness reads 1
  // (none can cross again on the way).
  void SuspendWitnesses(bool suspended) { suspended_ = suspended; }

  const Flow& flow() const { return flow_; }
  const Automaton& automaton() const { return automaton_; }
  const Location& location() const { return location_; }

  // The integrators' calls (integrators/integrator.h, dop853.h).
  void Rhs(double t, const double* y, double* dy) const { flow_.Rhs(t, y, dy); }
  SinCosBase Base(const double* y0) const { return flow_.Base(y0); }
  void RhsNear(double t, const double* y, const SinCosBase& base, double d_alpha,
               double* dy) const {
    flow_.RhsNear(t, y, base, d_alpha, dy);
  }
  void Witnesses(double t, const double* y, double* g) const {
    if (suspended_) {
      for (int i = 0; i < kMaxWitnesses; ++i) g[i] = 1.0;
      return;
    }
    automaton_.Values(location_, t, y, g);
  }

 private:
  Flow flow_;
  Automaton automaton_;
  Location location_;
  bool suspended_{false};
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_HYBRID_SYSTEM_H_
