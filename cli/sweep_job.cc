#include "job_kinds.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "bifurcation_output.h"
#include "errors.h"
#include "executor.h"
#include "job_common.h"
#include "journal.h"
#include "json_libsim.h"
#include "json_sweep.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/format.h"
#include "stickslip/sweep.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPointsFile = "points.jsonl";
// Changes whenever the meaning of a points.jsonl line changes.
constexpr const char* kPointsFormat = "stickslip-sweep-points-2";

// The points that failed, and those whose convergence check failed.
struct Tally {
  long failed{0}, unconverged{0};
  explicit Tally(const std::vector<SweepPoint>& points) {
    for (const SweepPoint& p : points) {
      failed += p.ok ? 0 : 1;
      unconverged += p.convergence_checked && !p.converged ? 1 : 0;
    }
  }
};

class SweepJob : public JobBase {
 public:
  using JobBase::JobBase;
  std::string kind() const override { return "sweep"; }
  bool ResumesFromStaging() const override { return true; }

  std::string Describe() const override {
    std::ostringstream os;
    os << "sweep over ";
    for (size_t i = 0; i < sweep_axes_.size(); ++i) {
      const std::vector<double>& v = sweep_axes_[i].values;
      os << (i ? " x " : "") << sweep_axes_[i].name << " (" << v.size() << " values, "
         << FormatNumber(*std::min_element(v.begin(), v.end())) << " .. "
         << FormatNumber(*std::max_element(v.begin(), v.end())) << ")";
    }
    os << ": " << SweepSize(sweep_axes_) << " points, t_a = "
       << FormatNumber(scenario_.t_a) << " s, " << MethodName(options_.method)
       << " rtol " << FormatNumber(options_.rtol)
       << (spec_.options.check_convergence ? ", convergence checked" : "");
    return os.str();
  }

  Json Resolved(const RunContext& ctx) const override {
    Json j = ResolvedHead(scenario_, /*resolve_defaults=*/false, options_);
    j["sweep"] = SweepToJson(spec_, Threads(ctx));
    j["output"] = FieldsToJson(PlotOutputTable(), output_);
    return WithLimits(std::move(j));
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;
  void Serve(const RunContext& ctx) override { ServeJournaled(ctx, Items(ctx)); }
  std::optional<ThreadSetting> OwnThreads() const override {
    return ThreadSetting{"sweep.threads", spec_.options.threads};
  }

  // points.jsonl: one record per finished point, keyed by its grid index.
  Journal::Identity PointsIdentity() const {
    Json names = Json::array();
    for (const SweepAxis& a : sweep_axes_) names.push_back(a.name);
    return JournalIdentity("sweep", kPointsFormat,
                           Json{{"points_total", SweepSize(sweep_axes_)}, {"parameters", names}},
                           SweepSize(sweep_axes_), "points");
  }
  // The points as journaled items: payload = the points.jsonl record.
  JournaledItems Items(const RunContext& ctx) const;
  void WriteOutputs(const fs::path& staging, const std::vector<SweepPoint>& points,
                    double wall, long resumed, const RunContext& ctx) const;
  void WritePlot(const fs::path& staging, const std::vector<SweepPoint>& points,
                 const RunContext& ctx) const;

  Scenario scenario_;
  SimulatorOptions options_;
  SweepSpec spec_;
  std::vector<SweepAxis> sweep_axes_;  // spec_.Axes()
  PlotOutput output_;
};

JournaledItems SweepJob::Items(const RunContext& ctx) const {
  return {kind(), limits_, [this, &ctx](RunBudget* budget) {
            WorkItems work;
            work.noun = "points";
            work.items = SweepSize(sweep_axes_);
            work.threads = Threads(ctx);
            work.label = context_.job_file.string();
            SimulatorOptions options = options_;
            options.budget = budget;
            work.compute = [this, options](long index, HybridSimulator& simulator) {
              return SweepPointToJson(
                  RunSweepPoint(scenario_, options, sweep_axes_, spec_.options, index, simulator));
            };
            return work;
          }};
}

RunReport SweepJob::Run(const fs::path& staging, const RunContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const long total = SweepSize(sweep_axes_);
  std::vector<SweepPoint> points(static_cast<size_t>(total));
  SweepOptions sweep = spec_.options;
  sweep.threads = Threads(ctx);
  std::string error;
  if (!CheckSweep(scenario_, options_, sweep_axes_, sweep, &error)) throw InputError(error);
  // A record is reused if it is a whole point of this grid position.
  auto accept = [&](const Journal::Record& r) {
    SweepPoint& p = points[static_cast<size_t>(r.index)];
    return SweepPointFromJson(r.index, r.payload, &p) &&
           p.values == SweepValues(sweep_axes_, r.index);
  };
  const JournaledRun run = RunJournaled(
      ctx, Items(ctx), staging / kPointsFile, PointsIdentity(), accept,
      [&](long index, const Json& payload) {
        if (!SweepPointFromJson(index, payload, &points[static_cast<size_t>(index)])) {
          throw RuntimeError("point " + std::to_string(index) + " came back unreadable");
        }
      });
  const long resumed_count = run.resumed, computed = run.computed;
  const double wall = SecondsSince(start);
  WriteOutputs(staging, points, wall, resumed_count, ctx);

  const auto [failed, unconverged] = Tally(points);
  std::ostringstream msg;
  if (failed == 0) {
    msg << "sweep: " << total << " points";
    if (resumed_count > 0) msg << " (" << resumed_count << " resumed)";
    if (spec_.options.check_convergence) msg << ", " << unconverged << " not converged";
    msg << "; " << FixedSeconds(wall);
  } else {
    msg << failed << " of " << total << " sweep points failed";
  }
  return {failed == 0, msg.str(), total, computed, resumed_count};
}

void SweepJob::WriteOutputs(const fs::path& staging,
                            const std::vector<SweepPoint>& points, double wall,
                            long resumed, const RunContext& ctx) const {
  const auto [failed, unconverged] = Tally(points);
  Json list = Json::array();
  for (const SweepPoint& p : points) list.push_back(SweepPointResultJson(p, sweep_axes_));
  std::string message =
      std::to_string(points.size()) + " points, " + std::to_string(failed) + " failed";
  if (spec_.options.check_convergence) {
    message += ", " + std::to_string(unconverged) + " not converged";
  }
  Json r = ResultHead(failed == 0, message);
  Json names = Json::array(), shape = Json::array();
  for (const SweepAxis& a : sweep_axes_) {
    names.push_back(a.name);
    shape.push_back(a.values.size());
  }
  r["parameters"] = names;
  r["shape"] = shape;
  r["points_total"] = points.size();
  r["points_resumed"] = resumed;
  r["failed_points"] = failed;
  r["convergence_checked"] = spec_.options.check_convergence;
  r["unconverged_points"] = unconverged;
  r["points"] = std::move(list);
  r["wall_seconds"] = wall;
  r["scenario"] = Resolved(ctx);
  WriteTextFile(staging / "result.json", DumpJson(r));

  std::string csv = "index";
  for (const SweepAxis& a : sweep_axes_) csv += "," + a.name;
  csv += ",stick_time,ok,stick_episodes,reversals,steps";
  if (spec_.options.check_convergence) csv += ",stick_time_tight,converged";
  if (spec_.options.lyapunov) csv += ",lyapunov_exponent,lyapunov_std_error";
  csv += "\n";
  for (const SweepPoint& p : points) {
    csv += std::to_string(p.index);
    for (double v : p.values) csv += "," + FormatNumber(v);
    csv += "," + FormatNumber(p.stick_time) + "," + (p.ok ? "1" : "0") + "," +
           std::to_string(p.stick_episodes) + "," + std::to_string(p.reversals) +
           "," + std::to_string(p.steps);
    if (spec_.options.check_convergence) {
      csv += "," + FormatNumber(p.stick_time_tight) + "," + (p.converged ? "1" : "0");
    }
    if (spec_.options.lyapunov) {
      csv += p.lyapunov_estimated ? "," + FormatNumber(p.lyapunov_exponent) + "," +
                                        FormatNumber(p.lyapunov_std_error)
                                  : std::string(",nan,nan");
    }
    csv += "\n";
  }
  WriteTextFile(staging / "sweep.csv", csv);
  if (output_.plot) WritePlot(staging, points, ctx);
  if (spec_.options.poincare.enabled || spec_.options.lyapunov) {
    WriteBifurcationOutputs(staging, points, sweep_axes_, spec_.options, scenario_,
                            output_.plot, *ctx.err);
  }
}

// Half the distance to the neighbouring distinct values: the width of a
// heat-map cell centred on each value.
std::map<double, double> HalfWidths(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  std::map<double, double> half;
  for (size_t i = 0; i < values.size(); ++i) {
    const double left = i > 0 ? values[i] - values[i - 1] : 0.0;
    const double right = i + 1 < values.size() ? values[i + 1] - values[i] : 0.0;
    double w = 0.5 * (left > 0 && right > 0 ? std::min(left, right)
                                            : std::max(left, right));
    if (w <= 0.0) w = 0.5 * std::max(std::fabs(values[i]) * 0.1, 1e-12);
    half[values[i]] = w;
  }
  return half;
}

void SweepJob::WritePlot(const fs::path& staging, const std::vector<SweepPoint>& points,
                         const RunContext& ctx) const {
  const bool checked = spec_.options.check_convergence;
  std::ostringstream gp;
  gp << GnuplotHeader("sweep", 1400, 900, 12) << "set grid lc rgb \"#dddddd\"\n";
  std::ostringstream title;
  title << "Total stick time over t_a = " << FormatNumber(scenario_.t_a) << " s ("
        << DescribeVoltage(scenario_.voltage) << ", " << MethodName(options_.method)
        << " rtol " << FormatNumber(options_.rtol) << ")";
  gp << "set title " << GnuplotQuote(title.str()) << "\n"
     << "set xlabel " << GnuplotQuote(AxisLabel(sweep_axes_[0].name)) << "\n";
  const auto [failed, unconverged] = Tally(points);
  std::string data;  // columns: x [y] stick_time ok converged [dx dy]
  if (sweep_axes_.size() == 1) {
    std::vector<const SweepPoint*> sorted;
    for (const SweepPoint& p : points) sorted.push_back(&p);
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const SweepPoint* a, const SweepPoint* b) {
                       return a->values[0] < b->values[0];
                     });
    for (const SweepPoint* p : sorted) {
      data += FormatNumber(p->values[0]) + " " + FormatNumber(p->stick_time) + " " +
              (p->ok ? "1" : "0") + " " +
              (p->convergence_checked && !p->converged ? "0" : "1") + "\n";
    }
    gp << "set ylabel \"total stick time [s]\"\n"
       << "set yrange [0:*]\nset autoscale xfix\n"
       << "set offsets graph 0.01, graph 0.01, graph 0.05, 0\n"
       << "set key top left box opaque\n"
       << "plot \"sweep_plot.dat\" using 1:($3 == 1 ? $2 : 1/0) with linespoints lw 1.5 pt 7 ps 0.6 lc rgb \"#2166ac\" title \"stick time"
       << (checked ? "" : " (convergence not checked)") << "\"";
    if (checked) {
      gp << ", \\\n     \"sweep_plot.dat\" using 1:($3 == 1 && $4 == 0 ? $2 : 1/0) with points pt 6 ps 1.8 lw 2 lc rgb \"#d6604d\" title "
         << GnuplotQuote("not converged: |T(rtol) - T(rtol/" +
                         FormatNumber(spec_.options.sensitivity.tight_factor) + ")| > " +
                         FormatNumber(spec_.options.sensitivity.converged_threshold) +
                         " s (" + std::to_string(unconverged) + " points)");
    }
    if (failed > 0) {
      gp << ", \\\n     \"sweep_plot.dat\" using 1:($3 == 0 ? 0 : 1/0) with points pt 2 ps 2 lw 2 lc rgb \"black\" title "
         << GnuplotQuote("simulation failed (" + std::to_string(failed) +
                         " points, drawn at 0)");
    }
  } else {
    const std::map<double, double> hx = HalfWidths(sweep_axes_[0].values);
    const std::map<double, double> hy = HalfWidths(sweep_axes_[1].values);
    for (const SweepPoint& p : points) {
      const double x = p.values[0], y = p.values[1];
      data += FormatNumber(x) + " " + FormatNumber(y) + " " +
              FormatNumber(p.stick_time) + " " + (p.ok ? "1" : "0") + " " +
              (p.convergence_checked && !p.converged ? "0" : "1") + " " +
              FormatNumber(hx.at(x)) + " " + FormatNumber(hy.at(y)) + "\n";
    }
    gp << "set ylabel " << GnuplotQuote(AxisLabel(sweep_axes_[1].name)) << "\n"
       << "set cblabel \"total stick time [s]\"\n"
       << "set palette defined (0 \"#440154\", 1 \"#3b528b\", 2 \"#21918c\", 3 \"#5ec962\", 4 \"#fde725\")\n"
       << "set key below\n"
       << "set autoscale fix\n"
       << "plot \"sweep_plot.dat\" using 1:2:6:7:($4 == 1 ? $3 : 1/0) with boxxyerror fillstyle solid 1.0 noborder lc palette notitle";
    if (checked) {
      gp << ", \\\n     \"sweep_plot.dat\" using 1:($5 == 0 ? $2 : 1/0) with points pt 6 ps 2 lw 2 lc rgb \"#ff4040\" title "
         << GnuplotQuote("not converged (" + std::to_string(unconverged) + " points)");
    }
    if (failed > 0) {
      gp << ", \\\n     \"sweep_plot.dat\" using 1:($4 == 0 ? $2 : 1/0) with points pt 2 ps 1.2 lw 1.5 lc rgb \"black\" title "
         << GnuplotQuote("simulation failed (" + std::to_string(failed) + " points)");
    }
  }
  gp << "\n";
  WriteTextFile(staging / "sweep_plot.dat", data);
  WriteAndRunGnuplot(staging, "sweep", gp.str(), *ctx.err);
}

std::unique_ptr<Job> ParseSweep(JsonObject& top, const ParseContext& ctx) {
  auto job = std::make_unique<SweepJob>(ctx);
  job->scenario_ = ReadScenario(top, ctx.job_dir);
  job->options_ = ReadSolverOptions(top);
  ReadObjectFields(top, "output", PlotOutputTable(), &job->output_);
  if (top.Has("sensitivity")) {
    throw InputError("\"sensitivity\" is for simulate jobs; a sweep checks convergence with \"sweep.check_convergence\"");
  }
  std::optional<JsonObject> s = top.ReadObject("sweep");
  if (!s) {
    top.CheckNoUnknownKeys();  // "swep" is a typo, not a missing key
    throw InputError("missing key \"sweep\" (e.g. \"sweep\": {\"parameter\": \"mu\", \"start\": 0, \"stop\": 3.5, \"step\": 0.01})");
  }
  job->spec_ = ReadSweep(*s, job->scenario_);
  job->sweep_axes_ = job->spec_.Axes();
  job->limits_ = ReadLimits(top);
  top.CheckNoUnknownKeys();
  return job;
}

}  // namespace

JobKind SweepJobKind() {
  return {"sweep", "stick time over a range, list or 2-D grid of parameters",
          ParseSweep};
}

}  // namespace stickslip::cli
