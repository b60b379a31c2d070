#include "hybrid_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "energy_ledger.h"
#include "stickslip/format.h"

namespace stickslip {
namespace internal {
namespace {

// True if `later` is no more than a few rounding units after t: closer than
// any integrator step can reach (DOP853 refuses steps below 16 eps |t|), and
// so the same instant for the flow. Runs meet such slivers when an event
// lands on a voltage kink or the horizon, or a run starts just short of a
// witness's surface (as a shooting window may).
bool WithinASliverAfter(double t, double later) {
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  return !(later - t > 64.0 * kEps * std::max(1.0, std::fabs(t)));
}

}  // namespace

HybridLoop::HybridLoop(HybridSystem* system, IntegratorSet* integrators, const Scenario& scenario,
                       const SimulatorOptions& options, const RecordOptions& record,
                       SimulationResult* result)
    : system_(*system),
      integrators_(*integrators),
      sc_(scenario),
      opt_(options),
      rec_(record),
      res_(result),
      recorder_(record, result) {}

HybridLoop::~HybridLoop() {
  if (opt_.budget == nullptr) return;
  // The run's last addition may pass the limit too (a run shorter than 1024
  // steps makes no other).
  const long total = opt_.budget->steps += steps_ - charged_steps_;
  if (opt_.budget->max_steps > 0 && total >= opt_.budget->max_steps) opt_.budget->stop = true;
}

bool HybridLoop::ChargeBudget() {
  const long total = opt_.budget->steps += steps_ - charged_steps_;
  charged_steps_ = steps_;
  if (opt_.budget->max_steps > 0 && total >= opt_.budget->max_steps) {
    opt_.budget->stop = true;
  }
  if (opt_.budget->stop.load(std::memory_order_relaxed)) {
    return Fail("stopped: the job's budget is exhausted");
  }
  return true;
}

void HybridLoop::Execute(double t0, const double* y0) {
  // A run started after the budget's stop fails at once (it would not reach
  // the check every 1024 steps if it is short).
  if (opt_.budget != nullptr && opt_.budget->stop.load(std::memory_order_relaxed)) {
    Fail("stopped: the job's budget is exhausted");
    return;
  }
  integrators_.Select(sc_);
  system_.Configure(sc_, integrators_.capabilities().splits_half_turns);
  integrators_.BeginRun(sc_, opt_);
  std::copy(y0, y0 + kStateSize, y_);
  std::copy(y0, y0 + kStateSize, y_start_);
  const Automaton& automaton = system_.automaton();
  const Mode mode = automaton.InitialMode(t0, y_);
  recorder_.Start(t0, mode, y_);
  if (!Restart(automaton.Enter(mode, y_), t0)) return;

  const double t_a = sc_.t_a;
  const std::vector<double> kinks = sc_.voltage.Kinks(t0, t_a);
  size_t next_kink = 0;
  double t = t0;
  EmitSamples(t0, t0, true);
  if (rec_.every_step) Sample(t0, y_);
  res_->ok = true;
  res_->message = "ok";
  while (t < t_a) {
    // Kinks at t or a sliver after it (an event on a kink) are passed: the
    // voltage is continuous there, and a restarting integrator was restarted
    // by the event.
    while (next_kink < kinks.size() && WithinASliverAfter(t, kinks[next_kink])) ++next_kink;
    if (WithinASliverAfter(t, t_a)) {
      // An event a sliver before the horizon ends the run; samples inside
      // the sliver are the state here.
      const std::vector<double>& ts = rec_.sample_times;
      while (next_sample_ < ts.size() && ts[next_sample_] < t_a) {
        if (ts[next_sample_] >= t) Sample(ts[next_sample_], y_);
        ++next_sample_;
      }
      t = t_a;
      break;
    }
    const double t_stop = next_kink < kinks.size() ? std::min(kinks[next_kink], t_a) : t_a;
    integ_->SetStopTime(t_stop);
    double t_new = t;
    const StepStatus st = integ_->Step(t_stop, y_, &t_new);
    if (++steps_ > opt_.max_steps) {
      Fail("step limit reached: more than " + std::to_string(opt_.max_steps) +
           " steps by t = " + FormatNumber(t_new) + " s (raise max_steps)");
      break;
    }
    if (opt_.budget != nullptr && (steps_ & 1023) == 0 && !ChargeBudget()) break;
    if (st == StepStatus::kError) {
      Fail("integrator failed at t = " + FormatNumber(t) + " s: " + integ_->error());
      break;
    }
    if (st == StepStatus::kRoot) {
      EmitSamples(t, t_new, false);
      if (rec_.energy) AddStepIntegrals(system_.flow(), integ_, t, t_new, &res_->energy);
      double t_event = t_new;
      const int slot = std::max(0, integ_->RootIndex());
      if (!Locate(&t_event, slot)) break;
      if (t_event > t_a) t_event = t_a;  // a Newton step never leaves the horizon
      if (rec_.every_step) Sample(t_event, y_);
      if (!Apply(automaton.Reset(system_.location(), slot, t_event, y_), t_event)) break;
      t = t_event;
      if (t >= t_a) break;
      continue;
    }
    EmitSamples(t, t_new, true);
    if (rec_.energy) AddStepIntegrals(system_.flow(), integ_, t, t_new, &res_->energy);
    if (rec_.every_step) Sample(t_new, y_);
    t = t_new;
    if (st == StepStatus::kStopTime && next_kink < kinks.size() && t >= kinks[next_kink]) {
      ++next_kink;
      if (integ_->capabilities().restart_at_kinks && t < t_a &&
          !Restart(system_.location(), t))
        break;
    }
  }
  EmitSamples(t, t, true);
  Finish(t);
}

bool HybridLoop::Restart(const Location& q, double t) {
  system_.Enter(q);
  integ_ = integrators_.For(q.mode);
  if (!integ_->Start(t, y_))
    return Fail("integrator start failed at t = " + FormatNumber(t) + " s: " + integ_->error());
  int crossings[kMaxWitnesses] = {};
  for (int i = 0; i < q.witnesses.size; ++i)
    crossings[i] = static_cast<int>(q.witnesses.at[i].crossing);
  integ_->SetWitnesses(q.witnesses.size, crossings);
  return true;
}

bool HybridLoop::Locate(double* t_event, int slot) {
  if (integ_->capabilities().restep_to_root && !ReStep(*t_event)) return false;
  Polish(t_event, slot);
  return true;
}

bool HybridLoop::ReStep(double t_event) {
  const double t_prev = integ_->LastStepStart();
  if (!(t_event > t_prev)) return true;
  // A root a sliver after the step's start: the continuous output there is
  // the start point to rounding.
  if (WithinASliverAfter(t_prev, t_event)) {
    integ_->Interpolate(t_event, y_);
    return true;
  }
  // The continuous output reproduces the step's start point exactly.
  integ_->Interpolate(t_prev, tmp_);
  system_.SuspendWitnesses(true);
  std::copy(tmp_, tmp_ + kStateSize, y_);
  if (!integ_->Start(t_prev, y_)) return Fail("integrator restart failed: " + integ_->error());
  integ_->SetStopTime(t_event);
  double t = t_prev;
  while (t < t_event) {
    const StepStatus st = integ_->Step(t_event, y_, &t);
    ++steps_;
    if (st == StepStatus::kError)
      return Fail("integrator failed while locating an event at t = " + FormatNumber(t_event) +
                  " s: " + integ_->error());
    if (st == StepStatus::kStopTime) break;
  }
  system_.SuspendWitnesses(false);
  return true;
}

void HybridLoop::Polish(double* t_event, int slot) {
  system_.Rhs(*t_event, y_, dy_);
  double g = 0.0, g_rate = 0.0;
  system_.automaton().ValueAndRate(system_.location(), slot, y_, dy_, &g, &g_rate);
  if (g_rate == 0.0) return;
  const double dt = -g / g_rate;
  // Only a correction of the size of the integration error is taken.
  if (!(std::fabs(dt) < 1e-6 * (1.0 + std::fabs(*t_event)))) return;
  if (rec_.energy) AddPowers(system_.flow(), *t_event, y_, dt, &res_->energy);
  for (int i = 0; i < kStateSize; ++i) y_[i] += dt * dy_[i];
  *t_event += dt;
}

bool HybridLoop::Apply(const Transition& tr, double t) {
  if (tr.event) {
    recorder_.Switch(t, tr.kind, system_.location().mode, tr.next.mode, y_);
    if (res_->num_events > opt_.max_events)
      return Fail("event limit reached: more than " + std::to_string(opt_.max_events) +
                  " mode switches by t = " + FormatNumber(t) +
                  " s (raise max_events, or the motion chatters)");
  }
  return Restart(tr.next, t);
}

void HybridLoop::EmitSamples(double t_from, double t_to, bool inclusive) {
  const std::vector<double>& ts = rec_.sample_times;
  while (next_sample_ < ts.size() &&
         (ts[next_sample_] < t_to || (inclusive && ts[next_sample_] == t_to))) {
    const double ts_i = ts[next_sample_++];
    if (ts_i < t_from) continue;  // before the start of the run
    if (ts_i == t_to) {
      Sample(ts_i, y_);
    } else {
      integ_->Sample(ts_i, tmp_);
      Sample(ts_i, tmp_);
    }
  }
}

void HybridLoop::Sample(double t, const double* y) {
  recorder_.Sample(t, y, system_.flow().Voltage(t), system_.location().mode);
}

void HybridLoop::Finish(double t) {
  recorder_.Finish(t, system_.location().mode, y_, integrators_.Stats());
  if (rec_.energy) {
    CloseLedger(sc_.model, y_start_, y_, &res_->energy);
    res_->energy_tracked = true;
  }
}

bool HybridLoop::Fail(const std::string& message) {
  res_->ok = false;
  res_->message = message;
  return false;
}

}  // namespace internal
}  // namespace stickslip
