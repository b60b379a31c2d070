// HybridSimulator (stickslip/hybrid_simulator.h): method names, validation
// of the options, and Run, which hands a validated run to the hybrid loop
// (hybrid_loop.h) with the simulator's integrators for the method.
#include "stickslip/hybrid_simulator.h"

#include <cmath>
#include <memory>

#include "hybrid_loop.h"
#include "hybrid_system.h"
#include "integrator_set.h"
#include "state.h"
#include "stickslip/format.h"

namespace stickslip {

const char* MethodName(Method m) {
  switch (m) {
    case Method::kDop853: return "dop853";
    case Method::kTaylor: return "taylor";
    case Method::kArkodeFehlberg78: return "fehlberg78";
    case Method::kArkodeVerner65: return "verner65";
    case Method::kArkodeDormandPrince54: return "dopri54";
    case Method::kCvodeBdf: return "bdf";
    case Method::kCvodeAdams: return "adams";
  }
  return "?";
}

bool ParseMethod(const std::string& name, Method* m) {
  for (Method c : {Method::kTaylor, Method::kDop853, Method::kArkodeFehlberg78, Method::kArkodeVerner65,
                   Method::kArkodeDormandPrince54, Method::kCvodeBdf,
                   Method::kCvodeAdams}) {
    if (name == MethodName(c)) {
      *m = c;
      return true;
    }
  }
  return false;
}

bool SimulatorOptions::IsValid(std::string* error) const {
  std::string e;
  if (!(rtol > 0.0) || !std::isfinite(rtol) || rtol >= 1.0)
    e = "rtol = " + FormatNumber(rtol) + ": must be in (0, 1)";
  else if (!(atol > 0.0) || !std::isfinite(atol))
    e = "atol = " + FormatNumber(atol) + ": must be > 0";
  else if (!(max_step >= 0.0) || !std::isfinite(max_step))
    e = "max_step = " + FormatNumber(max_step) + ": must be >= 0 (0 = no limit) [s]";
  else if (!(current_tol_scale >= 0.0) || !std::isfinite(current_tol_scale))
    e = "current_tol_scale = " + FormatNumber(current_tol_scale) +
        ": must be >= 0 (0 = method default)";
  else if (max_order < 0 || max_order > 12)
    e = "max_order = " + std::to_string(max_order) + ": must be in 0..12 (0 = method maximum)";
  else if (max_steps < 1)
    e = "max_steps = " + std::to_string(max_steps) + ": must be >= 1";
  else if (max_events < 1)
    e = "max_events = " + std::to_string(max_events) + ": must be >= 1";
  else
    return true;
  if (error) *error = e;
  return false;
}

bool RecordOptions::IsValid(std::string* error) const {
  for (size_t i = 0; i < sample_times.size(); ++i) {
    const std::string field = "sample_times[" + std::to_string(i) + "] = ";
    std::string e;
    if (!std::isfinite(sample_times[i]))
      e = field + FormatNumber(sample_times[i]) + ": must be finite";
    else if (i > 0 && sample_times[i] < sample_times[i - 1])
      e = field + FormatNumber(sample_times[i]) + ": sample times must be sorted (previous " +
          FormatNumber(sample_times[i - 1]) + ")";
    else
      continue;
    if (error) *error = e;
    return false;
  }
  return true;
}

SimulatorOptions PaperSimulatorOptions() {
  SimulatorOptions o;
  o.method = Method::kArkodeDormandPrince54;
  o.rtol = 1e-4;
  o.atol = 1e-4;
  o.max_step = 1e-4;
  return o;
}

// What a simulator keeps across runs: the system its integrators point to,
// and the integrators of the last run's method.
struct HybridSimulator::Impl {
  internal::HybridSystem system;
  std::unique_ptr<internal::IntegratorSet> integrators;
};

HybridSimulator::HybridSimulator() : impl_(std::make_unique<Impl>()) {}
HybridSimulator::~HybridSimulator() = default;

SimulationResult HybridSimulator::Run(const Scenario& scenario,
                                      const SimulatorOptions& options,
                                      const RecordOptions& record) {
  SimulationResult result;
  std::string error;
  if (!scenario.IsValid(&error) || !options.IsValid(&error) || !record.IsValid(&error)) {
    result.message = "invalid input: " + error;
    return result;
  }
  // A run of a stopped budget fails before its first step: a short run (a
  // fit's window, its first horizon) would finish before its first check.
  if (options.budget != nullptr && options.budget->stop.load(std::memory_order_relaxed)) {
    result.message = "stopped: the job's budget is exhausted";
    return result;
  }
  if (!impl_->integrators || impl_->integrators->method() != options.method)
    impl_->integrators = std::make_unique<internal::IntegratorSet>(options.method, &impl_->system);
  const double y0[internal::kStateSize] = {scenario.initial.alpha0, scenario.initial.omega0,
                                           InitialCurrent(scenario)};
  internal::HybridLoop loop(&impl_->system, impl_->integrators.get(), scenario, options, record,
                            &result);
  loop.Execute(0.0, y0);
  return result;
}

SimulationResult Simulate(const Scenario& scenario,
                          const SimulatorOptions& options,
                          const RecordOptions& record) {
  HybridSimulator sim;
  return sim.Run(scenario, options, record);
}

}  // namespace stickslip
