#include "stickslip/sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include "stickslip/format.h"
#include "stickslip/simulator_pool.h"

namespace stickslip {

std::vector<double> RangeValues(double start, double stop, double step) {
  std::vector<double> v;
  if (!(step > 0.0) || !std::isfinite(start) || !std::isfinite(stop) ||
      !std::isfinite(step) || stop < start)
    return v;
  const long n = static_cast<long>(std::floor((stop - start) / step + 1e-9)) + 1;
  v.reserve(n);
  // start + i * step, not repeated addition: no drift over many points.
  for (long i = 0; i < n; ++i) v.push_back(start + i * step);
  return v;
}

bool PoincareOptions::IsValid(std::string* error) const {
  if (!(t_skip >= 0.0) || !std::isfinite(t_skip)) {
    if (error) *error = "poincare.t_skip = " + FormatNumber(t_skip) + ": must be >= 0 [s]";
    return false;
  }
  if (!(period >= 0.0) || !std::isfinite(period)) {
    if (error) *error = "poincare.period = " + FormatNumber(period) + ": must be >= 0 [s] (0 = the voltage's period)";
    return false;
  }
  return true;
}

double StrobePeriod(const Scenario& scenario, const PoincareOptions& poincare) {
  if (poincare.period > 0.0) return poincare.period;
  const VoltageProfile& v = scenario.voltage;
  switch (v.kind) {
    case VoltageKind::kSine:
    case VoltageKind::kFourier:
      return v.omega_v > 0.0 ? 2.0 * M_PI / v.omega_v : 0.0;
    case VoltageKind::kPiecewiseLinear:
      return v.periodic && v.times.size() >= 2 ? v.times.back() - v.times.front() : 0.0;
    case VoltageKind::kConstant:
      return 0.0;
  }
  return 0.0;
}

bool SweepOptions::IsValid(std::string* error) const {
  if (threads < 0) {
    if (error) *error = "threads = " + std::to_string(threads) + ": must be >= 0 (0 = all cores)";
    return false;
  }
  if (poincare.enabled && !poincare.IsValid(error)) return false;
  return !(check_convergence || lyapunov) || sensitivity.IsValid(error);
}

namespace {

// The strobe times t_skip + k T in [0, t_a].
std::vector<double> StrobeTimes(const Scenario& sc, const PoincareOptions& poincare, double period) {
  std::vector<double> times;
  for (long k = 0;; ++k) {
    const double t = poincare.t_skip + static_cast<double>(k) * period;
    if (t > sc.t_a) break;
    times.push_back(t);
  }
  return times;
}

}  // namespace

SweepPoint RunSweepPoint(const Scenario& base, const SimulatorOptions& options,
                         const std::vector<SweepAxis>& axes, const SweepOptions& sweep,
                         long index, HybridSimulator& sim) {
  const auto t0 = std::chrono::steady_clock::now();
  SweepPoint pt;
  pt.index = index;
  pt.values = SweepValues(axes, pt.index);
  Scenario sc = base;
  for (size_t a = 0; a < axes.size(); ++a) sc.Set(axes[a].name, pt.values[a]);
  RecordOptions record = RecordOptions::None();
  const double period = sweep.poincare.enabled ? StrobePeriod(sc, sweep.poincare) : 0.0;
  if (sweep.poincare.enabled && period > 0.0) {
    record.sample_times = StrobeTimes(sc, sweep.poincare, period);
  }
  const SimulationResult r = sim.Run(sc, options, record);
  pt.ok = r.ok;
  pt.message = r.message;
  if (r.ok && sweep.poincare.enabled && !(period > 0.0)) {
    pt.ok = false;
    pt.message = "poincare: the voltage has no period; give poincare.period";
  }
  pt.stick_time = r.stick_time;
  pt.stick_episodes = static_cast<int>(r.stick_episodes.size());
  pt.reversals = static_cast<int>(r.reversal_times.size());
  pt.steps = r.stats.steps;
  for (const Sample& s : r.trajectory) {
    const double a = std::fmod(s.alpha, 2.0 * M_PI);
    pt.strobe.push_back({s.t, s.omega, a < 0.0 ? a + 2.0 * M_PI : a, s.c});
  }
  if (r.ok && (sweep.check_convergence || sweep.lyapunov)) {
    SensitivityOptions sens = sweep.sensitivity;
    sens.estimate_lyapunov = sweep.lyapunov;
    const SensitivityEstimate e = EstimateSensitivity(sc, options, sens, &r, &sim);
    if (sweep.check_convergence) {
      pt.convergence_checked = e.ok;
      pt.stick_time_tight = e.stick_time_tight;
      pt.converged = e.ok && e.converged;
    }
    pt.lyapunov_estimated = e.lyapunov.ok;
    pt.lyapunov_exponent = e.lyapunov.exponent;
    pt.lyapunov_std_error = e.lyapunov.std_error;
  }
  pt.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return pt;
}

long SweepSize(const std::vector<SweepAxis>& axes) {
  long n = axes.empty() ? 0 : 1;
  for (const SweepAxis& a : axes) n *= static_cast<long>(a.values.size());
  return n;
}

std::vector<double> SweepValues(const std::vector<SweepAxis>& axes, long index) {
  std::vector<double> v(axes.size());
  for (size_t k = axes.size(); k-- > 0;) {
    const long m = static_cast<long>(axes[k].values.size());
    v[k] = axes[k].values[index % m];
    index /= m;
  }
  return v;
}

bool CheckSweep(const Scenario& base, const SimulatorOptions& options,
                const std::vector<SweepAxis>& axes, const SweepOptions& sweep,
                std::string* error) {
  if (axes.empty() || axes.size() > 2) {
    if (error) *error = "sweep: needs one or two axes, got " + std::to_string(axes.size());
    return false;
  }
  for (const SweepAxis& a : axes) {
    double dummy = 0.0;
    if (!base.Get(a.name, &dummy)) {
      if (error) *error = "sweep.parameter = \"" + a.name + "\": not a parameter of this scenario";
      return false;
    }
    if (a.values.empty()) {
      if (error) *error = "sweep." + a.name + ": the range is empty";
      return false;
    }
    for (double v : a.values)
      if (!std::isfinite(v)) {
        if (error) *error = "sweep." + a.name + " = " + FormatNumber(v) + ": must be finite";
        return false;
      }
  }
  return sweep.IsValid(error) && options.IsValid(error);
}

bool RunSweep(const Scenario& base, const SimulatorOptions& options,
              const std::vector<SweepAxis>& axes, const SweepOptions& sweep,
              const std::vector<long>& skip,
              const std::function<void(const SweepPoint&)>& on_point,
              std::string* error) {
  if (!CheckSweep(base, options, axes, sweep, error)) return false;

  const long total = SweepSize(axes);
  std::vector<long> todo;
  todo.reserve(total);
  for (long i = 0; i < total; ++i)
    if (!std::binary_search(skip.begin(), skip.end(), i)) todo.push_back(i);

  SimulatorPool pool(sweep.threads);  // one integrator workspace per thread
  std::mutex callback_mutex;
  pool.ForEach(static_cast<long>(todo.size()), [&](long k, HybridSimulator& sim) {
    if (sweep.cancel != nullptr && sweep.cancel->load()) return;
    const SweepPoint pt = RunSweepPoint(base, options, axes, sweep, todo[static_cast<size_t>(k)], sim);
    std::lock_guard<std::mutex> lock(callback_mutex);
    on_point(pt);
  });
  if (sweep.cancel != nullptr && sweep.cancel->load()) {
    if (error) *error = "sweep: cancelled";
    return false;
  }
  return true;
}

}  // namespace stickslip
