// tests/libsim/rig.h — a scenario's flow and automaton, configured as a run
// configures them, for tests of the vector field, the witnesses and the
// resets without an integrator.
#ifndef STICKSLIP_TESTS_LIBSIM_RIG_H_
#define STICKSLIP_TESTS_LIBSIM_RIG_H_

#include "automaton.h"
#include "flow.h"
#include "state.h"
#include "stickslip/scenario.h"

namespace stickslip::test {

struct Rig {
  // The paper's rig (defaults of Scenario: v = 4 + 4 sin(30 t) V).
  explicit Rig(bool split = true) : Rig(Scenario{}, split) {}
  Rig(const Scenario& s, bool split) : scenario(s) { Configure(split); }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  // Again, after `scenario` was changed.
  void Configure(bool split) {
    flow.Configure(scenario.model, &scenario.voltage, split);
    automaton.Configure(scenario.model, &flow, split);
  }
  // f(t, y) in location q (its friction coefficients).
  void Rhs(const internal::Location& q, double t, const double* y, double* dy) {
    flow.SetMode(q.mode, q.sigma, q.s_sign, q.mu_kinetic, q.mu_static);
    flow.Rhs(t, y, dy);
  }
  // The location the automaton enters in `mode` at y (y copied: Enter may
  // zero omega).
  internal::Location At(Mode mode, const double* y) const {
    double copy[internal::kStateSize] = {y[0], y[1], y[2]};
    return automaton.Enter(mode, copy);
  }

  Scenario scenario;
  internal::Flow flow;
  internal::Automaton automaton;
};

}  // namespace stickslip::test

#endif  // STICKSLIP_TESTS_LIBSIM_RIG_H_
