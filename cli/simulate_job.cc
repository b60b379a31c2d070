#include "job_kinds.h"

#include <cmath>
#include <sstream>

#include "errors.h"
#include "job_common.h"
#include "json_libsim.h"
#include "input_limits.h"
#include "fields.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/hybrid_simulator.h"
#include "stickslip/sensitivity.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

// The "output" object of a simulate job.
struct SimulateOutput {
  // Trajectory samples every sample_interval seconds (t = 0, dt, 2 dt, ...,
  // and t_a), by dense output; 0 = no grid (then every_step must be true).
  double sample_interval{0.005};  // 30 s -> 6001 rows
  bool every_step{false};         // also a sample after every internal step
  bool plot{true};                // draw simulate.png
  // Time window [t0, t1] of simulate.png; empty = the whole horizon.
  std::vector<double> plot_window;
};

FieldTable<SimulateOutput> SimulateOutputTable() {
  using O = SimulateOutput;
  Field<O> window = OmitDefault(Numbers("plot_window", &O::plot_window, "s",
                                        "time window [t0, t1] of simulate.png, 0 <= t0 < t1 <= t_a"));
  window.schema["minItems"] = window.schema["maxItems"] = 2;
  return {Number("sample_interval", &O::sample_interval, "s", Ge(0),
                 "trajectory rows every this many seconds; 0 = none (needs every_step)"),
          Bool("every_step", &O::every_step, "also a row after every integrator step"),
          Bool("plot", &O::plot, "draw simulate.png"), window};
}

// With every_step each step and each event adds a trajectory row, so a run
// is bounded to this many of each (and the grid to half of kMaxOutputRows):
// the rows stay below kMaxOutputRows.
constexpr long kEveryStepMaxSteps = static_cast<long>(kMaxOutputRows / 4);
// An energy ledger that misses more than this fraction of the input energy
// means the numbers are not to be trusted: a warning (docs/accuracy.md,
// "The energy ledger's warning threshold").
constexpr double kMeaninglessResidual = 1e-2;

class SimulateJob : public JobBase {
 public:
  using JobBase::JobBase;
  std::string kind() const override { return "simulate"; }

  std::string Describe() const override {
    std::ostringstream os;
    os << "simulate, t_a = " << FormatNumber(scenario_.t_a) << " s, "
       << DescribeFriction(scenario_.model) << ", "
       << DescribeVoltage(scenario_.voltage) << ", " << MethodName(options_.method)
       << " rtol " << FormatNumber(options_.rtol)
       << (sensitivity_ ? ", with sensitivity estimate" : "");
    return os.str();
  }

  Json Resolved(const RunContext&) const override {
    Json j = ResolvedHead(scenario_, /*resolve_defaults=*/true, options_);
    j["output"] = FieldsToJson(SimulateOutputTable(), output_);
    if (sensitivity_) j["sensitivity"] = FieldsToJson(SensitivityTable(), sensitivity_options_);
    return WithLimits(std::move(j));
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;
  SimulateOutcome Compute(const RunContext& ctx, const SimulateRecording& recording) const;

  std::vector<double> SampleTimes() const;
  void WritePlot(const fs::path& staging, const SimulationResult& result,
                 const RunContext& ctx) const;

  Scenario scenario_;
  SimulatorOptions options_;
  SimulateOutput output_;
  bool sensitivity_{false};
  SensitivityOptions sensitivity_options_;
};

std::vector<double> SimulateJob::SampleTimes() const {
  std::vector<double> times;
  if (output_.sample_interval <= 0.0) return times;
  const double dt = output_.sample_interval;
  const long n = static_cast<long>(std::floor(scenario_.t_a / dt + 1e-9));
  times.reserve(static_cast<size_t>(n) + 2);
  for (long i = 0; i <= n; ++i) {
    times.push_back(std::min(static_cast<double>(i) * dt, scenario_.t_a));
  }
  // End exactly at t_a; drop a grid point within 1e-9 dt of it.
  if (scenario_.t_a - times.back() > 1e-9 * dt) {
    times.push_back(scenario_.t_a);
  } else {
    times.back() = scenario_.t_a;
  }
  return times;
}

SimulateOutcome SimulateJob::Compute(const RunContext& ctx,
                                     const SimulateRecording& recording) const {
  RecordOptions record;
  if (recording.trajectory) {
    record.sample_times = SampleTimes();
    record.every_step = output_.every_step;
  }
  record.energy = recording.energy;
  record.events = true;

  SimulatorOptions options = options_;
  if (output_.every_step) {
    options.max_steps = std::min(options.max_steps, kEveryStepMaxSteps);
    options.max_events = std::min(options.max_events, kEveryStepMaxSteps);
  }
  BudgetWatch watch(limits_, ctx.stop);
  options.budget = watch.budget();

  const auto start = std::chrono::steady_clock::now();
  SimulateOutcome outcome;
  HybridSimulator simulator;
  outcome.result = simulator.Run(scenario_, options, record);
  const SimulationResult& result = outcome.result;
  outcome.viscous_cart = scenario_.model.c_v > 0.0;
  outcome.sensitivity = sensitivity_;
  if (sensitivity_) {
    outcome.estimate = EstimateSensitivity(scenario_, options, sensitivity_options_, &result);
  }
  outcome.wall_seconds = SecondsSince(start);
  watch.ThrowIfExhausted("at t = " + FormatNumber(result.t_end) + " s of t_a = " +
                         FormatNumber(scenario_.t_a) + " s");
  if (result.ok && result.energy_tracked &&
      !(result.energy.relative_residual <= kMeaninglessResidual)) {
    const std::string residual = FormatNumber(result.energy.relative_residual, 3);
    outcome.result_warnings.push_back("energy ledger relative residual " + residual + " > " +
                                      FormatNumber(kMeaninglessResidual) +
                                      ": the numbers are not to be trusted");
    outcome.warnings.push_back("the energy ledger misses " + residual +
                               " of the input energy (relative residual > " +
                               FormatNumber(kMeaninglessResidual) +
                               "): the numbers are not to be trusted (parameters out of scale, or too loose tolerances)");
  }
  if (sensitivity_ && !outcome.estimate.ok) {
    outcome.warnings.push_back("sensitivity estimate failed: " + outcome.estimate.message);
  }
  return outcome;
}

RunReport SimulateJob::Run(const fs::path& staging, const RunContext& ctx) {
  const SimulateOutcome outcome = Compute(ctx, SimulateRecording{});
  const SimulationResult& result = outcome.result;
  const SensitivityEstimate& estimate = outcome.estimate;
  const double wall = outcome.wall_seconds;

  Json j = ResultHead(result.ok, result.message);
  WriteSimulationResult(result, scenario_.model, &j);
  if (sensitivity_) j["sensitivity"] = SensitivityEstimateToJson(estimate);
  j["wall_seconds"] = wall;
  if (!outcome.result_warnings.empty()) j["warnings"] = outcome.result_warnings;
  j["scenario"] = Resolved(ctx);

  WriteTextFile(staging / "trajectory.csv",
                CsvTable("t,alpha,omega,c,v,mode", result.trajectory, [](const Sample& x) {
                  return CsvRow(x.t, x.alpha, x.omega, x.c, x.v, ModeName(x.mode));
                }));
  WriteTextFile(staging / "events.csv",
                CsvTable("t,kind,from,to,alpha,omega,c", result.events, [](const Event& e) {
                  return CsvRow(e.t, EventKindName(e.kind), ModeName(e.from), ModeName(e.to),
                                e.alpha, e.omega, e.c);
                }));
  WriteTextFile(staging / "stick_episodes.csv",
                CsvTable("start,end,alpha", result.stick_episodes,
                         [](const StickEpisode& e) { return CsvRow(e.start, e.end, e.alpha); }));
  WriteTextFile(staging / "result.json", DumpJson(j));
  if (output_.plot) WritePlot(staging, result, ctx);

  Tell(ctx, "warning", outcome.warnings);
  std::ostringstream msg;
  if (result.ok) {
    msg << "simulate: stick time " << FormatNumber(result.stick_time) << " s in "
        << result.stick_episodes.size() << " episodes, "
        << result.reversal_times.size() << " reversals";
    if (sensitivity_ && estimate.ok) {
      msg << " (" << (estimate.converged ? "converged" : "NOT converged")
          << ": tight-tolerance difference "
          << FormatNumber(estimate.stick_time_difference) << " s)";
    }
    msg << "; " << FixedSeconds(wall);
  } else {
    msg << "simulation failed at t = " << FormatNumber(result.t_end)
        << " s: " << result.message;
  }
  return {result.ok, msg.str(), 1, 1};
}

// The last panel of a run with a friction field: the cart position x = d
// cos(alpha) [mm] against t, each breakpoint a dashed line, each segment
// labelled with its mu and mu_s at the left edge; a field of more than
// kMaxDrawnSegments segments (a rough rail) without lines and labels, which
// would be unreadable and cost gnuplot seconds each thousand.
void WriteFieldPanel(std::ostream& gp, const ModelParameters& m) {
  constexpr int kMaxDrawnSegments = 50;
  const FrictionField& f = m.friction_field;
  const double mm = 1000.0 * m.d;
  gp << "set format x \"%g\"\nset xlabel \"t [s]\"\n"
     << "set ylabel \"x = d cos(α) [mm]\"\n"
     << "set yrange [" << FormatNumber(-mm) << ":" << FormatNumber(mm) << "]\n";
  const bool draw_segments = f.segments() <= kMaxDrawnSegments;
  if (!draw_segments) {
    gp << "set title \"friction field of " << f.segments() << " segments\"\n";
  }
  for (size_t i = 0; draw_segments && i < f.x.size(); ++i) {
    gp << "set arrow from graph 0, first " << FormatNumber(1000.0 * f.x[i]) << " to graph 1, first "
       << FormatNumber(1000.0 * f.x[i]) << " nohead dt 2 lw 1.5 lc rgb \"#b2182b\" front\n";
  }
  for (int k = 0; draw_segments && k < f.segments(); ++k) {
    const double lo = k == 0 ? -mm : 1000.0 * f.x[static_cast<size_t>(k - 1)];
    const double hi = k + 1 == f.segments() ? mm : 1000.0 * f.x[static_cast<size_t>(k)];
    std::ostringstream label;
    label << "mu " << FormatNumber(f.Kinetic(k), 4) << ", mu_s " << FormatNumber(f.Static(k), 4);
    gp << "set label " << GnuplotQuote(label.str()) << " at graph 0.005, first "
       << FormatNumber(0.5 * (lo + hi)) << " left front textcolor rgb \"#b2182b\"\n";
  }
  gp << "plot \"trajectory.csv\" skip 1 using 1:(" << FormatNumber(mm)
     << "*cos($2)) with lines lw 1 lc rgb \"#404040\" title \"cart position\", \\\n"
     << "     keyentry with lines dt 2 lw 1.5 lc rgb \"#b2182b\" title \"breakpoints\"\n";
}

void SimulateJob::WritePlot(const fs::path& staging, const SimulationResult& result,
                            const RunContext& ctx) const {
  if (result.trajectory.empty()) return;
  const bool windowed = !output_.plot_window.empty();
  const double t0 = windowed ? output_.plot_window[0] : 0.0;
  const double t1 = windowed ? output_.plot_window[1] : scenario_.t_a;
  // Stick episodes are shaded behind all panels; a friction field adds a
  // fourth, the cart position with the breakpoints.
  const bool field = scenario_.model.friction_field.active();
  std::ostringstream gp;
  WriteShadedTimePlotHeader(gp, "simulate", field ? 1550 : 1200, t0, t1, result.stick_episodes);
  std::ostringstream title;
  title << DescribeFriction(scenario_.model) << ", "
        << DescribeVoltage(scenario_.voltage) << ": stick time "
        << FormatNumber(std::round(result.stick_time * 1e6) / 1e6) << " s in "
        << result.stick_episodes.size() << " episodes (shaded), "
        << result.reversal_times.size() << " reversals";
  if (windowed) title << "; shown: t in [" << FormatNumber(t0) << ", " << FormatNumber(t1) << "] s";
  gp << "set multiplot layout " << (field ? 4 : 3) << ",1 title " << GnuplotQuote(title.str())
     << "\n"
     << "set key top right opaque\n"
     << "set format x \"\"\n"
     << "set ylabel \"dα/dt [rad/s]\"\n"
     << "plot \"trajectory.csv\" skip 1 using 1:3 with lines lw 1 lc rgb \"#2166ac\" title \"dα/dt\", \\\n"
     << "     keyentry with boxes fillstyle solid 0.6 lc rgb \"#f4a582\" title \"stick\"\n"
     << "set ylabel \"c [A]\"\n"
     << "plot \"trajectory.csv\" skip 1 using 1:4 with lines lw 1 lc rgb \"#1b7837\" title \"c\"\n"
     << (field ? "" : "set format x \"%g\"\nset xlabel \"t [s]\"\n")
     << "set ylabel \"v [V]\"\n"
     << "plot \"trajectory.csv\" skip 1 using 1:5 with lines lw 1 lc rgb \"#762a83\" title \"v\"\n";
  if (field) WriteFieldPanel(gp, scenario_.model);
  gp << "unset multiplot\n";
  WriteAndRunGnuplot(staging, "simulate", gp.str(), *ctx.err);
}

std::unique_ptr<Job> ParseSimulate(JsonObject& top, const ParseContext& ctx) {
  auto job = std::make_unique<SimulateJob>(ctx);
  const Scenario& scenario = job->scenario_ = ReadScenario(top, ctx.job_dir);
  job->options_ = ReadSolverOptions(top);
  SimulateOutput& output = job->output_;
  if (std::optional<JsonObject> o = top.ReadObject("output")) {
    ReadFields(*o, SimulateOutputTable(), &output);
    if (!output.plot_window.empty()) {
      const std::string wf = o->FieldName("plot_window");
      const std::vector<double>& w = output.plot_window;
      if (w.size() != 2 || !(w[0] >= 0.0) || !(w[1] > w[0]) || w[1] > scenario.t_a) {
        std::ostringstream msg;
        msg << wf << " = [";
        for (size_t i = 0; i < w.size(); ++i) msg << (i ? ", " : "") << FormatNumber(w[i]);
        msg << "]: must be [t0, t1] with 0 <= t0 < t1 <= t_a = " << FormatNumber(scenario.t_a);
        throw InputError(msg.str());
      }
    }
    o->CheckNoUnknownKeys();
    const std::string field = o->FieldName("sample_interval");
    if (output.sample_interval < 0.0) {
      throw InputError(field + " = " + FormatNumber(output.sample_interval) +
                       ": must be > 0 [s] (or 0 with every_step)");
    }
    if (output.sample_interval == 0.0 && !output.every_step) {
      throw InputError(field + " = 0: must be > 0 [s] unless " +
                       o->FieldName("every_step") + " is true");
    }
    const double max_rows = output.every_step ? kMaxOutputRows / 2 : kMaxOutputRows;
    if (output.sample_interval > 0.0 && scenario.t_a / output.sample_interval > max_rows) {
      throw InputError(field + " = " + FormatNumber(output.sample_interval) +
                       ": gives more than " + FormatNumber(max_rows) +
                       " trajectory rows for t_a = " + FormatNumber(scenario.t_a) + " s");
    }
  }
  const SensitivityOptions& sensitivity = job->sensitivity_options_;
  job->sensitivity_ = ReadSensitivityOptions(top, &job->sensitivity_options_);
  if (job->sensitivity_ && sensitivity.estimate_lyapunov) {
    CheckLyapunovIntervals("sensitivity.lyapunov", scenario.t_a, sensitivity.lyapunov);
  }
  job->limits_ = ReadLimits(top);
  top.CheckNoUnknownKeys();
  return job;
}

}  // namespace

Json SimulateOutputSchema() { return SchemaOf(SimulateOutputTable()); }

JobKind SimulateJobKind() {
  return {"simulate", "one hybrid simulation over [0, t_a]", ParseSimulate};
}

SimulateOutcome ComputeSimulation(const Job& job, const RunContext& ctx,
                                  const SimulateRecording& recording) {
  const auto* simulate = dynamic_cast<const SimulateJob*>(&job);
  if (simulate == nullptr) {
    throw std::invalid_argument("ComputeSimulation: a \"" + job.kind() + "\" job, not a simulate job");
  }
  return simulate->Compute(ctx, recording);
}

}  // namespace stickslip::cli
