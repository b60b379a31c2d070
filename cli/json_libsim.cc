#include "json_libsim.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "csv.h"
#include "errors.h"
#include "fields.h"
#include "input_limits.h"
#include "stickslip/format.h"

// The report structs written whole, as nlohmann's to_json (found by ADL).
namespace stickslip {

using cli::Json;
using cli::NumberOrNull;

void to_json(Json& j, const StickEpisode& x) { j = Json{STICKSLIP_MEMBERS(start, end, alpha)}; }

void to_json(Json& j, const Event& x) {
  j = Json{STICKSLIP_MEMBERS(t) {"kind", EventKindName(x.kind)}, {"from", ModeName(x.from)},
           {"to", ModeName(x.to)}, STICKSLIP_MEMBERS(alpha, omega, c)};
}

void to_json(Json& j, const LyapunovEstimate& x) {
  // std_error and decade_time are null, not a non-finite number, also in
  // memory: a sweep point's payload reads them back as NaN either way.
  j = Json{STICKSLIP_MEMBERS(ok, message, exponent) {"std_error", NumberOrNull(x.std_error)},
           STICKSLIP_MEMBERS(from, to, intervals) {"decade_time", NumberOrNull(x.decade_time)},
           STICKSLIP_MEMBERS(simulations)};
}

}  // namespace stickslip

namespace stickslip::cli {

namespace fs = std::filesystem;

namespace {

// A periodic piecewise-linear voltage may not put more than
// kMaxVoltageKinks kinks (stop times of the integrator) into [0, t_a].
void CheckVoltageKinks(const Scenario& s) {
  const VoltageProfile& v = s.voltage;
  if (v.kind != VoltageKind::kPiecewiseLinear || !v.periodic) return;
  const double period = v.times.back() - v.times.front();
  const double kinks = (s.t_a / period + 1.0) * static_cast<double>(v.times.size() - 1);
  if (kinks > kMaxVoltageKinks) {
    throw InputError("voltage: a periodic table of period " + FormatNumber(period) + " s with " +
                     std::to_string(v.times.size()) + " knots has more than " +
                     FormatNumber(kMaxVoltageKinks) + " kinks over t_a = " +
                     FormatNumber(s.t_a) + " s");
  }
}

FieldTable<LyapunovOptions> LyapunovTable() {
  using L = LyapunovOptions;
  return {Number("transient", &L::transient, "s", Ge(0), "time not averaged"),
          Number("duration", &L::duration, "s", Ge(0),
                 "averaging time; 0 = max(t_a − transient, 50 s): the estimate runs past t_a when "
                 "t_a is short"),
          Number("interval", &L::interval, "s", Gt(0), "renormalisation interval"),
          Number("delta0", &L::delta0, "", Gt(0).Le(1e-3), "separation after each renormalisation, in units of (1 rad, 10 rad/s, 1 A)"),
          Integer("batches", &L::batches, 2, 1000, "batch means for the standard error"),
          Number("tight_factor", &L::tight_factor, "", Ge(1),
                 "both trajectories run at rtol / tight_factor and atol / tight_factor")};
}

// `key` of `parent`: true, false or an object of `table`'s keys over T's
// defaults, validated (its IsValid message after `prefix`). nullopt when
// absent, else whether it is on; an object's values go to *out.
template <typename T>
std::optional<bool> ReadSwitch(JsonObject& parent, const std::string& key,
                               const FieldTable<T>& table, const std::string& prefix, T* out) {
  const Json* v = parent.Get(key);
  if (v == nullptr) return std::nullopt;
  if (v->is_boolean()) return v->get<bool>();
  if (!v->is_object()) parent.TypeError(key, "true, false or an object");
  JsonObject s(*v, parent.FieldName(key));
  T o;
  ReadFields(s, table, &o);
  s.CheckNoUnknownKeys();
  Validate(o, prefix);
  *out = o;
  return true;
}

// A "voltage" object as read: the profile, and for a table from a CSV file
// its path and columns (not written: the resolved job holds the table).
struct VoltageObject {
  VoltageProfile profile;
  std::string csv{}, time_column{"t"}, value_column{"v"};
};

constexpr VoltageKind kVoltageKinds[] = {VoltageKind::kSine, VoltageKind::kConstant,
                                         VoltageKind::kFourier, VoltageKind::kPiecewiseLinear};

// The keys of each voltage type, in kVoltageKinds order; the first (sine)
// are also the top-level shorthand.
TypedTables<VoltageObject> VoltageTables() {
  using P = VoltageProfile;
  using V = VoltageObject;
  auto lift = [](Field<P> f) { return Lift(&V::profile, std::move(f)); };
  auto coefficients = [&lift](const char* key, std::vector<double> P::*m, const char* doc) {
    Field<V> f = lift(Numbers(key, m, "V", doc));
    f.schema["maxItems"] = kMaxFourierHarmonics;
    f.read = [read = f.read, key, m](JsonObject& o, V* v) {
      read(o, v);
      if ((v->profile.*m).size() > kMaxFourierHarmonics) {
        throw InputError(o.FieldName(key) + ": " + std::to_string((v->profile.*m).size()) +
                         " coefficients; at most " + std::to_string(kMaxFourierHarmonics) +
                         " harmonics");
      }
    };
    return f;
  };
  auto unwritten = [](Field<V> f) {
    f.write = [](const V&, Json*) {};
    return f;
  };
  const Field<V> v0 =
      lift(Number("v0", &P::v0, "V", Range{}, "voltage offset (sine, constant, fourier)"));
  const Field<V> omega = lift(Number("omega_v", &P::omega_v, "rad/s", Ge(0),
                                     "voltage angular frequency (sine; fourier: > 0)"));
  const FieldTable<V> tables[] = {
      {v0, lift(Number("v1", &P::v1, "V", Range{}, "sine amplitude: v = v0 + v1 sin(omega_v t)")),
       omega},
      {v0},
      {v0, omega, coefficients("a", &P::a, "cosine amplitudes a_1, a_2, …"),
       coefficients("b", &P::b, "sine amplitudes b_1, b_2, …")},
      {lift(Numbers("times", &P::times, "s", "knot times, increasing")),
       lift(Numbers("values", &P::values, "V", "knot values")),
       lift(Bool("periodic", &P::periodic, "repeat the table")),
       unwritten(String("csv", &V::csv, "a CSV file of the table, relative to the job file")),
       unwritten(String("time_column", &V::time_column, "its time column (default \"t\")")),
       unwritten(String("value_column", &V::value_column, "its voltage column (default \"v\")"))}};
  TypedTables<V> typed;
  P p;
  for (size_t i = 0; i < std::size(kVoltageKinds); ++i) {
    p.kind = kVoltageKinds[i];
    typed.push_back({p.KindName(), tables[i]});
  }
  return typed;
}

// The sine voltage's top-level shorthand: v0, v1, omega_v.
FieldTable<VoltageObject> SineShorthand() { return VoltageTables()[0].second; }

VoltageProfile ReadVoltageObject(JsonObject& v, const fs::path& job_dir) {
  const TypedTables<VoltageObject> tables = VoltageTables();
  const size_t type = ReadType(v, tables);
  VoltageObject o;  // defaults: v0 = 4, v1 = 4, omega_v = 30
  VoltageProfile& p = o.profile;
  p.kind = kVoltageKinds[type];
  ReadFields(v, tables[type].second, &o);
  if (p.kind == VoltageKind::kPiecewiseLinear) {
    const bool from_csv = v.Has("csv");
    if (from_csv && (v.Has("times") || v.Has("values"))) {
      throw InputError("give either \"" + v.FieldName("csv") + "\" or \"" +
                       v.FieldName("times") + "\"/\"" + v.FieldName("values") +
                       "\", not both");
    }
    if (from_csv) {
      const fs::path path = ResolveDataFile(v.FieldName("csv"), o.csv, job_dir);
      ReadTimeSeriesCsv(path, path.string(), o.time_column, o.value_column, &p.times, &p.values);
    } else if (v.Has("time_column") || v.Has("value_column")) {
      throw InputError("\"" + v.FieldName("time_column") + "\" and \"" +
                       v.FieldName("value_column") + "\" need \"" + v.FieldName("csv") + "\"");
    } else if (!v.Has("times") || !v.Has("values")) {
      throw InputError("a piecewise_linear voltage needs \"" + v.FieldName("times") +
                       "\" and \"" + v.FieldName("values") + "\", or \"" +
                       v.FieldName("csv") + "\"");
    }
  }
  // A key of another voltage type ("v1" in a constant voltage) gets a
  // clearer message than "unknown key".
  CheckOtherTypes(v, tables, type, "voltage", true);
  v.CheckNoUnknownKeys();
  return p;
}

VoltageProfile ReadVoltage(JsonObject& top, const fs::path& job_dir) {
  const FieldTable<VoltageObject> shorthand = SineShorthand();
  if (std::optional<JsonObject> object = top.ReadObject("voltage")) {
    for (const Field<VoltageObject>& f : shorthand) {
      if (top.Has(f.key)) {
        throw InputError("give either top-level \"" + f.key +
                         "\" (the sine shorthand) or a \"voltage\" object, not both");
      }
    }
    return ReadVoltageObject(*object, job_dir);
  }
  VoltageObject v;
  ReadFields(top, shorthand, &v);
  return v.profile;
}

FieldTable<FrictionField> FrictionFieldTable() {
  using F = FrictionField;
  return {Numbers("x", &F::x, "m", "breakpoints along the rail, increasing"),
          Required(Numbers("mu", &F::mu, "", "kinetic coefficient of each segment")),
          OmitDefault(
              Numbers("mu_static", &F::mu_static, "", "static coefficient of each segment"))};
}

// "friction_field": {"x": [...], "mu": [...], "mu_static": [...]}; the
// field is validated with the model (it needs d).
FrictionField ReadFrictionField(JsonObject& f) {
  FrictionField field;
  ReadFields(f, FrictionFieldTable(), &field);
  f.CheckNoUnknownKeys();
  if (field.mu.empty()) {
    throw InputError("field \"" + f.FieldName("mu") +
                     "\" is required: the kinetic coefficient of each segment (one more "
                     "than the breakpoints in \"" + f.FieldName("x") + "\")");
  }
  return field;
}

const char* CentripetalName(Centripetal c) {
  return c == Centripetal::kAsPrinted ? "as_printed" : "quadratic";
}

FieldTable<Scenario> ScenarioTable() {
  using S = Scenario;
  Field<S> field = Custom<S>(
      "friction_field", SchemaOf(FrictionFieldTable()),
      "mu(x), mu_s(x) piecewise constant in x = d cos(alpha); replaces mu, mu_static",
      [](JsonObject& top, S* s) {
        if (std::optional<JsonObject> f = top.ReadObject("friction_field")) {
          s->model.friction_field = ReadFrictionField(*f);
        }
      },
      [](const S& s, Json* j) {
        if (s.model.friction_field.active()) {
          (*j)["friction_field"] = FieldsToJson(FrictionFieldTable(), s.model.friction_field);
        }
      });
  field.default_text = "none";
  return {field,
          Lift(&S::model, Choice("centripetal", &ModelParameters::centripetal,
                                 {Centripetal::kQuadratic, Centripetal::kAsPrinted},
                                 CentripetalName,
                                 "centripetal term of Eq. (10): physical or as printed")),
          Number("t_a", &S::t_a, "s", Gt(0), "analysis horizon")};
}

}  // namespace

Scenario ReadScenario(JsonObject& top, const fs::path& job_dir) {
  Scenario s;
  // The friction field first: the model parameters check that mu and
  // mu_static are not given with it.
  ReadFields(top, ScenarioTable(), &s);
  ReadFields(top, InitialStateTable(), &s.initial);
  // Model parameters, flat, in the order of the parameter table.
  for (const ParameterInfo& info : ModelParameterTable()) {
    double value = 0.0;
    if (top.ReadNumber(info.name, &value) && !SetModelParameter(&s.model, info.name, value)) {
      throw InputError("give either \"" + top.FieldName(info.name) +
                       "\" or \"friction_field\" (whose \"mu\" and \"mu_static\" replace it), "
                       "not both");
    }
  }
  Validate(s.model);
  s.voltage = ReadVoltage(top, job_dir);
  Validate(s.voltage);
  Validate(s);
  CheckVoltageKinks(s);
  return s;
}

FieldTable<SimulatorOptions> SolverTable() {
  using O = SimulatorOptions;
  // Bounds of the step and event counts far beyond any run (10^15 steps
  // take decades) but readable.
  constexpr long kMaxCount = 1000000000000000L;
  return {Choice("method", &O::method,
                 {Method::kTaylor, Method::kDop853, Method::kArkodeFehlberg78,
                  Method::kArkodeVerner65, Method::kArkodeDormandPrince54, Method::kCvodeBdf,
                  Method::kCvodeAdams},
                 MethodName, "`taylor`: native Taylor series, stick arcs in closed form (a Stribeck model is "
                 "integrated by `dop853`); `dop853`: native Dormand–Prince 8(5,3); the others: "
                 "CVODE (Adams, BDF) or ARKODE explicit RK (docs/performance.md)"),
          Number("rtol", &O::rtol, "", Gt(0).Lt(1), "relative tolerance"),
          Number("atol", &O::atol, "", Gt(0), "absolute tolerance on (alpha, omega, c)"),
          Number("max_step", &O::max_step, "s", Ge(0), "largest step; 0 = no limit"),
          Number("current_tol_scale", &O::current_tol_scale, "", Ge(0),
                 "the current's rtol and atol are this multiple of `rtol`, `atol`; 0 = the method's "
                 "default: 10 for `taylor` and `dop853`, 1 for the SUNDIALS methods (docs/accuracy.md)"),
          Integer("max_steps", &O::max_steps, 1, kMaxCount, "bound on integrator steps over the run; reaching it is a failed run"),
          Integer("max_events", &O::max_events, 1, kMaxCount, "bound on mode switches over the run; reaching it is a failed run")};
}

SimulatorOptions ReadSolverOptions(JsonObject& top) {
  SimulatorOptions o;
  std::optional<JsonObject> solver = top.ReadObject("solver");
  if (!solver) return o;
  std::string preset;
  if (solver->ReadChoice("preset", {"default", "paper"}, &preset) &&
      preset == "paper") {
    o = PaperSimulatorOptions();
  }
  ReadFields(*solver, SolverTable(), &o);
  solver->CheckNoUnknownKeys();
  Validate(o);
  return o;
}

Json LyapunovSchema() {
  return Json{{"oneOf", Json::array({Json{{"type", "boolean"}}, SchemaOf(LyapunovTable())})}};
}

FieldTable<SensitivityOptions> SensitivityTable() {
  using S = SensitivityOptions;
  return {Number("tight_factor", &S::tight_factor, "", Gt(1), "the reference run uses rtol / tight_factor"),
          Number("converged_threshold", &S::converged_threshold, "s", Gt(0),
                 "the stick time is trusted when the reference run's differs by less"),
          Custom<S>("lyapunov", LyapunovSchema(), "estimate the largest Lyapunov exponent with the defaults (true), not (false), or "
                    "with the Lyapunov options given",
                    [](JsonObject& s, S* o) {
                      ReadLyapunovOptions(s, "lyapunov", &o->estimate_lyapunov, &o->lyapunov);
                    },
                    [](const S& o, Json* j) {
                      (*j)["lyapunov"] = o.estimate_lyapunov ? LyapunovOptionsToJson(o.lyapunov)
                                                             : Json(false);
                    })};
}

bool ReadSensitivityOptions(JsonObject& top, SensitivityOptions* out) {
  return ReadSwitch(top, "sensitivity", SensitivityTable(), "", out).value_or(false);
}

void ReadLyapunovOptions(JsonObject& parent, const std::string& key, bool* enabled,
                         LyapunovOptions* out) {
  const std::optional<bool> on =
      ReadSwitch(parent, key, LyapunovTable(), parent.FieldName(key) + ".", out);
  if (on) *enabled = *on;
}

void CheckLyapunovIntervals(const std::string& field, double t_a, const LyapunovOptions& o) {
  if ((o.transient + o.DurationFor(t_a)) / o.interval > kMaxOutputRows) {
    throw InputError(field + ".interval = " + FormatNumber(o.interval) + ": gives more than " +
                     FormatNumber(kMaxOutputRows) + " intervals for t_a = " + FormatNumber(t_a) +
                     " s");
  }
}

void WriteScenario(const Scenario& s, bool resolve_defaults, Json* out) {
  for (const ParameterInfo& info : ModelParameterTable()) {
    const std::string name = info.name;
    if (name == "mu_static" && !s.model.mu_static && !resolve_defaults) {
      continue;
    }
    double value = 0.0, fallback = 0.0;
    // mu and mu_static are not parameters while a friction field is set.
    if (!GetModelParameter(s.model, name, &value)) continue;
    // c_v, v_stribeck and stribeck_exponent only when they differ from the
    // default, which switches their friction term off.
    const bool optional_term = name == "c_v" || name == "v_stribeck" || name == "stribeck_exponent";
    if (optional_term && GetModelParameter(ModelParameters{}, name, &fallback) &&
        value == fallback) {
      continue;
    }
    (*out)[name] = value;
  }
  WriteFields(ScenarioTable(), s, out);
  WriteFields(InitialStateTable(), s.initial, out);
  if (!s.initial.c0 && resolve_defaults) {
    (*out)[InitialStateTable().back().key] = InitialCurrent(s);  // the default v(0)/r
  }
  (*out)["voltage"] = VoltageToJson(s.voltage);
}

FieldTable<InitialState> InitialStateTable() {
  using I = InitialState;
  Field<I> c0 = Custom<I>(
      "c0", Json{{"type", "number"}}, Describe("initial armature current", "A"),
      [](JsonObject& o, I* i) {
        double c = 0.0;
        if (o.ReadNumber("c0", &c)) i->c0 = c;
      },
      [](const I& i, Json* j) {
        if (i.c0) (*j)["c0"] = *i.c0;
      });
  c0.unit = "A";
  c0.default_text = "v(0)/r";
  return {Number("alpha0", &I::alpha0, "rad", Range{}, "initial motor angle (the paper's pi/2)"),
          Number("omega0", &I::omega0, "rad/s", Range{}, "initial angular speed"), c0};
}

namespace {

// A row of `stickslip params` for a key of a table whose defaults are
// `defaults` (an object written by the table).
template <typename T>
ParameterRow RowOf(const Field<T>& f, const Json& defaults) {
  ParameterRow row;
  row.name = f.key;
  row.unit = f.unit.empty() ? "-" : f.unit;
  row.description = f.schema.value("description", "");
  const std::string suffix = " [" + f.unit + "]";
  if (!f.unit.empty() && row.description.size() > suffix.size() &&
      row.description.compare(row.description.size() - suffix.size(), suffix.size(), suffix) == 0) {
    row.description.resize(row.description.size() - suffix.size());
  }
  row.fallback = f.default_text;
  if (defaults.contains(f.key) && defaults[f.key].is_number()) {
    row.default_value = defaults[f.key].template get<double>();
    row.fallback = FormatNumber(*row.default_value);
  } else if (defaults.contains(f.key) && defaults[f.key].is_string()) {
    row.fallback = defaults[f.key].template get<std::string>();
  }
  if (f.schema.contains("enum")) {
    for (const Json& name : f.schema["enum"]) {
      row.bounds += (row.bounds.empty() ? "" : "|") + name.get<std::string>();
    }
  } else if (f.schema.contains("properties")) {
    for (const auto& [key, value] : f.schema["properties"].items()) {
      row.bounds += (row.bounds.empty() ? "" : ", ") + key;
    }
  } else {
    row.bounds = f.range.Text();
    if (!std::isnan(f.range.lo)) row.lower = f.range.lo;
    row.strictly_positive = f.range.lo_open;
  }
  return row;
}

template <typename T>
void AddRows(const FieldTable<T>& table, const T& defaults, std::vector<ParameterRow>* rows) {
  const Json d = FieldsToJson(table, defaults);
  for (const Field<T>& f : table) rows->push_back(RowOf(f, d));
}

}  // namespace

std::vector<ParameterRow> ParameterRows() {
  std::vector<ParameterRow> rows;
  const ModelParameters defaults;
  for (const ParameterInfo& info : ModelParameterTable()) {
    ParameterRow row;
    row.name = info.name;
    row.unit = info.unit;
    if (row.name == "mu_static" && !defaults.mu_static) {
      row.fallback = "= mu";
    } else {
      double value = 0.0;
      GetModelParameter(defaults, info.name, &value);
      row.fallback = FormatNumber(value);
      row.default_value = value;
    }
    row.bounds = (info.strictly_positive ? "> " : ">= ") + FormatNumber(info.lower);
    row.lower = info.lower;
    row.strictly_positive = info.strictly_positive;
    row.description = info.description;
    rows.push_back(row);
  }
  // Then the scenario's own keys, the horizon (ScenarioTable's last) after
  // the voltage and the initial state.
  const Scenario scenario;
  AddRows(ScenarioTable(), scenario, &rows);
  const ParameterRow horizon = rows.back();
  rows.pop_back();
  AddRows(SineShorthand(), VoltageObject{scenario.voltage}, &rows);
  AddRows(InitialStateTable(), scenario.initial, &rows);
  rows.push_back(horizon);
  return rows;
}

Scenario ReadExperimentScenario(JsonObject& obj, const Scenario& base,
                                const fs::path& job_dir) {
  std::vector<std::string> shared = {"solver"};
  for (const ParameterInfo& info : ModelParameterTable()) shared.push_back(info.name);
  for (const Field<Scenario>& f : ScenarioTable()) shared.push_back(f.key);
  for (const std::string& key : obj.Keys()) {
    if (std::find(shared.begin(), shared.end(), key) != shared.end()) {
      throw InputError("\"" + obj.FieldName(key) + "\": model parameters and the solver "
                       "are shared by all experiments; give them at the top level");
    }
  }
  Scenario s = base;
  bool voltage_given = obj.Has("voltage");
  for (const Field<VoltageObject>& f : SineShorthand()) voltage_given |= obj.Has(f.key);
  if (voltage_given) {
    s.voltage = ReadVoltage(obj, job_dir);
    Validate(s.voltage);
  }
  ReadFields(obj, InitialStateTable(), &s.initial);
  Validate(s);
  CheckVoltageKinks(s);
  return s;
}

Json ExperimentScenarioSchema() {
  const Json all = ScenarioKeysSchema();
  Json p{{"voltage", VoltageSchema()}};
  for (const Field<VoltageObject>& f : SineShorthand()) p[f.key] = all[f.key];
  for (const Field<InitialState>& f : InitialStateTable()) p[f.key] = all[f.key];
  return p;
}

Json ScenarioKeysSchema() {
  const Scenario s;
  Json p = SchemaOf(ScenarioTable(), s)["properties"];
  for (const Json& extra : {SchemaOf(SineShorthand(), VoltageObject{s.voltage})["properties"],
                            SchemaOf(InitialStateTable(), s.initial)["properties"]}) {
    for (const auto& [key, value] : extra.items()) p[key] = value;
  }
  return p;
}

Json VoltageToJson(const VoltageProfile& v) {
  Json j{{"type", v.KindName()}};
  for (const auto& [type, table] : VoltageTables()) {
    if (type == v.KindName()) WriteFields(table, VoltageObject{v}, &j);
  }
  return j;
}

Json VoltageSchema() { return TypedSchema(VoltageTables(), "the voltage profile v(t)"); }

Json LyapunovOptionsToJson(const LyapunovOptions& o) { return FieldsToJson(LyapunovTable(), o); }

Json SensitivityEstimateToJson(const SensitivityEstimate& x) {
  return Json{STICKSLIP_MEMBERS(ok, message, stick_time, stick_time_tight, stick_time_difference,
                                converged, leading_episodes_agreeing, episodes)
              {"lyapunov", x.lyapunov}};
}

Json EnergyLedgerToJson(const EnergyLedger& x, bool viscous_cart) {
  Json j{STICKSLIP_MEMBERS(input, resistive, damping, friction)};
  if (viscous_cart) j["viscous_cart"] = x.viscous_cart;
  j.update(Json{STICKSLIP_MEMBERS(delta_kinetic, delta_magnetic, residual, relative_residual)});
  return j;
}

Json IntegratorStatsToJson(const IntegratorStats& x) {
  return Json{STICKSLIP_MEMBERS(steps, rhs_evaluations, failed_steps, root_evaluations, reinits)};
}

void WriteSimulationResult(const SimulationResult& r, const ModelParameters& model, Json* out) {
  Json& j = *out;
  j["stick_time"] = r.stick_time;
  j["stick_episodes"] = r.stick_episodes;
  j["reversals"] = r.reversal_times.size();
  j["reversal_times"] = r.reversal_times;
  j["energy"] = EnergyLedgerToJson(r.energy, model.c_v > 0.0);
  j["events"] = r.events;
  j["num_events"] = r.num_events;
  j["stats"] = IntegratorStatsToJson(r.stats);
  j["t_end"] = r.t_end;
  j["final_state"] = FinalStateToJson(r);
}

Json FinalStateToJson(const SimulationResult& r) {
  return Json{{"mode", ModeName(r.final_mode)},
              {"alpha", r.final_alpha},
              {"omega", r.final_omega},
              {"c", r.final_c}};
}

}  // namespace stickslip::cli
