#include "stickslip/identify/fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <set>
#include <sstream>

#include "stickslip/format.h"

#include <ceres/ceres.h>

#include "start_design.h"
#include "trace_problem.h"
#include "uncertainty.h"

namespace stickslip::identify {

namespace {

using internal::ExperimentData;
using internal::Slot;
using internal::TraceCostFunction;
using internal::TraceProblem;

const double kInf = std::numeric_limits<double>::infinity();


bool IsModelParameter(const std::string& name) {
  for (const ParameterInfo& info : ModelParameterTable()) {
    if (name == info.name) return true;
  }
  return false;
}

const ParameterInfo* TableEntry(const std::string& name) {
  for (const ParameterInfo& info : ModelParameterTable()) {
    if (name == info.name) return &info;
  }
  return nullptr;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Horizons of the growing-horizon stages.
std::vector<double> Horizons(double start, double growth, double total) {
  std::vector<double> h;
  if (start > 0.0 && start < total) {
    for (double x = start; x < total; x *= growth) h.push_back(x);
    if (!h.empty() && total < 1.5 * h.back()) h.pop_back();
  }
  h.push_back(total);
  return h;
}

struct StageResult {
  bool ok{false};
  std::string message;
  double cost{0.0};
  int iterations{0};
  std::string termination;
};

StageResult SolveStage(TraceProblem* problem, std::vector<double>* z,
                       const FitOptions& options, bool final_stage, bool all_bounds) {
  StageResult out;
  ceres::Problem::Options problem_options;
  ceres::Problem cp(problem_options);
  const int p = problem->num_parameters();
  cp.AddResidualBlock(new TraceCostFunction(problem, options.loss, options.loss_scale),
                      nullptr, z->data());
  // Box bounds through Ceres (projected steps). With bounds, Ceres' trust
  // region tries each step by a projected line search that evaluates the
  // gradient, i.e. the whole finite-difference Jacobian (2P + 1 runs), at
  // every trial point; without, a trial costs one run. The first stage is
  // short and needs the projection (from guesses a factor 2 off, b_m is
  // pushed against 0 there). Later stages start from the previous stage's
  // estimate, so there only bounds within 0.25 of z (25% of the initial
  // value, or a factor 1.28 in log space) are given to Ceres; a trial
  // beyond any other bound is rejected by TraceCostFunction without a
  // simulation. (Measured on the 10 s benchmark: the last stage went from
  // 142 to 46 runs.)
  for (int k = 0; k < p; ++k) {
    const Slot& s = problem->slots()[static_cast<size_t>(k)];
    const double zk = (*z)[static_cast<size_t>(k)];
    const double near = 0.25;
    if (std::isfinite(s.z_lower) && (all_bounds || zk - s.z_lower < near)) {
      cp.SetParameterLowerBound(z->data(), k, s.z_lower);
    }
    if (std::isfinite(s.z_upper) && (all_bounds || s.z_upper - zk < near)) {
      cp.SetParameterUpperBound(z->data(), k, s.z_upper);
    }
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.num_threads = 1;  // the parallelism is inside the cost function
  // The trust region lives in z itself, not in Jacobi-scaled coordinates:
  // z is already of order 1 for every parameter (ln x, or x / |initial|),
  // and a radius in z limits each step to a relative change of the
  // parameters. Jacobi scaling would instead let a weakly determined
  // parameter (b_m over a short horizon, whose column is small) take huge
  // steps along the valley of the cost.
  so.jacobi_scaling = false;
  so.max_num_iterations = options.max_iterations;
  // Earlier stages only have to land in the basin of the next one.
  so.function_tolerance = final_stage ? options.function_tolerance : 1e-5;
  so.gradient_tolerance = final_stage ? options.gradient_tolerance : 1e-10;
  so.parameter_tolerance = final_stage ? options.parameter_tolerance : 1e-7;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = std::getenv("STICKSLIP_FIT_PROGRESS") != nullptr;
  if (so.minimizer_progress_to_stdout) so.logging_type = ceres::PER_MINIMIZER_ITERATION;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &cp, &summary);
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.cost = summary.final_cost;
  out.termination = summary.message;
  out.ok = summary.IsSolutionUsable();
  if (!out.ok) {
    out.message = summary.message;
    if (!problem->last_error().empty()) out.message += " (" + problem->last_error() + ")";
  }
  return out;
}

}  // namespace

const char* DerivativeName(Derivative d) {
  switch (d) {
    case Derivative::kForward: return "forward";
    case Derivative::kCentral: return "central";
    case Derivative::kRidders: return "ridders";
  }
  return "?";
}
const char* LossName(Loss l) {
  switch (l) {
    case Loss::kNone: return "none";
    case Loss::kHuber: return "huber";
    case Loss::kCauchy: return "cauchy";
  }
  return "?";
}
const char* StartDesignName(StartDesign s) {
  return s == StartDesign::kHalton ? "halton" : "lhs";
}

std::vector<FitParameter> DefaultFitParameters() {
  std::vector<FitParameter> p(3);
  p[0].name = "mu";
  p[1].name = "b_m";
  p[2].name = "k_e";
  return p;
}

bool FitOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  os.precision(17);
  std::set<std::string> seen;
  for (const FitParameter& p : parameters) {
    if (p.name.empty()) {
      os << "parameters: a fitted parameter has no name";
    } else if (!seen.insert(p.name).second) {
      os << "parameters: " << p.name << " is listed twice";
    } else if (p.name == "t_a") {
      os << "parameters: t_a cannot be fitted (the horizon is the trace's)";
    } else if (std::isnan(p.lower) || std::isnan(p.upper) || !(p.lower < p.upper)) {
      os << p.name << ": bounds [" << p.lower << ", " << p.upper
         << "] must satisfy lower < upper";
    } else if (std::isinf(p.initial)) {
      os << p.name << ": initial = " << p.initial << ": must be finite";
    }
    if (!os.str().empty()) break;
  }
  if (!os.str().empty()) {
  } else if (!simulator.IsValid(error)) {
    return false;
  } else if (!(relative_step > 0.0 && relative_step < 0.1)) {
    os << "relative_step = " << relative_step << ": must be in (0, 0.1)";
  } else if (!(step_target >= 0.0 && step_target < 0.1)) {
    os << "step_target = " << step_target << ": must be in [0, 0.1) (0 = fixed relative_step)";
  } else if (!(ridders_initial_step > 0.0 && ridders_initial_step < 1.0)) {
    os << "ridders_initial_step = " << ridders_initial_step << ": must be in (0, 1)";
  } else if (ridders_levels < 1 || ridders_levels > 10) {
    os << "ridders_levels = " << ridders_levels << ": must be in 1..10";
  } else if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) {
    os << "loss_scale = " << loss_scale << ": must be > 0";
  } else if (!(horizon_start >= 0.0) || !std::isfinite(horizon_start)) {
    os << "horizon_start = " << horizon_start << ": must be >= 0 [s] (0 = whole trace)";
  } else if (!(horizon_growth > 1.0) || !std::isfinite(horizon_growth)) {
    os << "horizon_growth = " << horizon_growth << ": must be > 1";
  } else if (!(sigma_floor_fraction >= 0.0)) {
    os << "sigma_floor_fraction = " << sigma_floor_fraction << ": must be >= 0";
  } else if (starts < 1 || starts > 10000) {
    os << "starts = " << starts << ": must be in 1..10000";
  } else if (max_iterations < 1) {
    os << "max_iterations = " << max_iterations << ": must be >= 1";
  } else if (!(function_tolerance > 0.0) || !(gradient_tolerance > 0.0) ||
             !(parameter_tolerance > 0.0)) {
    os << "function_tolerance, gradient_tolerance, parameter_tolerance must be > 0";
  } else if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    os << "rank_tolerance = " << rank_tolerance << ": must be in (0, 1)";
  } else if (!(stage_consistency > 0.0)) {
    os << "stage_consistency = " << stage_consistency << ": must be > 0";
  } else if (!(poor_relative_se > 0.0)) {
    os << "poor_relative_se = " << poor_relative_se << ": must be > 0";
  } else if (threads < 0) {
    os << "threads = " << threads << ": must be >= 0 (0 = all)";
  } else {
    return true;
  }
  if (error) *error = os.str();
  return false;
}

bool SimulateExperiment(const Experiment& experiment, const SimulatorOptions& options,
                        Trace* fitted, std::string* error) {
  Scenario s = experiment.scenario;
  const Trace& tr = experiment.trace;
  if (tr.t.empty()) {
    *error = "empty trace";
    return false;
  }
  if (experiment.use_recorded_voltage) {
    s.voltage = VoltageProfile::PiecewiseLinear(tr.t, tr.voltage);
  }
  s.t_a = std::max(tr.t.back(), 1e-9);
  RecordOptions record = RecordOptions::None();
  record.sample_times = tr.t;
  const SimulationResult result = Simulate(s, options, record);
  if (!result.ok || result.trajectory.size() != tr.t.size()) {
    *error = "simulation failed: " + result.message;
    return false;
  }
  *fitted = Trace{};
  for (const Sample& x : result.trajectory) {
    fitted->t.push_back(x.t);
    fitted->current.push_back(x.c);
    fitted->angle.push_back(x.alpha);
    fitted->voltage.push_back(x.v);
  }
  return true;
}

FitReport Fit(const std::vector<Experiment>& experiments, const FitOptions& options_in) {
  const auto start_time = std::chrono::steady_clock::now();
  FitReport report;
  std::string error;
  auto fail = [&](const std::string& message) {
    report.ok = false;
    report.message = message;
    report.wall_seconds = SecondsSince(start_time);
    return report;
  };
  FitOptions options = options_in;
  if (options.parameters.empty()) options.parameters = DefaultFitParameters();
  if (!options.IsValid(&error)) return fail("invalid fit options: " + error);
  if (experiments.empty()) return fail("no experiments to fit");
  const int ne = static_cast<int>(experiments.size());

  // ---- Experiments -----------------------------------------------------
  std::vector<ExperimentData> data(static_cast<size_t>(ne));
  for (int e = 0; e < ne; ++e) {
    const Experiment& x = experiments[static_cast<size_t>(e)];
    const std::string label = ne > 1 ? "experiment " + std::to_string(e) + ": " : "";
    if (!x.trace.IsValid(&error)) return fail(label + error);
    ExperimentData& d = data[static_cast<size_t>(e)];
    d.scenario = x.scenario;
    d.trace = &x.trace;
    if (x.use_recorded_voltage) {
      if (!x.trace.has_voltage()) {
        return fail(label + "use_recorded_voltage, but the trace has no voltage channel");
      }
      if (x.trace.size() < 2) return fail(label + "a recorded voltage needs >= 2 samples");
      d.scenario.voltage = VoltageProfile::PiecewiseLinear(x.trace.t, x.trace.voltage);
    }
    d.scenario.t_a = std::max(x.trace.t.back(), 1e-9);
    if (!d.scenario.IsValid(&error)) return fail(label + error);
    d.fit_channel[0] = x.use_current && x.trace.has_current();
    d.fit_channel[1] = x.use_angle && x.trace.has_angle();
    if (!d.fit_channel[0] && !d.fit_channel[1]) {
      return fail(label + "no channel to fit (current and angle absent or switched off)");
    }
    const double given[2] = {x.sigma_current, x.sigma_angle};
    for (int c = 0; c < 2; ++c) {
      if (!(given[c] >= 0.0) || !std::isfinite(given[c])) {
        return fail(label + (c == 0 ? "sigma_current = " : "sigma_angle = ") +
                    FormatNumber(given[c]) + ": must be >= 0 (0 = estimate)");
      }
      if (!d.fit_channel[c]) continue;
      ChannelFit ch;
      ch.experiment = e;
      ch.channel = c == 0 ? Channel::kCurrent : Channel::kAngle;
      ch.samples = static_cast<long>(x.trace.size());
      if (given[c] > 0.0) {
        d.sigma[c] = given[c];
      } else {
        const std::vector<double>& y = c == 0 ? x.trace.current : x.trace.angle;
        const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
        const double range = std::max(*hi - *lo, std::fabs(*hi));
        d.sigma[c] = std::max(EstimateNoiseSigma(y), options.sigma_floor_fraction * range);
        if (!(d.sigma[c] > 0.0)) d.sigma[c] = 1e-300 + 1e-12 * std::max(range, 1.0);
        ch.sigma_estimated = true;
      }
      ch.sigma = d.sigma[c];
      report.channels.push_back(ch);
    }
  }

  // ---- Fitted coordinates ---------------------------------------------
  std::vector<Slot> slots;
  for (const FitParameter& fp : options.parameters) {
    const bool model = IsModelParameter(fp.name);
    const int copies = model ? 1 : ne;
    for (int c = 0; c < copies; ++c) {
      Slot s;
      s.scenario_name = fp.name;
      s.experiment = model ? -1 : c;
      s.name = model || ne == 1 ? fp.name : fp.name + "[" + std::to_string(c) + "]";
      const Scenario& sc = data[static_cast<size_t>(model ? 0 : c)].scenario;
      double value = 0.0;
      if (!sc.Get(fp.name, &value)) {
        std::string names;
        for (const std::string& nm : sc.ScalarNames()) {
          if (nm != "t_a") names += (names.empty() ? "" : ", ") + nm;
        }
        return fail("parameters: " + fp.name + " is not a scalar of this scenario (" +
                    (data[static_cast<size_t>(model ? 0 : c)].scenario.voltage.kind ==
                             VoltageKind::kPiecewiseLinear
                         ? "a piecewise-linear voltage has no scalars; "
                         : "") +
                    "fittable: " + names + ")");
      }
      s.initial = std::isnan(fp.initial) ? value : fp.initial;
      s.lower = fp.lower;
      s.upper = fp.upper;
      if (const ParameterInfo* info = TableEntry(fp.name)) {
        s.lower = std::max(s.lower, info->lower);
      }
      // Auto: log space for the parameters that cannot be zero (l, r, k_e,
      // j_m); linear (scaled) space for those whose zero is physical (b_m,
      // mu, m, d, g, mu_static): in log space b_m -> 0 is a spurious
      // stationary point at ln b_m = -inf, where the gradient b_m dC/db_m
      // vanishes and a fit that wanders there never returns.
      const ParameterInfo* entry = TableEntry(fp.name);
      s.log_space = fp.space == Space::kLog ||
                    (fp.space == Space::kAuto && entry != nullptr && entry->strictly_positive);
      if (s.log_space && !(s.initial > 0.0)) {
        if (fp.space == Space::kLog) {
          return fail(s.name + ": initial = " + FormatNumber(s.initial) +
                      ": log space needs a positive initial value");
        }
        s.log_space = false;
      }
      if (s.log_space && s.upper <= 0.0) {
        return fail(s.name + ": upper = " + FormatNumber(s.upper) + ": log space needs upper > 0");
      }
      if (!(s.initial >= s.lower && s.initial <= s.upper) ||
          (s.log_space && !(s.initial > 0.0))) {
        return fail(s.name + ": initial = " + FormatNumber(s.initial) + " is outside its bounds [" +
                    FormatNumber(s.lower) + ", " + FormatNumber(s.upper) + "]");
      }
      s.scale = s.initial != 0.0 ? std::fabs(s.initial) : 1.0;
      s.z_lower = s.log_space ? (s.lower > 0.0 ? std::log(s.lower) : -kInf) : s.lower / s.scale;
      s.z_upper = s.log_space ? std::log(s.upper) : s.upper / s.scale;
      slots.push_back(s);
    }
  }
  const int p = static_cast<int>(slots.size());

  TraceProblem problem(std::move(data), slots, options);
  const double total = problem.horizon();
  if (problem.num_residuals() <= p) {
    return fail("fewer samples than parameters: " + std::to_string(problem.num_residuals()) +
                " residuals for " + std::to_string(p) +
                " fitted parameters (need more than " + std::to_string(p) + ")");
  }
  report.residuals = problem.num_residuals();
  report.horizons = Horizons(options.horizon_start, options.horizon_growth, total);
  // A stage must have more residuals than parameters; drop the ones that don't.
  while (report.horizons.size() > 1) {
    problem.SetHorizon(report.horizons.front());
    if (problem.num_residuals() > p) break;
    report.horizons.erase(report.horizons.begin());
  }

  // ---- Starts ---------------------------------------------------------
  std::vector<std::vector<double>> z_starts;
  std::vector<double> z0(static_cast<size_t>(p));
  for (int k = 0; k < p; ++k) z0[static_cast<size_t>(k)] = slots[static_cast<size_t>(k)].ToInternal(slots[static_cast<size_t>(k)].initial);
  const int designed = options.starts - (options.include_initial_guess ? 1 : 0);
  if (options.include_initial_guess) z_starts.push_back(z0);
  if (designed > 0) {
    const auto points = internal::StartDesignPoints(options.start_design, designed, p, options.seed);
    for (const auto& u : points) {
      std::vector<double> z(static_cast<size_t>(p));
      for (int k = 0; k < p; ++k) {
        const Slot& s = slots[static_cast<size_t>(k)];
        const double zk = z0[static_cast<size_t>(k)];
        // z is ln(x) or x / |initial|: a factor 4 either way, or +- |initial|.
        const double half = s.log_space ? std::log(4.0) : 1.0;
        const double lo = std::isfinite(s.z_lower) ? s.z_lower : zk - half;
        const double hi = std::isfinite(s.z_upper) ? s.z_upper : zk + half;
        z[static_cast<size_t>(k)] = lo + u[static_cast<size_t>(k)] * (hi - lo);
      }
      z_starts.push_back(z);
    }
  }

  std::vector<std::vector<double>> z_final(z_starts.size());
  double best_cost = kInf;
  for (size_t i = 0; i < z_starts.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const long sims0 = problem.simulations();
    StartReport sr;
    sr.index = static_cast<int>(i);
    sr.from_initial_guess = options.include_initial_guess && i == 0;
    for (int k = 0; k < p; ++k) sr.initial.push_back(slots[static_cast<size_t>(k)].ToPhysical(z_starts[i][static_cast<size_t>(k)]));
    std::vector<double> z = z_starts[i];
    sr.ok = true;
    for (size_t st = 0; st < report.horizons.size(); ++st) {
      problem.SetHorizon(report.horizons[st]);
      const auto stage_start = std::chrono::steady_clock::now();
      const long stage_sims = problem.simulations();
      const StageResult r =
          SolveStage(&problem, &z, options, st + 1 == report.horizons.size(), st == 0);
      StageReport stage;
      stage.horizon = report.horizons[st];
      stage.iterations = r.iterations;
      stage.simulations = problem.simulations() - stage_sims;
      stage.cost = r.cost;
      stage.wall_seconds = SecondsSince(stage_start);
      sr.stages.push_back(stage);
      sr.iterations += std::max(r.iterations, 0);
      if (!r.ok) {
        sr.ok = false;
        std::ostringstream where;
        where << "stage " << st + 1 << " (horizon " << report.horizons[st] << " s) failed: ";
        sr.message = where.str() + r.message;
        break;
      }
      sr.cost = r.cost;
      sr.message = r.termination;
    }
    for (int k = 0; k < p; ++k) sr.estimate.push_back(slots[static_cast<size_t>(k)].ToPhysical(z[static_cast<size_t>(k)]));
    sr.simulations = problem.simulations() - sims0;
    sr.wall_seconds = SecondsSince(t0);
    z_final[i] = z;
    if (sr.ok && sr.cost < best_cost) {
      best_cost = sr.cost;
      report.best_start = static_cast<int>(i);
      report.termination = sr.message;
    }
    report.starts.push_back(sr);
  }
  if (report.best_start < 0) {
    report.simulations = problem.simulations();
    return fail("every start failed; first: " + report.starts.front().message);
  }
  std::vector<double> z = z_final[static_cast<size_t>(report.best_start)];
  report.iterations = report.starts[static_cast<size_t>(report.best_start)].iterations;
  problem.SetHorizon(total);

  // ---- Estimated noise levels: re-weight and solve once more ----------
  std::vector<double> r(static_cast<size_t>(problem.num_residuals()));
  const bool any_estimated = std::any_of(report.channels.begin(), report.channels.end(),
                                         [](const ChannelFit& c) { return c.sigma_estimated; });
  auto channel_rms = [&](const std::vector<double>& res, int e, int c) {
    // Unweighted RMS of one channel's residuals.
    const ExperimentData& x = problem.experiments()[static_cast<size_t>(e)];
    const int n = problem.samples(e);
    const int first = problem.offset(e) + (c == 1 && x.fit_channel[0] ? n : 0);
    double ss = 0.0;
    for (int i = 0; i < n; ++i) ss += res[static_cast<size_t>(first + i)] * res[static_cast<size_t>(first + i)];
    return std::sqrt(ss / std::max(n, 1)) * x.sigma[c];
  };
  if (!problem.Residuals(z.data(), r.data(), &error)) return fail(error);
  if (any_estimated) {
    const double dof = static_cast<double>(problem.num_residuals() - p) / problem.num_residuals();
    // Only the relative weights of the channels move the estimate (a common
    // factor does not); re-solve only if they changed by more than 1.5x.
    double lowest = kInf, highest = 0.0;
    for (ChannelFit& ch : report.channels) {
      const int c = ch.channel == Channel::kCurrent ? 0 : 1;
      double sigma = ch.sigma;
      if (ch.sigma_estimated) {
        sigma = channel_rms(r, ch.experiment, c) / std::sqrt(dof);
        if (!(sigma > 0.0)) sigma = ch.sigma;
      }
      lowest = std::min(lowest, sigma / ch.sigma);
      highest = std::max(highest, sigma / ch.sigma);
      problem.set_sigma(ch.experiment, c, sigma);
      ch.sigma = sigma;
    }
    StageResult rs;
    rs.ok = true;
    rs.termination = report.termination;
    if (highest > 1.5 * lowest) rs = SolveStage(&problem, &z, options, true, false);
    report.iterations += std::max(rs.iterations, 0);
    if (!rs.ok) return fail("re-weighted fit failed: " + rs.message);
    report.termination = rs.termination;
  }

  // ---- Uncertainty at the estimate ------------------------------------
  std::vector<double> jac(static_cast<size_t>(problem.num_residuals()) * p);
  if (!problem.ResidualsAndJacobian(z.data(), r.data(), jac.data(), &error)) {
    return fail("Jacobian at the estimate failed: " + error);
  }
  double ss = 0.0;
  for (double x : r) ss += x * x;
  report.cost = 0.5 * ss;  // without the robust loss
  internal::ComputeUncertainty(slots, z, r, jac, options, &report);
  // Consistency with a shorter horizon. Where the flow is regular, the
  // information grows about linearly with the trace, so the SE from the
  // samples t <= H_{n-1} exceeds the final SE by about sqrt(N / N_{n-1}).
  // Where it is chaotic over the trace, the sensitivity and hence the
  // information grow exponentially: the cost has many narrow minima of equal
  // depth (each as good a fit), and the SE at any one of them describes that
  // well, not the uncertainty (measured: mu = 1, 10 s trace, SE 9e-9 while the
  // estimate is 7e-5 off). The shorter-horizon SEs come from the rows of the
  // same Jacobian, so this costs no simulation. Only checked when the
  // residuals are noise (residual variance > 0.1), not integration error.
  double worst_growth = 0.0, worst_horizon = 0.0;
  std::string poor_names;
  for (size_t hi = 0; hi + 1 < report.horizons.size() && report.residual_variance > 0.1; ++hi) {
    const double h_prev = report.horizons[hi];
    std::vector<int> rows;
    for (int e = 0; e < ne; ++e) {
      const ExperimentData& x = problem.experiments()[static_cast<size_t>(e)];
      const std::vector<double>& t = x.trace->t;
      const int n = problem.samples(e);
      const int m = static_cast<int>(std::upper_bound(t.begin(), t.begin() + n, h_prev * (1 + 1e-12)) - t.begin());
      int block = problem.offset(e);
      for (int c = 0; c < 2; ++c) {
        if (!x.fit_channel[c]) continue;
        for (int i = 0; i < m; ++i) rows.push_back(block + i);
        block += n;
      }
    }
    if (static_cast<int>(rows.size()) > p) {
      const std::vector<double> se_prev = internal::StandardErrorsZ(
          jac, problem.num_residuals(), p, rows, report.residual_variance);
      const double expected = std::sqrt(static_cast<double>(problem.num_residuals()) / rows.size());
      for (int k = 0; k < p; ++k) {
        ParameterEstimate& est = report.parameters[static_cast<size_t>(k)];
        const Slot& sl = slots[static_cast<size_t>(k)];
        const double se_z = sl.log_space ? est.std_error / est.estimate : est.std_error / sl.scale;
        if (!(se_z > 0.0) || !std::isfinite(se_z) || !std::isfinite(se_prev[static_cast<size_t>(k)])) continue;
        const double growth = se_prev[static_cast<size_t>(k)] / se_z / expected;
        if (growth > worst_growth) worst_growth = growth, worst_horizon = h_prev;
        if (growth > options.stage_consistency && est.identifiability == "ok") {
          est.identifiability = "poor";
          poor_names += (poor_names.empty() ? "" : ", ") + est.name;
        }
      }
    }
  }
  if (!poor_names.empty()) {
    std::ostringstream w;
    w.precision(3);
    w << "standard errors not trustworthy for " << poor_names << ": from " << worst_horizon
      << " s to " << report.horizons.back() << " s of data they shrink " << worst_growth
      << " times faster than the amount of data explains; the trajectory is too sensitive to "
         "the parameters over this trace (chaotic stick-slip), so the cost has many equally "
         "good narrow minima. Fit shorter traces, or several experiments";
    report.warnings.push_back(w.str());
    report.identifiable = false;
  }
  for (ChannelFit& ch : report.channels) {
    ch.rmse = channel_rms(r, ch.experiment, ch.channel == Channel::kCurrent ? 0 : 1);
  }
  for (ParameterEstimate& est : report.parameters) {
    est.initial = report.starts[static_cast<size_t>(report.best_start)]
                      .initial[static_cast<size_t>(&est - report.parameters.data())];
  }

  // ---- Fitted traces ---------------------------------------------------
  for (int e = 0; e < ne; ++e) {
    Experiment x = experiments[static_cast<size_t>(e)];
    x.scenario = problem.ScenarioAt(e, z.data());
    x.use_recorded_voltage = false;  // already in the scenario
    Trace fitted;
    if (!SimulateExperiment(x, options.simulator, &fitted, &error)) return fail(error);
    report.fitted.push_back(std::move(fitted));
  }
  report.simulations = problem.simulations() + ne;
  report.ok = true;
  std::ostringstream msg;
  int failed = 0;
  for (const StartReport& s : report.starts) failed += s.ok ? 0 : 1;
  msg << "fitted " << p << " parameters to " << report.residuals << " residuals ("
      << ne << (ne == 1 ? " experiment" : " experiments") << "), "
      << report.starts.size() << (report.starts.size() == 1 ? " start" : " starts");
  if (failed > 0) msg << " (" << failed << " failed)";
  msg << "; " << (report.identifiable ? "all parameters identified"
                                      : std::to_string(report.warnings.size()) + " warnings");
  report.message = msg.str();
  report.wall_seconds = SecondsSince(start_time);
  return report;
}

std::string FitReport::BriefReport() const {
  std::ostringstream os;
  os.precision(6);
  os << (ok ? "ok" : "FAILED") << ": " << message << "\n";
  for (const ParameterEstimate& p : parameters) {
    os << "  " << p.name << " = " << p.estimate << " +- " << p.std_error << "  [" << p.ci95_low
       << ", " << p.ci95_high << "]  " << p.identifiability << "\n";
  }
  if (ok) {
    os << "  cost " << cost << ", " << iterations << " iterations, " << simulations
       << " simulations, " << wall_seconds << " s\n";
  }
  for (const std::string& w : warnings) os << "  warning: " << w << "\n";
  return os.str();
}

}  // namespace stickslip::identify
