#include "job_kinds.h"

#include <algorithm>
#include <cmath>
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

namespace stickslip::cli {

namespace fs = std::filesystem;
using optimize::DesignProblem;
using optimize::DesignResult;
using optimize::ObjectiveKind;
using optimize::SearchOptions;

namespace {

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
    j["family"] = FamilyToJson(problem_.family);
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
  job->search_ = ReadSearchOptions(top);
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

Json OptimizeOutputSchema() { return SchemaOf(OptimizeOutputTable()); }

JobKind OptimizeJobKind() {
  return {"optimize", "design a voltage profile: least stick time or D-optimal identification",
          ParseOptimize};
}

}  // namespace stickslip::cli
