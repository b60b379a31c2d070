#include "sweep_job.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "csv.h"
#include "errors.h"
#include "job_common.h"
#include "json_config.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/sweep.h"
#include "suggest.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

// Bound on the number of sweep points, so that a typo in a step cannot ask
// for billions of simulations.
constexpr double kMaxPoints = 1e7;
constexpr const char* kPointsFile = "points.jsonl";
// Changes whenever the meaning of a points.jsonl line changes.
constexpr const char* kPointsFormat = "stickslip-sweep-points-1";

// One swept parameter as the user wrote it, and its values.
struct AxisSpec {
  SweepAxis axis;
  Json spec;  // {"parameter", "start", "stop", "step"} or {"parameter", "values"}
};

// RangeValues gives start + i step, so 57 * 0.01 arrives as
// 0.5700000000000001. Each value is replaced by the shortest decimal within
// 1e-10 step of it ("mu": 0.57), which changes the simulated parameter by far
// less than any tolerance while keeping results readable and matchable.
double SnapToShortDecimal(double x, double tolerance) {
  for (int digits = 1; digits <= 17; ++digits) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
    const double y = std::strtod(buffer, nullptr);
    if (std::fabs(y - x) <= tolerance) return y;
  }
  return x;
}

void CheckValue(const Scenario& base, const std::string& name, double value,
                const std::string& field) {
  Scenario s = base;
  std::string error;
  if (!s.Set(name, value) || !s.IsValid(&error)) {
    throw InputError(field + ": " + (error.empty() ? name + " = " +
                                         FormatNumber(value) + ": rejected"
                                                   : error));
  }
}

AxisSpec ReadAxis(JsonObject& o, const Scenario& base) {
  AxisSpec a;
  std::string name;
  // Keys nobody asked for yet (the range or list keys) are marked first, so
  // a misspelt key is reported as such, not as a missing one.
  for (const char* key : {"start", "stop", "step", "values"}) o.Has(key);
  if (!o.ReadString("parameter", &name)) {
    o.CheckNoUnknownKeys();
    throw InputError("field \"" + o.FieldName("parameter") +
                     "\" is required (the name of the swept parameter)");
  }
  const std::vector<std::string> names = base.ScalarNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw InputError(o.FieldName("parameter") + " = \"" + name +
                     "\": not a scalar parameter of this scenario" +
                     SuggestionSuffix(name, names));
  }
  a.axis.name = name;
  a.spec = Json{{"parameter", name}};
  const bool has_range = o.Has("start") || o.Has("stop") || o.Has("step");
  const bool has_values = o.Has("values");
  if (has_range && has_values) {
    throw InputError("give either \"" + o.FieldName("values") + "\" or \"" +
                     o.FieldName("start") + "\"/\"stop\"/\"step\", not both");
  }
  if (has_values) {
    o.ReadNumberArray("values", &a.axis.values);
    if (a.axis.values.empty()) {
      throw InputError("field \"" + o.FieldName("values") +
                       "\" is empty: nothing to sweep");
    }
    for (size_t i = 0; i < a.axis.values.size(); ++i) {
      CheckValue(base, name, a.axis.values[i],
                 o.FieldName("values") + "[" + std::to_string(i) + "]");
    }
    a.spec["values"] = a.axis.values;
  } else {
    double start = 0.0, stop = 0.0, step = 0.0;
    for (const char* key : {"start", "stop", "step"}) {
      if (!o.Has(key)) {
        o.CheckNoUnknownKeys();
        throw InputError("field \"" + o.FieldName(key) + "\" is required (a range "
                         "needs start, stop and step; or give \"values\")");
      }
    }
    o.ReadNumber("start", &start);
    o.ReadNumber("stop", &stop);
    o.ReadNumber("step", &step);
    if (!(step > 0.0)) {
      throw InputError(o.FieldName("step") + " = " + FormatNumber(step) +
                       ": must be > 0 (empty sweep range)");
    }
    if (start > stop) {
      throw InputError(o.FieldName("start") + " = " + FormatNumber(start) +
                       " > " + o.FieldName("stop") + " = " + FormatNumber(stop) +
                       ": empty sweep range");
    }
    if ((stop - start) / step + 1.0 > kMaxPoints) {
      throw InputError(o.FieldName("step") + " = " + FormatNumber(step) +
                       ": more than 1e7 points from " + FormatNumber(start) +
                       " to " + FormatNumber(stop));
    }
    a.axis.values = RangeValues(start, stop, step);
    for (double& v : a.axis.values) v = SnapToShortDecimal(v, 1e-10 * step);
    if (a.axis.values.empty()) {
      throw InputError(o.FieldName("start") + " = " + FormatNumber(start) + ", " +
                       o.FieldName("stop") + " = " + FormatNumber(stop) + ", " +
                       o.FieldName("step") + " = " + FormatNumber(step) +
                       ": empty sweep range");
    }
    // Validity bounds are intervals, so the two ends decide.
    CheckValue(base, name, a.axis.values.front(), o.FieldName("start"));
    CheckValue(base, name, a.axis.values.back(), o.FieldName("stop"));
    a.spec["start"] = start;
    a.spec["stop"] = stop;
    a.spec["step"] = step;
  }
  return a;
}

class SweepJob : public Job {
 public:
  SweepJob(ParseContext context, Scenario scenario, SimulatorOptions options,
           std::vector<AxisSpec> axes, SweepOptions sweep, bool plot)
      : context_(std::move(context)),
        scenario_(std::move(scenario)),
        options_(std::move(options)),
        axes_(std::move(axes)),
        sweep_(sweep),
        plot_(plot) {
    for (const AxisSpec& a : axes_) sweep_axes_.push_back(a.axis);
  }

  std::string kind() const override { return "sweep"; }
  bool ResumesFromStaging() const override { return true; }

  std::string Describe() const override {
    std::ostringstream os;
    os << "sweep over ";
    for (size_t i = 0; i < axes_.size(); ++i) {
      os << (i ? " x " : "") << axes_[i].axis.name << " ("
         << axes_[i].axis.values.size() << " values, "
         << FormatNumber(*std::min_element(axes_[i].axis.values.begin(),
                                           axes_[i].axis.values.end()))
         << " .. "
         << FormatNumber(*std::max_element(axes_[i].axis.values.begin(),
                                           axes_[i].axis.values.end()))
         << ")";
    }
    os << ": " << SweepSize(sweep_axes_) << " points, t_a = "
       << FormatNumber(scenario_.t_a) << " s, " << MethodName(options_.method)
       << " rtol " << FormatNumber(options_.rtol)
       << (sweep_.check_convergence ? ", convergence checked" : "");
    return os.str();
  }

  Json Resolved(const RunContext& ctx) const override {
    Json j = ResolvedBase(kind(), context_.description, scenario_,
                          /*resolve_defaults=*/false, options_);
    Json s = Json::object();
    if (axes_.size() == 1) {
      s = axes_[0].spec;
    } else {
      Json grid = Json::array();
      for (const AxisSpec& a : axes_) grid.push_back(a.spec);
      s["grid"] = std::move(grid);
    }
    s["threads"] = Threads(ctx);
    s["check_convergence"] = sweep_.check_convergence;
    s["convergence_threshold"] = sweep_.sensitivity.converged_threshold;
    s["tight_factor"] = sweep_.sensitivity.tight_factor;
    j["sweep"] = std::move(s);
    j["output"] = Json{{"plot", plot_}};
    return j;
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;

 private:
  int Threads(const RunContext& ctx) const {
    return ctx.threads ? *ctx.threads : sweep_.threads;
  }
  // The resolved job without what cannot change a point's numbers (threads,
  // plotting, description): the identity of a points.jsonl file.
  std::string PointsFingerprint() const {
    RunContext none;
    Json j = Resolved(none);
    j.erase("description");
    j.erase("output");
    j["sweep"].erase("threads");
    j["format"] = kPointsFormat;
    return Fingerprint(j.dump());
  }
  std::vector<SweepPoint> LoadFinishedPoints(const fs::path& file,
                                             const std::string& fingerprint,
                                             const RunContext& ctx) const;
  void WriteOutputs(const fs::path& staging, const std::vector<SweepPoint>& points,
                    double wall, long resumed, const RunContext& ctx) const;
  void WritePlot(const fs::path& staging, const std::vector<SweepPoint>& points,
                 const RunContext& ctx) const;

  ParseContext context_;
  Scenario scenario_;
  SimulatorOptions options_;
  std::vector<AxisSpec> axes_;
  std::vector<SweepAxis> sweep_axes_;
  SweepOptions sweep_;
  bool plot_;
};

Json HeaderLine(const std::string& fingerprint, long total,
                const std::vector<SweepAxis>& axes) {
  Json names = Json::array();
  for (const SweepAxis& a : axes) names.push_back(a.name);
  return Json{{"format", kPointsFormat},
              {"fingerprint", fingerprint},
              {"points_total", total},
              {"parameters", names}};
}

// Reads the finished points of an interrupted run of the same job. Lines
// that do not parse (a truncated last line after a kill), that name another
// grid position, or that repeat an index are dropped; those points are
// simply computed again.
std::vector<SweepPoint> SweepJob::LoadFinishedPoints(
    const fs::path& file, const std::string& fingerprint,
    const RunContext& ctx) const {
  std::vector<SweepPoint> points;
  std::ifstream in(file, std::ios::binary);
  if (!in) return points;
  const std::string where = file.string();
  std::string line;
  if (!std::getline(in, line)) return points;
  Json header = Json::parse(line, nullptr, /*allow_exceptions=*/false);
  const std::string found = header.is_object() && header.contains("fingerprint") &&
                                    header["fingerprint"].is_string()
                                ? header["fingerprint"].get<std::string>()
                                : std::string("unreadable");
  if (found != fingerprint) {
    *ctx.err << "note: " << where << " is from a different job (fingerprint "
             << found << ", this job " << fingerprint << "); starting over\n";
    return points;
  }
  const long total = SweepSize(sweep_axes_);
  std::vector<char> seen(static_cast<size_t>(total), 0);
  long dropped = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    SweepPoint p;
    if (j.is_discarded() || !SweepPointFromJson(j, &p) || p.index < 0 ||
        p.index >= total || seen[static_cast<size_t>(p.index)] ||
        p.values != SweepValues(sweep_axes_, p.index)) {
      ++dropped;
      continue;
    }
    seen[static_cast<size_t>(p.index)] = 1;
    points.push_back(std::move(p));
  }
  if (dropped > 0) {
    *ctx.err << "note: " << where << ": ignored " << dropped
             << " incomplete or stray line(s) (e.g. cut off by a kill); those "
                "points are computed again\n";
  }
  return points;
}

// Progress lines on stderr: at most two a second (a terminal line is
// rewritten in place up to five times a second).
class Progress {
 public:
  Progress(std::ostream* err, bool enabled, long total, long resumed)
      : err_(err),
        enabled_(enabled),
        tty_(isatty(STDERR_FILENO) != 0),
        total_(total),
        resumed_(resumed),
        start_(std::chrono::steady_clock::now()) {}

  void Update(long computed, bool final) {
    if (!enabled_) return;
    const double elapsed = SecondsSince(start_);
    const double interval = tty_ ? 0.2 : 0.5;
    if (!final && elapsed - last_ < interval) return;
    if (!final && !printed_ && elapsed < 1.0) return;  // quick sweeps stay quiet
    last_ = elapsed;
    printed_ = true;
    const long done = resumed_ + computed;
    const long remaining = total_ - done;
    std::ostringstream os;
    os << "sweep: " << done << "/" << total_ << " points ("
       << std::fixed << std::setprecision(0)
       << 100.0 * static_cast<double>(done) / static_cast<double>(total_) << "%)";
    if (resumed_ > 0) os << ", " << resumed_ << " resumed";
    os << std::setprecision(1) << ", elapsed " << elapsed << " s";
    if (!final && computed > 0) {
      os << ", ETA " << elapsed / static_cast<double>(computed) *
                            static_cast<double>(remaining)
         << " s";
    }
    if (tty_) {
      *err_ << "\r" << os.str() << "\033[K" << (final ? "\n" : "") << std::flush;
    } else {
      *err_ << os.str() << "\n" << std::flush;
    }
  }

 private:
  std::ostream* err_;
  bool enabled_;
  bool tty_;
  long total_, resumed_;
  std::chrono::steady_clock::time_point start_;
  double last_{-1.0};
  bool printed_{false};
};

RunReport SweepJob::Run(const fs::path& staging, const RunContext& ctx) {
  const auto start = std::chrono::steady_clock::now();
  const long total = SweepSize(sweep_axes_);
  const fs::path points_file = staging / kPointsFile;
  const std::string fingerprint = PointsFingerprint();

  // Keep only the finished points of an interrupted run of this very job;
  // everything else in the staging directory is stale.
  std::vector<SweepPoint> resumed = LoadFinishedPoints(points_file, fingerprint, ctx);
  for (const fs::directory_entry& entry : fs::directory_iterator(staging)) {
    if (entry.path().filename() != kPointsFile) fs::remove_all(entry.path());
  }
  if (!resumed.empty()) {
    *ctx.err << "note: resuming: " << resumed.size() << " of " << total
             << " points already done in " << staging.string() << "\n";
  }
  // Rewrite the file cleanly (a cut-off last line must not be appended to),
  // then append to it.
  {
    std::string text = HeaderLine(fingerprint, total, sweep_axes_).dump() + "\n";
    for (const SweepPoint& p : resumed) {
      text += SweepPointToJson(p).dump(-1, ' ', false, Json::error_handler_t::replace) +
              "\n";
    }
    const fs::path tmp = staging / "points.jsonl.tmp";
    WriteTextFile(tmp, text);
    fs::rename(tmp, points_file);
  }
  std::ofstream append(points_file, std::ios::binary | std::ios::app);
  if (!append) throw RuntimeError("cannot append to \"" + points_file.string() + "\"");

  std::vector<SweepPoint> points(static_cast<size_t>(total));
  std::vector<char> have(static_cast<size_t>(total), 0);
  std::vector<long> skip;
  for (SweepPoint& p : resumed) {
    skip.push_back(p.index);
    have[static_cast<size_t>(p.index)] = 1;
    points[static_cast<size_t>(p.index)] = std::move(p);
  }
  std::sort(skip.begin(), skip.end());
  const long resumed_count = static_cast<long>(skip.size());

  SweepOptions sweep = sweep_;
  sweep.threads = Threads(ctx);

  Progress progress(ctx.err, !ctx.quiet, total, resumed_count);
  long computed = 0;
  bool write_failed = false;
  // A failed append stops the sweep: points computed after it would be lost.
  std::atomic<bool> cancel{false};
  sweep.cancel = &cancel;
  // Serialised by RunSweep. Nothing may throw out of it (it may run inside a
  // parallel region), so failures are recorded and raised afterwards.
  auto on_point = [&](const SweepPoint& p) {
    if (p.index < 0 || p.index >= total) return;
    if (!write_failed) {
      append << SweepPointToJson(p).dump(-1, ' ', false,
                                         Json::error_handler_t::replace)
             << "\n"
             << std::flush;
      if (!append) {
        write_failed = true;
        cancel = true;
      }
    }
    points[static_cast<size_t>(p.index)] = p;
    have[static_cast<size_t>(p.index)] = 1;
    ++computed;
    progress.Update(computed, false);
  };
  std::string error;
  const bool swept = RunSweep(scenario_, options_, sweep_axes_, sweep, skip, on_point, &error);
  if (!swept && !write_failed) throw InputError(error);
  append.close();
  if (write_failed) {
    throw RuntimeError("cannot append to \"" + points_file.string() + "\"");
  }
  progress.Update(computed, true);
  const long missing = static_cast<long>(std::count(have.begin(), have.end(), 0));
  if (missing > 0) {
    throw RuntimeError("the sweep returned without " + std::to_string(missing) +
                       " of its points");
  }
  const double wall = SecondsSince(start);
  WriteOutputs(staging, points, wall, resumed_count, ctx);

  RunReport report;
  report.units_total = total;
  report.units_computed = computed;
  report.units_resumed = resumed_count;
  long failed = 0, unconverged = 0;
  for (const SweepPoint& p : points) {
    failed += p.ok ? 0 : 1;
    unconverged += p.convergence_checked && !p.converged ? 1 : 0;
  }
  report.ok = failed == 0;
  std::ostringstream msg;
  if (failed == 0) {
    msg << "sweep: " << total << " points";
    if (resumed_count > 0) msg << " (" << resumed_count << " resumed)";
    if (sweep_.check_convergence) msg << ", " << unconverged << " not converged";
    msg << "; " << std::fixed << std::setprecision(2) << wall << " s";
  } else {
    msg << failed << " of " << total << " sweep points failed";
  }
  report.message = msg.str();
  return report;
}

void SweepJob::WriteOutputs(const fs::path& staging,
                            const std::vector<SweepPoint>& points, double wall,
                            long resumed, const RunContext& ctx) const {
  long failed = 0, unconverged = 0;
  Json list = Json::array();
  for (const SweepPoint& p : points) {
    Json j = Json::object();
    j["index"] = p.index;
    for (size_t k = 0; k < sweep_axes_.size(); ++k) {
      j[sweep_axes_[k].name] = p.values[k];
    }
    j["stick_time"] = p.stick_time;
    j["ok"] = p.ok;
    j["stick_episodes"] = p.stick_episodes;
    j["reversals"] = p.reversals;
    j["steps"] = p.steps;
    if (p.convergence_checked) {
      j["stick_time_tight"] = p.stick_time_tight;
      j["converged"] = p.converged;
      unconverged += p.converged ? 0 : 1;
    }
    if (!p.ok) {
      j["message"] = p.message;
      ++failed;
    }
    list.push_back(std::move(j));
  }
  Json r = Json::object();
  r["job"] = kind();
  r["ok"] = failed == 0;
  std::ostringstream message;
  message << points.size() << " points, " << failed << " failed";
  if (sweep_.check_convergence) message << ", " << unconverged << " not converged";
  r["message"] = message.str();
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
  r["convergence_checked"] = sweep_.check_convergence;
  r["unconverged_points"] = unconverged;
  r["points"] = std::move(list);
  r["wall_seconds"] = wall;
  r["scenario"] = Resolved(ctx);
  WriteTextFile(staging / "result.json", DumpJson(r));

  std::string csv = "index";
  for (const SweepAxis& a : sweep_axes_) csv += "," + a.name;
  csv += ",stick_time,ok,stick_episodes,reversals,steps";
  if (sweep_.check_convergence) csv += ",stick_time_tight,converged";
  csv += "\n";
  for (const SweepPoint& p : points) {
    csv += std::to_string(p.index);
    for (double v : p.values) csv += "," + FormatNumber(v);
    csv += "," + FormatNumber(p.stick_time) + "," + (p.ok ? "1" : "0") + "," +
           std::to_string(p.stick_episodes) + "," + std::to_string(p.reversals) +
           "," + std::to_string(p.steps);
    if (sweep_.check_convergence) {
      csv += "," + FormatNumber(p.stick_time_tight) + "," + (p.converged ? "1" : "0");
    }
    csv += "\n";
  }
  WriteTextFile(staging / "sweep.csv", csv);
  if (plot_) WritePlot(staging, points, ctx);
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
  const bool checked = sweep_.check_convergence;
  std::ostringstream gp;
  gp << "# gnuplot script written by stickslip; redraw with: gnuplot sweep.gp\n"
     << "set terminal pngcairo size 1400,900 noenhanced font \"Sans,12\"\n"
     << "set output \"sweep.png\"\n"
     << "set grid lc rgb \"#dddddd\"\n";
  std::ostringstream title;
  title << "Total stick time over t_a = " << FormatNumber(scenario_.t_a) << " s ("
        << DescribeVoltage(scenario_.voltage) << ", " << MethodName(options_.method)
        << " rtol " << FormatNumber(options_.rtol) << ")";
  long unconverged = 0, failed = 0;
  for (const SweepPoint& p : points) {
    unconverged += p.convergence_checked && !p.converged ? 1 : 0;
    failed += p.ok ? 0 : 1;
  }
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
    WriteTextFile(staging / "sweep_plot.dat", data);
    gp << "set title " << GnuplotQuote(title.str()) << "\n"
       << "set xlabel " << GnuplotQuote(AxisLabel(sweep_axes_[0].name)) << "\n"
       << "set ylabel \"total stick time [s]\"\n"
       << "set yrange [0:*]\nset autoscale xfix\n"
       << "set offsets graph 0.01, graph 0.01, graph 0.05, 0\n"
       << "set key top left box opaque\n"
       << "plot \"sweep_plot.dat\" using 1:($3 == 1 ? $2 : 1/0) with linespoints "
          "lw 1.5 pt 7 ps 0.6 lc rgb \"#2166ac\" title \"stick time"
       << (checked ? "" : " (convergence not checked)") << "\"";
    if (checked) {
      gp << ", \\\n     \"sweep_plot.dat\" using 1:($3 == 1 && $4 == 0 ? $2 : 1/0) "
            "with points pt 6 ps 1.8 lw 2 lc rgb \"#d6604d\" title "
         << GnuplotQuote("not converged: |T(rtol) - T(rtol/" +
                         FormatNumber(sweep_.sensitivity.tight_factor) + ")| > " +
                         FormatNumber(sweep_.sensitivity.converged_threshold) +
                         " s (" + std::to_string(unconverged) + " points)");
    }
    if (failed > 0) {
      gp << ", \\\n     \"sweep_plot.dat\" using 1:($3 == 0 ? 0 : 1/0) with points "
            "pt 2 ps 2 lw 2 lc rgb \"black\" title "
         << GnuplotQuote("simulation failed (" + std::to_string(failed) +
                         " points, drawn at 0)");
    }
    gp << "\n";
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
    WriteTextFile(staging / "sweep_plot.dat", data);
    gp << "set title " << GnuplotQuote(title.str()) << "\n"
       << "set xlabel " << GnuplotQuote(AxisLabel(sweep_axes_[0].name)) << "\n"
       << "set ylabel " << GnuplotQuote(AxisLabel(sweep_axes_[1].name)) << "\n"
       << "set cblabel \"total stick time [s]\"\n"
       << "set palette defined (0 \"#440154\", 1 \"#3b528b\", 2 \"#21918c\", "
          "3 \"#5ec962\", 4 \"#fde725\")\n"
       << "set key below\n"
       << "set autoscale fix\n"
       << "plot \"sweep_plot.dat\" using 1:2:6:7:($4 == 1 ? $3 : 1/0) with "
          "boxxyerror fillstyle solid 1.0 noborder lc palette notitle";
    if (checked) {
      gp << ", \\\n     \"sweep_plot.dat\" using 1:($5 == 0 ? $2 : 1/0) with points "
            "pt 6 ps 2 lw 2 lc rgb \"#ff4040\" title "
         << GnuplotQuote("not converged (" + std::to_string(unconverged) + " points)");
    }
    if (failed > 0) {
      gp << ", \\\n     \"sweep_plot.dat\" using 1:($4 == 0 ? $2 : 1/0) with points "
            "pt 2 ps 1.2 lw 1.5 lc rgb \"black\" title "
         << GnuplotQuote("simulation failed (" + std::to_string(failed) + " points)");
    }
    gp << "\n";
  }
  WriteTextFile(staging / "sweep.gp", gp.str());
  RunGnuplot(staging, "sweep.gp", *ctx.err);
}

std::unique_ptr<Job> ParseSweep(JsonObject& top, const ParseContext& ctx) {
  Scenario scenario = ReadScenario(top, ctx.job_dir);
  SimulatorOptions options = ReadSolverOptions(top);

  bool plot = true;
  if (std::optional<JsonObject> o = top.ReadObject("output")) {
    o->ReadBool("plot", &plot);
    o->CheckNoUnknownKeys();
  }
  if (top.Has("sensitivity")) {
    throw InputError("\"sensitivity\" is for simulate jobs; a sweep checks "
                     "convergence with \"sweep.check_convergence\"");
  }
  std::optional<JsonObject> s = top.ReadObject("sweep");
  if (!s) {
    top.CheckNoUnknownKeys();  // "swep" is a typo, not a missing key
    throw InputError("missing key \"sweep\" (e.g. \"sweep\": {\"parameter\": "
                     "\"mu\", \"start\": 0, \"stop\": 3.5, \"step\": 0.01})");
  }
  // The sweep's own settings, known before an axis is read from the same
  // object (see ReadAxis).
  for (const char* key : {"threads", "check_convergence", "convergence_threshold",
                          "tight_factor"}) {
    s->Has(key);
  }
  std::vector<AxisSpec> axes;
  if (const Json* grid = s->Get("grid")) {
    for (const char* key : {"parameter", "start", "stop", "step", "values"}) {
      if (s->Has(key)) {
        throw InputError("give either \"sweep.grid\" or \"sweep." +
                         std::string(key) + "\", not both");
      }
    }
    if (!grid->is_array()) s->TypeError("grid", "an array of two axis objects");
    if (grid->size() != 2) {
      throw InputError("field \"sweep.grid\" must list exactly 2 axes, got " +
                       std::to_string(grid->size()) +
                       " (a 1-D sweep puts \"parameter\" in \"sweep\" itself)");
    }
    for (size_t i = 0; i < grid->size(); ++i) {
      JsonObject axis((*grid)[i], "sweep.grid[" + std::to_string(i) + "]");
      axes.push_back(ReadAxis(axis, scenario));
      axis.CheckNoUnknownKeys();
    }
    if (axes[0].axis.name == axes[1].axis.name) {
      throw InputError("sweep.grid[1].parameter = \"" + axes[1].axis.name +
                       "\": the same parameter as sweep.grid[0]");
    }
  } else {
    axes.push_back(ReadAxis(*s, scenario));
  }
  SweepOptions sweep;
  long threads = 0;
  if (s->ReadInteger("threads", &threads, 0, 4096)) {
    sweep.threads = static_cast<int>(threads);
  }
  s->ReadBool("check_convergence", &sweep.check_convergence);
  s->ReadNumber("convergence_threshold", &sweep.sensitivity.converged_threshold);
  s->ReadNumber("tight_factor", &sweep.sensitivity.tight_factor);
  s->CheckNoUnknownKeys();
  // A sweep compares stick times only; the Lyapunov estimate is for simulate.
  sweep.sensitivity.estimate_lyapunov = false;
  std::string error;
  if (!sweep.IsValid(&error)) throw InputError("sweep: " + error);
  top.CheckNoUnknownKeys();
  return std::make_unique<SweepJob>(ctx, std::move(scenario), std::move(options),
                                    std::move(axes), sweep, plot);
}

}  // namespace

JobKind SweepJobKind() {
  return {"sweep", "stick time over a range, list or 2-D grid of parameters",
          ParseSweep};
}

}  // namespace stickslip::cli
