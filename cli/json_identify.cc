// Over 500 lines on purpose: each key of the synthesize and identify jobs
// (multiple shooting, profiles and the start search included) is read and
// written here side by side, so that a resolved job reads back as the same
// job.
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

namespace {

Json StateJson(double alpha, double omega, double c) {
  return Json{{"alpha", alpha}, {"omega", omega}, {"c", c}};
}

// {names[k]: values[k]} for the first min(sizes) names.
Json Named(const std::vector<std::string>& names, const std::vector<double>& values) {
  Json j = Json::object();
  for (size_t k = 0; k < names.size() && k < values.size(); ++k) j[names[k]] = values[k];
  return j;
}

}  // namespace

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

void to_json(Json& j, const ShootingStage& x) {
  j = Json{STICKSLIP_MEMBERS(continuity, windows, iterations, simulations, cost, continuity_cost,
                             wall_seconds)};
}

void to_json(Json& j, const WindowReport& x) {
  j = Json{STICKSLIP_MEMBERS(experiment, t_start, t_end, samples, stick_start)
           {"start", StateJson(x.alpha, x.omega, x.c)},
           {"start_from_data", StateJson(x.alpha_data, x.omega_data, x.c_data)},
           STICKSLIP_MEMBERS(cost, defect)};
}

void to_json(Json& j, const ShootingReport& x) {
  j = Json{STICKSLIP_MEMBERS(window, window_automatic, lyapunov_estimated, lyapunov_exponent,
                             windows)
           {"state_scale", StateJson(x.state_scale[0], x.state_scale[1], x.state_scale[2])},
           STICKSLIP_MEMBERS(max_defect, stages, window_list)};
}

void to_json(Json& j, const ProfilePoint& x) {
  j = Json{STICKSLIP_MEMBERS(value) {"delta_cost", x.ok ? Json(x.delta_cost) : Json()},
           STICKSLIP_MEMBERS(ok, iterations)};
}

void to_json(Json& j, const ParameterProfile& x) {
  j = Json{STICKSLIP_MEMBERS(ok, message)
           {"ci95",
            {x.low_open ? Json() : Json(x.ci95_low), x.high_open ? Json() : Json(x.ci95_high)}},
           {"reached", {x.ci95_low, x.ci95_high}},
           {"covariance_ci95", {x.covariance_low, x.covariance_high}},
           STICKSLIP_MEMBERS(disagreement, agrees, lowest, points)
           {"plot", cli::ProfilePlotName(x.name) + ".png"},
           STICKSLIP_MEMBERS(simulations, wall_seconds)};
}

void to_json(Json& j, const StartSearchReport& x) {
  j = Json{STICKSLIP_MEMBERS(checked, triggered, reason, data_moving, guess_moving, mismatch,
                             candidates, prefit_iterations, simulations)
           {"guess", Named(x.names, x.guess)},
           {"chosen", Named(x.names, x.chosen)},
           STICKSLIP_MEMBERS(cost_at_guess, cost_at_chosen, wall_seconds)};
}

void to_json(Json& j, const MethodChoice& x) {
  j = Json{{"requested", FitMethodName(x.requested)},
           STICKSLIP_MEMBERS(reason, checked, at, lyapunov_exponent, growth, record_length)};
}

}  // namespace stickslip::identify

namespace stickslip::cli {

namespace fs = std::filesystem;

using identify::Derivative;
using identify::Experiment;
using identify::FitOptions;
using identify::FitMethod;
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
              {"initial", identify::Named(names, x.initial)},
              {"estimate", identify::Named(names, x.estimate)},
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

// The listed channels in schema order: "current", then "angle".
std::vector<std::string> ChannelNames(bool current, bool angle) {
  std::vector<std::string> names;
  if (current) names.push_back("current");
  if (angle) names.push_back("angle");
  return names;
}

// "channels": a non-empty array of "current" and "angle", setting the two
// flags to whether each is listed (absent: they stay); written as
// ChannelNames of the flags.
template <typename T>
Field<T> ChannelsField(bool T::*current, bool T::*angle, const std::string& doc) {
  return Custom<T>(
      "channels",
      Json{{"type", "array"}, {"items", {{"enum", {"current", "angle"}}}}, {"minItems", 1}}, doc,
      [current, angle](JsonObject& o, T* t) {
        const Json* c = o.Get("channels");
        if (c == nullptr) return;
        if (!c->is_array() || c->empty()) {
          o.TypeError("channels", "a non-empty array of \"current\", \"angle\"");
        }
        t->*current = t->*angle = false;
        for (const Json& v : *c) {
          if (v != "current" && v != "angle") {
            throw InputError("field \"" + o.FieldName("channels") +
                             "\" may hold only \"current\" and \"angle\", got " + Abbreviate(v));
          }
          (v == "current" ? t->*current : t->*angle) = true;
        }
      },
      [current, angle](const T& t, Json* j) {
        (*j)["channels"] = ChannelNames(t.*current, t.*angle);
      });
}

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

FieldTable<identify::MultipleShootingOptions> ShootingTable() {
  using S = identify::MultipleShootingOptions;
  Field<S> continuity = Numbers("continuity", &S::continuity, "",
                                "continuity weights κ of the successive solves, each > 0");
  continuity.schema["minItems"] = 1;
  continuity.read = [](JsonObject& o, S* s) {
    if (o.ReadNumberArray("continuity", &s->continuity) && s->continuity.empty()) {
      throw InputError("field \"" + o.FieldName("continuity") +
                       "\" is empty: at least one continuity weight");
    }
  };
  return {Number("window_growth", &S::window_growth, "", Gt(1),
                 "automatic window: ln(window_growth) / λ"),
          Number("min_window", &S::min_window, "s", Gt(0), "shortest automatic window"),
          Number("max_window", &S::max_window, "s", Gt(0),
                 "longest automatic window, >= min_window"),
          continuity,
          Number("stick_min_duration", &S::stick_min_duration, "s", Gt(0),
                 "a window starting inside a stuck run this long has omega = 0 fixed"),
          Number("step_target", &S::step_target, "", Gt(0).Lt(0.1),
                 "finite-difference step target of the window states")};
}

FieldTable<identify::ProfileOptions> ProfileTable() {
  using P = identify::ProfileOptions;
  return {Number("step", &P::step, "", Gt(0).Le(10), "profile step in covariance SEs"),
          Integer("max_steps", &P::max_steps, 1, 1000, "profile steps per side"),
          Number("disagreement", &P::disagreement, "", Gt(0),
                 "warning threshold on |profile - covariance bound| / covariance half-width")};
}

FieldTable<identify::StartSearchOptions> StartSearchTable() {
  using S = identify::StartSearchOptions;
  return {Bool("enabled", &S::enabled, "search for a start when the guess does not move as the data do"),
          Number("mismatch", &S::mismatch, "", Gt(0).Le(1),
                 "fraction of samples whose stick/move state may disagree"),
          Integer("scan_points", &S::scan_points, 2, 1000, "scan points per model parameter"),
          Number("scan_factor", &S::scan_factor, "", Gt(1), "scan over x/÷ this factor"),
          Number("window", &S::window, "s", Gt(0), "length of the short scan windows")};
}

// The fitted names a profile may name: each parameter, and with several
// experiments the per-experiment copies ("c0[1]") as well.
bool IsFittedName(const FitOptions& o, const std::string& name) {
  std::string base = name;
  const size_t bracket = name.find('[');
  if (bracket != std::string::npos && name.back() == ']') base = name.substr(0, bracket);
  return std::any_of(o.parameters.begin(), o.parameters.end(),
                     [&](const identify::FitParameter& p) { return p.name == base; });
}

void ReadProfileNames(JsonObject& owner, const std::string& key, const Json& list,
                      FitOptions* o) {
  if (!list.is_array()) owner.TypeError(key, "an array of fitted parameter names");
  std::vector<std::string> fitted;
  for (const identify::FitParameter& p : o->parameters) fitted.push_back(p.name);
  o->profile.parameters.clear();
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string field = owner.FieldName(key) + "[" + std::to_string(i) + "]";
    if (!list[i].is_string()) throw InputError("field \"" + field + "\" must be a parameter name");
    const std::string name = list[i].get<std::string>();
    if (!IsFittedName(*o, name)) {
      throw InputError(field + ": \"" + name + "\" is not a fitted parameter" +
                       SuggestionSuffix(name, fitted) + " (fitted: " + QuotedList(fitted) + ")");
    }
    o->profile.parameters.push_back(name);
  }
}

// "profile": an array of fitted names, or an object of them and the
// ProfileOptions keys. Needs o->parameters read already.
void ReadProfile(JsonObject& f, FitOptions* o) {
  const Json* v = f.Get("profile");
  if (v == nullptr) return;
  if (v->is_array()) {
    ReadProfileNames(f, "profile", *v, o);
    return;
  }
  if (!v->is_object()) f.TypeError("profile", "an array of parameter names or an object");
  JsonObject p(*v, f.FieldName("profile"));
  if (const Json* names = p.Get("parameters")) ReadProfileNames(p, "parameters", *names, o);
  ReadFields(p, ProfileTable(), &o->profile);
  p.CheckNoUnknownKeys();
}

}  // namespace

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
      ChannelsField(&S::current, &S::angle, "channels recorded"),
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

ExperimentSpec ReadExperiment(JsonObject& obj, const Scenario& base, bool top_level,
                              const fs::path& job_dir) {
  ExperimentSpec spec;
  Experiment& x = spec.experiment;
  x.scenario = top_level ? base : ReadExperimentScenario(obj, base, job_dir);
  ReadFields(obj, ExperimentTable(!top_level), &spec);
  spec.resolved_path = ResolveDataFile(obj.FieldName("trace"), spec.trace_path, job_dir);
  TraceColumns columns;
  if (obj.Has("channels")) columns.channels = ChannelNames(x.use_current, x.use_angle);
  columns.voltage = x.use_recorded_voltage;
  x.trace = ReadTraceCsv(spec.resolved_path, spec.resolved_path.string(), columns);
  CheckSensors(obj, x, spec.resolved_path.string());
  if (!x.trace.has_current()) x.use_current = false;
  if (!x.trace.has_angle()) x.use_angle = false;
  return spec;
}

FieldTable<ExperimentSpec> ExperimentTable(bool element) {
  using S = ExperimentSpec;
  FieldTable<S> t;
  if (element) {
    t.push_back(Lift(&S::experiment, OmitDefault(String("name", &Experiment::name,
                                                        "the experiment's name in reports"))));
  }
  Field<S> trace = Required(String("trace", &S::trace_path,
                                   "the CSV file of the measured trace, relative to the job file"));
  trace.read = [read = trace.read](JsonObject& o, S* s) {
    if (!o.Has("trace")) {
      throw InputError("field \"" + o.FieldName("trace") + "\" is required: the CSV file of the measured trace");
    }
    read(o, s);
  };
  t.push_back(trace);
  t.push_back(Lift(&S::experiment, ChannelsField(&Experiment::use_current, &Experiment::use_angle,
                                                 "the fitted channels; absent = those of the trace")));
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
  Json window_schema{{"oneOf", Json::array({Json{{"type", "number"}, {"exclusiveMinimum", 0}},
                                             Json{{"const", "auto"}}})}};
  Json profile_schema = SchemaOf(ProfileTable());
  profile_schema["properties"]["parameters"] = names;
  Json search_schema = SchemaOf(StartSearchTable());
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
            const char* expected = "an array of names or an object of name -> settings";
            if (!ps->is_array() && !ps->is_object()) f.TypeError("parameters", expected);
            const std::string field = f.FieldName("parameters");
            o->parameters.clear();
            size_t i = 0;
            for (auto it = ps->begin(); it != ps->end(); ++it, ++i) {
              FitParameter fp;
              if (ps->is_object()) {
                fp.name = it.key();
                check_name(fp.name, field);
                JsonObject p(it.value(), field + "." + it.key());
                ReadFields(p, ParameterTable(), &fp);
                p.CheckNoUnknownKeys();
              } else {
                if (!it->is_string()) f.TypeError("parameters", expected);
                fp.name = it->get<std::string>();
                check_name(fp.name, field + "[" + std::to_string(i) + "]");
              }
              o->parameters.push_back(fp);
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
      Integer("threads", &F::threads, 0, 4096, "perturbation threads, 0 = all cores; `--threads` overrides; results do not depend on it"),
      Choice("method", &F::method,
             {FitMethod::kAuto, FitMethod::kSingleShooting, FitMethod::kMultipleShooting},
             identify::FitMethodName,
             "one simulation per experiment over a growing horizon, or windows that each start from "
             "a fitted state joined by continuity residuals, or `\"auto\"`: single shooting while "
             "the record is predictable, multiple shooting beyond (docs/identification.md)"),
      Number("max_growth", &F::max_growth, "", Gt(0),
             "the predictability bound: the largest growth Λ = λ T of a perturbation over the record "
             "at which single shooting is trusted"),
      Custom<F>(
          "window", window_schema,
          "multiple shooting's window length [s], or `\"auto\"`: ln(`window_growth`) / λ at the "
          "first estimate, clamped to [`min_window`, `max_window`]",
          [](JsonObject& f, F* o) {
            const Json* v = f.Get("window");
            if (v == nullptr) return;
            if (o->method == FitMethod::kSingleShooting) {
              throw InputError("field \"" + f.FieldName("window") +
                               "\" applies to \"method\": \"multiple_shooting\" or \"auto\" only");
            }
            if (v->is_string() && *v == "auto") {
              o->shooting.window = 0.0;
            } else if (v->is_number() && v->get<double>() > 0.0) {
              o->shooting.window = v->get<double>();
            } else {
              f.TypeError("window", "a window length > 0 [s] or \"auto\"");
            }
          },
          [](const F& o, Json* j) {
            if (o.method == FitMethod::kSingleShooting) return;
            (*j)["window"] = o.shooting.window > 0.0 ? Json(o.shooting.window) : Json("auto");
          }),
      Object("shooting", &F::shooting, ShootingTable(), "multiple shooting's settings"),
      Custom<F>("profile", Json{{"oneOf", Json::array({names, profile_schema})}},
                "profile-likelihood 95% intervals (re-optimising the others until ΔC = 1.92 s²) of these "
                "fitted names",
                ReadProfile,
                [](const F& o, Json* j) {
                  Json p{{"parameters", o.profile.parameters}};
                  WriteFields(ProfileTable(), o.profile, &p);
                  (*j)["profile"] = p;
                }),
      Custom<F>("start_search",
                Json{{"oneOf", Json::array({Json{{"type", "boolean"}}, search_schema})}},
                "when the guess does not move where the data do, scan each model parameter on short "
                "windows and pre-fit from the best",
                [](JsonObject& f, F* o) {
                  const Json* v = f.Get("start_search");
                  if (v != nullptr && v->is_boolean()) {
                    o->start_search.enabled = v->get<bool>();
                  } else if (v != nullptr) {
                    if (!v->is_object()) f.TypeError("start_search", "true, false or an object");
                    ReadObjectFields(f, "start_search", StartSearchTable(), &o->start_search);
                  }
                },
                [](const F& o, Json* j) {
                  (*j)["start_search"] = FieldsToJson(StartSearchTable(), o.start_search);
                })};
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
        [candidates](const F&, Json* j) {
          if (!candidates->empty()) (*j)["candidates"] = *candidates;
        }));
  }
  return table;
}

void WriteFitReport(const FitReport& x, size_t experiments, Json* out) {
  Json params = Json::object(), rmse = Json::object(), starts = Json::array(),
       profiles = Json::object();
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
  for (const identify::ParameterProfile& p : x.profiles) {
    profiles[p.name] = p;
    if (params.contains(p.name)) params[p.name]["profile_ci95"] = profiles[p.name]["ci95"];
  }
  out->update(Json{{"parameters", params},
                   STICKSLIP_MEMBERS(identifiable, adequate, warnings, notes)
                   {"correlation", {{"names", names}, {"matrix", x.correlation}}},
                   {"covariance", {{"names", names}, {"matrix", x.covariance}}},
                   STICKSLIP_MEMBERS(cost, residuals, residual_variance)
                   {"rmse", rmse},
                   STICKSLIP_MEMBERS(channels, iterations, simulations, wall_seconds, termination,
                                     horizons, collinearity_index, singular_values, best_start)
                   {"starts", starts},
                   {"method_used", identify::FitMethodName(x.method)},
                   STICKSLIP_MEMBERS(method_choice) {"profiles", profiles}});
  if (x.method == FitMethod::kMultipleShooting) (*out)["shooting"] = x.shooting;
  (*out)["start_search"] = x.start_search;
}

std::string ProfilePlotName(const std::string& name) {
  std::string s = "profile_";
  for (char c : name) {
    if (c == '[') s += '_';
    else if (c != ']') s += c;
  }
  return s;
}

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
