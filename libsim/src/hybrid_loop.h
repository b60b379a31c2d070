// Internal: the hybrid loop of one run. It runs the automaton's table
// (automaton.h) with the integrators of the run's method (integrator_set.h):
// step; on a witness's crossing, locate it (re-step to it if the integrator
// asks, then one Newton step on the witness along the flow), apply its reset
// and restart the integrator in the next location; restart at voltage kinks
// if the integrator asks. Recording (recorder.h) and the energy ledger
// (energy_ledger.h) look on and never change the steps.
#ifndef STICKSLIP_SRC_HYBRID_LOOP_H_
#define STICKSLIP_SRC_HYBRID_LOOP_H_

#include <string>

#include "automaton.h"
#include "hybrid_system.h"
#include "integrator_set.h"
#include "recorder.h"
#include "state.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace internal {

class HybridLoop {
 public:
  // All arguments must outlive the loop; the result is filled by Execute.
  HybridLoop(HybridSystem* system, IntegratorSet* integrators, const Scenario& scenario,
             const SimulatorOptions& options, const RecordOptions& record,
             SimulationResult* result);

  // Runs the automaton from state y0 at time t0 to scenario.t_a (t0 <
  // t_a): the mode at t0 is the sign of omega, or Decide at omega = 0.
  void Execute(double t0, const double* y0);
  // Charges the run's last steps to the budget (SimulatorOptions::budget),
  // setting its stop if they reach max_steps.
  ~HybridLoop();

 private:
  // Enters location q at (t, y_): the system's field and witnesses, the
  // integrator for q's mode started and told q's witnesses.
  bool Restart(const Location& q, double t);
  // Moves (t_event, y_) onto the crossing of witness `slot`: re-steps to it
  // if the integrator asks (restep_to_root), then polishes.
  bool Locate(double* t_event, int slot);
  bool ReStep(double t_event);
  // One Newton step on the witness along the flow, g(t + dt) ~ g + dt g',
  // taken only if it is of the size of the integration error.
  void Polish(double* t_event, int slot);
  // Records a mode switch (if the transition is one) and restarts.
  bool Apply(const Transition& tr, double t);
  // Samples at the requested times in [t_from, t_to) (or ..., t_to]).
  void EmitSamples(double t_from, double t_to, bool inclusive);
  void Sample(double t, const double* y);
  void Finish(double t);
  bool Fail(const std::string& message);
  // Adds the steps taken since the last call to the options' budget; false
  // (the run failed) if the budget's owner has stopped it.
  bool ChargeBudget();

  HybridSystem& system_;
  IntegratorSet& integrators_;
  const Scenario& sc_;
  const SimulatorOptions& opt_;
  const RecordOptions& rec_;
  SimulationResult* res_;
  Recorder recorder_;
  Integrator* integ_{nullptr};  // the integrator of the current location
  double y_[kStateSize]{}, y_start_[kStateSize]{}, tmp_[kStateSize]{}, dy_[kStateSize]{};
  size_t next_sample_{0};
  long steps_{0};
  long charged_steps_{0};  // steps_ already added to opt_.budget
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_HYBRID_LOOP_H_
