#include "stickslip/identify/synthesize.h"

#include <cmath>
#include <string>

#include "stickslip/format.h"
#include "stickslip/identify/random.h"

namespace stickslip::identify {

bool SynthesisOptions::IsValid(std::string* error) const {
  std::string why;
  if (!(sample_rate > 0.0) || !std::isfinite(sample_rate))
    why = "sample_rate = " + FormatNumber(sample_rate) + ": must be > 0 [Hz]";
  else if (!(sigma_current >= 0.0) || !std::isfinite(sigma_current))
    why = "sigma_current = " + FormatNumber(sigma_current) + ": must be >= 0 [A]";
  else if (!(sigma_angle >= 0.0) || !std::isfinite(sigma_angle))
    why = "sigma_angle = " + FormatNumber(sigma_angle) + ": must be >= 0 [rad]";
  else if (counts_per_rev < 0)
    why = "counts_per_rev = " + std::to_string(counts_per_rev) + ": must be >= 0 (0 = exact angle)";
  else if (!current && !angle)
    why = "current = false and angle = false: record at least one channel";
  else
    return true;
  if (error) *error = why;
  return false;
}

SynthesisResult Synthesize(const Scenario& scenario,
                           const SimulatorOptions& options,
                           const SynthesisOptions& synthesis) {
  SynthesisResult out;
  std::string error;
  if (!synthesis.IsValid(&error) || !scenario.IsValid(&error)) {
    out.message = error;
    return out;
  }
  const double n_max = std::floor(scenario.t_a * synthesis.sample_rate * (1.0 + 1e-12));
  if (n_max > 1e8) {
    out.message = "sample_rate x t_a gives more than 1e8 samples";
    return out;
  }
  RecordOptions o;  // events kept: they are part of the synthesis result
  const long n = static_cast<long>(n_max) + 1;
  for (long i = 0; i < n; ++i) {
    // i / rate, not i * (1 / rate): exact for integral rates and times.
    o.sample_times.push_back(std::fmin(static_cast<double>(i) / synthesis.sample_rate,
                                       scenario.t_a));
  }
  out.simulation = HybridSimulator().Run(scenario, options, o);
  if (!out.simulation.ok) {
    out.message = "simulation failed: " + out.simulation.message;
    return out;
  }
  if (out.simulation.trajectory.size() != o.sample_times.size()) {
    out.message = "simulation returned " +
                  std::to_string(out.simulation.trajectory.size()) +
                  " samples, expected " + std::to_string(o.sample_times.size());
    return out;
  }
  NormalGenerator noise(synthesis.seed);
  const double q = synthesis.counts_per_rev > 0
                       ? 6.283185307179586 / static_cast<double>(synthesis.counts_per_rev)
                       : 0.0;
  Trace& tr = out.trace;
  for (const Sample& s : out.simulation.trajectory) {
    tr.t.push_back(s.t);
    if (synthesis.current) {
      double c = s.c;
      if (synthesis.sigma_current > 0.0) c += synthesis.sigma_current * noise.Normal();
      tr.current.push_back(c);
    }
    if (synthesis.angle) {
      double a = s.alpha;
      if (synthesis.sigma_angle > 0.0) a += synthesis.sigma_angle * noise.Normal();
      if (q > 0.0) a = q * std::round(a / q);
      tr.angle.push_back(a);
    }
    if (synthesis.voltage) tr.voltage.push_back(s.v);
  }
  out.ok = true;
  out.message = std::to_string(tr.size()) + " samples at " +
                FormatNumber(synthesis.sample_rate, 6) + " Hz";
  return out;
}

}  // namespace stickslip::identify
