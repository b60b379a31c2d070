#include "stickslip/identify/synthesize.h"

#include <cmath>
#include <limits>
#include <string>

#include "sensor_readings.h"
#include "stickslip/format.h"
#include "stickslip/identify/random.h"

namespace stickslip::identify {

bool SynthesisOptions::IsValid(std::string* error) const {
  // The sensors as a fit checks them, for a record of any length.
  if (!sensors.IsValid(std::numeric_limits<double>::infinity(), error)) return false;
  std::string why;
  if (!(sample_rate > 0.0) || !std::isfinite(sample_rate))
    why = "sample_rate = " + FormatNumber(sample_rate) + ": must be > 0 [Hz]";
  else if (!(sigma_current >= 0.0) || !std::isfinite(sigma_current))
    why = "sigma_current = " + FormatNumber(sigma_current) + ": must be >= 0 [A]";
  else if (!(sigma_angle >= 0.0) || !std::isfinite(sigma_angle))
    why = "sigma_angle = " + FormatNumber(sigma_angle) + ": must be >= 0 [rad]";
  else if (!(sensors.delay >= 0.0))
    why = "delay = " + FormatNumber(sensors.delay) + ": must be >= 0 [s]";
  else if (!std::isfinite(time_origin))
    why = "time_origin = " + FormatNumber(time_origin) + ": must be finite [s]";
  else if (!(record_start >= 0.0) || !std::isfinite(record_start))
    why = "record_start = " + FormatNumber(record_start) + ": must be >= 0 [s]";
  else if (!(sigma_voltage >= 0.0) || !std::isfinite(sigma_voltage))
    why = "sigma_voltage = " + FormatNumber(sigma_voltage) + ": must be >= 0 [V]";
  else if (!(spike_rate >= 0.0 && spike_rate <= 1.0))
    why = "spike_rate = " + FormatNumber(spike_rate) + ": must be in [0, 1]";
  else if (!(spike_min >= 0.0 && spike_max >= spike_min) || !std::isfinite(spike_max))
    why = "spike_min, spike_max = " + FormatNumber(spike_min) + ", " + FormatNumber(spike_max) +
          ": must satisfy 0 <= spike_min <= spike_max";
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
  if (!(synthesis.record_start < scenario.t_a)) {
    out.message = "record_start = " + FormatNumber(synthesis.record_start) +
                  ": must be before t_a = " + FormatNumber(scenario.t_a);
    return out;
  }
  const double n_max = std::floor((scenario.t_a - synthesis.record_start) *
                                  synthesis.sample_rate * (1.0 + 1e-12));
  if (n_max > 1e8) {
    out.message = "sample_rate x t_a gives more than 1e8 samples";
    return out;
  }
  RecordOptions o;  // events kept: they are part of the synthesis result
  const long n = static_cast<long>(n_max) + 1;
  std::vector<double> rig(static_cast<size_t>(n));
  for (long i = 0; i < n; ++i) {
    // i / rate, not i * (1 / rate): exact for integral rates and times.
    rig[static_cast<size_t>(i)] = std::fmin(
        synthesis.record_start + static_cast<double>(i) / synthesis.sample_rate, scenario.t_a);
    // Sensed at s_i - delay; before the start, the initial state (t = 0).
    o.sample_times.push_back(
        std::fmax(rig[static_cast<size_t>(i)] - synthesis.sensors.delay, 0.0));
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
  const SensorModel& sensors = synthesis.sensors;
  Trace& tr = out.trace;
  for (size_t i = 0; i < out.simulation.trajectory.size(); ++i) {
    const Sample& s = out.simulation.trajectory[i];
    tr.t.push_back(synthesis.time_origin == 0.0 && synthesis.record_start == 0.0 &&
                           sensors.delay == 0.0
                       ? s.t
                       : synthesis.time_origin + static_cast<double>(i) / synthesis.sample_rate);
    if (synthesis.current) {
      double c = internal::SensedCurrent(sensors, s.c);
      if (synthesis.sigma_current > 0.0) c += synthesis.sigma_current * noise.Normal();
      tr.current.push_back(c);
    }
    if (synthesis.angle) {
      const double z = synthesis.sigma_angle > 0.0 ? synthesis.sigma_angle * noise.Normal() : 0.0;
      tr.angle.push_back(internal::RecordedAngle(sensors, s.alpha, z));
    }
    if (synthesis.voltage) {
      double v = scenario.voltage(rig[i]);
      if (synthesis.sigma_voltage > 0.0) v += synthesis.sigma_voltage * noise.Normal();
      tr.voltage.push_back(v);
    }
    if (synthesis.current && synthesis.spike_rate > 0.0) {
      const bool spike = noise.Uniform() <= synthesis.spike_rate;
      const double size = synthesis.spike_min +
                          (synthesis.spike_max - synthesis.spike_min) * noise.Uniform();
      const double sign = noise.Uniform() <= 0.5 ? -1.0 : 1.0;
      if (spike) tr.current.back() += sign * size;
    }
  }
  out.ok = true;
  out.message = std::to_string(tr.size()) + " samples at " +
                FormatNumber(synthesis.sample_rate, 6) + " Hz";
  return out;
}

}  // namespace stickslip::identify
