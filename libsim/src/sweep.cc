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

bool SweepOptions::IsValid(std::string* error) const {
  if (threads < 0) {
    if (error) *error = "threads = " + std::to_string(threads) + ": must be >= 0 (0 = all cores)";
    return false;
  }
  return !check_convergence || sensitivity.IsValid(error);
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

bool RunSweep(const Scenario& base, const SimulatorOptions& options,
              const std::vector<SweepAxis>& axes, const SweepOptions& sweep,
              const std::vector<long>& skip,
              const std::function<void(const SweepPoint&)>& on_point,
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
  if (!sweep.IsValid(error) || !options.IsValid(error)) return false;

  const long total = SweepSize(axes);
  std::vector<long> todo;
  todo.reserve(total);
  for (long i = 0; i < total; ++i)
    if (!std::binary_search(skip.begin(), skip.end(), i)) todo.push_back(i);

  SensitivityOptions sens = sweep.sensitivity;
  sens.estimate_lyapunov = false;

  SimulatorPool pool(sweep.threads);  // one integrator workspace per thread
  std::mutex callback_mutex;
  pool.ForEach(static_cast<long>(todo.size()), [&](long k, HybridSimulator& sim) {
    if (sweep.cancel != nullptr && sweep.cancel->load()) return;
    const auto t0 = std::chrono::steady_clock::now();
    SweepPoint pt;
    pt.index = todo[static_cast<size_t>(k)];
    pt.values = SweepValues(axes, pt.index);
    Scenario sc = base;
    for (size_t a = 0; a < axes.size(); ++a) sc.Set(axes[a].name, pt.values[a]);
    const SimulationResult r = sim.Run(sc, options, RecordOptions::None());
    pt.ok = r.ok;
    pt.message = r.message;
    pt.stick_time = r.stick_time;
    pt.stick_episodes = static_cast<int>(r.stick_episodes.size());
    pt.reversals = static_cast<int>(r.reversal_times.size());
    pt.steps = r.stats.steps;
    if (r.ok && sweep.check_convergence) {
      const SensitivityEstimate e = EstimateSensitivity(sc, options, sens, &r, &sim);
      pt.convergence_checked = e.ok;
      pt.stick_time_tight = e.stick_time_tight;
      pt.converged = e.ok && e.converged;
    }
    pt.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
