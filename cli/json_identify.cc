// Over 500 lines on purpose: each key of the synthesize and identify jobs is
// read and written here side by side, so that a resolved job reads back as
// the same job.
#include "json_identify.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "csv.h"
#include "errors.h"
#include "fields.h"
#include "message.h"
#include "json_libsim.h"
#include "stickslip/format.h"
#include "suggest.h"
#include "trace_csv.h"

// The report structs written whole, as nlohmann's to_json (found by ADL).
namespace stickslip::identify {

using cli::Json;

void to_json(Json& j, const ParameterEstimate& x) {
  j = Json{STICKSLIP_MEMBERS(estimate, std_error) {"ci95", {x.ci95_low, x.ci95_high}},
           STICKSLIP_MEMBERS(initial, lower, upper) {"space", x.log_space ? "log" : "linear"},
           STICKSLIP_MEMBERS(at_bound, identifiability)};
}

void to_json(Json& j, const StageReport& x) {
  j = Json{STICKSLIP_MEMBERS(horizon, iterations, simulations, cost, wall_seconds)};
}

void to_json(Json& j, const ChannelFit& x) {
  j = Json{STICKSLIP_MEMBERS(experiment) {"channel", ChannelName(x.channel)},
           STICKSLIP_MEMBERS(samples, sigma, sigma_estimated, rmse, outliers, adequate,
                             effective_samples, chi2, chi2_dof, chi2_p, ljung_box, ljung_box_lags,
                             ljung_box_p, runs_z, runs_p, null_replicates, chi2_null_sd,
                             ljung_box_null_mean, ljung_box_null_sd, runs_z_null_mean,
                             runs_z_null_sd, stick_ratio, stick_p)};
}

void to_json(Json& j, const Candidate& x) { j = Json{STICKSLIP_MEMBERS(name, add, remove)}; }

void to_json(Json& j, const CandidateResult& x) {
  Json est = Json::object();
  for (const ParameterEstimate& p : x.report.parameters) {
    est[p.name] = Json{{"estimate", p.estimate}, {"std_error", p.std_error}};
  }
  j = x.candidate;
  j.update(Json{{"ok", x.report.ok}, {"message", x.report.message}, {"adequate", x.report.adequate},
                STICKSLIP_MEMBERS(parameters, log_likelihood, aic, bic)
                {"estimates", est},
                {"warnings", x.report.warnings},
                {"wall_seconds", x.report.wall_seconds}});
}

}  // namespace stickslip::identify

namespace stickslip::cli {

namespace fs = std::filesystem;

using identify::Derivative;
using identify::Experiment;
using identify::FitOptions;
using identify::FitParameter;
using identify::FitReport;
using identify::Loss;
using identify::Space;
using identify::StartDesign;

namespace {

// The "space" of a fitted parameter (identify has no name function for it).
const char* SpaceName(Space s) {
  return s == Space::kLog ? "log" : s == Space::kLinear ? "linear" : "auto";
}

// The settings of one fitted parameter; a guess left to the scenario's
// value and an open side of the bounds are not written, so the resolved
// job reads back as a job.
FieldTable<FitParameter> ParameterTable() {
  using P = FitParameter;
  return {FiniteNumber("initial", &P::initial, "", Range{}, "the guess; absent = the scenario's value"),
          FiniteNumber("lower", &P::lower, "", Range{}, "lower bound; absent = none"),
          FiniteNumber("upper", &P::upper, "", Range{}, "upper bound; absent = none"),
          Choice("space", &FitParameter::space, {Space::kAuto, Space::kLog, Space::kLinear},
                 SpaceName, "fitted coordinate: log, scaled linear, or auto")};
}

// One start of a multi-start fit; `names` are the fitted parameters, in
// the order of the start's initial and estimate vectors.
Json StartReportToJson(const identify::StartReport& x, const std::vector<std::string>& names) {
  return Json{STICKSLIP_MEMBERS(index, from_initial_guess, ok, message)
              {"initial", Named(names, x.initial)},
              {"estimate", Named(names, x.estimate)},
              STICKSLIP_MEMBERS(cost, iterations, simulations, wall_seconds, screened_out, stages)};
}

// The keys of a SensorModel (an experiment's, a synthesize job's): the
// encoder's counts and quantizer, the current's offset and gain, the
// angle's offset, the delay.
FieldTable<identify::SensorModel> SensorTable() {
  using M = identify::SensorModel;
  return {Integer("counts_per_rev", &M::counts_per_rev, 0, 1000000000L,
                  "encoder: angle = Q(α + offset + noise), Q(x) = q·floor(x/q) or q·round(x/q) "
                  "(`quantizer`), q = 2π/counts; 0 = exact"),
          Choice("quantizer", &M::quantizer, {identify::Quantizer::kFloor, identify::Quantizer::kRound},
                 identify::QuantizerName, "the encoder's reading (a counter floors)"),
          Number("current_offset", &M::current_offset, "A", Range{}, "current = gain·c(t − delay) + offset"),
          Number("current_gain", &M::current_gain, "", Gt(0), "current = gain·c(t − delay) + offset"),
          Number("angle_offset", &M::angle_offset, "rad", Range{}, "added to α before the encoder"),
          Number("delay", &M::delay, "s", Range{},
                 "the sensed channels behind the voltage; \\|delay\\| below the record (synthesize: ≥ 0)")};
}

// sigma_current, sigma_angle of an experiment: a number > 0 or "estimate" (0).
Field<Experiment> SigmaField(const char* key, double Experiment::*m, const char* unit) {
  return Custom<Experiment>(
      key,
      Json{{"oneOf", Json::array({Json{{"type", "number"}, {"exclusiveMinimum", 0}},
                                  Json{{"const", "estimate"}}})},
           {"default", "estimate"}},
      Describe("noise sd of the channel, or \"estimate\" from the data", unit),
      [key, m](JsonObject& obj, Experiment* x) {
        const Json* v = obj.Get(key);
        if (v == nullptr) return;
        if (v->is_string() && *v == "estimate") {
          x->*m = 0.0;
        } else if (v->is_number() && v->get<double>() > 0.0) {
          obj.ReadNumber(key, &(x->*m));  // and its magnitude checked
        } else {
          obj.TypeError(key, "a number > 0 or \"estimate\"");
        }
      },
      [key, m](const Experiment& x, Json* j) {
        (*j)[key] = x.*m > 0 ? Json(x.*m) : Json("estimate");
      });
}

// "channels": some of "current", "angle" (ReadChannels).
Json ChannelsSchema() {
  return Json{{"type", "array"}, {"items", {{"enum", {"current", "angle"}}}}, {"minItems", 1}};
}

// The keys of an experiment that fill identify::Experiment, in the order
// written.
FieldTable<Experiment> SettingsTable() {
  using X = Experiment;
  FieldTable<X> t = {Bool("use_recorded_voltage", &X::use_recorded_voltage,
                          "drive the model with the trace's voltage column"),
                     SigmaField("sigma_current", &X::sigma_current, "A"),
                     SigmaField("sigma_angle", &X::sigma_angle, "rad")};
  for (const Field<identify::SensorModel>& f : SensorTable()) t.push_back(Lift(&X::sensors, f));
  Field<X> origin = Number("time_origin", &X::time_origin, "s", Range{},
                           "the time column's value at the state's time 0; absent = the first sample's");
  origin.write = [](const X& x, Json* j) {
    if (!std::isnan(x.time_origin)) (*j)["time_origin"] = x.time_origin;
  };
  t.push_back(origin);
  t.push_back(Choice("start", &X::start,
                     {identify::StartState::kAuto, identify::StartState::kGiven,
                      identify::StartState::kEstimate},
                     identify::StartStateName,
                     "the initial state as given, estimated, or auto: estimated when not at rest"));
  t.push_back(Choice("voltage_input", &X::voltage_input,
                     {identify::VoltageInput::kAuto, identify::VoltageInput::kRaw,
                      identify::VoltageInput::kSmooth},
                     identify::VoltageInputName,
                     "a recorded voltage as recorded, smoothed, or auto"));
  return t;
}

// Range checks of the sensor keys once the trace is read (the delay must
// be shorter than the record, the origin not after its first sample).
void CheckSensors(JsonObject& obj, const Experiment& x, const std::string& file) {
  const double duration = x.trace.t.back() - x.trace.t.front();
  std::string why;
  if (!x.sensors.IsValid(x.trace.size() > 1 ? duration : 1e300, &why)) {
    throw InputError(obj.FieldName(why.substr(0, why.find(' '))) + why.substr(why.find(' ')),
                     file);
  }
  if (!std::isnan(x.time_origin) && x.time_origin > x.trace.t.front()) {
    throw InputError(obj.FieldName("time_origin") + " = " + FormatNumber(x.time_origin) +
                         ": after the first sample (" + FormatNumber(x.trace.t.front()) + " s)",
                     file);
  }
}

}  // namespace

bool ReadChannels(JsonObject& o, const std::string& key, bool* current, bool* angle) {
  const Json* c = o.Get(key);
  if (c == nullptr) return false;
  if (!c->is_array() || c->empty()) {
    o.TypeError(key, "a non-empty array of \"current\", \"angle\"");
  }
  *current = *angle = false;
  for (const Json& v : *c) {
    if (v == "current") {
      *current = true;
    } else if (v == "angle") {
      *angle = true;
    } else {
      throw InputError("field \"" + o.FieldName(key) +
                       "\" may hold only \"current\" and \"angle\", got " + Abbreviate(v));
    }
  }
  return true;
}

std::vector<std::string> ChannelNames(bool current, bool angle) {
  std::vector<std::string> names;
  if (current) names.push_back("current");
  if (angle) names.push_back("angle");
  return names;
}

FieldTable<identify::SynthesisOptions> SynthesisTable() {
  using S = identify::SynthesisOptions;
  const FieldTable<identify::SensorModel> sensors = SensorTable();
  // spike_min, spike_max: written when there are spikes.
  auto spike = [](const std::string& key, double S::*m, const std::string& doc) {
    return Custom<S>(key, Json{{"type", "number"}, {"minimum", 0}}, doc,
                     [key, m](JsonObject& o, S* s) { o.ReadNumber(key, &(s->*m)); },
                     [key, m](const S& s, Json* j) {
                       if (s.spike_rate > 0.0) (*j)[key] = s.*m;
                     });
  };
  FieldTable<S> t = {
      Number("sample_rate", &S::sample_rate, "Hz", Gt(0), "samples per second: t_i = i / rate, i = 0 … ⌊t_a · rate⌋"),
      Number("sigma_current", &S::sigma_current, "A", Ge(0), "Gaussian noise sd on the current"),
      Number("sigma_angle", &S::sigma_angle, "rad", Ge(0), "Gaussian noise sd on the angle (before quantisation)"),
      Lift(&S::sensors, sensors[0]),
      Integer("seed", &S::seed, 0, 9007199254740992L, "seed of `std::mt19937_64`; Box–Muller written out in `identify/random.h`, so the "
                  "numbers are the same on every platform"),
      Custom<S>("channels", ChannelsSchema(), "channels recorded",
                [](JsonObject& o, S* s) { ReadChannels(o, "channels", &s->current, &s->angle); },
                [](const S& s, Json* j) { (*j)["channels"] = ChannelNames(s.current, s.angle); }),
      Bool("voltage", &S::voltage, "also record the voltage column")};
  for (size_t k = 1; k < sensors.size(); ++k) t.push_back(OmitDefault(Lift(&S::sensors, sensors[k])));
  for (Field<S> f : {Number("record_start", &S::record_start, "s", Ge(0),
                            "the first sample is the rig at `record_start` (a record that starts mid-motion; "
                            "before `t_a`)"),
                     Number("time_origin", &S::time_origin, "s", Range{},
                            "the time column starts at `time_origin`"),
                     Number("sigma_voltage", &S::sigma_voltage, "V", Ge(0),
                            "Gaussian noise on the voltage column"),
                     Number("spike_rate", &S::spike_rate, "", Ge(0).Le(1),
                            "current spikes of random sign: per-sample probability")}) {
    t.push_back(OmitDefault(f));
  }
  t.push_back(spike("spike_min", &S::spike_min, "smallest current spike [A]"));
  t.push_back(spike("spike_max", &S::spike_max, "largest current spike, >= spike_min [A]"));
  return t;
}

identify::SynthesisOptions ReadSynthesisOptions(JsonObject& top) {
  identify::SynthesisOptions synthesis;
  ReadObjectFields(top, "synthesize", SynthesisTable(), &synthesis);
  return synthesis;
}

Json SynthesisOptionsToJson(const identify::SynthesisOptions& o) {
  return FieldsToJson(SynthesisTable(), o);
}

ExperimentSpec ReadExperiment(JsonObject& obj, const Scenario& base, bool top_level,
                              const fs::path& job_dir) {
  ExperimentSpec spec;
  Experiment& x = spec.experiment;
  x.scenario = top_level ? base : ReadExperimentScenario(obj, base, job_dir);
  ReadFields(obj, ExperimentTable(!top_level), &spec);
  spec.resolved_path = ResolveDataFile(obj.FieldName("trace"), spec.trace_path, job_dir);
  TraceColumns columns;
  columns.channels = spec.channels;
  columns.voltage = x.use_recorded_voltage;
  x.trace = ReadTraceCsv(spec.resolved_path, spec.resolved_path.string(), columns);
  CheckSensors(obj, x, spec.resolved_path.string());
  if (!x.trace.has_current()) x.use_current = false;
  if (!x.trace.has_angle()) x.use_angle = false;
  if (spec.channels.empty()) spec.channels = ChannelNames(x.use_current, x.use_angle);
  return spec;
}

FieldTable<ExperimentSpec> ExperimentTable(bool element) {
  using S = ExperimentSpec;
  FieldTable<S> t;
  if (element) {
    Field<S> name = Lift(&S::experiment, String("name", &Experiment::name, "the experiment's name in reports"));
    name.write = [write = name.write](const S& s, Json* j) {
      if (!s.experiment.name.empty()) write(s, j);
    };
    t.push_back(name);
  }
  Field<S> trace = Required(String("trace", &S::trace_path,
                                   "the CSV file of the measured trace, relative to the job file"));
  trace.read = [read = trace.read, key = trace.key](JsonObject& o, S* s) {
    read(o, s);
    if (o.Get(key) == nullptr) {
      throw InputError("field \"" + o.FieldName(key) +
                       "\" is required: the CSV file of the measured trace");
    }
  };
  t.push_back(trace);
  const std::string channels = "channels";
  t.push_back(Custom<S>(
      channels, ChannelsSchema(), "the fitted channels; absent = those of the trace",
      [channels](JsonObject& o, S* s) {
        if (ReadChannels(o, channels, &s->experiment.use_current, &s->experiment.use_angle)) {
          s->channels = ChannelNames(s->experiment.use_current, s->experiment.use_angle);
        }
      },
      [channels](const S& s, Json* j) { (*j)[channels] = s.channels; }));
  t.back().no_schema_default = true;
  for (const Field<Experiment>& f : SettingsTable()) t.push_back(Lift(&S::experiment, f));
  return t;
}

Json ExperimentToJson(const ExperimentSpec& e) {
  Json x = FieldsToJson(ExperimentTable(true), e);
  WriteFields(InitialStateTable(), e.experiment.scenario.initial, &x);
  if (!e.experiment.use_recorded_voltage) x["voltage"] = VoltageToJson(e.experiment.scenario.voltage);
  return x;
}

namespace {

std::vector<std::string> ReadTerms(JsonObject& c, const std::string& key,
                                   const std::function<void(const std::string&,
                                                            const std::string&)>& check) {
  std::vector<std::string> terms;
  c.ReadNames(key, &terms);
  for (size_t i = 0; i < terms.size(); ++i) {
    check(terms[i], c.FieldName(key) + "[" + std::to_string(i) + "]");
  }
  return terms;
}

}  // namespace

FieldTable<FitOptions> FitTable(const Scenario& scenario,
                                std::vector<identify::Candidate>* candidates) {
  using F = FitOptions;
  std::vector<std::string> valid = scenario.ScalarNames();
  valid.erase(std::remove(valid.begin(), valid.end(), "t_a"), valid.end());
  for (const std::string& name : identify::SensorParameterNames()) valid.push_back(name);
  auto check_name = [valid](const std::string& name, const std::string& field) {
    if (std::find(valid.begin(), valid.end(), name) == valid.end()) {
      throw InputError(field + ": " + Quoted(name) + " is not a fittable parameter" +
                       SuggestionSuffix(name, valid) + " (fittable: " + QuotedList(valid) + ")");
    }
  };
  const Json names{{"type", "array"}, {"items", {{"type", "string"}}}};
  Json parameter_schema = SchemaOf(ParameterTable());
  FieldTable<F> table = {
      Custom<F>(
          "parameters",
          Json{{"oneOf", Json::array({names, Json{{"type", "object"},
                                                  {"additionalProperties", parameter_schema}}})},
               {"default", Json::array({"mu", "b_m", "k_e"})}},
          "any scalar `Scenario::Set` takes except `t_a`; `alpha0`, `omega0`, `c0` and voltage "
          "scalars are per experiment (`\"c0[1]\"` in the result)",
          [check_name](JsonObject& f, F* o) {
            const Json* ps = f.Get("parameters");
            if (ps == nullptr) return;
            o->parameters.clear();
            const std::string field = f.FieldName("parameters");
            if (ps->is_array()) {
              for (size_t i = 0; i < ps->size(); ++i) {
                if (!(*ps)[i].is_string()) {
                  f.TypeError("parameters", "an array of names or an object of name -> settings");
                }
                const std::string name = (*ps)[i].get<std::string>();
                check_name(name, field + "[" + std::to_string(i) + "]");
                FitParameter fp;
                fp.name = name;
                o->parameters.push_back(fp);
              }
            } else if (ps->is_object()) {
              for (auto it = ps->begin(); it != ps->end(); ++it) {
                check_name(it.key(), field);
                JsonObject p(it.value(), field + "." + it.key());
                FitParameter fp;
                fp.name = it.key();
                ReadFields(p, ParameterTable(), &fp);
                p.CheckNoUnknownKeys();
                o->parameters.push_back(fp);
              }
            } else {
              f.TypeError("parameters", "an array of names or an object of name -> settings");
            }
            if (o->parameters.empty()) {
              throw InputError("field \"" + field + "\" is empty: nothing to fit");
            }
          },
          [](const F& o, Json* j) {
            Json params = Json::object();
            for (const FitParameter& p : o.parameters) {
              params[p.name] = FieldsToJson(ParameterTable(), p);
            }
            (*j)["parameters"] = params;
          }),
      Choice("derivative", &F::derivative,
             {Derivative::kCentral, Derivative::kForward, Derivative::kRidders},
             identify::DerivativeName, "finite differences through the simulator"),
      Number("relative_step", &F::relative_step, "", Gt(0).Lt(0.1), "first finite-difference step"),
      Number("step_target", &F::step_target, "", Ge(0).Lt(0.1),
             "then each parameter's step is set so that it changes the weighted traces by this, "
             "relative; 0 = keep `relative_step`"),
      Number("ridders_initial_step", &F::ridders_initial_step, "", Gt(0).Lt(1),
             "Ridders: steps h/2^k from this h, Richardson-extrapolated"),
      Integer("ridders_levels", &F::ridders_levels, 1, 10, "Ridders: levels k"),
      Choice("loss", &F::loss, {Loss::kNone, Loss::kHuber, Loss::kCauchy}, identify::LossName,
             "robust loss per residual"),
      Number("loss_scale", &F::loss_scale, "", Gt(0), "threshold of the robust loss in units of σ"),
      Number("horizon_start", &F::horizon_start, "s", Ge(0),
             "growing horizon: fit [0, 0.1 s], then [0, 0.2 s], … the whole trace; 0 = all at once"),
      Number("horizon_growth", &F::horizon_growth, "", Gt(1), "ratio of successive horizons"),
      Integer("starts", &F::starts, 1, 10000, "multi-start over the bounds box (unbounded sides: ×/÷ 4 in log space, ± \\|initial\\| "
              "linear); under `mpirun` spread over the processes, one start per work item"),
      Integer("screen_starts", &F::screen_starts, 0, 10000,
              "with more starts than this, single shooting fits every start up to the first stage of "
              "at least a tenth of the record (and 0.4 s) and only this many, of lowest cost there, "
              "through the rest (the others `screened_out`); 0 = every start to the end"),
      Choice("start_design", &F::start_design, {StartDesign::kHalton, StartDesign::kLatinHypercube},
             identify::StartDesignName, "design of the starts"),
      Integer("seed", &F::seed, 0, 9007199254740992L, "seed of the start design"),
      Bool("include_initial_guess", &F::include_initial_guess,
           "the first start is the initial guess"),
      Integer("max_iterations", &F::max_iterations, 1, 100000, "Ceres, last stage (earlier stages stop at fixed looser tolerances)"),
      Number("function_tolerance", &F::function_tolerance, "", Gt(0), "Ceres, last stage"),
      Number("gradient_tolerance", &F::gradient_tolerance, "", Gt(0), "Ceres, last stage"),
      Number("parameter_tolerance", &F::parameter_tolerance, "", Gt(0), "Ceres, last stage"),
      Number("rank_tolerance", &F::rank_tolerance, "", Gt(0).Lt(1),
             "identifiability: singular values of the unit-column Jacobian below this are not identifiable"),
      Number("poor_relative_se", &F::poor_relative_se, "", Gt(0),
             "identifiability: an SE beyond this fraction of the value (log space: in ln θ) is poor"),
      Bool("sensor_parameters", &F::sensor_parameters,
           "also fit, per experiment, `current_offset` and `current_gain` (current fitted), `delay` "
           "(±20 ms or half the record), `angle_offset` (angle fitted, start not estimated), unless "
           "listed in `parameters` or `fixed`"),
      Custom<F>("fixed", names, "names never added automatically",
                [check_name](JsonObject& f, F* o) {
                  if (f.Has("fixed")) o->fixed = ReadTerms(f, "fixed", check_name);
                },
                [](const F& o, Json* j) { (*j)["fixed"] = o.fixed; }),
      Number("outlier_false_alarms", &F::outlier_false_alarms, "", Ge(0).Lt(1),
             "isolated samples beyond the Gaussian tail of the robust noise level are dropped (this "
             "many expected false drops per channel); 0 = keep all"),
      Number("adequacy_alpha", &F::adequacy_alpha, "", Gt(0).Lt(1),
             "adequacy tests: significance level of each"),
      Integer("ljung_box_lags", &F::ljung_box_lags, 1, 1000, "adequacy tests: Ljung–Box lags"),
      Number("stick_window", &F::stick_window, "s", Gt(0), "adequacy tests: window around stick exits"),
      Integer("threads", &F::threads, 0, 4096, "perturbation threads, 0 = all cores; `--threads` overrides; results do not depend on it")};
  AddShootingFields(&table);
  if (candidates != nullptr) {
    Json candidate{{"type", "object"},
                   {"properties", {{"name", {{"type", "string"}}}, {"add", names}, {"remove", names}}},
                   {"required", Json::array({"name"})},
                   {"additionalProperties", false}};
    table.push_back(Custom<F>(
        "candidates", Json{{"type", "array"}, {"items", candidate}, {"minItems", 1}},
        "model comparison: each candidate `{\"name\", \"add\": [names], \"remove\": [names]}` is "
        "this fit with `add` fitted too and `remove` not fitted",
        [check_name, candidates](JsonObject& f, F*) {
          const Json* cs = f.Get("candidates");
          if (cs == nullptr) return;
          if (!cs->is_array() || cs->empty()) {
            f.TypeError("candidates", "a non-empty array of {\"name\", \"add\", \"remove\"}");
          }
          for (size_t i = 0; i < cs->size(); ++i) {
            JsonObject c((*cs)[i], f.FieldName("candidates") + "[" + std::to_string(i) + "]");
            identify::Candidate cand;
            if (!c.ReadString("name", &cand.name) || cand.name.empty()) {
              throw InputError("field \"" + c.FieldName("name") +
                               "\" is required: the candidate's name");
            }
            for (const identify::Candidate& other : *candidates) {
              if (other.name == cand.name) {
                throw InputError(c.FieldName("name") + " = \"" + cand.name + "\": listed twice");
              }
            }
            cand.add = ReadTerms(c, "add", check_name);
            cand.remove = ReadTerms(c, "remove", check_name);
            c.CheckNoUnknownKeys();
            candidates->push_back(cand);
          }
        },
        [](const F&, Json*) {}));
  }
  return table;
}

FitOptions ReadFitOptions(JsonObject& top, const Scenario& scenario,
                          std::vector<identify::Candidate>* candidates) {
  FitOptions o;
  o.parameters = identify::DefaultFitParameters();
  ReadObjectFields(top, "fit", FitTable(scenario, candidates), &o);
  return o;
}

Json FitOptionsToJson(const FitOptions& o) {
  return FieldsToJson(FitTable(Scenario{}, nullptr), o);
}

void WriteFitReport(const FitReport& x, size_t experiments, Json* out) {
  Json params = Json::object(), rmse = Json::object(), starts = Json::array();
  std::vector<std::string> names;
  for (const identify::ParameterEstimate& p : x.parameters) {
    names.push_back(p.name);
    params[p.name] = p;
  }
  for (const identify::ChannelFit& c : x.channels) {
    const std::string ch = identify::ChannelName(c.channel);
    rmse[experiments == 1 ? ch : ch + "[" + std::to_string(c.experiment) + "]"] = c.rmse;
  }
  for (const identify::StartReport& s : x.starts) starts.push_back(StartReportToJson(s, names));
  out->update(Json{{"parameters", params},
                   STICKSLIP_MEMBERS(identifiable, adequate, warnings, notes)
                   {"correlation", {{"names", names}, {"matrix", x.correlation}}},
                   {"covariance", {{"names", names}, {"matrix", x.covariance}}},
                   STICKSLIP_MEMBERS(cost, residuals, residual_variance)
                   {"rmse", rmse},
                   STICKSLIP_MEMBERS(channels, iterations, simulations, wall_seconds, termination,
                                     horizons, collinearity_index, singular_values, best_start)
                   {"starts", starts}});
  WriteShootingReport(x, out);
}

Json CandidatesToJson(const std::vector<identify::Candidate>& c) { return c; }

Json ComparisonToJson(const identify::Comparison& x) {
  Json tests = Json::array();
  for (const identify::LikelihoodRatio& t : x.tests) {
    tests.push_back(Json{{"simpler", x.candidates[static_cast<size_t>(t.simpler)].candidate.name},
                         {"richer", x.candidates[static_cast<size_t>(t.richer)].candidate.name},
                         {"statistic", t.statistic},
                         {"dof", t.dof},
                         {"p_value", t.p_value}});
  }
  return Json{STICKSLIP_MEMBERS(ok, message)
              {"chosen", x.chosen >= 0
                             ? Json(x.candidates[static_cast<size_t>(x.chosen)].candidate.name)
                             : Json(nullptr)},
              STICKSLIP_MEMBERS(reason, candidates)
              {"likelihood_ratio_tests", tests},
              STICKSLIP_MEMBERS(wall_seconds)};
}

}  // namespace stickslip::cli
