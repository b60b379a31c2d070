// Stages 1-4 of Fit(): experiments, fitted coordinates, horizons, starts.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "fit_stages.h"
#include "stickslip/estimation/start_design.h"
#include "stickslip/format.h"

namespace stickslip::identify::internal {

namespace {

const double kInf = std::numeric_limits<double>::infinity();

// The noise level of one channel: given (> 0), or a first estimate from the
// data floored at sigma_floor_fraction of the channel's range.
double ChannelSigma(const std::vector<double>& y, double given, const FitOptions& options) {
  if (given > 0.0) return given;
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  const double range = std::max(*hi - *lo, std::fabs(*hi));
  double sigma = std::max(EstimateNoiseSigma(y), options.sigma_floor_fraction * range);
  if (!(sigma > 0.0)) sigma = 1e-300 + 1e-12 * std::max(range, 1.0);
  return sigma;
}

// The trace with times relative to the origin, and the origin.
bool ShiftedTrace(const Experiment& x, ExperimentData* d, std::string* error) {
  const double origin = std::isnan(x.time_origin) ? x.trace.t.front() : x.time_origin;
  if (!std::isfinite(origin) || origin > x.trace.t.front()) {
    *error = "time_origin = " + FormatNumber(x.time_origin) +
             ": must be finite and not after the first sample (" +
             FormatNumber(x.trace.t.front()) + " s)";
    return false;
  }
  auto shifted = std::make_shared<Trace>(x.trace);
  for (double& t : shifted->t) t -= origin;
  d->origin = origin;
  d->trace = std::move(shifted);
  return true;
}

// The voltage that drives the simulation: the scenario's, or the recorded
// column (raw or smoothed, VoltageInput).
bool ChooseVoltage(const Experiment& x, ExperimentData* d, std::string* error) {
  if (!x.use_recorded_voltage) return true;
  const Trace& tr = *d->trace;
  if (!tr.has_voltage()) {
    *error = "use_recorded_voltage, but the trace has no voltage channel";
    return false;
  }
  if (tr.size() < 2) {
    *error = "a recorded voltage needs >= 2 samples";
    return false;
  }
  d->scenario.voltage = VoltageProfile::PiecewiseLinear(tr.t, tr.voltage);
  return RecordedVoltageProfile(x, tr, &d->scenario.voltage, &d->voltage_fit, error);
}

// Fitted channels, their noise levels and weights; channels appended.
bool ChooseChannels(const Experiment& x, int e, const FitOptions& options, ExperimentData* d,
                    std::vector<ChannelFit>* channels, std::string* error) {
  const Trace& tr = *d->trace;
  d->fit_channel[0] = x.use_current && tr.has_current();
  d->fit_channel[1] = x.use_angle && tr.has_angle();
  if (!d->fit_channel[0] && !d->fit_channel[1]) {
    *error = "no channel to fit (current and angle absent or switched off)";
    return false;
  }
  const double given[2] = {x.sigma_current, x.sigma_angle};
  const double q = x.sensors.quantum();
  for (int c = 0; c < 2; ++c) {
    if (!(given[c] >= 0.0) || !std::isfinite(given[c])) {
      *error = std::string(c == 0 ? "sigma_current = " : "sigma_angle = ") +
               FormatNumber(given[c]) + ": must be >= 0 (0 = estimate)";
      return false;
    }
    if (!d->fit_channel[c]) continue;
    ChannelFit ch;
    ch.experiment = e;
    ch.channel = c == 0 ? Channel::kCurrent : Channel::kAngle;
    ch.samples = static_cast<long>(tr.size());
    if (c == 1 && q > 0.0) {
      // An encoder: its quantisation error, uniform over a count (variance
      // q^2/12), on top of any Gaussian noise before it; stated, not
      // estimated. Runs of identical readings weigh as one observation.
      d->sigma[c] = std::sqrt(given[c] * given[c] + q * q / 12.0);
      ch.sigma_estimated = false;
      d->weight[c] = EncoderRunWeights(tr.angle);
    } else {
      d->sigma[c] = ChannelSigma(c == 0 ? tr.current : tr.angle, given[c], options);
      ch.sigma_estimated = !(given[c] > 0.0);
    }
    ch.sigma = d->sigma[c];
    channels->push_back(ch);
  }
  if (d->voltage_fit.smoothed) {
    // Errors in variables: the smoothed profile's coefficients are fitted
    // with the model (WithNuisance), against the column and the response.
    d->fit_channel[2] = true;
    d->sigma[2] = d->voltage_fit.sigma;
    ChannelFit ch;
    ch.experiment = e;
    ch.channel = Channel::kVoltage;
    ch.samples = static_cast<long>(tr.size());
    ch.sigma = d->sigma[2];
    ch.sigma_estimated = true;
    channels->push_back(ch);
  }
  return true;
}

// One experiment; channels of it appended to *channels.
bool PrepareExperiment(const Experiment& x, int e, const FitOptions& options,
                       ExperimentData* d, std::vector<ChannelFit>* channels,
                       std::string* error) {
  if (!x.trace.IsValid(error)) return false;
  const double duration = x.trace.t.back() - x.trace.t.front();
  if (!x.sensors.IsValid(x.trace.size() > 1 ? duration : 1e300, error)) return false;
  d->scenario = x.scenario;
  d->sensors = x.sensors;
  if (!ShiftedTrace(x, d, error) || !ChooseVoltage(x, d, error)) return false;
  d->scenario.t_a = std::max(d->trace->t.back(), 1e-9);
  if (!d->scenario.IsValid(error)) return false;
  if (!ChooseChannels(x, e, options, d, channels, error)) return false;
  // The start: as stated, or estimated from the first samples.
  d->guess = GuessStart(*d->trace, d->scenario, d->sensors, x.sensors.quantum() > 0.0
                                                                 ? x.sigma_angle
                                                                 : d->sigma[1]);
  d->start = x.start;
  if (d->start == StartState::kAuto) {
    d->start = d->guess.moving || d->guess.displaced ? StartState::kEstimate
                                                      : StartState::kGiven;
  }
  d->estimate_omega0 = d->start == StartState::kEstimate &&
                       (x.start == StartState::kEstimate || d->guess.moving);
  if (d->start == StartState::kEstimate) {
    if (!d->estimate_omega0) d->guess.omega0 = x.scenario.initial.omega0;
    d->scenario.initial.alpha0 = d->guess.alpha0;
    d->scenario.initial.omega0 = d->guess.omega0;
    d->scenario.initial.c0 = d->guess.c0;
  }
  return true;
}

// The message for a name that is not a scalar of the scenario.
std::string NotAScalar(const std::string& name, const Scenario& sc) {
  std::string names;
  for (const std::string& nm : sc.ScalarNames()) {
    if (nm != "t_a") names += (names.empty() ? "" : ", ") + nm;
  }
  return "parameters: " + name + " is not a scalar of this scenario (" +
         (sc.voltage.kind == VoltageKind::kPiecewiseLinear
              ? "a piecewise-linear voltage has no scalars; "
              : "") +
         "fittable: " + names + ", and the sensors' current_offset, current_gain, "
         "angle_offset, delay)";
}

// Space, bounds and scale of one slot whose name, experiment and initial
// value are set.
bool ChooseSpace(const FitParameter& fp, Slot* s, std::string* error) {
  s->lower = fp.lower;
  s->upper = fp.upper;
  const ParameterInfo* entry = FindParameterInfo(fp.name);  // mu_2 of a field: mu's row
  if (entry != nullptr) s->lower = std::max(s->lower, entry->lower);
  // Auto: log space for the parameters that cannot be zero (l, r, k_e,
  // j_m, stribeck_exponent); linear (scaled) space for those whose zero is
  // physical (b_m, mu, m, d, g, mu_static, c_v, v_stribeck, a field's
  // mu_K): in log space b_m -> 0 is a spurious
  // stationary point at ln b_m = -inf, where the gradient b_m dC/db_m
  // vanishes and a fit that wanders there never returns.
  s->log_space = fp.space == Space::kLog ||
                 (fp.space == Space::kAuto && entry != nullptr && entry->strictly_positive);
  if (s->log_space && !(s->initial > 0.0)) {
    if (fp.space == Space::kLog) {
      *error = s->name + ": initial = " + FormatNumber(s->initial) +
               ": log space needs a positive initial value";
      return false;
    }
    s->log_space = false;
  }
  if (s->log_space && s->upper <= 0.0) {
    *error = s->name + ": upper = " + FormatNumber(s->upper) + ": log space needs upper > 0";
    return false;
  }
  if (!(s->initial >= s->lower && s->initial <= s->upper) ||
      (s->log_space && !(s->initial > 0.0))) {
    *error = s->name + ": initial = " + FormatNumber(s->initial) + " is outside its bounds [" +
             FormatNumber(s->lower) + ", " + FormatNumber(s->upper) + "]";
    return false;
  }
  s->unit_scale = std::isfinite(fp.scale) && fp.scale > 0.0;
  s->scale = s->unit_scale ? fp.scale
             : s->initial != 0.0                        ? std::fabs(s->initial)
                                                        : 1.0;
  s->z_lower = s->log_space ? (s->lower > 0.0 ? std::log(s->lower) : -kInf)
                            : s->lower / s->scale;
  s->z_upper = s->log_space ? std::log(s->upper) : s->upper / s->scale;
  return true;
}

}  // namespace

bool PrepareExperiments(const std::vector<Experiment>& experiments, const FitOptions& options,
                        std::vector<ExperimentData>* data, std::vector<ChannelFit>* channels,
                        std::string* error) {
  const int ne = static_cast<int>(experiments.size());
  data->assign(static_cast<size_t>(ne), ExperimentData{});
  for (int e = 0; e < ne; ++e) {
    std::string why;
    if (!PrepareExperiment(experiments[static_cast<size_t>(e)], e, options,
                           &(*data)[static_cast<size_t>(e)], channels, &why)) {
      *error = (ne > 1 ? "experiment " + std::to_string(e) + ": " : "") + why;
      return false;
    }
  }
  return true;
}

bool ResolveSlots(const FitOptions& options, const std::vector<ExperimentData>& data,
                  std::vector<Slot>* slots, std::string* error) {
  const int ne = static_cast<int>(data.size());
  const std::vector<std::string>& sensor_names = SensorParameterNames();
  for (const FitParameter& fp : options.parameters) {
    const bool model = FindParameterInfo(fp.name) != nullptr;  // also a field's mu_K
    const bool sensor =
        std::find(sensor_names.begin(), sensor_names.end(), fp.name) != sensor_names.end();
    if (fp.experiment >= ne || (model && fp.experiment >= 0)) {
      *error = "parameters: " + fp.name + " of experiment " + std::to_string(fp.experiment) +
               ": " + (model ? "a model parameter is shared by all experiments"
                             : "no such experiment");
      return false;
    }
    for (int c = 0; c < (model ? 1 : ne); ++c) {
      if (!model && fp.experiment >= 0 && c != fp.experiment) continue;
      Slot s;
      s.scenario_name = fp.name;
      s.experiment = model ? -1 : c;
      s.sensor = sensor;
      s.name = model || ne == 1 ? fp.name : fp.name + "[" + std::to_string(c) + "]";
      const ExperimentData& x = data[static_cast<size_t>(model ? 0 : c)];
      double value = 0.0;
      if (sensor ? !x.sensors.Get(fp.name, &value) : !x.scenario.Get(fp.name, &value)) {
        *error = NotAScalar(fp.name, x.scenario);
        return false;
      }
      s.initial = std::isnan(fp.initial) ? value : fp.initial;
      if (!ChooseSpace(fp, &s, error)) return false;
      slots->push_back(s);
    }
  }
  return true;
}

std::vector<double> PlanHorizons(TraceProblem* problem, const FitOptions& options) {
  const double total = problem->horizon();
  const int p = problem->num_parameters();
  std::vector<double> h;
  if (options.horizon_start > 0.0 && options.horizon_start < total) {
    for (double x = options.horizon_start; x < total; x *= options.horizon_growth) {
      h.push_back(x);
    }
    if (!h.empty() && total < 1.5 * h.back()) h.pop_back();
  }
  h.push_back(total);
  // A stage must have more residuals than parameters; drop the ones that don't.
  while (h.size() > 1) {
    problem->SetHorizon(h.front());
    if (problem->num_residuals() > p) break;
    h.erase(h.begin());
  }
  return h;
}

std::vector<std::vector<double>> StartPoints(const std::vector<Slot>& slots,
                                             const FitOptions& options) {
  const int p = static_cast<int>(slots.size());
  std::vector<std::vector<double>> z_starts;
  std::vector<double> z0(static_cast<size_t>(p));
  for (size_t k = 0; k < slots.size(); ++k) z0[k] = slots[k].ToInternal(slots[k].initial);
  const int designed = options.starts - (options.include_initial_guess ? 1 : 0);
  if (options.include_initial_guess) z_starts.push_back(z0);
  if (designed <= 0) return z_starts;
  for (const std::vector<double>& u :
       estimation::StartDesignPoints(options.start_design, designed, p, options.seed)) {
    std::vector<double> z(static_cast<size_t>(p));
    for (size_t k = 0; k < slots.size(); ++k) {
      const Slot& s = slots[k];
      // z is ln(x) or x / |initial|: a factor 4 either way, or +- |initial|.
      const double half = s.log_space ? std::log(4.0) : 1.0;
      const double lo = std::isfinite(s.z_lower) ? s.z_lower : z0[k] - half;
      const double hi = std::isfinite(s.z_upper) ? s.z_upper : z0[k] + half;
      z[k] = lo + u[k] * (hi - lo);
    }
    z_starts.push_back(z);
  }
  return z_starts;
}

}  // namespace stickslip::identify::internal
