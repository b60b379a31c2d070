#include "job_kinds.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "distributed_search.h"
#include "errors.h"
#include "input_limits.h"
#include "job_common.h"
#include "json_identify.h"
#include "json_libsim.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/format.h"
#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

using identify::Experiment;
using identify::FitOptions;
using identify::FitParameter;
using identify::FitReport;

std::string FitCsvName(size_t k, size_t n) {
  return n == 1 ? "fit.csv" : "fit_" + std::to_string(k) + ".csv";
}

// fit.csv (fit_<k>.csv of several): t, then each recorded channel
// measured, fitted and their difference.
void WriteFitCsv(const fs::path& path, const Experiment& x, const identify::Trace& fit) {
  std::string s = "t";
  const bool c = x.trace.has_current(), a = x.trace.has_angle();
  if (c) s += ",current,current_fit,current_residual";
  if (a) s += ",angle,angle_fit,angle_residual";
  s += "\n";
  for (size_t i = 0; i < x.trace.size(); ++i) {
    s += FormatNumber(x.trace.t[i]);
    if (c) {
      s += "," + FormatNumber(x.trace.current[i]) + "," + FormatNumber(fit.current[i]) + "," +
           FormatNumber(x.trace.current[i] - fit.current[i]);
    }
    if (a) {
      s += "," + FormatNumber(x.trace.angle[i]) + "," + FormatNumber(fit.angle[i]) + "," +
           FormatNumber(x.trace.angle[i] - fit.angle[i]);
    }
    s += "\n";
  }
  WriteTextFile(path, s);
}

class IdentifyJob : public JobBase {
 public:
  using JobBase::JobBase;
  std::string kind() const override { return "identify"; }

  std::string Describe() const override {
    std::ostringstream os;
    os << "identify ";
    for (size_t i = 0; i < options_.parameters.size(); ++i) {
      os << (i ? ", " : "") << options_.parameters[i].name;
    }
    os << " from " << experiments_.size() << (experiments_.size() == 1 ? " trace" : " traces")
       << " (";
    for (size_t i = 0; i < experiments_.size(); ++i) {
      os << (i ? ", " : "") << experiments_[i].trace_path << ": "
         << experiments_[i].experiment.trace.size() << " samples";
    }
    os << "), " << options_.starts << (options_.starts == 1 ? " start" : " starts");
    return os.str();
  }

  Json Resolved(const RunContext& ctx) const override {
    Json j = ResolvedHead(base_, /*resolve_defaults=*/true, options_.simulator);
    j.erase("t_a");
    j["experiments"] = Json::array();
    for (const ExperimentSpec& e : experiments_) j["experiments"].push_back(ExperimentToJson(e));
    FitOptions o = options_;
    o.threads = Threads(ctx);
    std::vector<identify::Candidate> candidates = candidates_;  // written when not empty
    j["fit"] = FieldsToJson(FitTable(Scenario{}, &candidates), o);
    j["output"] = FieldsToJson(PlotOutputTable(), output_);
    return WithLimits(std::move(j));
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;
  // A worker's part: the same fit, whose starts stage it serves.
  void Serve(const RunContext& ctx) override {
    if (DistributesStarts()) identify::Fit(Experiments(), Options(ctx));
  }
  std::optional<ThreadSetting> OwnThreads() const override {
    return ThreadSetting{"fit.threads", options_.threads};
  }

  // Under mpirun the starts of a fit are spread over the processes (one
  // start per work item); a model comparison runs on rank 0 alone.
  bool DistributesStarts() const { return candidates_.empty(); }
  std::vector<Experiment> Experiments() const {
    std::vector<Experiment> experiments;
    for (const ExperimentSpec& e : experiments_) experiments.push_back(e.experiment);
    return experiments;
  }
  // The fit's options in this run: --threads, and the distributed starts.
  FitOptions Options(const RunContext& ctx) const {
    FitOptions options = options_;
    options.threads = Threads(ctx);
    if (IsDistributed(ctx) && DistributesStarts()) {
      options.run_starts = DistributedStarts(ctx, context_.job_file.string(), options.threads);
    }
    return options;
  }
  void WritePlot(const fs::path& staging, const FitReport& r, const RunContext& ctx) const;

  Scenario base_;
  std::vector<ExperimentSpec> experiments_;
  FitOptions options_;
  std::vector<identify::Candidate> candidates_;  // empty: one fit
  PlotOutput output_;
};

void IdentifyJob::WritePlot(const fs::path& staging, const FitReport& r,
                            const RunContext& ctx) const {
  // Experiment 0 (the others are in their CSV files): each channel above,
  // its residual below.
  const Experiment& x = experiments_[0].experiment;
  const std::string csv = FitCsvName(0, experiments_.size());
  std::vector<std::pair<std::string, int>> channels;  // name, first column
  int col = 2;
  if (x.trace.has_current()) channels.emplace_back("current", col), col += 3;
  if (x.trace.has_angle()) channels.emplace_back("angle", col);
  std::ostringstream title;
  title << "identify: ";
  for (size_t i = 0; i < r.parameters.size(); ++i) {
    const auto& p = r.parameters[i];
    title << (i ? ", " : "") << p.name << " = " << std::setprecision(6) << p.estimate << " +- "
          << std::setprecision(2) << p.std_error;
  }
  title << (r.adequate ? "  [adequate]" : "  [NOT ADEQUATE: the model does not explain the data]");
  // The residual panel's key: the channel's adequacy verdict and tests.
  auto verdict = [&](const std::string& name) {
    for (const identify::ChannelFit& ch : r.channels) {
      if (ch.experiment != 0 || identify::ChannelName(ch.channel) != name) continue;
      std::ostringstream v;
      v << (ch.adequate ? "adequate" : "NOT ADEQUATE") << ": ";
      if (ch.sigma_estimated) {
        v << "sigma estimated";
      } else {
        v << "chi2/dof " << std::setprecision(3) << ch.chi2 / std::max(ch.chi2_dof, 1.0);
      }
      v << ", Ljung-Box p " << std::setprecision(2) << ch.ljung_box_p << ", runs z "
        << std::setprecision(2) << ch.runs_z;
      // An encoder's angle: its null is the quantiser's (SCHEMA.md, channels).
      if (ch.null_replicates > 0) v << " (quantiser's null " << ch.runs_z_null_mean << ")";
      v << ", stick-exit ratio " << ch.stick_ratio;
      return v.str();
    }
    return std::string("measured - fitted");
  };
  std::ostringstream gp;
  gp << GnuplotHeader("identify", 1800, 450 * static_cast<int>(channels.size()), 11)
     << "set datafile separator \",\"\n"
     << "set grid lc rgb \"#dddddd\"\n"
     << "set lmargin at screen 0.08\nset rmargin at screen 0.98\n"
     << "set key top right opaque\n"
     << "set multiplot layout " << 2 * channels.size() << ",1 title "
     << GnuplotQuote(title.str()) << "\n";
  for (size_t k = 0; k < channels.size(); ++k) {
    const auto& [name, c] = channels[k];
    const std::string unit = name == "current" ? "A" : "rad";
    gp << "set xlabel \"\"\n"
       << "set ylabel \"" << name << " [" << unit << "]\"\n"
       << "plot \"" << csv << "\" skip 1 using 1:" << c
       << " with points pt 7 ps 0.3 lc rgb \"#999999\" title \"measured\", \\\n"
       << "     \"" << csv << "\" skip 1 using 1:" << c + 1
       << " with lines lw 1.5 lc rgb \"#2166ac\" title \"fitted\"\n"
       << "set ylabel \"residual [" << unit << "]\"\n"
       << (k + 1 == channels.size() ? "set xlabel \"t [s]\"\n" : "")
       << "plot \"" << csv << "\" skip 1 using 1:" << c + 2
       << " with points pt 7 ps 0.3 lc rgb \"" << (verdict(name).rfind("adequate", 0) == 0 ? "#4d4d4d" : "#b2182b")
       << "\" title " << GnuplotQuote("measured - fitted; " + verdict(name)) << "\n";
  }
  gp << "unset multiplot\n";
  WriteAndRunGnuplot(staging, "identify", gp.str(), *ctx.err);
}

// gnuplot's expression for the covariance's quadratic in x: 1/2 ((x - est)
// / se)^2, in the fitted coordinate (ln x for a log-space parameter).
std::string Quadratic(const identify::ParameterEstimate& p) {
  std::ostringstream q;
  q.precision(17);
  if (p.log_space) {
    const double se_z = p.std_error / p.estimate;
    q << "0.5*((log(x) - log(" << p.estimate << "))/" << se_z << ")**2";
  } else {
    q << "0.5*((x - " << p.estimate << ")/" << p.std_error << ")**2";
  }
  return q.str();
}

// The gnuplot script of profile `pr`, named `name`; `est` (may be null) is
// the parameter's estimate.
std::string ProfileScript(const identify::ParameterProfile& pr,
                          const identify::ParameterEstimate* est, const std::string& name) {
  std::ostringstream gp;
  gp.precision(17);
  gp << GnuplotHeader(name, 1000, 700, 11) << "set grid lc rgb \"#dddddd\"\n"
     << "set key top center opaque\n"
     << "set title " << GnuplotQuote("profile likelihood of " + pr.name) << "\n"
     << "set xlabel " << GnuplotQuote(pr.name) << "\n"
     << "set ylabel \"(C_p - C_min) / s^2\"\n"
     << "set yrange [0:*]\n";
  const auto vline = [&](double x, const char* colour) {
    if (std::isfinite(x)) {
      gp << "set arrow from " << x << ", graph 0 to " << x << ", graph 1 nohead lc rgb \""
         << colour << "\" dt 2\n";
    }
  };
  if (!pr.low_open) vline(pr.ci95_low, "#2166ac");
  if (!pr.high_open) vline(pr.ci95_high, "#2166ac");
  vline(pr.covariance_low, "#b2182b");
  vline(pr.covariance_high, "#b2182b");
  gp << "plot \"" << name << ".dat\" using 1:2 with linespoints pt 7 lw 1.5 lc rgb \"#2166ac\" "
        "title \"profile (re-optimised; dashed: its 95% interval)\"";
  if (est != nullptr && std::isfinite(est->std_error) && est->std_error > 0.0) {
    gp << ", \\\n     " << Quadratic(*est)
       << " with lines lw 1 lc rgb \"#b2182b\" title \"covariance quadratic (dashed: its 95% interval)\"";
  }
  gp << ", \\\n     1.9207294103470618 with lines lc rgb \"#444444\" title \"chi^2_1(0.95)/2\"\n";
  return gp.str();
}

// The profile-likelihood figures, for each profile of `r`:
// profile_<name>.dat (value, (C_p - C_min) / s^2 of each re-optimised
// point), profile_<name>.gp and, through gnuplot, profile_<name>.png: the
// profile, the quadratic the covariance implies, the threshold 1.92 and
// both 95% intervals. Returns the files written (a failing gnuplot is a
// warning on `warn`, as for every plot).
std::vector<std::string> WriteProfilePlots(const fs::path& dir, const FitReport& r, bool plot,
                                           std::ostream& warn) {
  std::vector<std::string> files;
  for (const identify::ParameterProfile& pr : r.profiles) {
    if (pr.points.empty()) continue;
    const std::string name = ProfilePlotName(pr.name);
    std::string dat = "# " + pr.name + ", (C_p - C_min) / s^2\n";
    for (const identify::ProfilePoint& q : pr.points) {
      if (q.ok) dat += FormatNumber(q.value) + " " + FormatNumber(q.delta_cost) + "\n";
    }
    WriteTextFile(dir / (name + ".dat"), dat);
    files.push_back(name + ".dat");
    if (!plot) continue;
    const identify::ParameterEstimate* est = nullptr;
    for (const identify::ParameterEstimate& p : r.parameters) {
      if (p.name == pr.name) est = &p;
    }
    const bool drawn = WriteAndRunGnuplot(dir, name, ProfileScript(pr, est, name), warn);
    files.push_back(name + ".gp");
    if (drawn) files.push_back(name + ".png");
  }
  return files;
}

RunReport IdentifyJob::Run(const fs::path& staging, const RunContext& ctx) {
  FitOptions options = Options(ctx);
  const std::vector<Experiment> experiments = Experiments();
  // The budget (limits) bounds a run on one process (SCHEMA.md).
  BudgetWatch watch(limits_, ctx.stop);
  if (!IsDistributed(ctx)) options.simulator.budget = watch.budget();
  // One fit, or the comparison's chosen candidate (the rest of the result
  // is that candidate's).
  identify::Comparison comparison;
  FitReport r;
  if (candidates_.empty()) {
    r = identify::Fit(experiments, options);
  } else {
    comparison = identify::CompareModels(experiments, options, candidates_);
    if (comparison.chosen >= 0) {
      r = comparison.candidates[static_cast<size_t>(comparison.chosen)].report;
    } else {
      r.message = comparison.message;
    }
  }
  watch.ThrowIfExhausted("during the fit");

  Json j = ResultHead(r.ok, r.message);
  WriteFitReport(r, experiments_.size(), &j);
  if (!candidates_.empty()) j["comparison"] = ComparisonToJson(comparison);
  Json files = Json::array();
  if (r.ok) {
    for (size_t k = 0; k < experiments_.size(); ++k) {
      const std::string name = FitCsvName(k, experiments_.size());
      WriteFitCsv(staging / name, experiments_[k].experiment, r.fitted[k]);
      files.push_back(name);
    }
    for (const std::string& f : WriteProfilePlots(staging, r, output_.plot, *ctx.err)) {
      files.push_back(f);
    }
  }
  j["files"] = files;
  j["scenario"] = Resolved(ctx);
  WriteTextFile(staging / "result.json", DumpJson(j));
  if (r.ok && output_.plot) WritePlot(staging, r, ctx);

  Tell(ctx, "note", r.notes);
  Tell(ctx, "warning", r.warnings);
  std::ostringstream msg;
  if (r.ok) {
    msg << "identify:";
    for (const auto& p : r.parameters) {
      msg << " " << p.name << " = " << std::setprecision(7) << p.estimate << " +- "
          << std::setprecision(2) << p.std_error << (p.identifiability == "ok" ? "" : " (" + p.identifiability + ")")
          << ";";
    }
    msg << " " << r.simulations << " simulations, " << FixedSeconds(r.wall_seconds);
    if (!candidates_.empty()) msg << "; chose " << comparison.reason;
    if (!r.adequate) msg << "; NOT ADEQUATE: the model does not explain the data";
  } else {
    msg << "fit failed: " << r.message;
  }
  return {r.ok, msg.str(), r.simulations, r.simulations};
}

std::unique_ptr<Job> ParseIdentify(JsonObject& top, const ParseContext& ctx) {
  if (top.Has("t_a")) {
    throw InputError("t_a: not used by identify (the horizon is each trace's last time)");
  }
  auto job = std::make_unique<IdentifyJob>(ctx);
  const Scenario& base = job->base_ = ReadScenario(top, ctx.job_dir);
  const SimulatorOptions solver = ReadSolverOptions(top);
  std::vector<ExperimentSpec>& experiments = job->experiments_;
  const bool has_trace = top.Has("trace");
  const Json* list = top.Get("experiments");
  if (has_trace && list != nullptr) {
    throw InputError("give either \"trace\" (one experiment) or \"experiments\", not both");
  }
  if (list != nullptr) {
    if (!list->is_array() || list->empty()) {
      top.TypeError("experiments", "a non-empty array of experiment objects");
    }
    if (list->size() > kMaxExperiments) {
      throw InputError("experiments: " + std::to_string(list->size()) + " experiments; at most " +
                       std::to_string(kMaxExperiments));
    }
    for (size_t i = 0; i < list->size(); ++i) {
      JsonObject e((*list)[i], "experiments[" + std::to_string(i) + "]");
      experiments.push_back(ReadExperiment(e, base, false, ctx.job_dir));
      e.CheckNoUnknownKeys();
    }
  } else if (has_trace) {
    experiments.push_back(ReadExperiment(top, base, true, ctx.job_dir));
  } else {
    throw InputError("missing key \"trace\" (the measured CSV file) or \"experiments\"");
  }
  FitOptions& options = job->options_;
  options.parameters = identify::DefaultFitParameters();
  ReadObjectFields(top, "fit", FitTable(base, &job->candidates_), &options);
  options.simulator = solver;
  ReadObjectFields(top, "output", PlotOutputTable(), &job->output_);
  job->limits_ = ReadLimits(top);
  top.CheckNoUnknownKeys();
  Validate(options, "fit.");
  if (options.method == identify::FitMethod::kMultipleShooting) {
    // What multiple shooting cannot fit, stated by the job itself (the fit
    // says the same when only the data choose it: an automatic smoothing):
    // a smoothed recorded voltage.
    for (size_t k = 0; k < experiments.size(); ++k) {
      const Experiment& x = experiments[k].experiment;
      if (x.use_recorded_voltage && x.voltage_input == identify::VoltageInput::kSmooth) {
        throw InputError((has_trace ? "" : "experiments[" + std::to_string(k) + "].") +
                             "voltage_input = \"smooth\": multiple shooting does not fit a smoothed voltage (fit.method \"multiple_shooting\"); use \"raw\"",
                         experiments[k].resolved_path.string());
      }
    }
  } else if (options.horizon_start > 0.0) {
    // Horizons h0, h0 g, h0 g^2, ... up to the longest record.
    double span = 0.0;
    for (const ExperimentSpec& e : experiments) {
      const std::vector<double>& t = e.experiment.trace.t;
      if (!t.empty()) span = std::max(span, t.back() - t.front());
    }
    const double stages =
        std::log(std::max(1.0, span / options.horizon_start)) / std::log(options.horizon_growth);
    if (stages > kMaxHorizonStages) {
      throw InputError("fit.horizon_start = " + FormatNumber(options.horizon_start) +
                       ", horizon_growth = " + FormatNumber(options.horizon_growth) + ": " +
                       FormatNumber(std::ceil(stages)) + " horizon stages to the record's " +
                       FormatNumber(span) + " s; at most " + std::to_string(kMaxHorizonStages));
    }
  }
  // Enough data for the parameters: the listed ones (per-experiment names
  // once per experiment) and, a lower bound of what the fit adds itself,
  // the sensor parameters it always adds (fit.sensor_parameters: the
  // current's offset and gain, the delay, and for the angle of a single-
  // shooting fit its offset or the start state). The residuals are an upper
  // bound (before outliers are dropped and an encoder's repeated readings
  // merged): too few here is too few for the fit.
  const std::vector<FitParameter>& listed = options.parameters;
  const auto added = [&](const std::string& name) {
    if (!options.sensor_parameters) return false;
    for (const FitParameter& fp : listed) {
      if (fp.name == name) return false;
    }
    return std::find(options.fixed.begin(), options.fixed.end(), name) == options.fixed.end();
  };
  size_t p = 0;
  for (const FitParameter& fp : listed) {
    const bool model = FindParameterInfo(fp.name) != nullptr;  // also a field's mu_K
    p += model ? 1 : experiments.size();
  }
  size_t residuals = 0;
  for (const ExperimentSpec& e : experiments) {
    const Experiment& x = e.experiment;
    residuals += x.trace.size() * ((x.use_current ? 1 : 0) + (x.use_angle ? 1 : 0));
    if (x.use_current) p += (added("current_offset") ? 1 : 0) + (added("current_gain") ? 1 : 0);
    const double span = x.trace.size() > 1 ? x.trace.t.back() - x.trace.t.front() : 0.0;
    if (span > 0.0 && std::fabs(x.sensors.delay) < std::min(0.02, 0.5 * span) && added("delay")) {
      ++p;
    }
    // The angle offset, or else the start state (alpha0 and c0), unless the
    // job lists a start parameter itself.
    if (x.use_angle && options.method != identify::FitMethod::kMultipleShooting &&
        added("angle_offset") && added("alpha0") && added("omega0") && added("c0")) {
      ++p;
    }
  }
  if (residuals <= p) {
    const ExperimentSpec& e = experiments.front();
    throw InputError("fewer samples than parameters: " + std::to_string(e.experiment.trace.size()) +
                         " samples (" + std::to_string(residuals) + " residuals in all) for " +
                         std::to_string(p) + " fitted parameters; need more residuals than parameters",
                     e.resolved_path.string());
  }
  return job;
}

}  // namespace

JobKind IdentifyJobKind() {
  return {"identify", "fit model parameters to measured traces (Ceres)", ParseIdentify};
}

}  // namespace stickslip::cli
