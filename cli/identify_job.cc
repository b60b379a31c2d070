#include "identify_job.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "csv.h"
#include "errors.h"
#include "job_common.h"
#include "json_libsim.h"
#include "output_dir.h"
#include "plot.h"
#include "stickslip/identify/fit.h"
#include "suggest.h"
#include "trace_csv.h"

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

using identify::Experiment;
using identify::FitOptions;
using identify::FitParameter;
using identify::FitReport;

// An experiment as the job file gave it.
struct ExperimentSpec {
  Experiment experiment;
  std::string trace_path;   // as written in the job
  fs::path resolved_path;   // where it was read
  std::vector<std::string> channels;
};

const std::vector<std::string>& ModelNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const ParameterInfo& info : ModelParameterTable()) n.push_back(info.name);
    n.push_back("centripetal");
    return n;
  }();
  return names;
}

// Reads the experiment keys of `obj` (an element of "experiments", or the
// top level for a single "trace"); the model comes from `base`.
ExperimentSpec ReadExperiment(JsonObject& obj, const Scenario& base, bool top_level,
                              const fs::path& job_dir) {
  ExperimentSpec spec;
  Experiment& x = spec.experiment;
  x.scenario = base;
  if (!top_level) {
    for (const std::string& key : obj.Keys()) {
      const auto& m = ModelNames();
      if (std::find(m.begin(), m.end(), key) != m.end() || key == "t_a" || key == "solver") {
        throw InputError("\"" + obj.FieldName(key) + "\": model parameters and the solver "
                         "are shared by all experiments; give them at the top level");
      }
    }
    bool voltage_given = obj.Has("voltage") || obj.Has("v0") || obj.Has("v1") || obj.Has("omega_v");
    const bool initial_given[3] = {obj.Has("alpha0"), obj.Has("omega0"), obj.Has("c0")};
    Scenario own = ReadScenario(obj, job_dir);
    if (voltage_given) x.scenario.voltage = own.voltage;
    if (initial_given[0]) x.scenario.initial.alpha0 = own.initial.alpha0;
    if (initial_given[1]) x.scenario.initial.omega0 = own.initial.omega0;
    if (initial_given[2]) x.scenario.initial.c0 = own.initial.c0;
    obj.ReadString("name", &x.name);
  }
  if (!obj.ReadString("trace", &spec.trace_path)) {
    throw InputError("field \"" + obj.FieldName("trace") +
                     "\" is required: the CSV file of the measured trace");
  }
  obj.ReadBool("use_recorded_voltage", &x.use_recorded_voltage);
  if (const Json* c = obj.Get("channels")) {
    if (!c->is_array() || c->empty()) {
      obj.TypeError("channels", "a non-empty array of \"current\", \"angle\"");
    }
    x.use_current = x.use_angle = false;
    for (const Json& v : *c) {
      if (v == "current") {
        x.use_current = true;
      } else if (v == "angle") {
        x.use_angle = true;
      } else {
        throw InputError("field \"" + obj.FieldName("channels") +
                         "\" may hold only \"current\" and \"angle\", got " + Abbreviate(v));
      }
    }
    if (x.use_current) spec.channels.push_back("current");
    if (x.use_angle) spec.channels.push_back("angle");
  }
  for (const char* key : {"sigma_current", "sigma_angle"}) {
    double* target = std::string(key) == "sigma_current" ? &x.sigma_current : &x.sigma_angle;
    if (const Json* v = obj.Get(key)) {
      if (v->is_string() && *v == "estimate") {
        *target = 0.0;
      } else if (v->is_number() && v->get<double>() > 0.0 && std::isfinite(v->get<double>())) {
        *target = v->get<double>();
      } else {
        obj.TypeError(key, "a number > 0 or \"estimate\"");
      }
    }
  }
  spec.resolved_path = ResolveDataFile(obj.FieldName("trace"), spec.trace_path, job_dir);
  TraceColumns columns;
  columns.channels = spec.channels;
  columns.voltage = x.use_recorded_voltage;
  x.trace = ReadTraceCsv(spec.resolved_path, spec.resolved_path.string(), columns);
  if (!x.trace.has_current()) x.use_current = false;
  if (!x.trace.has_angle()) x.use_angle = false;
  if (spec.channels.empty()) {
    if (x.use_current) spec.channels.push_back("current");
    if (x.use_angle) spec.channels.push_back("angle");
  }
  return spec;
}

FitParameter ReadParameterSpec(const std::string& name, JsonObject* p) {
  FitParameter fp;
  fp.name = name;
  if (p == nullptr) return fp;
  p->ReadNumber("initial", &fp.initial);
  p->ReadNumber("lower", &fp.lower);
  p->ReadNumber("upper", &fp.upper);
  std::string space;
  if (p->ReadChoice("space", {"auto", "log", "linear"}, &space)) {
    fp.space = space == "log" ? identify::Space::kLog
               : space == "linear" ? identify::Space::kLinear
                                   : identify::Space::kAuto;
  }
  p->CheckNoUnknownKeys();
  return fp;
}

FitOptions ReadFitOptions(JsonObject& top, const Scenario& scenario) {
  FitOptions o;
  o.parameters = identify::DefaultFitParameters();
  std::optional<JsonObject> f = top.ReadObject("fit");
  if (!f) return o;
  std::vector<std::string> valid = scenario.ScalarNames();
  valid.erase(std::remove(valid.begin(), valid.end(), "t_a"), valid.end());
  auto check_name = [&](const std::string& name, const std::string& field) {
    if (std::find(valid.begin(), valid.end(), name) == valid.end()) {
      throw InputError(field + ": \"" + name + "\" is not a fittable parameter" +
                       SuggestionSuffix(name, valid) + " (fittable: " + QuotedList(valid) + ")");
    }
  };
  if (const Json* ps = f->Get("parameters")) {
    o.parameters.clear();
    const std::string field = f->FieldName("parameters");
    if (ps->is_array()) {
      for (size_t i = 0; i < ps->size(); ++i) {
        if (!(*ps)[i].is_string()) {
          f->TypeError("parameters", "an array of names or an object of name -> settings");
        }
        const std::string name = (*ps)[i].get<std::string>();
        check_name(name, field + "[" + std::to_string(i) + "]");
        o.parameters.push_back(ReadParameterSpec(name, nullptr));
      }
    } else if (ps->is_object()) {
      for (auto it = ps->begin(); it != ps->end(); ++it) {
        check_name(it.key(), field);
        JsonObject p(it.value(), field + "." + it.key());
        o.parameters.push_back(ReadParameterSpec(it.key(), &p));
      }
    } else {
      f->TypeError("parameters", "an array of names or an object of name -> settings");
    }
    if (o.parameters.empty()) throw InputError("field \"" + field + "\" is empty: nothing to fit");
  }
  std::string choice;
  if (f->ReadChoice("derivative", {"central", "forward", "ridders"}, &choice)) {
    o.derivative = choice == "forward"   ? identify::Derivative::kForward
                   : choice == "ridders" ? identify::Derivative::kRidders
                                         : identify::Derivative::kCentral;
  }
  f->ReadNumber("relative_step", &o.relative_step);
  f->ReadNumber("step_target", &o.step_target);
  f->ReadNumber("ridders_initial_step", &o.ridders_initial_step);
  long n = 0;
  if (f->ReadInteger("ridders_levels", &n, 1, 10)) o.ridders_levels = static_cast<int>(n);
  if (f->ReadChoice("loss", {"none", "huber", "cauchy"}, &choice)) {
    o.loss = choice == "huber"    ? identify::Loss::kHuber
             : choice == "cauchy" ? identify::Loss::kCauchy
                                  : identify::Loss::kNone;
  }
  f->ReadNumber("loss_scale", &o.loss_scale);
  f->ReadNumber("horizon_start", &o.horizon_start);
  f->ReadNumber("horizon_growth", &o.horizon_growth);
  if (f->ReadInteger("starts", &n, 1, 10000)) o.starts = static_cast<int>(n);
  if (f->ReadChoice("start_design", {"halton", "lhs"}, &choice)) {
    o.start_design = choice == "lhs" ? identify::StartDesign::kLatinHypercube
                                     : identify::StartDesign::kHalton;
  }
  if (f->ReadInteger("seed", &n, 0, 9007199254740992L)) o.seed = static_cast<std::uint64_t>(n);
  f->ReadBool("include_initial_guess", &o.include_initial_guess);
  if (f->ReadInteger("max_iterations", &n, 1, 100000)) o.max_iterations = static_cast<int>(n);
  f->ReadNumber("function_tolerance", &o.function_tolerance);
  f->ReadNumber("gradient_tolerance", &o.gradient_tolerance);
  f->ReadNumber("parameter_tolerance", &o.parameter_tolerance);
  f->ReadNumber("rank_tolerance", &o.rank_tolerance);
  f->ReadNumber("poor_relative_se", &o.poor_relative_se);
  if (f->ReadInteger("threads", &n, 0, 4096)) o.threads = static_cast<int>(n);
  f->CheckNoUnknownKeys();
  return o;
}

Json FitOptionsToJson(const FitOptions& o) {
  Json params = Json::object();
  for (const FitParameter& p : o.parameters) {
    Json q = Json::object();
    q["initial"] = NumberOrNull(p.initial);
    q["lower"] = NumberOrNull(p.lower);
    q["upper"] = NumberOrNull(p.upper);
    q["space"] = p.space == identify::Space::kLog      ? "log"
                 : p.space == identify::Space::kLinear ? "linear"
                                                       : "auto";
    params[p.name] = q;
  }
  return Json{{"parameters", params},
              {"derivative", identify::DerivativeName(o.derivative)},
              {"relative_step", o.relative_step},
              {"step_target", o.step_target},
              {"ridders_initial_step", o.ridders_initial_step},
              {"ridders_levels", o.ridders_levels},
              {"loss", identify::LossName(o.loss)},
              {"loss_scale", o.loss_scale},
              {"horizon_start", o.horizon_start},
              {"horizon_growth", o.horizon_growth},
              {"starts", o.starts},
              {"start_design", identify::StartDesignName(o.start_design)},
              {"seed", o.seed},
              {"include_initial_guess", o.include_initial_guess},
              {"max_iterations", o.max_iterations},
              {"function_tolerance", o.function_tolerance},
              {"gradient_tolerance", o.gradient_tolerance},
              {"parameter_tolerance", o.parameter_tolerance},
              {"rank_tolerance", o.rank_tolerance},
              {"poor_relative_se", o.poor_relative_se},
              {"threads", o.threads}};
}

class IdentifyJob : public Job {
 public:
  IdentifyJob(ParseContext context, Scenario base, std::vector<ExperimentSpec> experiments,
              FitOptions options, bool plot, bool top_level_trace)
      : context_(std::move(context)),
        base_(std::move(base)),
        experiments_(std::move(experiments)),
        options_(std::move(options)),
        plot_(plot),
        top_level_trace_(top_level_trace) {}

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
    Json j = ResolvedBase(kind(), context_.description, base_, /*resolve_defaults=*/true,
                          options_.simulator);
    j.erase("t_a");
    Json exps = Json::array();
    for (const ExperimentSpec& e : experiments_) {
      Json x = Json::object();
      if (!e.experiment.name.empty()) x["name"] = e.experiment.name;
      x["trace"] = e.trace_path;
      x["channels"] = e.channels;
      x["use_recorded_voltage"] = e.experiment.use_recorded_voltage;
      x["sigma_current"] = e.experiment.sigma_current > 0 ? Json(e.experiment.sigma_current)
                                                          : Json("estimate");
      x["sigma_angle"] = e.experiment.sigma_angle > 0 ? Json(e.experiment.sigma_angle)
                                                      : Json("estimate");
      x["alpha0"] = e.experiment.scenario.initial.alpha0;
      x["omega0"] = e.experiment.scenario.initial.omega0;
      if (e.experiment.scenario.initial.c0) x["c0"] = *e.experiment.scenario.initial.c0;
      if (!e.experiment.use_recorded_voltage) x["voltage"] = VoltageToJson(e.experiment.scenario.voltage);
      exps.push_back(x);
    }
    j["experiments"] = exps;
    FitOptions o = options_;
    if (ctx.threads) o.threads = *ctx.threads;
    j["fit"] = FitOptionsToJson(o);
    j["output"] = Json{{"plot", plot_}};
    return j;
  }

  RunReport Run(const fs::path& staging, const RunContext& ctx) override;

 private:
  void WriteFitCsv(const fs::path& path, const Experiment& x, const identify::Trace& fit) const;
  void WritePlot(const fs::path& staging, const FitReport& r, const RunContext& ctx) const;

  ParseContext context_;
  Scenario base_;
  std::vector<ExperimentSpec> experiments_;
  FitOptions options_;
  bool plot_;
  bool top_level_trace_;
};

Json StagesJson(const identify::StartReport& s) {
  Json a = Json::array();
  for (const identify::StageReport& st : s.stages) {
    a.push_back(Json{{"horizon", st.horizon},
                     {"iterations", st.iterations},
                     {"simulations", st.simulations},
                     {"cost", st.cost},
                     {"wall_seconds", st.wall_seconds}});
  }
  return a;
}

std::string FitCsvName(size_t k, size_t n) {
  return n == 1 ? "fit.csv" : "fit_" + std::to_string(k) + ".csv";
}

void IdentifyJob::WriteFitCsv(const fs::path& path, const Experiment& x,
                              const identify::Trace& fit) const {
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
    std::ostringstream v;
    v << std::setprecision(6) << p.estimate << " +- " << std::setprecision(2) << p.std_error;
    title << (i ? ", " : "") << p.name << " = " << v.str();
  }
  std::ostringstream gp;
  gp << "# gnuplot script written by stickslip; redraw with: gnuplot identify.gp\n"
     << "set terminal pngcairo size 1800," << 450 * channels.size()
     << " noenhanced font \"Sans,11\"\n"
     << "set output \"identify.png\"\n"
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
       << " with points pt 7 ps 0.3 lc rgb \"#b2182b\" title \"measured - fitted\"\n";
  }
  gp << "unset multiplot\n";
  WriteTextFile(staging / "identify.gp", gp.str());
  RunGnuplot(staging, "identify.gp", *ctx.err);
}

RunReport IdentifyJob::Run(const fs::path& staging, const RunContext& ctx) {
  FitOptions options = options_;
  if (ctx.threads) options.threads = *ctx.threads;
  std::vector<Experiment> experiments;
  for (const ExperimentSpec& e : experiments_) experiments.push_back(e.experiment);
  const FitReport r = identify::Fit(experiments, options);

  Json j = Json::object();
  j["job"] = kind();
  j["ok"] = r.ok;
  j["message"] = r.message;
  Json params = Json::object();
  std::vector<std::string> names;
  for (const auto& p : r.parameters) {
    names.push_back(p.name);
    params[p.name] = Json{{"estimate", p.estimate},
                          {"std_error", NumberOrNull(p.std_error)},
                          {"ci95", Json::array({NumberOrNull(p.ci95_low), NumberOrNull(p.ci95_high)})},
                          {"initial", p.initial},
                          {"lower", NumberOrNull(p.lower)},
                          {"upper", NumberOrNull(p.upper)},
                          {"space", p.log_space ? "log" : "linear"},
                          {"at_bound", p.at_bound},
                          {"identifiability", p.identifiability}};
  }
  j["parameters"] = params;
  j["identifiable"] = r.identifiable;
  j["warnings"] = r.warnings;
  auto matrix = [](const std::vector<std::vector<double>>& m) {
    Json a = Json::array();
    for (const auto& row : m) {
      Json jr = Json::array();
      for (double v : row) jr.push_back(NumberOrNull(v));
      a.push_back(jr);
    }
    return a;
  };
  j["correlation"] = Json{{"names", names}, {"matrix", matrix(r.correlation)}};
  j["covariance"] = Json{{"names", names}, {"matrix", matrix(r.covariance)}};
  j["cost"] = r.cost;
  j["residuals"] = r.residuals;
  j["residual_variance"] = NumberOrNull(r.residual_variance);
  Json rmse = Json::object();
  Json channels = Json::array();
  for (const auto& c : r.channels) {
    const std::string ch = identify::ChannelName(c.channel);
    const std::string key = experiments_.size() == 1 ? ch : ch + "[" + std::to_string(c.experiment) + "]";
    rmse[key] = c.rmse;
    channels.push_back(Json{{"experiment", c.experiment},
                            {"channel", ch},
                            {"samples", c.samples},
                            {"sigma", c.sigma},
                            {"sigma_estimated", c.sigma_estimated},
                            {"rmse", c.rmse}});
  }
  j["rmse"] = rmse;
  j["channels"] = channels;
  j["iterations"] = r.iterations;
  j["simulations"] = r.simulations;
  j["wall_seconds"] = r.wall_seconds;
  j["termination"] = r.termination;
  j["horizons"] = r.horizons;
  j["collinearity_index"] = NumberOrNull(r.collinearity_index);
  j["singular_values"] = r.singular_values;
  j["best_start"] = r.best_start;
  Json starts = Json::array();
  for (const auto& s : r.starts) {
    Json init = Json::object(), est = Json::object();
    for (size_t k = 0; k < names.size() && k < s.initial.size(); ++k) {
      init[names[k]] = s.initial[k];
      if (k < s.estimate.size()) est[names[k]] = s.estimate[k];
    }
    starts.push_back(Json{{"index", s.index},
                          {"from_initial_guess", s.from_initial_guess},
                          {"ok", s.ok},
                          {"message", s.message},
                          {"initial", init},
                          {"estimate", est},
                          {"cost", s.cost},
                          {"iterations", s.iterations},
                          {"simulations", s.simulations},
                          {"wall_seconds", s.wall_seconds},
                          {"stages", StagesJson(s)}});
  }
  j["starts"] = starts;
  Json files = Json::array();
  if (r.ok) {
    for (size_t k = 0; k < experiments_.size(); ++k) {
      const std::string name = FitCsvName(k, experiments_.size());
      WriteFitCsv(staging / name, experiments_[k].experiment, r.fitted[k]);
      files.push_back(name);
    }
  }
  j["files"] = files;
  j["scenario"] = Resolved(ctx);
  WriteTextFile(staging / "result.json", DumpJson(j));
  if (r.ok && plot_) WritePlot(staging, r, ctx);

  for (const std::string& w : r.warnings) {
    *ctx.err << "warning: " << context_.job_file.string() << ": " << w << "\n";
  }
  RunReport report;
  report.ok = r.ok;
  report.units_total = report.units_computed = r.simulations;
  std::ostringstream msg;
  if (r.ok) {
    msg << "identify:";
    for (const auto& p : r.parameters) {
      msg << " " << p.name << " = " << std::setprecision(7) << p.estimate << " +- "
          << std::setprecision(2) << p.std_error << (p.identifiability == "ok" ? "" : " (" + p.identifiability + ")")
          << ";";
    }
    msg << " " << r.simulations << " simulations, " << std::fixed << std::setprecision(2)
        << r.wall_seconds << " s";
  } else {
    msg << "fit failed: " << r.message;
  }
  report.message = msg.str();
  return report;
}

std::unique_ptr<Job> ParseIdentify(JsonObject& top, const ParseContext& ctx) {
  if (top.Has("t_a")) {
    throw InputError("t_a: not used by identify (the horizon is each trace's last time)");
  }
  Scenario base = ReadScenario(top, ctx.job_dir);
  SimulatorOptions solver = ReadSolverOptions(top);
  std::vector<ExperimentSpec> experiments;
  const bool has_trace = top.Has("trace");
  const Json* list = top.Get("experiments");
  if (has_trace && list != nullptr) {
    throw InputError("give either \"trace\" (one experiment) or \"experiments\", not both");
  }
  if (list != nullptr) {
    if (!list->is_array() || list->empty()) {
      top.TypeError("experiments", "a non-empty array of experiment objects");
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
  FitOptions options = ReadFitOptions(top, base);
  options.simulator = solver;
  bool plot = true;
  if (std::optional<JsonObject> o = top.ReadObject("output")) {
    o->ReadBool("plot", &plot);
    o->CheckNoUnknownKeys();
  }
  top.CheckNoUnknownKeys();
  std::string error;
  if (!options.IsValid(&error)) throw InputError("fit." + error);
  // Enough data for the parameters: per-experiment names count once each.
  size_t p = 0;
  for (const FitParameter& fp : options.parameters) {
    bool model = false;
    for (const ParameterInfo& info : ModelParameterTable()) model = model || fp.name == info.name;
    p += model ? 1 : experiments.size();
  }
  size_t residuals = 0;
  for (const ExperimentSpec& e : experiments) {
    const Experiment& x = e.experiment;
    residuals += x.trace.size() * ((x.use_current ? 1 : 0) + (x.use_angle ? 1 : 0));
  }
  if (residuals <= p) {
    const ExperimentSpec& e = experiments.front();
    throw InputError("fewer samples than parameters: " + std::to_string(e.experiment.trace.size()) +
                         " samples (" + std::to_string(residuals) + " residuals in all) for " +
                         std::to_string(p) + " fitted parameters; need more residuals than parameters",
                     e.resolved_path.string());
  }
  return std::make_unique<IdentifyJob>(ctx, std::move(base), std::move(experiments),
                                       std::move(options), plot, has_trace);
}

}  // namespace

JobKind IdentifyJobKind() {
  return {"identify", "fit model parameters to measured traces (Ceres)", ParseIdentify};
}

}  // namespace stickslip::cli
