#include "json_identify.h"

#include <algorithm>
#include <cmath>

#include "errors.h"
#include "fields.h"
#include "suggest.h"

// The report structs written whole, as nlohmann's to_json (found by ADL).
namespace stickslip::identify {

using cli::Json;

namespace {

Json StateJson(double alpha, double omega, double c) {
  return Json{{"alpha", alpha}, {"omega", omega}, {"c", c}};
}

}  // namespace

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
           {"guess", cli::Named(x.names, x.guess)},
           {"chosen", cli::Named(x.names, x.chosen)},
           STICKSLIP_MEMBERS(cost_at_guess, cost_at_chosen, wall_seconds)};
}

void to_json(Json& j, const MethodChoice& x) {
  j = Json{{"requested", FitMethodName(x.requested)},
           STICKSLIP_MEMBERS(reason, checked, at, lyapunov_exponent, growth, record_length)};
}

}  // namespace stickslip::identify

namespace stickslip::cli {

using identify::FitMethod;
using identify::FitOptions;
using identify::FitReport;

namespace {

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
  if (!v->is_object()) {
    f.TypeError("profile", "an array of parameter names or an object");
  }
  JsonObject p(*v, f.FieldName("profile"));
  if (const Json* names = p.Get("parameters")) ReadProfileNames(p, "parameters", *names, o);
  ReadFields(p, ProfileTable(), &o->profile);
  p.CheckNoUnknownKeys();
}

// "start_search": true, false or an object of StartSearchOptions keys.
void ReadStartSearch(JsonObject& f, identify::StartSearchOptions* s) {
  const Json* v = f.Get("start_search");
  if (v == nullptr) return;
  if (v->is_boolean()) {
    s->enabled = v->get<bool>();
    return;
  }
  if (!v->is_object()) f.TypeError("start_search", "true, false or an object");
  JsonObject o(*v, f.FieldName("start_search"));
  ReadFields(o, StartSearchTable(), s);
  o.CheckNoUnknownKeys();
}

const Json kNames = Json{{"type", "array"}, {"items", {{"type", "string"}}}};
}  // namespace

Json Named(const std::vector<std::string>& names, const std::vector<double>& values) {
  Json j = Json::object();
  for (size_t k = 0; k < names.size() && k < values.size(); ++k) j[names[k]] = values[k];
  return j;
}

std::string ProfilePlotName(const std::string& name) {
  std::string s = "profile_";
  for (char c : name) {
    if (c == '[') s += '_';
    else if (c != ']') s += c;
  }
  return s;
}

void AddShootingFields(FieldTable<FitOptions>* table) {
  using F = FitOptions;
  Json window_schema{{"oneOf", Json::array({Json{{"type", "number"}, {"exclusiveMinimum", 0}},
                                             Json{{"const", "auto"}}})}};
  Json profile_schema = SchemaOf(ProfileTable());
  profile_schema["properties"]["parameters"] = kNames;
  Json search_schema = SchemaOf(StartSearchTable());
  table->insert(
      table->end(),
      {Choice("method", &F::method,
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
       Custom<F>("profile", Json{{"oneOf", Json::array({kNames, profile_schema})}},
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
                 [](JsonObject& f, F* o) { ReadStartSearch(f, &o->start_search); },
                 [](const F& o, Json* j) {
                   (*j)["start_search"] = FieldsToJson(StartSearchTable(), o.start_search);
                 })});
}

void WriteShootingReport(const FitReport& r, Json* out) {
  Json& j = *out;
  j["method_used"] = identify::FitMethodName(r.method);
  j["method_choice"] = r.method_choice;
  j["profiles"] = Json::object();
  for (const identify::ParameterProfile& p : r.profiles) {
    j["profiles"][p.name] = p;
    if (j["parameters"].contains(p.name)) {
      j["parameters"][p.name]["profile_ci95"] = j["profiles"][p.name]["ci95"];
    }
  }
  if (r.method == FitMethod::kMultipleShooting) j["shooting"] = r.shooting;
  j["start_search"] = r.start_search;
}

}  // namespace stickslip::cli
