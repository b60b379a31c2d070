// Stages 1-4 of Fit(): experiments, fitted coordinates, horizons, starts.
#include <algorithm>
#include <cmath>
#include <limits>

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

// One experiment; channels of it appended to *channels.
bool PrepareExperiment(const Experiment& x, int e, const FitOptions& options,
                       ExperimentData* d, std::vector<ChannelFit>* channels,
                       std::string* error) {
  if (!x.trace.IsValid(error)) return false;
  d->scenario = x.scenario;
  d->trace = &x.trace;
  if (x.use_recorded_voltage) {
    if (!x.trace.has_voltage()) {
      *error = "use_recorded_voltage, but the trace has no voltage channel";
      return false;
    }
    if (x.trace.size() < 2) {
      *error = "a recorded voltage needs >= 2 samples";
      return false;
    }
    d->scenario.voltage = VoltageProfile::PiecewiseLinear(x.trace.t, x.trace.voltage);
  }
  d->scenario.t_a = std::max(x.trace.t.back(), 1e-9);
  if (!d->scenario.IsValid(error)) return false;
  d->fit_channel[0] = x.use_current && x.trace.has_current();
  d->fit_channel[1] = x.use_angle && x.trace.has_angle();
  if (!d->fit_channel[0] && !d->fit_channel[1]) {
    *error = "no channel to fit (current and angle absent or switched off)";
    return false;
  }
  const double given[2] = {x.sigma_current, x.sigma_angle};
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
    ch.samples = static_cast<long>(x.trace.size());
    d->sigma[c] = ChannelSigma(c == 0 ? x.trace.current : x.trace.angle, given[c], options);
    ch.sigma_estimated = !(given[c] > 0.0);
    ch.sigma = d->sigma[c];
    channels->push_back(ch);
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
         "fittable: " + names + ")";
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
  s->scale = s->initial != 0.0 ? std::fabs(s->initial) : 1.0;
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
  for (const FitParameter& fp : options.parameters) {
    const bool model = FindParameterInfo(fp.name) != nullptr;  // shared by the experiments
    const int copies = model ? 1 : ne;
    for (int c = 0; c < copies; ++c) {
      Slot s;
      s.scenario_name = fp.name;
      s.experiment = model ? -1 : c;
      s.name = model || ne == 1 ? fp.name : fp.name + "[" + std::to_string(c) + "]";
      const Scenario& sc = data[static_cast<size_t>(model ? 0 : c)].scenario;
      double value = 0.0;
      if (!sc.Get(fp.name, &value)) {
        *error = NotAScalar(fp.name, sc);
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
