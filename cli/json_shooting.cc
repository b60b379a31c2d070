#include "json_shooting.h"

#include <algorithm>
#include <cmath>

#include "errors.h"
#include "suggest.h"

namespace stickslip::cli {

using identify::FitMethod;
using identify::FitOptions;
using identify::FitReport;

namespace {

// "window": a number > 0 [s] or "auto" (0).
void ReadWindow(JsonObject& f, double* window) {
  const Json* v = f.Get("window");
  if (v == nullptr) return;
  if (v->is_string() && *v == "auto") {
    *window = 0.0;
  } else if (v->is_number() && v->get<double>() > 0.0 && std::isfinite(v->get<double>())) {
    *window = v->get<double>();
  } else {
    f.TypeError("window", "a window length > 0 [s] or \"auto\"");
  }
}

void ReadShootingObject(JsonObject& f, identify::MultipleShootingOptions* s) {
  std::optional<JsonObject> o = f.ReadObject("shooting");
  if (!o) return;
  o->ReadNumber("window_growth", &s->window_growth);
  o->ReadNumber("min_window", &s->min_window);
  o->ReadNumber("max_window", &s->max_window);
  if (o->Has("continuity")) {
    o->ReadNumberArray("continuity", &s->continuity);
    if (s->continuity.empty()) {
      throw InputError("field \"" + o->FieldName("continuity") +
                       "\" is empty: at least one continuity weight");
    }
  }
  o->ReadNumber("stick_min_duration", &s->stick_min_duration);
  o->ReadNumber("step_target", &s->step_target);
  o->CheckNoUnknownKeys();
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
  p.ReadNumber("step", &o->profile.step);
  long n = 0;
  if (p.ReadInteger("max_steps", &n, 1, 1000)) o->profile.max_steps = static_cast<int>(n);
  p.ReadNumber("disagreement", &o->profile.disagreement);
  p.CheckNoUnknownKeys();
}

void ReadStartSearch(JsonObject& f, identify::StartSearchOptions* s) {
  const Json* v = f.Get("start_search");
  if (v == nullptr) return;
  if (v->is_boolean()) {
    s->enabled = v->get<bool>();
    return;
  }
  if (!v->is_object()) f.TypeError("start_search", "true, false or an object");
  JsonObject o(*v, f.FieldName("start_search"));
  o.ReadBool("enabled", &s->enabled);
  o.ReadNumber("mismatch", &s->mismatch);
  long n = 0;
  if (o.ReadInteger("scan_points", &n, 2, 1000)) s->scan_points = static_cast<int>(n);
  o.ReadNumber("scan_factor", &s->scan_factor);
  o.ReadNumber("window", &s->window);
  o.CheckNoUnknownKeys();
}

Json Named(const std::vector<std::string>& names, const std::vector<double>& values) {
  Json j = Json::object();
  for (size_t k = 0; k < names.size() && k < values.size(); ++k) j[names[k]] = values[k];
  return j;
}

Json StateJson(double alpha, double omega, double c) {
  return Json{{"alpha", alpha}, {"omega", omega}, {"c", c}};
}

Json ShootingJson(const identify::ShootingReport& s) {
  Json stages = Json::array();
  for (const identify::ShootingStage& st : s.stages) {
    stages.push_back(Json{{"continuity", st.continuity},
                          {"windows", st.windows},
                          {"iterations", st.iterations},
                          {"simulations", st.simulations},
                          {"cost", st.cost},
                          {"continuity_cost", st.continuity_cost},
                          {"wall_seconds", st.wall_seconds}});
  }
  Json windows = Json::array();
  for (const identify::WindowReport& w : s.window_list) {
    windows.push_back(Json{{"experiment", w.experiment},
                           {"t_start", w.t_start},
                           {"t_end", w.t_end},
                           {"samples", w.samples},
                           {"stick_start", w.stick_start},
                           {"start", StateJson(w.alpha, w.omega, w.c)},
                           {"start_from_data", StateJson(w.alpha_data, w.omega_data, w.c_data)},
                           {"cost", w.cost},
                           {"defect", Json::array({w.defect[0], w.defect[1], w.defect[2]})}});
  }
  return Json{{"window", s.window},
              {"window_automatic", s.window_automatic},
              {"lyapunov_estimated", s.lyapunov_estimated},
              {"lyapunov_exponent", s.lyapunov_exponent},
              {"windows", s.windows},
              {"state_scale", StateJson(s.state_scale[0], s.state_scale[1], s.state_scale[2])},
              {"max_defect", s.max_defect},
              {"stages", stages},
              {"window_list", windows}};
}

Json ProfileJson(const identify::ParameterProfile& p) {
  Json points = Json::array();
  for (const identify::ProfilePoint& q : p.points) {
    points.push_back(Json{{"value", q.value},
                          {"delta_cost", NumberOrNull(q.ok ? q.delta_cost : NAN)},
                          {"ok", q.ok},
                          {"iterations", q.iterations}});
  }
  return Json{{"ok", p.ok},
              {"message", p.message},
              {"ci95", Json::array({p.low_open ? Json(nullptr) : NumberOrNull(p.ci95_low),
                                    p.high_open ? Json(nullptr) : NumberOrNull(p.ci95_high)})},
              {"reached", Json::array({NumberOrNull(p.ci95_low), NumberOrNull(p.ci95_high)})},
              {"covariance_ci95",
               Json::array({NumberOrNull(p.covariance_low), NumberOrNull(p.covariance_high)})},
              {"disagreement", NumberOrNull(p.disagreement)},
              {"agrees", p.agrees},
              {"lowest", p.lowest},
              {"points", points},
              {"plot", ProfilePlotName(p.name) + ".png"},
              {"simulations", p.simulations},
              {"wall_seconds", p.wall_seconds}};
}

Json StartSearchJson(const identify::StartSearchReport& s) {
  return Json{{"checked", s.checked},
              {"triggered", s.triggered},
              {"reason", s.reason},
              {"data_moving", s.data_moving},
              {"guess_moving", s.guess_moving},
              {"mismatch", s.mismatch},
              {"candidates", s.candidates},
              {"prefit_iterations", s.prefit_iterations},
              {"simulations", s.simulations},
              {"guess", Named(s.names, s.guess)},
              {"chosen", Named(s.names, s.chosen)},
              {"cost_at_guess", s.cost_at_guess},
              {"cost_at_chosen", s.cost_at_chosen},
              {"wall_seconds", s.wall_seconds}};
}

}  // namespace

std::string ProfilePlotName(const std::string& name) {
  std::string s = "profile_";
  for (char c : name) {
    if (c == '[') s += '_';
    else if (c != ']') s += c;
  }
  return s;
}

void ReadShootingOptions(JsonObject& f, FitOptions* o) {
  ReadEnum(f, "method",
           {FitMethod::kAuto, FitMethod::kSingleShooting, FitMethod::kMultipleShooting},
           identify::FitMethodName, &o->method);
  if (f.Has("window") && o->method == FitMethod::kSingleShooting) {
    throw InputError("field \"" + f.FieldName("window") +
                     "\" applies to \"method\": \"multiple_shooting\" or \"auto\" only");
  }
  f.ReadNumber("max_growth", &o->max_growth);
  ReadWindow(f, &o->shooting.window);
  ReadShootingObject(f, &o->shooting);
  ReadProfile(f, o);
  ReadStartSearch(f, &o->start_search);
}

void ShootingOptionsToJson(const FitOptions& o, Json* fit) {
  Json& j = *fit;
  j["method"] = identify::FitMethodName(o.method);
  j["max_growth"] = o.max_growth;
  if (o.method != FitMethod::kSingleShooting) {
    j["window"] = o.shooting.window > 0.0 ? Json(o.shooting.window) : Json("auto");
  }
  j["shooting"] = Json{{"window_growth", o.shooting.window_growth},
                       {"min_window", o.shooting.min_window},
                       {"max_window", o.shooting.max_window},
                       {"continuity", o.shooting.continuity},
                       {"stick_min_duration", o.shooting.stick_min_duration},
                       {"step_target", o.shooting.step_target}};
  j["profile"] = Json{{"parameters", o.profile.parameters},
                      {"step", o.profile.step},
                      {"max_steps", o.profile.max_steps},
                      {"disagreement", o.profile.disagreement}};
  j["start_search"] = Json{{"enabled", o.start_search.enabled},
                           {"mismatch", o.start_search.mismatch},
                           {"scan_points", o.start_search.scan_points},
                           {"scan_factor", o.start_search.scan_factor},
                           {"window", o.start_search.window}};
}

void WriteShootingReport(const FitReport& r, Json* out) {
  Json& j = *out;
  j["method_used"] = identify::FitMethodName(r.method);
  const identify::MethodChoice& c = r.method_choice;
  j["method_choice"] = Json{{"requested", identify::FitMethodName(c.requested)},
                            {"reason", c.reason},
                            {"checked", c.checked},
                            {"at", c.at},
                            {"lyapunov_exponent", c.lyapunov_exponent},
                            {"growth", c.growth},
                            {"record_length", c.record_length}};
  Json profiles = Json::object();
  for (const identify::ParameterProfile& p : r.profiles) {
    profiles[p.name] = ProfileJson(p);
    if (j["parameters"].contains(p.name)) {
      j["parameters"][p.name]["profile_ci95"] = profiles[p.name]["ci95"];
    }
  }
  j["profiles"] = profiles;
  if (r.method == FitMethod::kMultipleShooting) j["shooting"] = ShootingJson(r.shooting);
  j["start_search"] = StartSearchJson(r.start_search);
}

}  // namespace stickslip::cli
