#include "job_kinds.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>

#include "distributed_search.h"
#include "errors.h"
#include "fields.h"
#include "job_common.h"
#include "json_libsim.h"
#include "json_optimize.h"
#include "input_limits.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/format.h"
#include "stickslip/optimize/design.h"

// The report structs written whole, as nlohmann's to_json (found by ADL).
namespace stickslip::optimize {

using cli::Json;

void to_json(Json& j, const ConstraintValues& x) {
  j = Json{STICKSLIP_MEMBERS(peak, rms, power, feasible, violation)};
}

void to_json(Json& j, const LocalRun& x) {
  j = Json{STICKSLIP_MEMBERS(start, start_objective, end_objective, iterations, termination)};
}

void to_json(Json& j, const HistoryEntry& x) {
  j = Json{STICKSLIP_MEMBERS(evaluation, stage, objective, best)};
}

}  // namespace stickslip::optimize

namespace stickslip::cli {

namespace fs = std::filesystem;
using optimize::DesignProblem;
using optimize::DesignResult;
using optimize::FamilyKind;
using optimize::ObjectiveKind;
using optimize::ProfileFamily;
using optimize::Score;
using optimize::SearchOptions;

namespace {

// "name": [lower, upper]
void ReadBound(JsonObject& bounds, const std::string& key, double* lower, double* upper) {
  std::vector<double> pair;
  if (!bounds.ReadNumberArray(key, &pair)) return;
  const std::string field = bounds.FieldName(key);
  if (pair.size() != 2) {
    throw InputError("field \"" + field + "\" must be [lower, upper], got " +
                     std::to_string(pair.size()) + " numbers");
  }
  if (pair[0] > pair[1]) {
    throw InputError(field + " = [" + FormatNumber(pair[0]) + ", " + FormatNumber(pair[1]) +
                     "]: lower bound " + FormatNumber(pair[0]) + " > upper bound " +
                     FormatNumber(pair[1]));
  }
  *lower = pair[0];
  *upper = pair[1];
}

// {"type": type, the keys of that type's table}.
template <typename T>
Json TypedToJson(const TypedTables<T>& tables, const std::string& type, const T& t) {
  Json j{{"type", type}};
  for (const auto& [name, table] : tables) {
    if (name == type) WriteFields(table, t, &j);
  }
  return j;
}

// Reads the object `o` of a type of `tables` (ReadType) into *t, whose
// *kind becomes kinds[type]; `what` names it in messages.
template <typename T, typename K>
void ReadTyped(JsonObject& o, const TypedTables<T>& tables, bool required, const K* kinds,
               K* kind, const std::string& what, T* t) {
  const size_t type = ReadType(o, tables, required);
  *kind = kinds[type];
  ReadFields(o, tables[type].second, t);
  CheckOtherTypes(o, tables, type, what, false);
  o.CheckNoUnknownKeys();
}

constexpr FamilyKind kFamilyKinds[] = {FamilyKind::kSine, FamilyKind::kFourier,
                                       FamilyKind::kPiecewiseLinear};

// The keys of each family type, in kFamilyKinds order. Reading "bounds"
// (always, after the size key) sets the default bounds of the family's
// size for a supply of `v_max` volts, then the bounds given: group keys
// first ("a", "b", "knot": every a_k, b_k, knot_i), then single
// parameters, which override them.
TypedTables<ProfileFamily> FamilyTables(double v_max) {
  using F = ProfileFamily;
  auto read = [v_max](JsonObject& f, F* family) {
    *family = F::Default(family->kind, v_max,
                         family->kind == FamilyKind::kFourier ? family->harmonics : family->knots);
    std::optional<JsonObject> b = f.ReadObject("bounds");
    if (!b) return;
    const std::vector<std::string> names = family->Names();
    auto group = [&](const std::string& key, const std::string& prefix) {
      if (!b->Has(key)) return;
      double lo = std::numeric_limits<double>::quiet_NaN(), hi = 0.0;
      ReadBound(*b, key, &lo, &hi);
      for (size_t i = 0; i < names.size(); ++i) {
        if (names[i].rfind(prefix, 0) == 0 && names[i].size() > prefix.size() &&
            std::isdigit(static_cast<unsigned char>(names[i][prefix.size()]))) {
          family->lower[i] = lo;
          family->upper[i] = hi;
        }
      }
    };
    if (family->kind == FamilyKind::kFourier) {
      group("a", "a");
      group("b", "b");
    }
    if (family->kind == FamilyKind::kPiecewiseLinear) group("knot", "knot");
    for (size_t i = 0; i < names.size(); ++i) ReadBound(*b, names[i], &family->lower[i], &family->upper[i]);
    b->CheckNoUnknownKeys();
  };
  const Json pair{{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2},
                  {"maxItems", 2}, {"description", "[lower, upper]"}};
  Field<F> bounds = Custom<F>(
      "bounds", Json{{"type", "object"}, {"additionalProperties", pair}},
      "[lower, upper] of each parameter, or of a group (\"a\", \"b\", \"knot\"); absent: defaults from the budget",
      read, [](const F& f, Json* j) {
        Json& bounds = (*j)["bounds"] = Json::object();
        const std::vector<std::string> names = f.Names();
        for (size_t i = 0; i < f.lower.size(); ++i) bounds[names[i]] = Json::array({f.lower[i], f.upper[i]});
      });
  bounds.no_schema_default = true;
  const FieldTable<F> tables[] = {
      {bounds},
      {Integer("harmonics", &F::harmonics, 1, 50, "fourier: K"), bounds},
      {Integer("knots", &F::knots, 2, 200, "piecewise_linear: knots per period"), bounds}};
  TypedTables<F> typed;
  for (size_t i = 0; i < std::size(kFamilyKinds); ++i) {
    typed.push_back({optimize::FamilyKindName(kFamilyKinds[i]), tables[i]});
  }
  return typed;
}

ProfileFamily ReadFamily(JsonObject& top, double v_max) {
  std::optional<JsonObject> f = top.ReadObject("family");
  if (!f) {
    throw InputError("field \"family\" is required: {\"type\": \"sine\" | \"fourier\" | \"piecewise_linear\", ...}");
  }
  ProfileFamily family;
  ReadTyped(*f, FamilyTables(v_max), true, kFamilyKinds, &family.kind, "family", &family);
  Validate(family, "family: ");
  return family;
}

// The keys of each objective type, stick_time first.
TypedTables<DesignProblem> ObjectiveTables() {
  using P = DesignProblem;
  using F = optimize::FisherOptions;
  return {
      {optimize::ObjectiveKindName(ObjectiveKind::kStickTime),
       {Number("t_skip", &P::t_skip, "s", Ge(0), "stick_time: count stick only in [t_skip, t_a]")}},
      {optimize::ObjectiveKindName(ObjectiveKind::kDOptimal),
       {Lift(&P::fisher,
             Custom<F>("parameters", Json{{"type", "array"}, {"items", {{"type", "string"}}}},
                       "d_optimal: model parameters, in log coordinates",
                       [](JsonObject& o, F* f) { o.ReadNames("parameters", &f->parameters); },
                       [](const F& f, Json* j) { (*j)["parameters"] = f.parameters; })),
        Lift(&P::fisher, Number("sample_rate", &F::sample_rate, "Hz", Gt(0), "d_optimal: sampling rate")),
        Lift(&P::fisher, Number("sigma_current", &F::sigma_current, "A", Ge(0),
                                "d_optimal: current noise; 0 = not measured")),
        Lift(&P::fisher, Number("sigma_angle", &F::sigma_angle, "rad", Ge(0),
                                "d_optimal: angle noise; 0 = not measured")),
        Lift(&P::fisher, Number("relative_step", &F::relative_step, "", Gt(0).Lt(0.1),
                                "d_optimal: finite-difference step in ln θ"))}}};
}

constexpr ObjectiveKind kObjectiveKinds[] = {ObjectiveKind::kStickTime, ObjectiveKind::kDOptimal};

// The "objective" object (absent: least stick time).
void ReadObjective(JsonObject& top, DesignProblem* out) {
  if (std::optional<JsonObject> o = top.ReadObject("objective")) {
    ReadTyped(*o, ObjectiveTables(), /*required=*/false, kObjectiveKinds, &out->objective,
              "objective", out);
  }
}

Json RobustnessToJson(const optimize::Robustness& x, const SearchOptions& search) {
  return Json{STICKSLIP_MEMBERS(passed, rtol, tight_rtol, objective, objective_tight, relative_change)
              {"tolerance", search.robust_tolerance}, {"fd_step_change", x.step_change},
              {"fd_step_tolerance", search.robust_step_tolerance}, STICKSLIP_MEMBERS(candidates_tried)};
}

// A profile's score under problem `p` (stick times; ln det and standard
// errors for d_optimal; the budget's constraint values).
Json ScoreToJson(const DesignProblem& p, const Score& x) {
  Json j{STICKSLIP_MEMBERS(ok, objective, stick_time, stick_time_total, stick_episodes)};
  if (p.objective == ObjectiveKind::kDOptimal) {
    j["log_det_fisher"] = NumberOrNull(x.log_det);
    Json se = Json::object(), abs = Json::object();
    for (size_t i = 0; i < x.relative_std_errors.size() && i < p.fisher.parameters.size(); ++i) {
      double theta = 0.0;
      GetModelParameter(p.scenario.model, p.fisher.parameters[i], &theta);
      se[p.fisher.parameters[i]] = NumberOrNull(x.relative_std_errors[i]);
      abs[p.fisher.parameters[i]] = NumberOrNull(theta * x.relative_std_errors[i]);
    }
    j["relative_std_errors"] = std::move(se);
    j["std_errors"] = std::move(abs);
  }
  j["constraints"] = x.constraints;
  return j;
}

// The design problem from the top level of an optimize job: the scenario
// and "solver" (json_libsim.h), "budget" (required, at least one limit),
// "family" (required; default bounds from the budget's peak voltage, or
// twice its RMS voltage, or 24 V) and "objective" (default: least stick
// time). The whole problem is checked by ParseOptimize, after the rest of
// the job.
DesignProblem ReadDesignProblem(JsonObject& top, const fs::path& job_dir) {
  DesignProblem problem;
  problem.scenario = ReadScenario(top, job_dir);
  problem.simulator = ReadSolverOptions(top);

  if (ReadObjectFields(top, "budget", BudgetTable(), &problem.budget)) {
    Validate(problem.budget, "budget.");
  }
  if (!problem.budget.HasAny()) {
    throw InputError(
        "no supply budget: give \"budget\" with at least one of \"v_peak\" [V], \"v_rms\" [V], \"p_mean\" [W]; without a limit on what the supply can give the answer is trivially full voltage all the time");
  }
  const double v_max = std::isfinite(problem.budget.v_peak)  ? problem.budget.v_peak
                       : std::isfinite(problem.budget.v_rms) ? 2.0 * problem.budget.v_rms
                                                             : 24.0;
  problem.family = ReadFamily(top, v_max);

  ReadObjective(top, &problem);
  // A D-optimal design samples each candidate's sensitivities at
  // sample_rate over the horizon: a table like a trace's, bounded the same.
  if (problem.objective == ObjectiveKind::kDOptimal &&
      !(problem.scenario.t_a * problem.fisher.sample_rate <= kMaxOutputRows)) {
    throw InputError("objective.sample_rate = " + FormatNumber(problem.fisher.sample_rate) +
                     ": more than " + FormatNumber(kMaxOutputRows) + " samples for t_a = " +
                     FormatNumber(problem.scenario.t_a) + " s");
  }
  return problem;
}

// type and the settings of that objective.
Json ObjectiveToJson(const DesignProblem& p) {
  return TypedToJson(ObjectiveTables(), optimize::ObjectiveKindName(p.objective), p);
}

// Adds a design's outcome to `out` (an object): when r.ok, profile,
// best_parameters, objective (with value, baseline and, for stick time,
// reduction), best, constraints (with limits), baseline (with its profile),
// robustness; always evaluations, simulations, wall_seconds, threads,
// local_runs, history. `search` is what the search ran with.
void WriteDesignResult(const DesignProblem& problem, const SearchOptions& search,
                       const DesignResult& r, Json* out) {
  Json& j = *out;
  if (r.ok) {
    j["profile"] = VoltageToJson(r.profile);
    Json params = Json::object();
    for (size_t i = 0; i < r.names.size(); ++i) params[r.names[i]] = r.best_parameters[i];
    j["best_parameters"] = std::move(params);
    j["objective"] = ObjectiveToJson(problem);
    j["objective"]["value"] = NumberOrNull(r.best.objective);
    j["objective"]["baseline"] = NumberOrNull(r.baseline.objective);
    if (problem.objective == ObjectiveKind::kStickTime && r.baseline.stick_time > 0.0) {
      j["objective"]["reduction"] = 1.0 - r.best.stick_time / r.baseline.stick_time;
    }
    j["best"] = ScoreToJson(problem, r.best);
    j["constraints"] = j["best"]["constraints"];
    j["constraints"]["limits"] = FieldsToJson(BudgetTable(), problem.budget);
    j["baseline"] = ScoreToJson(problem, r.baseline);
    j["baseline"]["profile"] = VoltageToJson(problem.scenario.voltage);
    j["robustness"] = RobustnessToJson(r.robustness, search);
  }
  j["evaluations"] = r.evaluations;
  j["simulations"] = r.simulations;
  j["wall_seconds"] = r.wall_seconds;
  j["threads"] = r.threads;
  j["local_runs"] = r.local_runs;
  j["history"] = r.history;
}

struct OptimizeOutput {
  bool plot{true};
  double sample_interval{0.002};  // best_trajectory.csv rows [s]
};

FieldTable<OptimizeOutput> OptimizeOutputTable() {
  using O = OptimizeOutput;
  return {Bool("plot", &O::plot, "draw profile.png and convergence.png"),
          Number("sample_interval", &O::sample_interval, "s", Gt(0),
                 "rows of best_trajectory.csv every this many seconds")};
}

class OptimizeJob : public JobBase {
 public:
  using JobBase::JobBase;
  std::string kind() const override { return "optimize"; }

  std::string Describe() const override {
    std::ostringstream os;
    os << "optimize " << optimize::ObjectiveKindName(problem_.objective) << ", "
       << optimize::FamilyKindName(problem_.family.kind) << " family ("
       << problem_.family.size() << " parameters), budget";
    if (std::isfinite(problem_.budget.v_peak)) os << " v_peak " << FormatNumber(problem_.budget.v_peak) << " V";
    if (std::isfinite(problem_.budget.v_rms)) os << " v_rms " << FormatNumber(problem_.budget.v_rms) << " V";
    if (std::isfinite(problem_.budget.p_mean)) os << " p_mean " << FormatNumber(problem_.budget.p_mean) << " W";
    os << ", " << DescribeFriction(problem_.scenario.model) << ", t_a = "
       << FormatNumber(problem_.scenario.t_a) << " s, " << search_.global_samples
       << " global samples + " << search_.local_starts << " local starts";
    return os.str();
  }

  Json Resolved(const RunContext& ctx) const override {
    Json j = ResolvedHead(problem_.scenario, /*resolve_defaults=*/false, problem_.simulator);
    const optimize::ProfileFamily& family = problem_.family;
    j["family"] = TypedToJson(FamilyTables(0.0), optimize::FamilyKindName(family.kind), family);
    j["budget"] = FieldsToJson(BudgetTable(), problem_.budget);
    j["objective"] = ObjectiveToJson(problem_);
    j["search"] = FieldsToJson(SearchTable(), search_);
    j["search"]["threads"] = Threads(ctx);
    j["output"] = FieldsToJson(OptimizeOutputTable(), output_);
    return WithLimits(std::move(j));
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;
  // A worker's part: the same design, whose global stage it serves.
  void Serve(const RunContext& ctx) override { optimize::Optimize(problem_, Search(ctx)); }
  std::optional<ThreadSetting> OwnThreads() const override {
    return ThreadSetting{"search.threads", search_.threads};
  }

  // The search in this run: --threads, and under mpirun the global stage
  // spread over the processes (one point per work item).
  SearchOptions Search(const RunContext& ctx) const {
    SearchOptions search = search_;
    search.threads = Threads(ctx);
    if (IsDistributed(ctx)) {
      search.run_global = DistributedPoints(ctx, context_.job_file.string(), search.threads);
    }
    return search;
  }
  SimulationResult SimulateBest(const DesignResult& r) const;
  void WritePlots(const fs::path& staging, const DesignResult& r,
                  const SimulationResult& best, const RunContext& ctx) const;

  DesignProblem problem_;
  SearchOptions search_;
  OptimizeOutput output_;
};

RunReport OptimizeJob::Run(const fs::path& staging, const RunContext& ctx) {
  const SearchOptions search = Search(ctx);
  if (!ctx.quiet) *ctx.err << "optimize: " << Describe() << "\n";
  // The budget (limits) bounds a run on one process (SCHEMA.md).
  BudgetWatch watch(limits_, ctx.stop);
  DesignProblem problem = problem_;
  if (!IsDistributed(ctx)) problem.simulator.budget = watch.budget();
  const DesignResult r = optimize::Optimize(problem, search);
  watch.ThrowIfExhausted("during the search");

  Json j = ResultHead(r.ok, r.message);
  WriteDesignResult(problem_, search, r, &j);
  j["scenario"] = Resolved(ctx);
  WriteTextFile(staging / "result.json", DumpJson(j));
  WriteTextFile(staging / "history.csv",
                CsvTable("evaluation,stage,objective,best", r.history,
                         [](const optimize::HistoryEntry& h) {
                           return CsvRow(h.evaluation, h.stage, h.objective,
                                         std::isfinite(h.best) ? h.best : NAN);
                         }));
  // The best profile once more with a trajectory, for the plot and CSV.
  const SimulationResult best_run = r.ok ? SimulateBest(r) : SimulationResult{};
  if (r.ok && best_run.ok) {
    WriteTextFile(staging / "best_trajectory.csv",
                  CsvTable("t,v,omega,c,mode", best_run.trajectory, [](const Sample& x) {
                    return CsvRow(x.t, x.v, x.omega, x.c, ModeName(x.mode));
                  }));
    if (output_.plot) WritePlots(staging, r, best_run, ctx);
  }

  return {r.ok,
          r.ok ? "optimize: " + r.message + "; " + std::to_string(r.evaluations) +
                     " evaluations, " + FixedSeconds(r.wall_seconds, 1)
               : "optimize failed: " + r.message,
          r.evaluations, r.evaluations};
}

SimulationResult OptimizeJob::SimulateBest(const DesignResult& r) const {
  Scenario sc = problem_.scenario;
  sc.voltage = r.profile;
  RecordOptions record;
  const double dt = output_.sample_interval;
  for (long i = 0; static_cast<double>(i) * dt < sc.t_a; ++i) record.sample_times.push_back(static_cast<double>(i) * dt);
  record.sample_times.push_back(sc.t_a);
  return Simulate(sc, problem_.simulator, record);
}

void OptimizeJob::WritePlots(const fs::path& staging, const DesignResult& r,
                             const SimulationResult& best, const RunContext& ctx) const {
  const double t_a = problem_.scenario.t_a;
  std::ostringstream gp;
  WriteShadedTimePlotHeader(gp, "profile", 1300, 0.0, t_a, best.stick_episodes);
  std::ostringstream title;
  title << "best " << optimize::FamilyKindName(problem_.family.kind) << " profile, "
        << DescribeFriction(problem_.scenario.model) << ": stick time "
        << FormatNumber(std::round(r.best.stick_time * 1e6) / 1e6) << " s (shaded; baseline "
        << FormatNumber(std::round(r.baseline.stick_time * 1e6) / 1e6) << " s), peak "
        << FormatNumber(std::round(r.best.constraints.peak * 1e4) / 1e4) << " V, rms "
        << FormatNumber(std::round(r.best.constraints.rms * 1e4) / 1e4) << " V";
  // A third panel zooms into the first second (or the whole horizon if
  // shorter), where the waveform and the stick episodes can be told apart.
  const double zoom = std::min(t_a, 1.0);
  gp << "set multiplot layout 3,1 title " << GnuplotQuote(title.str()) << "\n"
     << "set key top right opaque\n"
     << "set format x \"\"\n"
     << "set ylabel \"v [V]\"\n"
     << "plot \"best_trajectory.csv\" skip 1 using 1:2 with lines lw 1 lc rgb \"#762a83\" title \"v\", \\\n"
     << "     keyentry with boxes fillstyle solid 0.6 lc rgb \"#f4a582\" title \"stick\"\n"
     << "set format x \"%g\"\nset xlabel \"t [s]\"\n"
     << "set ylabel \"dα/dt [rad/s]\"\n"
     << "plot \"best_trajectory.csv\" skip 1 using 1:3 with lines lw 1 lc rgb \"#2166ac\" title \"dα/dt\"\n"
     << "set xrange [0:" << FormatNumber(zoom) << "]\n"
     << "set ylabel \"v [V]\"\nset y2label \"dα/dt [rad/s]\"\nset ytics nomirror\nset y2tics\n"
     << "set title \"zoom: first " << FormatNumber(zoom) << " s\"\n"
     << "plot \"best_trajectory.csv\" skip 1 using 1:2 axes x1y1 with lines lw 1.5 lc rgb \"#762a83\" title \"v\", \\\n"
     << "     \"best_trajectory.csv\" skip 1 using 1:3 axes x1y2 with lines lw 1 lc rgb \"#2166ac\" title \"dα/dt\"\n"
     << "unset multiplot\n";
  WriteAndRunGnuplot(staging, "profile", gp.str(), *ctx.err);

  std::ostringstream cg;
  cg << GnuplotHeader("convergence", 1200, 700, 11)
     << "set datafile separator \",\"\n"
     << "set datafile missing \"nan\"\n"
     << "set grid lc rgb \"#dddddd\"\n"
     << "set xlabel \"evaluation\"\n"
     << "set ylabel " << GnuplotQuote(problem_.objective == ObjectiveKind::kStickTime
                                          ? "stick time [s]"
                                          : "-ln det F") << "\n"
     << "set key top right opaque\n"
     << "set title " << GnuplotQuote("convergence: " + std::to_string(r.evaluations) +
                                     " evaluations, best " + FormatNumber(std::round(r.best.objective * 1e6) / 1e6)) << "\n"
     << "plot \"history.csv\" skip 1 using 1:($3 < " << FormatNumber(r.baseline.objective + 10.0 * std::max(1.0, std::fabs(r.baseline.objective)))
     << " ? $3 : 1/0) with points pt 7 ps 0.5 lc rgb \"#999999\" title \"evaluation\", \\\n"
     << "     \"history.csv\" skip 1 using 1:4 with lines lw 2 lc rgb \"#2166ac\" title \"best feasible\", \\\n"
     << "     " << FormatNumber(r.baseline.objective) << " with lines dt 2 lc rgb \"#b2182b\" title \"baseline\"\n";
  WriteAndRunGnuplot(staging, "convergence", cg.str(), *ctx.err);
}

std::unique_ptr<Job> ParseOptimize(JsonObject& top, const ParseContext& ctx) {
  auto job = std::make_unique<OptimizeJob>(ctx);
  const DesignProblem& problem = job->problem_ = ReadDesignProblem(top, ctx.job_dir);
  if (ReadObjectFields(top, "search", SearchTable(), &job->search_)) {
    Validate(job->search_, "search.");
  }
  OptimizeOutput& output = job->output_;
  if (std::optional<JsonObject> o =
          ReadObjectFields(top, "output", OptimizeOutputTable(), &output)) {
    if (!(output.sample_interval > 0.0) ||
        problem.scenario.t_a / output.sample_interval > kMaxOutputRows) {
      throw InputError(o->FieldName("sample_interval") + " = " + FormatNumber(output.sample_interval) +
                       ": must be > 0 [s] and give at most " + FormatNumber(kMaxOutputRows) +
                       " rows");
    }
  }
  job->limits_ = ReadLimits(top);
  top.CheckNoUnknownKeys();
  Validate(problem);
  std::string error;
  if (!optimize::CheckBudgetReachable(problem, &error)) throw InputError("budget." + error);
  return job;
}

}  // namespace

FieldTable<SearchOptions> SearchTable() {
  using S = SearchOptions;
  return {Integer("seed", &S::seed, 0, 9007199254740992L, "Halton shift seed"),
          Integer("global_samples", &S::global_samples, 1, 100000, "global stage points (under `mpirun`: spread over the processes, one point per work item)"),
          Integer("local_starts", &S::local_starts, 0, 1000,
                  "Ceres L-BFGS starts from the best global points; 0 = global stage only"),
          Integer("max_iterations", &S::max_iterations, 1, 100000,
                  "Ceres iterations per local start"),
          // Each evaluation is a row of history.csv and of result.json's history.
          Integer("max_evaluations", &S::max_evaluations, 1, static_cast<long>(kMaxOutputRows),
                  "no new local iteration beyond this many evaluations"),
          Number("fd_relative_step", &S::fd_relative_step, "", Gt(0).Le(0.1),
                 "gradient step, × (upper − lower)"),
          Integer("threads", &S::threads, 0, 1024, "0 = all cores; `--threads` overrides; results do not depend on it"),
          Number("robust_tight_factor", &S::robust_tight_factor, "", Gt(1),
                 "robustness re-check of the optimum at rtol / this"),
          Number("robust_tolerance", &S::robust_tolerance, "", Gt(0),
                 "robustness: largest relative change of the objective at the tight rtol"),
          Integer("robust_candidates", &S::robust_candidates, 1, 1000,
                  "robustness: candidates tried"),
          Number("robust_step_tolerance", &S::robust_step_tolerance, "", Gt(0),
                 "robustness, d_optimal: largest change of ln det per parameter at a 10× smaller step"),
          Number("penalty_scale", &S::penalty_scale, "", Ge(0),
                 "objective added to infeasible points; 0 = automatic")};
}

FieldTable<optimize::SupplyBudget> BudgetTable() {
  using B = optimize::SupplyBudget;
  return {FiniteNumber("v_peak", &B::v_peak, "V", Gt(0), "peak \\|v\\| over [0, t_a]; at least one of the budget keys is required"),
          FiniteNumber("v_rms", &B::v_rms, "V", Gt(0), "RMS voltage over [0, t_a]"),
          FiniteNumber("p_mean", &B::p_mean, "W", Gt(0), "mean input power ∫ v c dt / t_a")};
}

Json FamilySchema() { return TypedSchema(FamilyTables(0.0), "the profile family searched"); }

Json ObjectiveSchema() {
  Json s = TypedSchema(ObjectiveTables(), "what the design optimises");
  s["oneOf"][0].erase("required");  // least stick time: "type" may be left out
  return s;
}

Json OptimizeOutputSchema() { return SchemaOf(OptimizeOutputTable()); }

JobKind OptimizeJobKind() {
  return {"optimize", "design a voltage profile: least stick time or D-optimal identification",
          ParseOptimize};
}

}  // namespace stickslip::cli
