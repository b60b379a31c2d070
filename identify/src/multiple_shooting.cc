// The multiple-shooting fit (stickslip/identify/shooting.h): setup, starts,
// the continuity solves, re-weighting, uncertainty and the report.
#include "multiple_shooting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "adequacy.h"
#include "fit_stages.h"
#include "profile_path.h"
#include "start_scan.h"
#include "stickslip/format.h"
#include "stickslip/sensitivity.h"

namespace stickslip::identify::internal {

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool IsInitialState(const std::string& name) {
  return name == "alpha0" || name == "omega0" || name == "c0";
}

// The window length for a start at z: given, or ln(growth) / lambda at z
// (the longest experiment), clamped.
// *simulations counts the runs of the estimate (EstimateLyapunov).
double WindowLength(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                    const std::vector<double>& z, const FitOptions& options,
                    ShootingReport* setup, long* simulations) {
  const MultipleShootingOptions& o = options.shooting;
  size_t longest = 0;
  for (size_t e = 0; e < data.size(); ++e) {
    if (data[e].trace->t.back() > data[longest].trace->t.back()) longest = e;
  }
  const double record = data[longest].trace->t.back() - data[longest].trace->t.front();
  setup->window_automatic = !(o.window > 0.0);
  if (!setup->window_automatic) return std::min(o.window, std::max(record, 1e-9));
  Scenario s = SlotScenario(data[longest].scenario, static_cast<int>(longest), slots, z.data());
  s.t_a = std::max(data[longest].trace->t.back(), 1e-9);
  LyapunovOptions lo;
  lo.tight_factor = 10.0;
  const LyapunovEstimate est = EstimateLyapunov(s, options.simulator, lo);
  *simulations += est.simulations;
  setup->lyapunov_estimated = est.ok;
  setup->lyapunov_exponent = est.ok ? est.exponent : 0.0;
  double window = o.max_window;
  if (setup->lyapunov_estimated && setup->lyapunov_exponent > 0.0) {
    window = std::log(o.window_growth) / setup->lyapunov_exponent;
  }
  window = std::min(std::max(window, o.min_window), o.max_window);
  return std::min(window, std::max(record, 1e-9));
}

// One start through every continuity weight.
struct StartRun {
  StartReport report;
  ShootingReport setup;
  std::unique_ptr<ShootingProblem> problem;
  std::vector<double> x;
};

// A new problem for `run` with windows of nominal length `window` (or at
// the given nominal boundaries), states from the data, parameters z.
// With a problem in *run already, the new windows start from its joined
// trajectory (closer to the fit than the data's states) rather than the
// data's.
bool BuildProblem(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                  const std::vector<double>& z, double window,
                  const std::vector<std::vector<double>>* boundaries, const FitOptions& options,
                  StartRun* run, std::string* error) {
  std::vector<std::vector<WindowPlan>> plans;
  if (!PlanAllWindows(data, slots, z, window, options, &plans, error, boundaries)) return false;
  for (size_t e = 0; run->problem && e < plans.size(); ++e) {
    std::vector<double> times;
    for (const WindowPlan& w : plans[e]) times.push_back(data[e].trace->t[static_cast<size_t>(w.first)]);
    std::vector<std::array<double, 3>> states;
    if (!run->problem->TrajectoryStates(static_cast<int>(e), times, run->x.data(), &states,
                                        error)) {
      return false;
    }
    for (size_t k = 0; k < plans[e].size(); ++k) {
      WindowPlan& w = plans[e][k];
      w.alpha = states[k][0];
      w.omega = w.stick ? 0.0 : states[k][1];
      w.c = states[k][2];
    }
  }
  std::vector<std::array<double, 3>> scales;
  for (const ExperimentData& x : data) scales.push_back(StateScales(x));
  const long before = run->problem ? run->problem->simulations() : 0;
  run->problem = std::make_unique<ShootingProblem>(data, slots, plans, scales, options);
  run->report.simulations += before;
  run->x.assign(static_cast<size_t>(run->problem->num_coordinates()), 0.0);
  std::copy(z.begin(), z.end(), run->x.begin());
  return true;
}

// One continuity solve of the run's problem, recorded in its reports.
bool SolveRecorded(StartRun* run, size_t stage, const FitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  ShootingProblem& problem = *run->problem;
  const std::vector<double>& kappas = options.shooting.continuity;
  const long sims = problem.simulations();
  FitProgress where;
  where.start = run->report.index;
  where.stage = static_cast<int>(run->setup.stages.size());
  where.horizon = kappas[stage];
  problem.ResetSteps();
  const bool last = stage + 1 == kappas.size();
  const ShootingSolve s =
      SolveShooting(&problem, &run->x, kappas[stage], options, last, stage == 0, -1, where);
  ShootingStage st;
  st.continuity = kappas[stage];
  st.windows = problem.num_windows();
  st.iterations = s.iterations;
  st.simulations = problem.simulations() - sims;
  st.cost = s.cost;
  std::string error;
  double objective = 0.0;
  if (s.ok) {
    ShootingObjective(&problem, run->x, kappas[stage], options, &objective, nullptr,
                      &st.continuity_cost, &error);
  }
  st.wall_seconds = SecondsSince(t0);
  run->setup.stages.push_back(st);
  StageReport rep;
  rep.horizon = problem.windows().back().t1;
  rep.iterations = st.iterations;
  rep.simulations = st.simulations;
  rep.cost = st.cost;
  rep.wall_seconds = st.wall_seconds;
  run->report.stages.push_back(rep);
  run->report.iterations += s.iterations;
  if (!s.ok) {
    run->report.message = "continuity solve " + std::to_string(run->setup.stages.size()) +
                          " (kappa " + FormatNumber(kappas[stage], 3) + ") failed: " + s.message;
    return false;
  }
  run->report.cost = s.cost;
  run->report.message = s.termination;
  return true;
}

// Windows that did not follow the data (the mean squared weighted residual
// above 10 and above 10 times the median window's), split at their middle:
// the nominal boundaries of every experiment, with those added. False if no
// window failed.
bool SplitFailedWindows(const ShootingProblem& problem,
                        std::vector<std::vector<double>>* boundaries) {
  const std::vector<double>& g = problem.g();
  std::vector<double> mean(static_cast<size_t>(problem.num_windows()), 0.0);
  for (int w = 0; w < problem.num_windows(); ++w) {
    const Window& win = problem.windows()[static_cast<size_t>(w)];
    double ss = 0.0;
    for (int i = 0; i < win.data_rows; ++i) {
      ss += g[static_cast<size_t>(win.block_offset + i)] * g[static_cast<size_t>(win.block_offset + i)];
    }
    mean[static_cast<size_t>(w)] = ss / std::max(win.data_rows, 1);
  }
  std::vector<double> sorted = mean;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double limit = std::max(10.0, 10.0 * sorted[sorted.size() / 2]);
  boundaries->assign(problem.experiments().size(), {});
  bool any = false;
  for (int w = 0; w < problem.num_windows(); ++w) {
    const Window& win = problem.windows()[static_cast<size_t>(w)];
    std::vector<double>& b = (*boundaries)[static_cast<size_t>(win.experiment)];
    if (win.plan.first > 0) b.push_back(win.t0);
    if (mean[static_cast<size_t>(w)] > limit && win.samples >= 80) {
      b.push_back(0.5 * (win.t0 + win.t1));
      any = true;
    }
  }
  return any;
}

StartRun RunShootingStart(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                          const std::vector<double>& z, int index, const FitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  StartRun run;
  StartReport& sr = run.report;
  sr.index = index;
  sr.from_initial_guess = options.include_initial_guess && index == 0;
  for (size_t k = 0; k < slots.size(); ++k) sr.initial.push_back(slots[k].ToPhysical(z[k]));
  // The first solve on short windows (min_window): from a start far from
  // the estimate they stay in the basin where long ones would not (as the
  // growing horizon of single shooting does); then the windows of the
  // fit's own length, automatic at that first estimate.
  const double first = std::min(options.shooting.min_window, options.shooting.window > 0.0
                                                                 ? options.shooting.window
                                                                 : options.shooting.min_window);
  double window = first;
  std::string error;
  const auto finish = [&](bool ok) {
    sr.ok = ok;
    const size_t p = slots.size();
    for (size_t k = 0; k < p && k < run.x.size(); ++k) sr.estimate.push_back(slots[k].ToPhysical(run.x[k]));
    sr.simulations += run.problem ? run.problem->simulations() : 0;
    sr.wall_seconds = SecondsSince(t0);
    run.setup.window = window;
    return std::move(run);
  };
  if (!BuildProblem(data, slots, z, window, nullptr, options, &run, &error)) {
    sr.message = error;
    return finish(false);
  }
  if (!SolveRecorded(&run, 0, options)) return finish(false);
  const std::vector<double> z1(run.x.begin(), run.x.begin() + static_cast<long>(slots.size()));
  const double own = WindowLength(data, slots, z1, options, &run.setup, &sr.simulations);
  if (own > 1.2 * first) {
    window = own;
    if (!BuildProblem(data, slots, z1, window, nullptr, options, &run, &error)) {
      sr.message = error;
      return finish(false);
    }
    if (!SolveRecorded(&run, 0, options)) return finish(false);
  }
  // Windows that lost the data: split and solve again (twice at most).
  std::vector<std::vector<double>> boundaries;
  for (int round = 0; round < 2; ++round) {
    std::string why;
    if (!run.problem->Evaluate(run.x.data(), false, &why) ||
        !SplitFailedWindows(*run.problem, &boundaries)) {
      break;
    }
    const std::vector<double> z1(run.x.begin(), run.x.begin() + static_cast<long>(slots.size()));
    if (!BuildProblem(data, slots, z1, window, &boundaries, options, &run, &error)) break;
    if (!SolveRecorded(&run, 0, options)) return finish(false);
  }
  for (size_t st = 1; st < options.shooting.continuity.size(); ++st) {
    if (!SolveRecorded(&run, st, options)) return finish(false);
  }
  return finish(true);
}

// Windows, defects and fitted start states at the estimate.
void ReportWindows(const ShootingProblem& problem, const std::vector<double>& x,
                   ShootingReport* rep) {
  rep->windows = problem.num_windows();
  const std::array<double, 3>& s0 = problem.scales(0);
  std::copy(s0.begin(), s0.end(), rep->state_scale);
  rep->window_list.clear();
  rep->max_defect = 0.0;
  const std::vector<double>& g = problem.g();
  for (int w = 0; w < problem.num_windows(); ++w) {
    const Window& win = problem.windows()[static_cast<size_t>(w)];
    WindowReport wr;
    wr.experiment = win.experiment;
    wr.t_start = win.t0;
    wr.t_end = win.t1;
    wr.samples = win.samples;
    wr.stick_start = win.plan.stick;
    double state[3];
    problem.StateAt(w, x.data(), state);
    wr.alpha = state[0], wr.omega = state[1], wr.c = state[2];
    wr.alpha_data = win.plan.alpha_data, wr.omega_data = win.plan.omega_data;
    wr.c_data = win.plan.c_data;
    double ss = 0.0;
    for (int i = 0; i < win.data_rows; ++i) {
      ss += g[static_cast<size_t>(win.block_offset + i)] * g[static_cast<size_t>(win.block_offset + i)];
    }
    wr.cost = 0.5 * ss;
    if (win.has_next) {
      const Window& next = problem.windows()[static_cast<size_t>(w + 1)];
      for (int j = 0; j < 3; ++j) {
        const int c = next.Component(j);
        const double sn = c < 0 ? 0.0 : x[static_cast<size_t>(next.state_offset + c)];
        wr.defect[j] = g[static_cast<size_t>(win.block_offset + win.data_rows + j)] - sn;
        rep->max_defect = std::max(rep->max_defect, std::fabs(wr.defect[j]));
      }
    }
    rep->window_list.push_back(wr);
  }
}

// The shadowing trajectory: the windows' simulations joined, per
// experiment, in report->fitted (the readings) and *sensed (the states).
bool ShootingTraces(const ShootingProblem& problem, const std::vector<double>& x,
                    FitReport* report, std::vector<Sensed>* sensed, std::string* error) {
  HybridSimulator sim;
  const size_t ne = problem.experiments().size();
  report->fitted.assign(ne, Trace{});
  sensed->assign(ne, Sensed{});
  for (int w = 0; w < problem.num_windows(); ++w) {
    const size_t e = static_cast<size_t>(problem.windows()[static_cast<size_t>(w)].experiment);
    if (!problem.AppendWindowTrace(sim, w, x.data(), &report->fitted[e], &(*sensed)[e].samples,
                                   error)) {
      return false;
    }
  }
  for (size_t e = 0; e < ne; ++e) {
    (*sensed)[e].current = report->fitted[e].current;
    (*sensed)[e].angle = report->fitted[e].angle;
    report->fitted[e].t = problem.experiments()[e].trace->t;
    for (double& t : report->fitted[e].t) t += problem.experiments()[e].origin;
  }
  return true;
}

// The data residuals of every window at the last evaluation, laid out as
// a single-shooting problem's at the full horizon (AssessAdequacy).
std::vector<double> FullLayoutResiduals(const ShootingProblem& problem) {
  std::vector<int> offset;
  int total = 0;
  for (const ExperimentData& x : problem.experiments()) {
    offset.push_back(total);
    total += static_cast<int>(x.trace->size()) * x.num_channels();
  }
  std::vector<double> r(static_cast<size_t>(total), 0.0);
  for (const Window& win : problem.windows()) {
    const ExperimentData& x = problem.experiments()[static_cast<size_t>(win.experiment)];
    const int n = static_cast<int>(x.trace->size());
    int row = win.block_offset;
    for (int c = 0; c < 2; ++c) {
      if (!x.fit_channel[c]) continue;
      const int to = offset[static_cast<size_t>(win.experiment)] + n * x.rank(c) + win.plan.first;
      for (int i = 0; i < win.samples; ++i) {
        r[static_cast<size_t>(to + i)] = problem.g()[static_cast<size_t>(row++)];
      }
    }
  }
  return r;
}

// Outliers of the windows' data residuals (OutlierSamples, as single
// shooting drops them), dropped and the last continuity weight solved
// again, up to 3 rounds while new ones appear; counted in report->channels
// and noted.
bool DropShootingOutliers(ShootingProblem* problem, const FitOptions& options, double kappa,
                          std::vector<double>* x, FitReport* report, std::string* error) {
  if (!(options.outlier_false_alarms > 0.0)) return true;
  long total = 0;
  for (int round = 0; round < 3; ++round) {
    if (!problem->Evaluate(x->data(), false, error)) return false;
    const std::vector<double> r = FullLayoutResiduals(*problem);
    long added = 0;
    int offset = 0;
    for (size_t e = 0; e < problem->experiments().size(); ++e) {
      const ExperimentData& d = problem->experiments()[e];
      const int n = static_cast<int>(d.trace->size());
      for (int c = 0; c < 2; ++c) {
        if (!d.fit_channel[c]) continue;
        const std::vector<int> marked = OutlierSamples(
            r.data() + offset + n * d.rank(c), n, [&](int i) { return d.Weight(c, i); },
            options.outlier_false_alarms);
        for (int i : marked) problem->set_weight(static_cast<int>(e), c, i, 0.0);
        for (ChannelFit& ch : report->channels) {
          if (ch.experiment == static_cast<int>(e) && static_cast<int>(ch.channel) == c) {
            ch.outliers += static_cast<long>(marked.size());
          }
        }
        added += static_cast<long>(marked.size());
      }
      offset += n * d.num_channels();
    }
    if (added == 0) break;
    total += added;
    if (!ResolveLastStage(problem, x, kappa, options, "fit without the outliers", report, error)) {
      return false;
    }
  }
  if (total > 0) report->notes.push_back(OutlierNote(report->channels));
  return true;
}

// What multiple shooting cannot fit: a smoothed recorded voltage (its
// coefficients would need the voltage residuals in every window). "" when
// none.
std::string UnsupportedByWindows(const std::vector<ExperimentData>& data) {
  for (size_t e = 0; e < data.size(); ++e) {
    const std::string who = data.size() > 1 ? "experiment " + std::to_string(e) + ": " : "";
    if (data[e].fit_channel[2]) {
      return who + "multiple shooting does not fit a smoothed recorded voltage (voltage_input "
                   "resolved to \"smooth\"): set voltage_input to \"raw\"";
    }
  }
  return "";
}

// Profiles of the parameters named in options.profile, re-optimised at the
// last continuity weight.
void ShootingProfiles(ShootingProblem* problem, const std::vector<double>& x, double kappa,
                      const FitOptions& options, FitReport* report) {
  if (options.profile.parameters.empty()) return;
  std::string error;
  double objective = 0.0;
  if (!ShootingObjective(problem, x, kappa, options, &objective, nullptr, nullptr, &error)) {
    report->warnings.push_back("profiles not computed: " + error);
    return;
  }
  ProfileRefit refit;
  refit.refit = [&](int k, std::vector<double>* xx, double* cost, int* iterations,
                    std::string* why) {
    FitProgress where;
    where.start = report->best_start;
    where.stage = -2;
    const ShootingSolve s = SolveShooting(problem, xx, kappa, options, true, false, k, where);
    *iterations = s.iterations;
    if (!s.ok) {
      *why = s.message;
      return false;
    }
    double data_cost = 0.0;
    return ShootingObjective(problem, *xx, kappa, options, cost, &data_cost, nullptr, why);
  };
  refit.simulations = [&] { return problem->simulations(); };
  std::string why;
  if (problem->Evaluate(x.data(), true, &why)) {
    // The normal matrix at the estimate, once (the Jacobian is cached there).
    const ShootingProblem& at = *problem;
    std::vector<std::vector<double>> directions;
    for (int k = 0; k < at.num_parameters(); ++k) {
      directions.push_back(ShootingProfileDirection(at, x, kappa, k));
    }
    refit.direction = [directions](int k) { return directions[static_cast<size_t>(k)]; };
  }
  ProfileParameters(refit, problem->slots(), x, objective, options, report);
}

// Every start (one after another, or by options.run_starts), each
// recorded in report->starts; the best one's run in *best: kept from this
// process's own starts, or run again here if another process fitted it
// (RunShootingStart is a pure function of the start). False with *error if
// every start failed or the starts were not run.
bool BestShootingStart(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                       const FitOptions& options, FitReport* report, StartRun* best,
                       std::string* error) {
  std::vector<std::vector<double>> z_starts = StartPoints(slots, options);
  if (options.include_initial_guess && options.start_search.enabled) {
    SearchStart(data, slots, options, &z_starts[0], &report->start_search, &report->notes);
  }
  const size_t p = slots.size();
  // The best run fitted here: lowest cost, then lowest index.
  const StartFitter fit_one = [&](int i) {
    StartRun run = RunShootingStart(data, slots, z_starts[static_cast<size_t>(i)], i, options);
    StartOutcome o;
    o.report = run.report;
    o.z = z_starts[static_cast<size_t>(i)];
    if (run.x.size() >= p) std::copy(run.x.begin(), run.x.begin() + static_cast<long>(p), o.z.begin());
    const StartReport& b = best->report;
    if (run.report.ok && (!best->problem || run.report.cost < b.cost ||
                          (run.report.cost == b.cost && run.report.index < b.index))) {
      *best = std::move(run);
    }
    return o;
  };
  std::vector<StartOutcome> outcomes;
  if (!StartOutcomes(options, static_cast<int>(z_starts.size()), p, fit_one, &outcomes, error)) {
    return false;
  }
  double best_cost = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < outcomes.size(); ++i) {
    const StartReport& sr = outcomes[i].report;
    report->starts.push_back(sr);
    report->simulations += sr.simulations;
    if (sr.ok && sr.cost < best_cost) {
      best_cost = sr.cost;
      report->best_start = static_cast<int>(i);
      report->termination = sr.message;
    }
  }
  if (report->best_start < 0) {
    *error = "every start failed; first: " + report->starts.front().message;
    return false;
  }
  const int b = report->best_start;
  if (!best->problem || best->report.index != b) {
    *best = RunShootingStart(data, slots, z_starts[static_cast<size_t>(b)], b, options);
    if (!best->problem || !(best->report.cost == best_cost)) {
      *error = "start " + std::to_string(b) + " did not repeat its cost when run again";
      return false;
    }
  }
  return true;
}

}  // namespace

bool FitWithMultipleShooting(const std::vector<Experiment>& experiments,
                             std::vector<ExperimentData> data, std::vector<Slot> slots,
                             const FitOptions& options, FitReport* report, std::string* error) {
  (void)experiments;
  *error = UnsupportedByWindows(data);
  if (!error->empty()) return false;
  for (const Slot& s : slots) {
    if (IsInitialState(s.scenario_name)) {
      *error = "parameters: " + s.name +
               " cannot be fitted by multiple shooting: every window's start state "
               "(alpha, omega, c) is fitted already";
      return false;
    }
  }
  StartRun best;
  if (!BestShootingStart(data, slots, options, report, &best, error)) return false;
  report->iterations = best.report.iterations;
  ShootingProblem& problem = *best.problem;
  const double kappa = options.shooting.continuity.back();
  const long sims_before = problem.simulations();
  if (!DropShootingOutliers(&problem, options, kappa, &best.x, report, error)) return false;
  if (!ReweightShooting(&problem, options, kappa, &best.x, report, error)) return false;
  if (!ShootingUncertainty(&problem, best.x, kappa, options, report, error)) return false;
  report->residuals = problem.num_data_rows();
  for (ChannelFit& ch : report->channels) {
    ch.rmse = ShootingChannelRms(problem, ch.experiment, static_cast<int>(ch.channel));
  }
  for (size_t k = 0; k < report->parameters.size(); ++k) {
    report->parameters[k].initial = best.report.initial[k];
  }
  report->shooting = best.setup;
  ReportWindows(problem, best.x, &report->shooting);
  std::vector<Sensed> sensed;
  if (!ShootingTraces(problem, best.x, report, &sensed, error)) return false;
  // The adequacy tests on the windows' residuals at the estimate; the
  // fitted coordinates they spend: the parameters and the window states
  // less the continuity conditions that tie those (the first window's).
  if (!problem.Evaluate(best.x.data(), false, error)) return false;
  const bool identifiable = report->identifiable;
  AssessAdequacy(problem.experiments(),
                 std::max(problem.num_parameters(),
                          problem.num_coordinates() - problem.num_continuity_rows()),
                 FullLayoutResiduals(problem), sensed, options, report);
  report->identifiable = identifiable && report->adequate;
  ShootingProfiles(&problem, best.x, kappa, options, report);
  report->simulations += problem.simulations() - sims_before + problem.num_windows() +
                         report->start_search.simulations;
  return true;
}

}  // namespace stickslip::identify::internal
