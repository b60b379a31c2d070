#include "stickslip/sensitivity.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

#include "stickslip/format.h"

namespace stickslip {

bool LyapunovOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!(transient >= 0.0) || !std::isfinite(transient))
    os << "transient = " << FormatNumber(transient) << ": must be >= 0 [s]";
  else if (!(duration >= 0.0) || !std::isfinite(duration))
    os << "duration = " << FormatNumber(duration) << ": must be >= 0 [s] (0 = automatic)";
  else if (!(interval > 0.0) || !std::isfinite(interval))
    os << "interval = " << FormatNumber(interval) << ": must be > 0 [s]";
  else if (!(delta0 > 0.0 && delta0 <= 1e-3))
    os << "delta0 = " << FormatNumber(delta0) << ": must be in (0, 1e-3]";
  else if (batches < 2 || batches > 1000)
    os << "batches = " << batches << ": must be in 2..1000";
  else if (!(tight_factor >= 1.0) || !std::isfinite(tight_factor))
    os << "tight_factor = " << FormatNumber(tight_factor) << ": must be >= 1";
  else
    return true;
  if (error) *error = os.str();
  return false;
}

double LyapunovOptions::DurationFor(double t_a) const {
  return duration > 0.0 ? duration : std::max(t_a - transient, 50.0);
}

bool SensitivityOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!(tight_factor > 1.0) || !std::isfinite(tight_factor))
    os << "tight_factor = " << FormatNumber(tight_factor) << ": must be > 1";
  else if (!(converged_threshold > 0.0) || !std::isfinite(converged_threshold))
    os << "converged_threshold = " << FormatNumber(converged_threshold) << ": must be > 0 [s]";
  else if (!lyapunov.IsValid(error))
    return false;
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

// The scales S of the state's components (sensitivity.h): 1 rad, 10 rad/s, 1 A.
constexpr double kScale[3] = {1.0, 10.0, 1.0};

// A run of `base` over [t0, t0 + tau] from state x (alpha, omega, c):
// the voltage's clock moved to t0 and the angle reduced modulo 2 pi.
SimulationResult RunInterval(HybridSimulator& sim, const Scenario& base,
                             const VoltageProfile& shifted, double tau, const double* x,
                             const SimulatorOptions& options) {
  Scenario s = base;
  s.voltage = shifted;
  s.t_a = tau;
  s.initial.alpha0 = x[0];
  s.initial.omega0 = x[1];
  s.initial.c0 = x[2];
  return sim.Run(s, options, RecordOptions::None());
}

}  // namespace

LyapunovEstimate EstimateLyapunov(const Scenario& scenario, const SimulatorOptions& options,
                                  const LyapunovOptions& ly, HybridSimulator* simulator) {
  LyapunovEstimate out;
  std::string error;
  if (!ly.IsValid(&error) || !options.IsValid(&error) || !scenario.IsValid(&error)) {
    out.message = "invalid input: " + error;
    return out;
  }
  std::unique_ptr<HybridSimulator> own_simulator;
  if (simulator == nullptr) {
    own_simulator = std::make_unique<HybridSimulator>();
    simulator = own_simulator.get();
  }
  SimulatorOptions tight = options;
  tight.rtol = options.rtol / ly.tight_factor;
  tight.atol = options.atol / ly.tight_factor;
  const double tau = ly.interval;
  const long first = static_cast<long>(std::ceil(ly.transient / tau - 1e-9));
  const long window = static_cast<long>(std::floor(ly.DurationFor(scenario.t_a) / tau + 1e-9));
  const long total = first + window;
  if (window < 2L * ly.batches) {
    out.message = "averaging window too short: " + std::to_string(window) +
                  " renormalisation intervals of " + FormatNumber(tau) + " s, need " +
                  std::to_string(2 * ly.batches);
    return out;
  }
  double x[3] = {scenario.initial.alpha0, scenario.initial.omega0, InitialCurrent(scenario)};
  double u[3] = {1.0 / std::sqrt(3.0), 1.0 / std::sqrt(3.0), 1.0 / std::sqrt(3.0)};
  std::vector<double> batch_sum(static_cast<size_t>(ly.batches), 0.0);
  std::vector<long> batch_count(static_cast<size_t>(ly.batches), 0);
  double log_sum = 0.0;
  for (long k = 0; k < total; ++k) {
    const double t0 = static_cast<double>(k) * tau;
    const VoltageProfile shifted = TimeShifted(scenario.voltage, t0);
    x[0] -= 2.0 * M_PI * std::floor(x[0] / (2.0 * M_PI));
    double xp[3];
    for (int i = 0; i < 3; ++i) xp[i] = x[i] + ly.delta0 * kScale[i] * u[i];
    const SimulationResult a = RunInterval(*simulator, scenario, shifted, tau, x, tight);
    const SimulationResult b = RunInterval(*simulator, scenario, shifted, tau, xp, tight);
    out.simulations += 2;
    if (!a.ok || !b.ok) {
      out.message = "simulation of [" + FormatNumber(t0) + ", " + FormatNumber(t0 + tau) +
                    "] s failed: " + (a.ok ? b.message : a.message);
      return out;
    }
    const double d[3] = {(b.final_alpha - a.final_alpha) / kScale[0],
                         (b.final_omega - a.final_omega) / kScale[1],
                         (b.final_c - a.final_c) / kScale[2]};
    const double dist = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(dist > 0.0) || !std::isfinite(dist)) {
      out.message = "the displacement vanished or diverged over [" + FormatNumber(t0) + ", " +
                    FormatNumber(t0 + tau) + "] s";
      return out;
    }
    if (k >= first) {
      const double rate = std::log(dist / ly.delta0) / tau;
      log_sum += rate;
      const size_t batch = static_cast<size_t>((k - first) * ly.batches / window);
      batch_sum[batch] += rate;
      ++batch_count[batch];
    }
    for (int i = 0; i < 3; ++i) u[i] = d[i] / dist;
    x[0] = a.final_alpha;
    x[1] = a.final_omega;
    x[2] = a.final_c;
  }
  out.exponent = log_sum / static_cast<double>(window);
  double ss = 0.0;
  for (size_t b = 0; b < batch_sum.size(); ++b) {
    const double mean = batch_sum[b] / static_cast<double>(batch_count[b]);
    ss += (mean - out.exponent) * (mean - out.exponent);
  }
  const double nb = static_cast<double>(ly.batches);
  out.std_error = std::sqrt(ss / (nb - 1.0) / nb);
  out.from = static_cast<double>(first) * tau;
  out.to = static_cast<double>(total) * tau;
  out.intervals = static_cast<int>(window);
  out.decade_time = out.exponent > 0.0 ? std::log(10.0) / out.exponent
                                       : std::numeric_limits<double>::infinity();
  out.ok = true;
  out.message = "ok";
  return out;
}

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
  if (sens.estimate_lyapunov) {
    out.lyapunov = EstimateLyapunov(scenario, options, sens.lyapunov, &sim);
  }
  return out;
}

}  // namespace stickslip
