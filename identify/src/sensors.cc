// The measurement model of sensors.h (SensorModel) and the readings it gives
// (sensor_readings.h), the encoder's run weights, the initial state read
// from a record's first samples, and the nuisance parameters a fit adds by
// default (fit_stages.h, stage 1b).
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "fit_stages.h"
#include "sensor_readings.h"
#include "stickslip/format.h"
#include "stickslip/identify/experiment.h"
#include "stickslip/identify/sensors.h"

namespace stickslip::identify {

const char* QuantizerName(Quantizer q) { return q == Quantizer::kRound ? "round" : "floor"; }

const char* StartStateName(StartState s) {
  switch (s) {
    case StartState::kAuto: return "auto";
    case StartState::kGiven: return "given";
    case StartState::kEstimate: return "estimate";
  }
  return "?";
}

const char* VoltageInputName(VoltageInput v) {
  switch (v) {
    case VoltageInput::kAuto: return "auto";
    case VoltageInput::kRaw: return "raw";
    case VoltageInput::kSmooth: return "smooth";
  }
  return "?";
}

double SensorModel::quantum() const {
  return counts_per_rev > 0 ? 2.0 * M_PI / static_cast<double>(counts_per_rev) : 0.0;
}

bool SensorModel::IsValid(double duration, std::string* error) const {
  std::string why;
  if (counts_per_rev < 0) {
    why = "counts_per_rev = " + std::to_string(counts_per_rev) + ": must be >= 0 (0 = no encoder)";
  } else if (!(current_gain > 0.0) || !std::isfinite(current_gain)) {
    why = "current_gain = " + FormatNumber(current_gain) + ": must be > 0";
  } else if (!std::isfinite(current_offset)) {
    why = "current_offset = " + FormatNumber(current_offset) + ": must be finite [A]";
  } else if (!std::isfinite(angle_offset)) {
    why = "angle_offset = " + FormatNumber(angle_offset) + ": must be finite [rad]";
  } else if (!std::isfinite(delay) || !(std::fabs(delay) < duration)) {
    why = "delay = " + FormatNumber(delay) + ": must be shorter than the record (" +
          FormatNumber(duration) + " s)";
  }
  if (why.empty()) return true;
  if (error) *error = why;
  return false;
}

const std::vector<std::string>& SensorParameterNames() {
  static const std::vector<std::string> names = {"current_offset", "current_gain",
                                                 "angle_offset", "delay"};
  return names;
}

bool SensorModel::Get(const std::string& name, double* value) const {
  if (name == "current_offset") *value = current_offset;
  else if (name == "current_gain") *value = current_gain;
  else if (name == "angle_offset") *value = angle_offset;
  else if (name == "delay") *value = delay;
  else return false;
  return true;
}

bool SensorModel::Set(const std::string& name, double value) {
  if (name == "current_offset") current_offset = value;
  else if (name == "current_gain") current_gain = value;
  else if (name == "angle_offset") angle_offset = value;
  else if (name == "delay") delay = value;
  else return false;
  return true;
}

namespace internal {

double SensedCurrent(const SensorModel& m, double c) {
  return m.current_gain * c + m.current_offset;
}

double SensedAngle(const SensorModel& m, double alpha) {
  const double q = m.quantum();
  const double bias = q > 0.0 && m.quantizer == Quantizer::kFloor ? -0.5 * q : 0.0;
  return alpha + m.angle_offset + bias;
}

double RecordedAngle(const SensorModel& m, double alpha, double noise) {
  const double x = alpha + m.angle_offset + noise;
  const double q = m.quantum();
  if (q == 0.0) return x;
  return q * (m.quantizer == Quantizer::kFloor ? std::floor(x / q) : std::round(x / q));
}

std::vector<double> EncoderRunWeights(const std::vector<double>& angle) {
  std::vector<double> w(angle.size(), 1.0);
  size_t i = 0;
  while (i < angle.size()) {
    size_t j = i + 1;
    while (j < angle.size() && angle[j] == angle[i]) ++j;
    const double wi = 1.0 / std::sqrt(static_cast<double>(j - i));
    for (size_t k = i; k < j; ++k) w[k] = wi;
    i = j;
  }
  return w;
}

StartGuess GuessStart(const Trace& trace, const Scenario& scenario, const SensorModel& sensors,
                      double sigma_angle) {
  StartGuess g;
  g.alpha0 = scenario.initial.alpha0;
  g.omega0 = scenario.initial.omega0;
  g.c0 = InitialCurrent(scenario);
  const size_t n = trace.size();
  if (n >= 2 && trace.has_current()) {
    // The current changes on the motor's electrical time scale (l/r, well
    // under a millisecond) and with the voltage: the mean of the first
    // three samples, corrected for the sensor.
    const size_t m = std::min<size_t>(3, n);
    double sum = 0.0;
    for (size_t i = 0; i < m; ++i) sum += trace.current[i];
    g.c0 = (sum / static_cast<double>(m) - sensors.current_offset) / sensors.current_gain;
  }
  if (!trace.has_angle() || n < 6) return g;
  // A cubic a + b s + c s^2 + d s^3 through the first 20 ms (at least 6
  // samples), s = t - t_0: b is the initial speed, a the initial angle.
  // From rest the cubic's b stays far below 1 rad/s (docs/identification.md,
  // "Lab recordings"), so a speed above 1 rad/s that is also 5 of its
  // standard errors from 0 is motion, not the acceleration of a start.
  const double span = std::max(0.02, 5.0 * (trace.t[1] - trace.t[0]));
  size_t m = 0;
  while (m < n && trace.t[m] - trace.t[0] <= span * (1.0 + 1e-12)) ++m;
  m = std::max<size_t>(m, 6);
  Eigen::MatrixXd design(static_cast<int>(m), 4);
  Eigen::VectorXd y(static_cast<int>(m));
  for (size_t i = 0; i < m; ++i) {
    const double s = trace.t[i] - trace.t[0];
    design.row(static_cast<int>(i)) << 1.0, s, s * s, s * s * s;
    y(static_cast<int>(i)) = trace.angle[i];
  }
  const Eigen::Matrix4d normal = design.transpose() * design;
  const Eigen::Vector4d coef = normal.ldlt().solve(design.transpose() * y);
  const Eigen::Matrix4d inverse = normal.inverse();
  const double q = sensors.quantum();
  const double noise = std::sqrt(sigma_angle * sigma_angle + q * q / 12.0);
  const double se_b = noise * std::sqrt(std::max(inverse(1, 1), 0.0));
  const double bias = q > 0.0 && sensors.quantizer == Quantizer::kFloor ? -0.5 * q : 0.0;
  const double alpha_first = coef(0) - sensors.angle_offset - bias;
  g.moving = std::fabs(coef(1)) > std::max(5.0 * se_b, 1.0);
  g.displaced = std::fabs(alpha_first - scenario.initial.alpha0) >
                5.0 * noise + q + 1e-6 * (1.0 + std::fabs(scenario.initial.alpha0));
  if (g.moving || g.displaced) g.alpha0 = alpha_first;
  if (g.moving) g.omega0 = coef(1);
  return g;
}

namespace {

std::vector<std::string> FourierNames(const VoltageProfile& v) {
  std::vector<std::string> names = {"v0", "omega_v"};
  for (size_t k = 1; k <= v.a.size(); ++k) names.push_back("a" + std::to_string(k));
  for (size_t k = 1; k <= v.b.size(); ++k) names.push_back("b" + std::to_string(k));
  return names;
}

}  // namespace

std::vector<FitParameter> WithNuisance(const FitOptions& options,
                                       const std::vector<ExperimentData>& data) {
  std::vector<FitParameter> out =
      options.parameters.empty() ? DefaultFitParameters() : options.parameters;
  const std::vector<FitParameter> listed = out;
  auto add = [&](const std::string& name, int e, double initial, double scale, double lower,
                 double upper, bool sensor) {
    for (const FitParameter& p : listed) {
      if (p.name == name && (p.experiment < 0 || p.experiment == e)) return;
    }
    (void)sensor;
    if (std::find(options.fixed.begin(), options.fixed.end(), name) != options.fixed.end()) {
      return;
    }
    FitParameter p;
    p.name = name;
    p.experiment = e;
    p.initial = initial;
    p.scale = scale;
    p.lower = lower;
    p.upper = upper;
    p.space = Space::kLinear;
    out.push_back(p);
  };
  const double inf = std::numeric_limits<double>::infinity();
  // Multiple shooting fits every window's start state, the first one's
  // included: no initial state to add, and an angle offset would only
  // shift every window's angle (told apart by the sin(alpha) of the
  // dynamics alone).
  const bool windows = options.method == FitMethod::kMultipleShooting;
  for (size_t k = 0; k < data.size(); ++k) {
    const ExperimentData& x = data[k];
    const int e = static_cast<int>(k);
    const Trace& tr = *x.trace;
    if (x.start == StartState::kEstimate && !windows) {
      // Scales: what the first samples leave open, so that z is of order 1.
      add("alpha0", e, x.guess.alpha0, 0.1, -inf, inf, false);
      if (x.estimate_omega0) add("omega0", e, x.guess.omega0, 1.0, -inf, inf, false);
      add("c0", e, x.guess.c0, 1.0, -inf, inf, false);
    }
    if (x.voltage_fit.smoothed) {
      // The smoothed voltage's coefficients (errors in variables): the
      // column alone leaves its frequency uncertain by ~sqrt(12) sigma_v /
      // (amplitude T sqrt(N)), which over the record is a drifting phase
      // the response sees.
      for (const std::string& name : x.scenario.voltage.kind == VoltageKind::kFourier
                                         ? FourierNames(x.scenario.voltage)
                                         : std::vector<std::string>{}) {
        double v = 0.0;
        x.scenario.voltage.Get(name, &v);
        add(name, e, v, name == "omega_v" ? 0.01 : 0.1, -inf, inf, false);
      }
    }
    if (!options.sensor_parameters) continue;
    if (x.fit_channel[0]) {
      add("current_offset", e, x.sensors.current_offset, 0.01, -inf, inf, true);
      // The gain is separate from k_e through r (fixed): at rest the
      // current settles at v / r, read as gain v / r (its cost in SEs:
      // docs/identification.md, "Lab recordings").
      add("current_gain", e, x.sensors.current_gain, 0.01, 1e-6, inf, true);
    }
    // A sensor delay of up to 20 ms (or half the record): well beyond a
    // logger's filter or a bus latency, and short enough that the first
    // horizon stage (0.1 s) still sees the response to the voltage.
    const double span = tr.t.back() - tr.t.front();
    const double bound = std::min(0.02, 0.5 * span);
    if (span > 0.0 && std::fabs(x.sensors.delay) < bound) {
      add("delay", e, x.sensors.delay, 1e-3, -bound, bound, true);
    }
    if (x.fit_channel[1] && x.start != StartState::kEstimate && !windows) {
      add("angle_offset", e, x.sensors.angle_offset, 0.01, -inf, inf, true);
    }
  }
  return out;
}

}  // namespace internal
}  // namespace stickslip::identify
