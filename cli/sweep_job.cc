#include "job_kinds.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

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
    for (size_t i = 0; i < spec_.axes.size(); ++i) {
      const std::vector<double>& v = spec_.axes[i].values;
      os << (i ? " x " : "") << spec_.axes[i].name << " (" << v.size() << " values, "
         << FormatNumber(*std::min_element(v.begin(), v.end())) << " .. "
         << FormatNumber(*std::max_element(v.begin(), v.end())) << ")";
    }
    os << ": " << SweepSize(spec_.axes) << " points, t_a = "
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

  Json ParameterNames() const {
    Json names = Json::array();
    for (const SweepAxis& a : spec_.axes) names.push_back(a.name);
    return names;
  }
  // The points as journaled items: payload = the points.jsonl record.
  JournaledItems Items(const RunContext& ctx) const;
  void WriteOutputs(const fs::path& staging, const std::vector<SweepPoint>& points,
                    const Tally& tally, double wall, long resumed, const RunContext& ctx) const;
  void WritePlot(const fs::path& staging, const std::vector<SweepPoint>& points,
                 const Tally& tally, const RunContext& ctx) const;
  void WritePoincareCsv(const fs::path& staging, const std::vector<SweepPoint>& points) const;
  void WriteBifurcationPlot(const fs::path& staging, const std::vector<SweepPoint>& points,
                            std::ostream& warn) const;

  Scenario scenario_;
  SimulatorOptions options_;
  SweepSpec spec_;
  PlotOutput output_;
};

JournaledItems SweepJob::Items(const RunContext& ctx) const {
  return {kind(), limits_, [this, &ctx](RunBudget* budget) {
            WorkItems work;
            work.noun = "points";
            work.items = SweepSize(spec_.axes);
            work.threads = Threads(ctx);
            work.label = context_.job_file.string();
            SimulatorOptions options = options_;
            options.budget = budget;
            work.compute = [this, options](long index, HybridSimulator& simulator) {
              return SweepPointToJson(
                  RunSweepPoint(scenario_, options, spec_.axes, spec_.options, index, simulator));
            };
            return work;
          }};
}

RunReport SweepJob::Run(const fs::path& staging, const RunContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const long total = SweepSize(spec_.axes);
  std::vector<SweepPoint> points(static_cast<size_t>(total));
  SweepOptions sweep = spec_.options;
  sweep.threads = Threads(ctx);
  std::string error;
  if (!CheckSweep(scenario_, options_, spec_.axes, sweep, &error)) throw InputError(error);
  // A record is reused if it is a whole point of this grid position.
  auto accept = [&](const Journal::Record& r) {
    SweepPoint& p = points[static_cast<size_t>(r.index)];
    return SweepPointFromJson(r.index, r.payload, &p) &&
           p.values == SweepValues(spec_.axes, r.index);
  };
  // points.jsonl: one record per finished point, keyed by its grid index.
  const Journal::Identity identity = JournalIdentity(
      "sweep", kPointsFormat, Json{{"points_total", total}, {"parameters", ParameterNames()}},
      total, "points");
  const auto [resumed, computed] = RunJournaled(
      ctx, Items(ctx), staging / kPointsFile, identity, accept, [&](long index, const Json& payload) {
        if (!SweepPointFromJson(index, payload, &points[static_cast<size_t>(index)])) {
          throw RuntimeError("point " + std::to_string(index) + " came back unreadable");
        }
      });
  const double wall = SecondsSince(start);
  const Tally tally(points);
  WriteOutputs(staging, points, tally, wall, resumed, ctx);

  const auto [failed, unconverged] = tally;
  std::ostringstream msg;
  if (failed == 0) {
    msg << "sweep: " << total << " points";
    if (resumed > 0) msg << " (" << resumed << " resumed)";
    if (spec_.options.check_convergence) msg << ", " << unconverged << " not converged";
    msg << "; " << FixedSeconds(wall);
  } else {
    msg << failed << " of " << total << " sweep points failed";
  }
  return {failed == 0, msg.str(), total, computed, resumed};
}

void SweepJob::WriteOutputs(const fs::path& staging, const std::vector<SweepPoint>& points,
                            const Tally& tally, double wall, long resumed,
                            const RunContext& ctx) const {
  const bool checked = spec_.options.check_convergence;
  Json list = Json::array(), names = ParameterNames(), shape = Json::array();
  for (const SweepPoint& p : points) list.push_back(SweepPointResultJson(p, spec_.axes));
  for (const SweepAxis& a : spec_.axes) shape.push_back(a.values.size());
  Json r = ResultHead(tally.failed == 0,
                      std::to_string(points.size()) + " points, " + std::to_string(tally.failed) +
                          " failed" +
                          (checked ? ", " + std::to_string(tally.unconverged) + " not converged"
                                   : ""));
  r.update(Json{{"parameters", names}, {"shape", shape}, {"points_total", points.size()},
                {"points_resumed", resumed}, {"failed_points", tally.failed},
                {"convergence_checked", checked}, {"unconverged_points", tally.unconverged},
                {"points", std::move(list)}, {"wall_seconds", wall}, {"scenario", Resolved(ctx)}});
  WriteTextFile(staging / "result.json", DumpJson(r));
  // sweep.csv: index, the swept parameters, stick_time, ok, stick_episodes,
  // reversals, steps; stick_time_tight, converged if checked; the Lyapunov
  // pair if asked for ("nan" where not estimated). ok and converged as 1/0.
  std::string csv = "index";
  for (const SweepAxis& a : spec_.axes) csv += "," + a.name;
  csv += ",stick_time,ok,stick_episodes,reversals,steps";
  if (checked) csv += ",stick_time_tight,converged";
  if (spec_.options.lyapunov) csv += ",lyapunov_exponent,lyapunov_std_error";
  for (const SweepPoint& p : points) {
    csv += "\n" + std::to_string(p.index);
    for (double v : p.values) csv += "," + FormatNumber(v);
    csv += "," + FormatNumber(p.stick_time) + "," + (p.ok ? "1" : "0") + "," +
           std::to_string(p.stick_episodes) + "," + std::to_string(p.reversals) + "," +
           std::to_string(p.steps);
    if (checked) csv += "," + FormatNumber(p.stick_time_tight) + "," + (p.converged ? "1" : "0");
    if (spec_.options.lyapunov) {
      csv += p.lyapunov_estimated ? "," + FormatNumber(p.lyapunov_exponent) + "," +
                                        FormatNumber(p.lyapunov_std_error)
                                  : std::string(",nan,nan");
    }
  }
  WriteTextFile(staging / "sweep.csv", csv + "\n");
  if (output_.plot) WritePlot(staging, points, tally, ctx);
  if (spec_.options.poincare.enabled) WritePoincareCsv(staging, points);
  if (output_.plot && spec_.axes.size() == 1 &&
      (spec_.options.poincare.enabled || spec_.options.lyapunov)) {
    WriteBifurcationPlot(staging, points, *ctx.err);
  }
}

// poincare.csv: index, the swept parameters, k, t, omega, alpha_mod, c; one
// row per stroboscopic sample t = t_skip + k T.
void SweepJob::WritePoincareCsv(const fs::path& staging, const std::vector<SweepPoint>& points) const {
  OutFile out(staging / "poincare.csv");
  std::string header = "index";
  for (const SweepAxis& a : spec_.axes) header += "," + a.name;
  out.Write(header + ",k,t,omega,alpha_mod,c\n");
  for (const SweepPoint& p : points) {
    std::string prefix = std::to_string(p.index);
    for (double v : p.values) prefix += "," + FormatNumber(v);
    for (size_t k = 0; k < p.strobe.size(); ++k) {
      const StrobeSample& s = p.strobe[k];
      out.Write(prefix + "," + CsvRow(k, s.t, s.omega, s.alpha_mod, s.c));
    }
  }
  out.Close();
}

// bifurcation.png (1-D sweeps): the bifurcation diagram (omega, then alpha
// mod 2 pi, at the strobe times against the parameter, one dot per sample)
// above the largest Lyapunov exponent against the parameter (positive values
// shaded); whichever was asked for.
void SweepJob::WriteBifurcationPlot(const fs::path& staging, const std::vector<SweepPoint>& points,
                                    std::ostream& warn) const {
  const SweepOptions& options = spec_.options;
  const bool strobe = options.poincare.enabled, lyap = options.lyapunov;
  std::ostringstream gp;
  gp << GnuplotHeader("bifurcation", 1400, (strobe ? 900 : 0) + (lyap ? 450 : 0), 12)
     << "set grid lc rgb \"#dddddd\"\nset autoscale xfix\nunset key\n"
     << "set xlabel " << GnuplotQuote(AxisLabel(spec_.axes[0].name)) << "\n"
     << "set multiplot layout " << (strobe ? 2 : 0) + (lyap ? 1 : 0) << ",1\n";
  const std::string title = DescribeVoltage(scenario_.voltage) + ", t_a = " +
                            FormatNumber(scenario_.t_a) + " s";
  if (strobe) {
    gp << "set datafile separator \",\"\n"
       << "set title " << GnuplotQuote("Bifurcation diagram: omega at t = t_skip + k T (t_skip = " +
                                       FormatNumber(options.poincare.t_skip) + " s; " + title + ")")
       << "\nset ylabel \"omega at the strobe times [rad/s]\"\n"
       << "plot \"poincare.csv\" using 2:5 skip 1 with dots lc rgb \"#08306b\"\n"
       << "set title \"the same for alpha mod 2 pi (where a stick froze the angle, omega is 0)\"\n"
       << "set ylabel \"alpha mod 2 pi at the strobe times [rad]\"\nset yrange [0:2*pi]\n"
       << "plot \"poincare.csv\" using 2:6 skip 1 with dots lc rgb \"#08306b\"\n"
       << "set autoscale y\nset datafile separator whitespace\n";
  }
  if (lyap) {
    std::string dat;
    for (const SweepPoint& p : points) {
      if (p.lyapunov_estimated) {
        dat += FormatNumber(p.values[0]) + " " + FormatNumber(p.lyapunov_exponent) + " " +
               FormatNumber(p.lyapunov_std_error) + "\n";
      }
    }
    WriteTextFile(staging / "lyapunov.dat", dat);
    const LyapunovOptions& lo = options.sensitivity.lyapunov;
    gp << "set title " << GnuplotQuote("Largest Lyapunov exponent +- 2 SE (renormalised pair, "
                                       "averaged over [" + FormatNumber(lo.transient) + ", " +
                                       FormatNumber(lo.transient + lo.DurationFor(scenario_.t_a)) +
                                       "] s; " + title + ")")
       << "\nset ylabel \"lambda [1/s]\"\n"
       << "set style fill solid 0.35 noborder\n"
       << "plot \"lyapunov.dat\" using 1:($2 > 0 ? $2 : 0) with filledcurves y=0 lc rgb \"#d6604d\", \\\n"
       << "     \"lyapunov.dat\" using 1:2:(2*$3) with yerrorbars pt 7 ps 0.4 lw 1 lc rgb \"#2166ac\", \\\n"
       << "     \"lyapunov.dat\" using 1:2 with lines lw 1 lc rgb \"#2166ac\", \\\n"
       << "     0 with lines lc rgb \"black\"\n";
  }
  gp << "unset multiplot\n";
  WriteAndRunGnuplot(staging, "bifurcation", gp.str(), warn);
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
                         const Tally& tally, const RunContext& ctx) const {
  const bool checked = spec_.options.check_convergence;
  std::ostringstream gp;
  gp << GnuplotHeader("sweep", 1400, 900, 12) << "set grid lc rgb \"#dddddd\"\n";
  std::ostringstream title;
  title << "Total stick time over t_a = " << FormatNumber(scenario_.t_a) << " s ("
        << DescribeVoltage(scenario_.voltage) << ", " << MethodName(options_.method)
        << " rtol " << FormatNumber(options_.rtol) << ")";
  gp << "set title " << GnuplotQuote(title.str()) << "\n"
     << "set xlabel " << GnuplotQuote(AxisLabel(spec_.axes[0].name)) << "\n";
  const auto [failed, unconverged] = tally;
  // sweep_plot.dat: x [y] stick_time ok converged [dx dy], a 1-D sweep's
  // rows in order of x.
  const bool grid = spec_.axes.size() == 2;
  std::vector<const SweepPoint*> rows;
  for (const SweepPoint& p : points) rows.push_back(&p);
  if (!grid) {
    std::stable_sort(rows.begin(), rows.end(), [](const SweepPoint* a, const SweepPoint* b) {
      return a->values[0] < b->values[0];
    });
  }
  const std::map<double, double> hx = HalfWidths(spec_.axes.front().values),
                                 hy = HalfWidths(spec_.axes.back().values);
  std::string data;
  for (const SweepPoint* p : rows) {
    const double x = p->values[0], y = grid ? p->values[1] : 0.0;
    data += FormatNumber(x) + " " + (grid ? FormatNumber(y) + " " : "") +
            FormatNumber(p->stick_time) + " " + (p->ok ? "1" : "0") + " " +
            (p->convergence_checked && !p->converged ? "0" : "1") +
            (grid ? " " + FormatNumber(hx.at(x)) + " " + FormatNumber(hy.at(y)) : "") + "\n";
  }
  if (!grid) {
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
    gp << "set ylabel " << GnuplotQuote(AxisLabel(spec_.axes[1].name)) << "\n"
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
