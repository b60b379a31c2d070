#include "stickslip/sensitivity.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "stickslip/format.h"

namespace stickslip {

bool SensitivityOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!(tight_factor > 1.0) || !std::isfinite(tight_factor))
    os << "tight_factor = " << FormatNumber(tight_factor) << ": must be > 1";
  else if (!(converged_threshold > 0.0) || !std::isfinite(converged_threshold))
    os << "converged_threshold = " << FormatNumber(converged_threshold) << ": must be > 0 [s]";
  else if (!(delta0 > 0.0) || !std::isfinite(delta0))
    os << "delta0 = " << FormatNumber(delta0) << ": must be > 0 [rad]";
  else if (!(saturation_separation > delta0) || !std::isfinite(saturation_separation))
    os << "saturation_separation = " << FormatNumber(saturation_separation)
       << ": must be > delta0";
  else if (!(sample_interval > 0.0) || !std::isfinite(sample_interval))
    os << "sample_interval = " << FormatNumber(sample_interval) << ": must be > 0 [s]";
  else
    return true;
  if (error) *error = os.str();
  return false;
}

namespace {

// Leading stick episodes with start and end within 1e-9 s in both runs.
int LeadingAgreeing(const SimulationResult& a, const SimulationResult& b) {
  const size_t n = std::min(a.stick_episodes.size(), b.stick_episodes.size());
  int k = 0;
  for (size_t i = 0; i < n; ++i, ++k) {
    if (std::fabs(a.stick_episodes[i].start - b.stick_episodes[i].start) > 1e-9 ||
        std::fabs(a.stick_episodes[i].end - b.stick_episodes[i].end) > 1e-9)
      break;
  }
  return k;
}

}  // namespace

SensitivityEstimate EstimateSensitivity(const Scenario& scenario,
                                        const SimulatorOptions& options,
                                        const SensitivityOptions& sens,
                                        const SimulationResult* base,
                                        HybridSimulator* simulator) {
  SensitivityEstimate out;
  std::string error;
  if (!sens.IsValid(&error)) {
    out.message = "invalid sensitivity options: " + error;
    return out;
  }
  std::unique_ptr<HybridSimulator> own_simulator;
  if (simulator == nullptr) {
    own_simulator = std::make_unique<HybridSimulator>();
    simulator = own_simulator.get();
  }
  HybridSimulator& sim = *simulator;
  const RecordOptions quiet = RecordOptions::None();
  SimulationResult own;
  if (base == nullptr) {
    own = sim.Run(scenario, options, quiet);
    base = &own;
  }
  if (!base->ok) {
    out.message = "base run failed: " + base->message;
    return out;
  }
  SimulatorOptions tight = options;
  tight.rtol = options.rtol / sens.tight_factor;
  tight.atol = options.atol / sens.tight_factor;
  const SimulationResult ref = sim.Run(scenario, tight, quiet);
  if (!ref.ok) {
    out.message = "tight-tolerance run failed: " + ref.message;
    return out;
  }
  out.stick_time = base->stick_time;
  out.stick_time_tight = ref.stick_time;
  out.stick_time_difference = std::fabs(base->stick_time - ref.stick_time);
  out.converged = out.stick_time_difference <= sens.converged_threshold;
  out.episodes = static_cast<int>(ref.stick_episodes.size());
  out.leading_episodes_agreeing = LeadingAgreeing(*base, ref);
  out.ok = true;
  out.message = "ok";
  if (!sens.estimate_lyapunov) return out;

  // Two trajectories delta0 apart in alpha0, both at the tight tolerance so
  // that integration error stays far below the separation being measured.
  RecordOptions sampled = quiet;
  for (double t = 0.0; t <= scenario.t_a; t += sens.sample_interval)
    sampled.sample_times.push_back(t);
  Scenario perturbed = scenario;
  perturbed.initial.alpha0 += sens.delta0;
  const SimulationResult a = sim.Run(scenario, tight, sampled);
  const SimulationResult b = sim.Run(perturbed, tight, sampled);
  if (!a.ok || !b.ok || a.trajectory.size() != b.trajectory.size()) {
    out.message = "Lyapunov estimate skipped: a perturbed run failed";
    return out;
  }
  // Scales that make the state components comparable.
  double omega_scale = 1e-300, c_scale = 1e-300;
  for (const Sample& s : a.trajectory) {
    omega_scale = std::max(omega_scale, std::fabs(s.omega));
    c_scale = std::max(c_scale, std::fabs(s.c));
  }
  // Least-squares slope of ln(separation) vs t until saturation.
  double st = 0, sy = 0, stt = 0, sty = 0;
  int n = 0;
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    const Sample& p = a.trajectory[i];
    const Sample& q = b.trajectory[i];
    const double da = p.alpha - q.alpha;
    const double dw = (p.omega - q.omega) / omega_scale;
    const double dc = (p.c - q.c) / c_scale;
    const double sep = std::sqrt(da * da + dw * dw + dc * dc);
    if (sep > sens.saturation_separation) break;
    if (sep <= 0.0) continue;
    const double ly = std::log(sep);
    st += p.t;
    sy += ly;
    stt += p.t * p.t;
    sty += p.t * ly;
    if (n == 0) out.lyapunov_fit_start = p.t;
    out.lyapunov_fit_end = p.t;
    ++n;
  }
  if (n >= 3) {
    const double denom = n * stt - st * st;
    if (denom > 0) {
      out.lyapunov_exponent = (n * sty - st * sy) / denom;
      out.lyapunov_estimated = true;
    }
  }
  if (!out.lyapunov_estimated) out.message = "ok (too few samples for a Lyapunov fit)";
  return out;
}

}  // namespace stickslip
