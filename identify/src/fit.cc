// The public entry points of identify/ (fit.h and the types it takes); Fit() runs the stages of
// fit_stages.h.
#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>

#include "adequacy.h"
#include "fit_stages.h"
#include "multiple_shooting.h"
#include "profile_path.h"
#include "start_scan.h"
#include "stickslip/format.h"
#include "stickslip/sensitivity.h"
#include "trace_problem.h"
#include "uncertainty.h"

namespace stickslip::identify {

using internal::ChannelRms;
using internal::CheckStageConsistency;
using internal::ComputeUncertainty;
using internal::DropOutliers;
using internal::ExperimentData;
using internal::PlanHorizons;
using internal::PrepareExperiments;
using internal::ResolveSlots;
using internal::RecordGrowth;
using internal::Reweight;
using internal::RunStart;
using internal::Slot;
using internal::StartOutcomes;
using internal::StartPoints;
using internal::TraceProblem;
using internal::WithNuisance;

const char* DerivativeName(Derivative d) { return estimation::DifferenceName(d); }
const char* LossName(Loss l) {
  switch (l) {
    case Loss::kNone: return "none";
    case Loss::kHuber: return "huber";
    case Loss::kCauchy: return "cauchy";
  }
  return "?";
}

const char* FitMethodName(FitMethod m) {
  switch (m) {
    case FitMethod::kAuto: return "auto";
    case FitMethod::kSingleShooting: return "single_shooting";
    case FitMethod::kMultipleShooting: return "multiple_shooting";
  }
  return "?";
}

bool MultipleShootingOptions::IsValid(std::string* error) const {
  std::string why;
  if (!(window >= 0.0) || !std::isfinite(window)) {
    why = "window = " + FormatNumber(window) + ": must be >= 0 [s] (0 = automatic)";
  } else if (!(window_growth > 1.0) || !std::isfinite(window_growth)) {
    why = "window_growth = " + FormatNumber(window_growth) + ": must be > 1";
  } else if (!(min_window > 0.0) || !(max_window >= min_window) || !std::isfinite(max_window)) {
    why = "min_window = " + FormatNumber(min_window) + ", max_window = " +
          FormatNumber(max_window) + ": must satisfy 0 < min_window <= max_window";
  } else if (continuity.empty()) {
    why = "continuity: at least one weight";
  } else if (!(stick_min_duration > 0.0) || !std::isfinite(stick_min_duration)) {
    why = "stick_min_duration = " + FormatNumber(stick_min_duration) + ": must be > 0 [s]";
  } else if (!(step_target > 0.0 && step_target < 0.1)) {
    why = "step_target = " + FormatNumber(step_target) + ": must be in (0, 0.1)";
  }
  for (size_t i = 0; why.empty() && i < continuity.size(); ++i) {
    if (!(continuity[i] > 0.0) || !std::isfinite(continuity[i])) {
      why = "continuity[" + std::to_string(i) + "] = " + FormatNumber(continuity[i]) +
            ": must be > 0";
    }
  }
  if (why.empty()) return true;
  if (error) *error = why;
  return false;
}

bool ProfileOptions::IsValid(std::string* error) const {
  std::string why;
  std::set<std::string> seen;
  for (const std::string& p : parameters) {
    if (!seen.insert(p).second) why = "parameters: " + p + " is listed twice";
  }
  if (!why.empty()) {
  } else if (!(step > 0.0 && step <= 10.0)) {
    why = "step = " + FormatNumber(step) + ": must be in (0, 10] (covariance SEs)";
  } else if (max_steps < 1 || max_steps > 1000) {
    why = "max_steps = " + std::to_string(max_steps) + ": must be in 1..1000";
  } else if (!(disagreement > 0.0) || !std::isfinite(disagreement)) {
    why = "disagreement = " + FormatNumber(disagreement) + ": must be > 0";
  }
  if (why.empty()) return true;
  if (error) *error = why;
  return false;
}

bool StartSearchOptions::IsValid(std::string* error) const {
  std::string why;
  if (!(mismatch > 0.0 && mismatch <= 1.0)) {
    why = "mismatch = " + FormatNumber(mismatch) + ": must be in (0, 1]";
  } else if (scan_points < 2 || scan_points > 1000) {
    why = "scan_points = " + std::to_string(scan_points) + ": must be in 2..1000";
  } else if (!(scan_factor > 1.0) || !std::isfinite(scan_factor)) {
    why = "scan_factor = " + FormatNumber(scan_factor) + ": must be > 1";
  } else if (!(window > 0.0) || !std::isfinite(window)) {
    why = "window = " + FormatNumber(window) + ": must be > 0 [s]";
  }
  if (why.empty()) return true;
  if (error) *error = why;
  return false;
}

std::vector<FitParameter> DefaultFitParameters() {
  std::vector<FitParameter> p(3);
  p[0].name = "mu";
  p[1].name = "b_m";
  p[2].name = "k_e";
  return p;
}

namespace {

// "name = value: rule".
std::string Bad(const char* name, double value, const char* rule) {
  return std::string(name) + " = " + FormatNumber(value) + ": " + rule;
}

// The first problem with the list of fitted parameters, or "".
std::string ParameterListProblem(const std::vector<FitParameter>& parameters) {
  std::set<std::pair<std::string, int>> seen;
  for (const FitParameter& p : parameters) {
    if (p.name.empty()) return "parameters: a fitted parameter has no name";
    if (!seen.insert({p.name, p.experiment}).second) {
      return "parameters: " + p.name + " is listed twice";
    }
    if (p.name == "t_a") return "parameters: t_a cannot be fitted (the horizon is the trace's)";
    if (std::isnan(p.lower) || std::isnan(p.upper) || !(p.lower < p.upper)) {
      return p.name + ": bounds [" + FormatNumber(p.lower) + ", " + FormatNumber(p.upper) +
             "] must satisfy lower < upper";
    }
    if (std::isinf(p.initial)) {
      return p.name + ": initial = " + FormatNumber(p.initial) + ": must be finite";
    }
  }
  return "";
}

}  // namespace

bool FitOptions::IsValid(std::string* error) const {
  std::string why = ParameterListProblem(parameters);
  if (why.empty() && !simulator.IsValid(error)) return false;
  if (!why.empty()) {
  } else if (!(relative_step > 0.0 && relative_step < 0.1)) {
    why = Bad("relative_step", relative_step, "must be in (0, 0.1)");
  } else if (!(step_target >= 0.0 && step_target < 0.1)) {
    why = Bad("step_target", step_target, "must be in [0, 0.1) (0 = fixed relative_step)");
  } else if (!(ridders_initial_step > 0.0 && ridders_initial_step < 1.0)) {
    why = Bad("ridders_initial_step", ridders_initial_step, "must be in (0, 1)");
  } else if (ridders_levels < 1 || ridders_levels > 10) {
    why = Bad("ridders_levels", ridders_levels, "must be in 1..10");
  } else if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) {
    why = Bad("loss_scale", loss_scale, "must be > 0");
  } else if (!(horizon_start >= 0.0) || !std::isfinite(horizon_start)) {
    why = Bad("horizon_start", horizon_start, "must be >= 0 [s] (0 = whole trace)");
  } else if (!(max_growth > 0.0) || !std::isfinite(max_growth)) {
    why = Bad("max_growth", max_growth, "must be > 0");
  } else if (!(horizon_growth > 1.0) || !std::isfinite(horizon_growth)) {
    why = Bad("horizon_growth", horizon_growth, "must be > 1");
  } else if (!(sigma_floor_fraction >= 0.0)) {
    why = Bad("sigma_floor_fraction", sigma_floor_fraction, "must be >= 0");
  } else if (starts < 1 || starts > 10000) {
    why = Bad("starts", starts, "must be in 1..10000");
  } else if (screen_starts < 0 || screen_starts > 10000) {
    why = Bad("screen_starts", screen_starts, "must be in 0..10000 (0 = no screening)");
  } else if (max_iterations < 1 || max_iterations > 100000) {
    why = Bad("max_iterations", max_iterations, "must be in 1..100000");
  } else if (!(function_tolerance > 0.0) || !(gradient_tolerance > 0.0) ||
             !(parameter_tolerance > 0.0)) {
    why = "function_tolerance, gradient_tolerance, parameter_tolerance must be > 0";
  } else if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    why = Bad("rank_tolerance", rank_tolerance, "must be in (0, 1)");
  } else if (!(stage_consistency > 0.0)) {
    why = Bad("stage_consistency", stage_consistency, "must be > 0");
  } else if (!(poor_relative_se > 0.0)) {
    why = Bad("poor_relative_se", poor_relative_se, "must be > 0");
  } else if (!(outlier_false_alarms >= 0.0 && outlier_false_alarms < 1.0)) {
    why = Bad("outlier_false_alarms", outlier_false_alarms, "must be in [0, 1) (0 = keep every sample)");
  } else if (!(adequacy_alpha > 0.0 && adequacy_alpha < 1.0)) {
    why = Bad("adequacy_alpha", adequacy_alpha, "must be in (0, 1)");
  } else if (ljung_box_lags < 1 || ljung_box_lags > 1000) {
    why = Bad("ljung_box_lags", ljung_box_lags, "must be in 1..1000");
  } else if (!(stick_window > 0.0) || !std::isfinite(stick_window)) {
    why = Bad("stick_window", stick_window, "must be > 0 [s]");
  } else if (threads < 0 || threads > 4096) {
    why = Bad("threads", threads, "must be in 0..4096 (0 = all)");
  } else if (!shooting.IsValid(&why)) {
    why = "shooting." + why;
  } else if (!profile.IsValid(&why)) {
    why = "profile." + why;
  } else if (!start_search.IsValid(&why)) {
    why = "start_search." + why;
  }
  if (why.empty()) return true;
  if (error) *error = why;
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
  const double origin = std::isnan(experiment.time_origin) ? tr.t.front()
                                                            : experiment.time_origin;
  std::vector<double> times(tr.t);
  for (double& t : times) t -= origin;
  if (experiment.use_recorded_voltage) {
    s.voltage = VoltageProfile::PiecewiseLinear(times, tr.voltage);
  }
  HybridSimulator sim;
  internal::Sensed sensed;
  if (!internal::SimulateSensed(sim, s, experiment.sensors, times,
                                static_cast<int>(times.size()), options,
                                experiment.start == StartState::kEstimate, &sensed, error)) {
    return false;
  }
  *fitted = Trace{};
  fitted->t = tr.t;
  fitted->current = sensed.current;
  fitted->angle = sensed.angle;
  for (const Sample& x : sensed.samples) fitted->voltage.push_back(x.v);
  return true;
}

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The one-line summary of a successful fit.
std::string Summary(const FitReport& report, int p, int ne) {
  int failed = 0;
  for (const StartReport& s : report.starts) failed += s.ok ? 0 : 1;
  std::string msg = "fitted " + std::to_string(p) + " parameters to " +
                    std::to_string(report.residuals) + " residuals (" + std::to_string(ne) +
                    (ne == 1 ? " experiment" : " experiments") + "), " +
                    std::to_string(report.starts.size()) +
                    (report.starts.size() == 1 ? " start" : " starts");
  if (failed > 0) msg += " (" + std::to_string(failed) + " failed)";
  if (!report.adequate) {
    msg += "; the model does not explain the data (" + std::to_string(report.warnings.size()) +
           " warnings)";
  } else {
    msg += "; " + (report.identifiable ? std::string("all parameters identified")
                                       : std::to_string(report.warnings.size()) + " warnings");
  }
  return msg;
}

// Every start; the best one's estimate in *z. False if every start failed
// (*error empty) or the starts were not run (*error says why). Starts run
// elsewhere (run_starts) add their simulations to *moved_simulations.
bool RunStarts(TraceProblem* problem, const FitOptions& options, std::vector<double>* z,
               FitReport* report, long* moved_simulations, std::string* error) {
  std::vector<std::vector<double>> z_starts = StartPoints(problem->slots(), options);
  if (options.include_initial_guess && options.start_search.enabled) {
    internal::SearchStart(problem->experiments(), problem->slots(), options, &z_starts[0],
                          &report->start_search, &report->notes);
  }
  const std::vector<double>& horizons = report->horizons;
  const int n = static_cast<int>(z_starts.size());
  // Screening (FitOptions::screen_starts): every start up to the first
  // stage of at least a tenth of the record (and 0.4 s), then the best
  // ones through the rest.
  size_t screen = horizons.size();
  if (options.screen_starts > 0 && n > options.screen_starts) {
    const double reach = std::max(0.4, 0.1 * horizons.back());
    for (size_t st = 0; st + 1 < horizons.size(); ++st) {
      if (horizons[st] >= reach) {
        screen = st + 1;
        break;
      }
    }
  }
  const StartFitter fit_one = [&](int i) {
    StartOutcome o;
    o.z = z_starts[static_cast<size_t>(i)];
    o.report = RunStart(problem, i, horizons, options, &o.z, screen);
    return o;
  };
  const long sims_before = problem->simulations();
  std::vector<StartOutcome> outcomes;
  if (!StartOutcomes(options, n, z_starts[0].size(), fit_one, &outcomes, error)) return false;
  if (screen < horizons.size()) {
    // The screened starts of lowest cost (lowest index among equal ones)
    // go on; the others are reported as screened out.
    std::vector<int> order;
    for (int i = 0; i < n; ++i) {
      const StartReport& sr = outcomes[static_cast<size_t>(i)].report;
      if (sr.ok && !sr.unpredictable) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return outcomes[static_cast<size_t>(a)].report.cost <
             outcomes[static_cast<size_t>(b)].report.cost;
    });
    if (order.size() > static_cast<size_t>(options.screen_starts)) {
      order.resize(static_cast<size_t>(options.screen_starts));
    }
    std::sort(order.begin(), order.end());
    for (int i = 0; i < n; ++i) {
      StartReport& sr = outcomes[static_cast<size_t>(i)].report;
      if (sr.ok && !sr.unpredictable &&
          std::find(order.begin(), order.end(), i) == order.end()) {
        sr.screened_out = true;
        sr.message = "screened out at the " + FormatNumber(horizons[screen - 1], 3) +
                     " s horizon (cost " + FormatNumber(sr.cost, 6) + ", not among the " +
                     std::to_string(options.screen_starts) + " lowest)";
      }
    }
    // Their continuation, as a second set of starts (numbered in `order`).
    const StartFitter go_on = [&](int j) {
      StartOutcome o = outcomes[static_cast<size_t>(order[static_cast<size_t>(j)])];
      o.report.index = j;
      ContinueStart(problem, horizons, options, &o.z, &o.report);
      return o;
    };
    // On this process: a runner (run_starts) is called once per fit, the
    // processes that serve it having left the fit after the first set.
    FitOptions here = options;
    here.run_starts = nullptr;
    std::vector<StartOutcome> continued;
    if (!StartOutcomes(here, static_cast<int>(order.size()), z_starts[0].size(), go_on,
                       &continued, error)) {
      return false;
    }
    for (size_t j = 0; j < order.size(); ++j) {
      StartOutcome& o = outcomes[static_cast<size_t>(order[j])];
      o = continued[j];
      o.report.index = order[j];
    }
  }
  long start_sims = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < outcomes.size(); ++i) {
    StartReport& sr = outcomes[i].report;
    start_sims += sr.simulations;
    if (sr.ok && !sr.screened_out && sr.cost < best_cost) {
      best_cost = sr.cost;
      report->best_start = static_cast<int>(i);
      report->termination = sr.message;
      *z = outcomes[i].z;
    }
    report->starts.push_back(std::move(sr));
  }
  *moved_simulations = start_sims - (problem->simulations() - sims_before);
  if (report->best_start < 0) return false;
  report->iterations = report->starts[static_cast<size_t>(report->best_start)].iterations;
  return true;
}

// The simulation at the estimate, per experiment: the predicted channels
// in report->fitted (at the trace's own times) and the states in *sensed.
bool FittedTraces(const std::vector<Experiment>& experiments, const TraceProblem& problem,
                  const std::vector<double>& z, const FitOptions& options, FitReport* report,
                  std::vector<internal::Sensed>* sensed, std::string* error) {
  HybridSimulator sim;
  for (size_t e = 0; e < experiments.size(); ++e) {
    const ExperimentData& x = problem.experiments()[e];
    const int ei = static_cast<int>(e);
    internal::Sensed out;
    if (!internal::SimulateSensed(sim, problem.ScenarioAt(ei, z.data()),
                                  problem.SensorsAt(ei, z.data()), x.trace->t,
                                  static_cast<int>(x.trace->size()), options.simulator,
                                  x.start == StartState::kEstimate, &out, error)) {
      return false;
    }
    Trace fitted;
    fitted.t = experiments[e].trace.t;
    fitted.current = out.current;
    fitted.angle = out.angle;
    for (const Sample& q : out.samples) fitted.voltage.push_back(q.v);
    report->fitted.push_back(std::move(fitted));
    sensed->push_back(std::move(out));
  }
  return true;
}

// Residuals, Jacobian, cost, standard errors, adequacy and identifiability
// at the estimate z (full horizon). The stage-consistency (chaos) check
// runs only on an adequate fit: there the residuals are noise, and a
// standard error that shrinks too fast is the flow's sensitivity, not a
// misfit.
bool Uncertainty(TraceProblem* problem, const std::vector<double>& z,
                 const std::vector<internal::Sensed>& sensed, const FitOptions& options,
                 FitReport* report, std::string* error) {
  const int p = problem->num_parameters();
  std::vector<double> r(static_cast<size_t>(problem->num_residuals()));
  std::vector<double> jac(static_cast<size_t>(problem->num_residuals()) * p);
  if (!problem->ResidualsAndJacobian(z.data(), r.data(), jac.data(), error)) {
    *error = "Jacobian at the estimate failed: " + *error;
    return false;
  }
  double ss = 0.0;
  for (double x : r) ss += x * x;
  report->cost = 0.5 * ss;  // without the robust loss
  ComputeUncertainty(problem->slots(), z, r, jac, options, report);
  for (ChannelFit& ch : report->channels) {
    ch.rmse = ChannelRms(*problem, r, ch.experiment, static_cast<int>(ch.channel));
  }
  internal::AssessAdequacy(*problem, r, sensed, options, report);
  if (report->adequate) CheckStageConsistency(*problem, jac, options, report);
  const StartReport& best = report->starts[static_cast<size_t>(report->best_start)];
  for (size_t k = 0; k < report->parameters.size(); ++k) {
    report->parameters[k].initial = best.initial[k];
  }
  return true;
}

// Notes of the preparation (estimated starts, smoothed voltages).
// Multiple shooting estimates every window's start, the first one's too.
void PreparationNotes(const std::vector<ExperimentData>& data, FitMethod method,
                      FitReport* report) {
  const size_t ne = data.size();
  for (size_t e = 0; e < ne; ++e) {
    const ExperimentData& x = data[e];
    const std::string who = ne > 1 ? "experiment " + std::to_string(e) + ": " : "";
    if (x.start == StartState::kEstimate && method == FitMethod::kSingleShooting) {
      report->notes.push_back(
          who + "initial state estimated (" +
          (x.guess.moving ? "the record starts moving"
                          : x.guess.displaced ? "the record starts at rest away from alpha0"
                                              : "asked") +
          "): first guess alpha0 = " + FormatNumber(x.guess.alpha0, 6) + " rad, omega0 = " +
          FormatNumber(x.guess.omega0, 4) + " rad/s, c0 = " + FormatNumber(x.guess.c0, 4) +
          " A");
    }
    if (x.origin != 0.0) {
      report->notes.push_back(who + "time origin " + FormatNumber(x.origin) +
                              " s (the simulation's t = 0)");
    }
    if (!x.voltage_fit.note.empty()) {
      (x.voltage_fit.warn ? report->warnings : report->notes).push_back(who + x.voltage_fit.note);
    }
  }
}

// Profiles of options.profile at the full horizon (profile.h).
void Profiles(TraceProblem* problem, const std::vector<double>& z, const FitOptions& options,
              FitReport* report) {
  if (options.profile.parameters.empty()) return;
  std::string error;
  double objective = 0.0;
  if (!internal::TraceObjective(problem, z, options, &objective, &error)) {
    report->warnings.push_back("profiles not computed: " + error);
    return;
  }
  internal::ProfileRefit refit;
  refit.refit = [&](int k, std::vector<double>* zz, double* cost, int* iterations,
                    std::string* why) {
    return internal::SolveHeld(problem, zz, options, k, cost, iterations, why);
  };
  refit.simulations = [&] { return problem->simulations(); };
  internal::ProfileParameters(refit, problem->slots(), z, objective, options, report);
}

// When single shooting and multiple shooting both say misfit (kAuto),
// single shooting's report stands if a perturbation grows at most e-fold
// over the record (no ripples in its cost), multiple shooting's otherwise.
constexpr double kRippleGrowth = 1.0;

// "lambda = 3.5 1/s over 10 s: a perturbation grows e^35-fold".
std::string DescribeGrowth(const MethodChoice& c) {
  return "lambda = " + FormatNumber(c.lyapunov_exponent, 3) + " 1/s over " +
         FormatNumber(c.record_length, 3) + " s of record: a perturbation grows e^" +
         FormatNumber(c.growth, 3) + "-fold";
}

// Forced single shooting beyond the predictability bound: the estimate
// stays, its intervals are declared untrustworthy.
void FlagUnpredictable(const FitOptions& options, FitReport* report) {
  for (ParameterEstimate& p : report->parameters) {
    if (p.identifiability == "ok") p.identifiability = "poor";
  }
  report->identifiable = false;
  report->adequate = false;
  report->warnings.push_back(
      "single shooting over a record longer than the model's predictability horizon (" +
      DescribeGrowth(report->method_choice) + ", beyond max_growth = " +
      FormatNumber(options.max_growth) +
      "): the fit may sit in one of many narrow minima and its standard errors and intervals "
      "cannot be trusted; fit it with \"fit\": {\"method\": \"multiple_shooting\"} (or "
      "\"auto\")");
}

FitReport FitWith(const std::vector<Experiment>& experiments, const FitOptions& options_in);

// The single-shooting estimate as the guess of a multiple-shooting fit:
// every listed (or default) shared parameter starts at its estimate.
FitOptions FromEstimate(const FitOptions& options, const FitReport& ss) {
  FitOptions o = options;
  o.method = FitMethod::kMultipleShooting;
  if (o.parameters.empty()) o.parameters = DefaultFitParameters();
  for (FitParameter& fp : o.parameters) {
    for (const ParameterEstimate& pe : ss.parameters) {
      if (pe.experiment < 0 && pe.scenario_name == fp.name && fp.experiment < 0) {
        fp.initial = pe.estimate;
      }
    }
  }
  // The guess is the estimate of a fit of the same data: no regime to
  // search, and no further starts (single shooting's starts searched the
  // space; a random start fitted by windows can cost minutes).
  o.start_search.enabled = false;
  o.starts = 1;
  o.include_initial_guess = true;
  return o;
}

// Multiple shooting is possible for these experiments and options (no
// smoothed voltage, no listed initial state).
bool WindowsPossible(const std::vector<Experiment>& experiments, const FitOptions& options,
                     std::string* why) {
  for (const FitParameter& fp : options.parameters) {
    if (fp.name == "alpha0" || fp.name == "omega0" || fp.name == "c0") {
      *why = "fit.parameters lists " + fp.name;
      return false;
    }
  }
  for (const Experiment& x : experiments) {
    if (x.use_recorded_voltage && x.voltage_input == VoltageInput::kSmooth) {
      *why = "voltage_input is \"smooth\"";
      return false;
    }
  }
  return true;
}

}  // namespace

FitReport Fit(const std::vector<Experiment>& experiments, const FitOptions& options_in) {
  if (options_in.method != FitMethod::kAuto) return FitWith(experiments, options_in);
  const auto start_time = std::chrono::steady_clock::now();
  std::string why;
  if (!WindowsPossible(experiments, options_in, &why)) {
    FitOptions ss = options_in;
    ss.method = FitMethod::kSingleShooting;
    FitReport r = FitWith(experiments, ss);
    r.method_choice.requested = FitMethod::kAuto;
    r.method_choice.reason = "single shooting: multiple shooting is not possible here (" + why +
                             ")" + (r.method_choice.checked
                                        ? "; " + DescribeGrowth(r.method_choice)
                                        : std::string());
    return r;
  }
  // Single shooting, checked after its stages (RunStart) and at its
  // estimate (FitWith).
  FitReport first = FitWith(experiments, options_in);
  // A fit that failed (simulations, options, a stop) fails the same way
  // with windows.
  if (!first.ok) return first;
  const MethodChoice& c = first.method_choice;
  const bool beyond = c.checked && c.growth > options_in.max_growth;
  // An inadequate single-shooting fit may be a local minimum (of a cost
  // that ripples where perturbations grow, or one the growing horizon
  // slid into), not a misfit: multiple shooting from the guess decides.
  const bool rippled = !first.adequate;
  if (first.method == FitMethod::kSingleShooting && !beyond && !first.se_shrink_too_fast &&
      !rippled) {
    first.method_choice.reason =
        "single shooting: the record is predictable at the estimate (" + DescribeGrowth(c) +
        ", within max_growth = " + FormatNumber(options_in.max_growth) + ")";
    return first;
  }
  std::string reason;
  FitOptions ms = options_in;
  ms.method = FitMethod::kMultipleShooting;
  if (first.method == FitMethod::kMultipleShooting || beyond) {
    ms = FromEstimate(options_in, first);
    reason = "multiple shooting from the single-shooting estimate on the first " +
             FormatNumber(c.horizon, 3) + " s of the record: there the record is not predictable (" +
             DescribeGrowth(c) + ", beyond max_growth = " + FormatNumber(options_in.max_growth) +
             ")";
  } else if (first.se_shrink_too_fast) {
    ms = FromEstimate(options_in, first);
    reason = "multiple shooting from the single-shooting estimate: its standard errors shrink "
             "faster than the data explain (" + DescribeGrowth(c) + ")";
  } else {
    reason = "multiple shooting from the guess: single shooting did not explain the data (" +
             DescribeGrowth(c) + ")";
  }
  // On this process: the processes serving options.run_starts left the
  // fit after single shooting's starts (one runner call per fit).
  ms.run_starts = nullptr;
  FitReport r = FitWith(experiments, ms);
  if (!r.ok) {
    // Single shooting's result stands, with what happened.
    first.warnings.push_back("multiple shooting was tried (" + reason + ") and failed: " +
                             r.message);
    first.method_choice.reason = "single shooting: multiple shooting failed (" + r.message + ")";
    first.simulations += r.simulations;
    first.wall_seconds = SecondsSince(start_time);
    return first;
  }
  if (rippled && !r.adequate && c.checked && c.growth <= kRippleGrowth) {
    // Neither explains a record over which perturbations do not grow:
    // single shooting's verdict and estimate stand (its cost has no
    // ripples to be caught in).
    first.method_choice.reason =
        "single shooting: the record is predictable at the estimate (" + DescribeGrowth(c) +
        "); multiple shooting from the guess did not explain the data either";
    first.simulations += r.simulations;
    first.wall_seconds = SecondsSince(start_time);
    return first;
  }
  r.method_choice = c;
  r.method_choice.requested = FitMethod::kAuto;
  r.method_choice.reason = reason;
  r.simulations += first.simulations;
  if (first.start_search.checked && !r.start_search.checked) {
    // The search ran before single shooting; its note stays.
    r.start_search = first.start_search;
    for (const std::string& n : first.notes) {
      if (std::find(r.notes.begin(), r.notes.end(), n) == r.notes.end()) r.notes.push_back(n);
    }
  }
  r.notes.insert(r.notes.begin(), reason);
  r.wall_seconds = SecondsSince(start_time);
  return r;
}

namespace {

FitReport FitWith(const std::vector<Experiment>& experiments, const FitOptions& options_in) {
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

  std::vector<ExperimentData> data;
  if (!PrepareExperiments(experiments, options, &data, &report.channels, &error)) {
    return fail(error);
  }
  options.parameters = WithNuisance(options, data);
  std::vector<Slot> slots;
  if (!ResolveSlots(options, data, &slots, &error)) return fail(error);
  const int p = static_cast<int>(slots.size());
  report.method_choice.requested = options_in.method;
  long growth_simulations = 0;
  // kAuto needs windows to switch to: not with a smoothed recorded voltage
  // (UnsupportedByWindows); then single shooting, checked as if forced.
  std::string no_windows;
  for (size_t e = 0; e < data.size() && options.method == FitMethod::kAuto; ++e) {
    if (data[e].voltage_fit.smoothed) {
      no_windows = "the recorded voltage was smoothed (voltage_input \"auto\" resolved to "
                   "\"smooth\"; multiple shooting needs \"raw\")";
      options.method = FitMethod::kSingleShooting;
    }
  }
  report.method = options.method == FitMethod::kAuto ? FitMethod::kSingleShooting : options.method;
  PreparationNotes(data, report.method, &report);
  if (options.method == FitMethod::kMultipleShooting) {
    report.method_choice.reason = "multiple shooting, as asked";
    if (!internal::FitWithMultipleShooting(experiments, std::move(data), std::move(slots),
                                           options, &report, &error)) {
      return fail(error);
    }
    report.ok = true;
    report.message = Summary(report, p, ne);
    report.wall_seconds = SecondsSince(start_time);
    return report;
  }
  TraceProblem problem(std::move(data), std::move(slots), options);
  const double total = problem.horizon();
  if (problem.num_residuals() <= p) {
    return fail("fewer samples than parameters: " + std::to_string(problem.num_residuals()) +
                " residuals for " + std::to_string(p) +
                " fitted parameters (need more than " + std::to_string(p) + ")");
  }
  report.residuals = problem.num_residuals();
  report.horizons = PlanHorizons(&problem, options);

  std::vector<double> z;
  long moved = 0;  // simulations of starts fitted through options.run_starts
  if (!RunStarts(&problem, options, &z, &report, &moved, &error)) {
    report.simulations = problem.simulations() + moved;
    if (!error.empty()) return fail(error);
    return fail("every start failed; first: " + report.starts.front().message);
  }
  if (options.method == FitMethod::kAuto) {
    // A start stopped where its estimate said the record is beyond the
    // predictability bound: the caller refits by multiple shooting from
    // that estimate (the lowest cost among such starts).
    const StartReport* stopped = nullptr;
    for (const StartReport& sr : report.starts) {
      if (sr.unpredictable && (stopped == nullptr || sr.cost < stopped->cost)) stopped = &sr;
    }
    if (stopped != nullptr) {
      report.method = FitMethod::kMultipleShooting;
      report.method_choice = stopped->check;
      for (size_t k = 0; k < problem.slots().size(); ++k) {
        ParameterEstimate pe;
        pe.name = problem.slots()[k].name;
        pe.scenario_name = problem.slots()[k].scenario_name;
        pe.experiment = problem.slots()[k].experiment;
        pe.estimate = stopped->estimate[k];
        report.parameters.push_back(pe);
      }
      report.ok = true;
      report.simulations = problem.simulations() + moved + report.start_search.simulations;
      return report;
    }
  }
  problem.SetHorizon(total);
  if (!DropOutliers(&problem, options, &z, &report, &error)) return fail(error);
  if (!Reweight(&problem, options, &z, &report, &error)) return fail(error);
  std::vector<internal::Sensed> sensed;
  if (!FittedTraces(experiments, problem, z, options, &report, &sensed, &error)) {
    return fail(error);
  }
  if (!Uncertainty(&problem, z, sensed, options, &report, &error)) return fail(error);
  // The predictability of the record at the estimate (MethodChoice).
  RecordGrowth(problem.experiments(), problem.slots(), z, options.simulator, "estimate", total,
               &report.method_choice, &growth_simulations);
  const bool unpredictable =
      report.method_choice.checked && report.method_choice.growth > options.max_growth;
  if (unpredictable && options.method == FitMethod::kSingleShooting) {
    FlagUnpredictable(options, &report);
  }
  if (options.method == FitMethod::kSingleShooting) {
    report.method_choice.reason =
        (no_windows.empty() ? "single shooting, as asked" : "single shooting: " + no_windows) +
        (report.method_choice.checked ? " (" + DescribeGrowth(report.method_choice) + ")"
                                      : std::string());
  }
  // kAuto: not for an estimate the caller replaces by multiple shooting's.
  if (!(options.method == FitMethod::kAuto &&
        (unpredictable || report.se_shrink_too_fast || !report.adequate))) {
    Profiles(&problem, z, options, &report);
  }
  report.simulations = problem.simulations() + moved + ne + report.start_search.simulations +
                       growth_simulations;
  report.ok = true;
  report.message = Summary(report, p, ne);
  report.wall_seconds = SecondsSince(start_time);
  return report;
}

}  // namespace

std::string FitReport::BriefReport() const {
  // Six significant digits: a summary for reading, not for reuse.
  auto num = [](double x) { return FormatNumber(x, 6); };
  std::string s = std::string(ok ? "ok" : "FAILED") + ": " + message + "\n";
  for (const ParameterEstimate& p : parameters) {
    s += "  " + p.name + " = " + num(p.estimate) + " +- " + num(p.std_error) + "  [" +
         num(p.ci95_low) + ", " + num(p.ci95_high) + "]  " + p.identifiability + "\n";
  }
  if (ok) {
    s += "  cost " + num(cost) + ", " + std::to_string(iterations) + " iterations, " +
         std::to_string(simulations) + " simulations, " + num(wall_seconds) + " s\n";
    if (!method_choice.reason.empty()) s += "  method: " + method_choice.reason + "\n";
  }
  for (const std::string& w : warnings) s += "  warning: " + w + "\n";
  return s;
}

}  // namespace stickslip::identify
