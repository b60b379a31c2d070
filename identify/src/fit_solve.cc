// Stages 5-6 of Fit(): Ceres solves of the growing-horizon stages of one
// start, and the re-weighted final solve.
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <functional>
#include <mutex>
#include <optional>

#include <ceres/ceres.h>

#include "fit_stages.h"
#include "stickslip/format.h"
#include "stickslip/sensitivity.h"

namespace stickslip::identify::internal {

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Ceres reports an evaluation that fails (a start whose simulation fails at
// a trial point) through glog, straight to stderr. Fit reports such starts
// itself (StartReport::message), so while a solve runs only glog's fatal
// messages are let through; the level is restored when the last concurrent
// solve ends.
class QuietCeresLog {
 public:
  QuietCeresLog() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (Depth()++ == 0) {
      saved_ = FLAGS_minloglevel;
      FLAGS_minloglevel = std::max(saved_, static_cast<int>(google::GLOG_FATAL));
    }
  }
  ~QuietCeresLog() {
    std::lock_guard<std::mutex> lock(Mutex());
    if (--Depth() == 0) FLAGS_minloglevel = saved_;
  }
  QuietCeresLog(const QuietCeresLog&) = delete;
  QuietCeresLog& operator=(const QuietCeresLog&) = delete;

 private:
  static std::mutex& Mutex() {
    static std::mutex m;
    return m;
  }
  static int& Depth() {
    static int depth = 0;
    return depth;
  }
  static inline int saved_ = 0;
};

// FitOptions::progress as a Ceres callback.
class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(const FitOptions& options, FitProgress where)
      : options_(options), where_(where) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    where_.iteration = summary.iteration;
    where_.cost = summary.cost;
    options_.progress(where_);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const FitOptions& options_;
  FitProgress where_;
};

// Ends a solve after the iteration in which the job's budget stopped the
// runs (SimulatorOptions::budget: a limit reached, an interrupt): every
// evaluation after that fails, and Ceres would go on shrinking its trust
// region over failed steps, each a parallel round of runs.
class BudgetCallback : public ceres::IterationCallback {
 public:
  explicit BudgetCallback(const RunBudget& budget) : budget_(budget) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return budget_.stop.load(std::memory_order_relaxed) ? ceres::SOLVER_ABORT
                                                        : ceres::SOLVER_CONTINUE;
  }

 private:
  const RunBudget& budget_;
};

struct StageResult {
  bool ok{false};
  std::string message;
  double cost{0.0};
  int iterations{0};
  std::string termination;
};

// Box bounds through Ceres (projected steps). With bounds, Ceres' trust
// region tries each step by a projected line search that evaluates the
// gradient, i.e. the whole finite-difference Jacobian (2P + 1 runs), at
// every trial point; without, a trial costs one run. The first stage is
// short and needs the projection (from guesses a factor 2 off, b_m is
// pushed against 0 there). Later stages start from the previous stage's
// estimate, so there only bounds within 0.25 of z (25% of the initial
// value, or a factor 1.28 in log space) are given to Ceres; a trial
// beyond any other bound is rejected by TraceCostFunction without a
// simulation (the runs it saves: docs/identification.md, "Speed").
void SetBounds(const TraceProblem& problem, bool all_bounds, std::vector<double>* z,
               ceres::Problem* cp) {
  SetSlotBounds(problem.slots(), all_bounds, z->data(), cp);
}

// `fixed`: a slot held at its value in *z (profile likelihood), -1 none.
StageResult SolveStage(TraceProblem* problem, std::vector<double>* z,
                       const FitOptions& options, bool final_stage, bool all_bounds,
                       const FitProgress& where, int fixed = -1) {
  StageResult out;
  ceres::Problem::Options problem_options;
  ceres::Problem cp(problem_options);
  cp.AddResidualBlock(new TraceCostFunction(problem, options.loss, options.loss_scale),
                      nullptr, z->data());
  SetBounds(*problem, all_bounds, z, &cp);
  if (fixed >= 0 && problem->num_parameters() == 1) {
    cp.SetParameterBlockConstant(z->data());
  } else if (fixed >= 0) {
    cp.SetManifold(z->data(), new ceres::SubsetManifold(problem->num_parameters(), {fixed}));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  ConfigureSolver(options, final_stage, &so);
  ceres::Solver::Summary summary;
  RunCeresSolve(options, where, &so, &cp, &summary);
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

void SetSlotBounds(const std::vector<Slot>& slots, bool all_bounds, double* z,
                   ceres::Problem* cp) {
  for (size_t k = 0; k < slots.size(); ++k) {
    const Slot& s = slots[k];
    const double zk = z[k];
    const double near = 0.25;
    const int i = static_cast<int>(k);
    if (std::isfinite(s.z_lower) && (all_bounds || zk - s.z_lower < near)) {
      cp->SetParameterLowerBound(z, i, s.z_lower);
    }
    if (std::isfinite(s.z_upper) && (all_bounds || s.z_upper - zk < near)) {
      cp->SetParameterUpperBound(z, i, s.z_upper);
    }
  }
}

void ConfigureSolver(const FitOptions& options, bool final_stage, ceres::Solver::Options* so) {
  so->minimizer_type = ceres::TRUST_REGION;
  so->trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so->num_threads = 1;  // the parallelism is inside the cost function
  // The trust region lives in z itself, not in Jacobi-scaled coordinates:
  // z is already of order 1 for every parameter (ln x, or x / |initial|),
  // and a radius in z limits each step to a relative change of the
  // parameters. Jacobi scaling would instead let a weakly determined
  // parameter (b_m over a short horizon, whose column is small) take huge
  // steps along the valley of the cost.
  so->jacobi_scaling = false;
  so->max_num_iterations = options.max_iterations;
  // Earlier stages only have to land in the basin of the next one.
  so->function_tolerance = final_stage ? options.function_tolerance : 1e-5;
  so->gradient_tolerance = final_stage ? options.gradient_tolerance : 1e-10;
  so->parameter_tolerance = final_stage ? options.parameter_tolerance : 1e-7;
  so->logging_type = ceres::SILENT;
  so->minimizer_progress_to_stdout = false;
}

void RunCeresSolve(const FitOptions& options, const FitProgress& where,
                   ceres::Solver::Options* so, ceres::Problem* problem,
                   ceres::Solver::Summary* summary) {
  ProgressCallback progress(options, where);
  if (options.progress) so->callbacks.push_back(&progress);
  std::optional<BudgetCallback> budget;
  if (options.simulator.budget != nullptr) {
    budget.emplace(*options.simulator.budget);
    so->callbacks.push_back(&*budget);
  }
  {
    QuietCeresLog quiet;
    ceres::Solve(*so, problem, summary);
  }
  so->callbacks.clear();
}

void RecordGrowth(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                  const std::vector<double>& z, const SimulatorOptions& simulator,
                  const char* at, double horizon, MethodChoice* choice, long* simulations) {
  HybridSimulator sim;
  choice->checked = false;
  choice->at = at;
  choice->horizon = horizon;
  for (size_t e = 0; e < data.size(); ++e) {
    const ExperimentData& x = data[e];
    // The run starts where SimulateSensed starts it: the origin, or the
    // first sensed instant of an estimated start.
    const double t0 = x.start == StartState::kEstimate ? x.trace->t.front() : 0.0;
    const double length = x.trace->t.back() - t0;
    if (!(length > 0.0)) continue;
    Scenario s = SlotScenario(x.scenario, static_cast<int>(e), slots, z.data());
    s.voltage = TimeShifted(s.voltage, t0);
    s.t_a = length;
    LyapunovOptions lo;
    lo.transient = 0.0;
    lo.duration = length;
    lo.interval = std::min(0.1, length / (2.0 * lo.batches));
    lo.tight_factor = 10.0;  // the separation 1e-7 against rtol 1e-11: far apart
    const LyapunovEstimate est = EstimateLyapunov(s, simulator, lo, &sim);
    *simulations += est.simulations;
    if (!est.ok) continue;
    const double growth = est.exponent * (est.to - est.from);
    if (!choice->checked || growth > choice->growth) {
      choice->checked = true;
      choice->growth = growth;
      choice->lyapunov_exponent = est.exponent;
      choice->record_length = est.to - est.from;
    }
  }
}

// The shortest stage whose estimate is checked for predictability: over
// the first 0.1-0.2 s b_m and k_e are barely seen (their SEs there are
// 5-10x the final ones), so the trajectory of such an estimate says
// little about the record's.
constexpr double kCheckHorizon = 0.25;

StartReport RunStart(TraceProblem* problem, int index, const std::vector<double>& horizons,
                     const FitOptions& options, std::vector<double>* z, size_t end_stage) {
  StartReport sr;
  sr.index = index;
  sr.from_initial_guess = options.include_initial_guess && index == 0;
  for (const Slot& slot : problem->slots()) {
    sr.initial.push_back(slot.ToPhysical((*z)[sr.initial.size()]));
  }
  sr.ok = true;
  ContinueStart(problem, horizons, options, z, &sr, end_stage);
  return sr;
}

void ContinueStart(TraceProblem* problem, const std::vector<double>& horizons,
                   const FitOptions& options, std::vector<double>* z, StartReport* report,
                   size_t end_stage) {
  const auto t0 = std::chrono::steady_clock::now();
  const long sims0 = problem->simulations();
  const std::vector<Slot>& slots = problem->slots();
  StartReport& sr = *report;
  const int index = sr.index;
  long growth_sims = 0;  // the predictability checks' runs
  const size_t end = std::min(end_stage, horizons.size());
  // A start (or its continuation) begun after the job's budget stopped
  // the runs fails at once.
  const RunBudget* budget = options.simulator.budget;
  if (budget != nullptr && budget->stop.load(std::memory_order_relaxed)) {
    sr.ok = false;
    sr.message = "stopped: the job's budget is exhausted";
  }
  for (size_t st = sr.stages.size(); sr.ok && st < end; ++st) {
    problem->SetHorizon(horizons[st]);
    const auto stage_start = std::chrono::steady_clock::now();
    const long stage_sims = problem->simulations();
    FitProgress where;
    where.start = index;
    where.stage = static_cast<int>(st);
    where.horizon = horizons[st];
    const StageResult r =
        SolveStage(problem, z, options, st + 1 == horizons.size(), st == 0, where);
    StageReport stage;
    stage.horizon = horizons[st];
    stage.iterations = r.iterations;
    stage.simulations = problem->simulations() - stage_sims;
    stage.cost = r.cost;
    stage.wall_seconds = SecondsSince(stage_start);
    sr.stages.push_back(stage);
    sr.iterations += std::max(r.iterations, 0);
    if (!r.ok) {
      sr.ok = false;
      sr.message = "stage " + std::to_string(st + 1) + " (horizon " +
                   FormatNumber(horizons[st], 6) + " s) failed: " + r.message;
      break;
    }
    sr.cost = r.cost;
    sr.message = r.termination;
    // kAuto: a stage of at least kCheckHorizon whose estimate says the
    // whole record is beyond the predictability bound ends single shooting
    // (the caller refits by multiple shooting from this estimate).
    if (options.method == FitMethod::kAuto && st + 1 < horizons.size() &&
        horizons[st] >= kCheckHorizon) {
      long sims = 0;
      RecordGrowth(problem->experiments(), slots, *z, options.simulator, "stage", horizons[st],
                   &sr.check, &sims);
      growth_sims += sims;
      if (sr.check.checked && sr.check.growth > options.max_growth) {
        sr.unpredictable = true;
        break;
      }
    }
  }
  sr.estimate.clear();
  for (size_t k = 0; k < slots.size(); ++k) sr.estimate.push_back(slots[k].ToPhysical((*z)[k]));
  sr.simulations += problem->simulations() - sims0 + growth_sims;
  sr.wall_seconds += SecondsSince(t0);
}

bool StartOutcomes(const FitOptions& options, int n, size_t z_size, const StartFitter& fit_one,
                   std::vector<StartOutcome>* outcomes, std::string* error) {
  if (!options.run_starts) {
    for (int i = 0; i < n; ++i) outcomes->push_back(fit_one(i));
    return true;
  }
  outcomes->assign(static_cast<size_t>(n), StartOutcome{});
  if (!options.run_starts(n, fit_one, outcomes)) {
    *error = "stopped: the starts' outcomes were not returned";
    return false;
  }
  for (int i = 0; i < n; ++i) {
    if (outcomes->size() != static_cast<size_t>(n) ||
        (*outcomes)[static_cast<size_t>(i)].report.index != i ||
        (*outcomes)[static_cast<size_t>(i)].z.size() != z_size) {
      *error = "run_starts returned no outcome of start " + std::to_string(i);
      return false;
    }
  }
  return true;
}

bool SolveHeld(TraceProblem* problem, std::vector<double>* z, const FitOptions& options,
               int fixed, double* objective, int* iterations, std::string* error) {
  FitProgress where;
  where.stage = -2;
  where.horizon = problem->horizon();
  const StageResult r = SolveStage(problem, z, options, true, false, where, fixed);
  *iterations = std::max(r.iterations, 0);
  if (!r.ok) {
    *error = r.message;
    return false;
  }
  *objective = r.cost;
  return true;
}

bool TraceObjective(TraceProblem* problem, const std::vector<double>& z,
                    const FitOptions& options, double* objective, std::string* error) {
  std::vector<double> r(static_cast<size_t>(problem->num_residuals()));
  if (!problem->Residuals(z.data(), r.data(), error)) return false;
  const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options.loss, options.loss_scale);
  RobustifyResiduals(loss.get(), static_cast<int>(r.size()), r.data(), nullptr);
  double ss = 0.0;
  for (double v : r) ss += v * v;
  *objective = 0.5 * ss;
  return true;
}

double ChannelRms(const TraceProblem& problem, const std::vector<double>& r, int e, int c) {
  const ExperimentData& x = problem.experiments()[static_cast<size_t>(e)];
  const int n = problem.samples(e);
  const int first = problem.channel_offset(e, c);
  // Weighted: a run of identical encoder readings counts once.
  double ss = 0.0, ww = 0.0;
  for (int i = 0; i < n; ++i) {
    ss += r[static_cast<size_t>(first + i)] * r[static_cast<size_t>(first + i)];
    ww += x.Weight(c, i) * x.Weight(c, i);
  }
  return std::sqrt(ss / std::max(ww, 1.0)) * x.sigma[c];
}

namespace {

// k with 2 (1 - Phi(k)) = p (bisection on erfc).
double TwoSidedQuantile(double p) {
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Marks the outliers of channel c of experiment e; returns how many new.
long MarkOutliers(TraceProblem* problem, const std::vector<double>& r, int e, int c,
                  double false_alarms) {
  const ExperimentData& x = problem->experiments()[static_cast<size_t>(e)];
  const std::vector<int> marked = OutlierSamples(
      r.data() + problem->channel_offset(e, c), problem->samples(e),
      [&](int i) { return x.Weight(c, i); }, false_alarms);
  for (int i : marked) problem->set_weight(e, c, i, 0.0);
  return static_cast<long>(marked.size());
}

}  // namespace

std::vector<int> OutlierSamples(const double* r, int n, const std::function<double(int)>& weight,
                                double false_alarms) {
  std::vector<double> a;
  for (int i = 0; i < n; ++i) {
    const double w = weight(i);
    if (w > 0.0) a.push_back(std::fabs(r[i]) / w);
  }
  if (a.size() < 10) return {};
  std::nth_element(a.begin(), a.begin() + static_cast<long>(a.size() / 2), a.end());
  const double robust = std::max(1.4826 * a[a.size() / 2], 1.0);
  const double k = TwoSidedQuantile(false_alarms / static_cast<double>(a.size()));
  auto beyond = [&](int i) {
    const double w = weight(i);
    return w > 0.0 && std::fabs(r[i]) / w > k * robust;
  };
  // An outlier is isolated (a spike); a run of samples beyond the tail is
  // a misfit for the adequacy tests to report, not noise to drop. And
  // more than 0.5% of a channel beyond it is a misfit too.
  std::vector<int> marked;
  for (int i = 0; i < n; ++i) {
    if (beyond(i) && !(i > 0 && beyond(i - 1)) && !(i + 1 < n && beyond(i + 1))) {
      marked.push_back(i);
    }
  }
  if (static_cast<double>(marked.size()) > 0.005 * static_cast<double>(a.size())) return {};
  return marked;
}

std::string OutlierNote(const std::vector<ChannelFit>& channels) {
  std::string s;
  for (const ChannelFit& ch : channels) {
    if (ch.outliers == 0) continue;
    s += (s.empty() ? "" : ", ") + std::to_string(ch.outliers) + " " + ChannelName(ch.channel) +
         (channels.back().experiment > 0 ? "[" + std::to_string(ch.experiment) + "]" : "");
  }
  return s.empty() ? s
                   : "outliers dropped (residuals beyond the Gaussian tail of the robust noise "
                     "level, e.g. current spikes): " + s + " samples";
}

bool DropOutliers(TraceProblem* problem, const FitOptions& options, std::vector<double>* z,
                  FitReport* report, std::string* error) {
  if (!(options.outlier_false_alarms > 0.0)) return true;
  long total = 0;
  for (int round = 0; round < 3; ++round) {
    std::vector<double> r(static_cast<size_t>(problem->num_residuals()));
    if (!problem->Residuals(z->data(), r.data(), error)) return false;
    long added = 0;
    for (ChannelFit& ch : report->channels) {
      const int c = static_cast<int>(ch.channel);
      const long k = MarkOutliers(problem, r, ch.experiment, c, options.outlier_false_alarms);
      ch.outliers += k;
      added += k;
    }
    if (added == 0) break;
    total += added;
    FitProgress where;
    where.start = report->best_start;
    where.stage = -1;
    where.horizon = problem->horizon();
    const StageResult rs = SolveStage(problem, z, options, true, false, where);
    report->iterations += std::max(rs.iterations, 0);
    if (!rs.ok) {
      *error = "fit without the outliers failed: " + rs.message;
      return false;
    }
    report->termination = rs.termination;
  }
  if (total > 0) report->notes.push_back(OutlierNote(report->channels));
  return true;
}

bool Reweight(TraceProblem* problem, const FitOptions& options, std::vector<double>* z,
              FitReport* report, std::string* error) {
  std::vector<double> r(static_cast<size_t>(problem->num_residuals()));
  if (!problem->Residuals(z->data(), r.data(), error)) return false;
  const bool any_estimated = std::any_of(report->channels.begin(), report->channels.end(),
                                         [](const ChannelFit& c) { return c.sigma_estimated; });
  if (!any_estimated) return true;
  const int p = problem->num_parameters();
  const double dof =
      static_cast<double>(problem->num_residuals() - p) / problem->num_residuals();
  // Only the relative weights of the channels move the estimate (a common
  // factor does not); re-solve only if they changed by more than 1.5x.
  double lowest = std::numeric_limits<double>::infinity(), highest = 0.0;
  for (ChannelFit& ch : report->channels) {
    const int c = static_cast<int>(ch.channel);
    double sigma = ch.sigma;
    if (ch.sigma_estimated) {
      sigma = ChannelRms(*problem, r, ch.experiment, c) / std::sqrt(dof);
      if (!(sigma > 0.0)) sigma = ch.sigma;
    }
    lowest = std::min(lowest, sigma / ch.sigma);
    highest = std::max(highest, sigma / ch.sigma);
    problem->set_sigma(ch.experiment, c, sigma);
    ch.sigma = sigma;
  }
  StageResult rs;
  rs.ok = true;
  rs.termination = report->termination;
  if (highest > 1.5 * lowest) {
    FitProgress where;
    where.start = report->best_start;
    where.stage = -1;
    where.horizon = problem->horizon();
    rs = SolveStage(problem, z, options, true, false, where);
  }
  report->iterations += std::max(rs.iterations, 0);
  if (!rs.ok) {
    *error = "re-weighted fit failed: " + rs.message;
    return false;
  }
  report->termination = rs.termination;
  return true;
}

}  // namespace stickslip::identify::internal
