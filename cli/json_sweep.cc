#include "json_sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "errors.h"
#include "fields.h"
#include "json_reader.h"
#include "json_libsim.h"
#include "input_limits.h"
#include "message.h"
#include "stickslip/format.h"
#include "suggest.h"

namespace stickslip::cli {

namespace {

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

// The keys of a sweep axis: a parameter, and its values or a range.
struct AxisKeys {
  std::string parameter;
  double start{std::nan("")}, stop{std::nan("")}, step{std::nan("")};
  std::vector<double> values;
};

FieldTable<AxisKeys> AxisTable() {
  using A = AxisKeys;
  Field<A> values = Numbers("values", &A::values, "", "the values swept, in order (instead of a range)");
  values.schema["minItems"] = 1;
  values.write = [write = values.write](const A& a, Json* j) {
    if (!a.values.empty()) write(a, j);
  };
  return {Required(String("parameter", &A::parameter, "the swept scalar name"),
                   "the name of the swept parameter"),
          FiniteNumber("start", &A::start, "", Range{}, "first value of the range"),
          FiniteNumber("stop", &A::stop, "", Range{}, "last value, >= start"),
          FiniteNumber("step", &A::step, "", Gt(0), "the range's step"), values};
}

// An axis has its "values" or a range.
Json ValuesOrRange() {
  return Json::array({Json{{"required", {"values"}}}, Json{{"required", {"start", "stop", "step"}}}});
}

// One axis object `o` into spec->axes and spec->axis_specs.
void ReadAxis(JsonObject& o, const Scenario& base, SweepSpec* spec) {
  const FieldTable<AxisKeys> table = AxisTable();
  AxisKeys k;
  ReadFields(o, table, &k);
  const std::string& name = k.parameter;
  const std::vector<std::string> names = base.ScalarNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    const bool replaced =
        base.model.friction_field.active() && (name == "mu" || name == "mu_static");
    throw InputError(o.FieldName("parameter") + " = " + Quoted(name) +
                     ": not a scalar parameter of this scenario" +
                     (replaced ? " (its friction_field replaces it by \"" + name + "_1\" ... \"" +
                                     name + "_" +
                                     std::to_string(base.model.friction_field.segments()) + "\")"
                               : SuggestionSuffix(name, names)));
  }
  SweepAxis a;
  a.name = name;
  const bool has_range = o.Has("start") || o.Has("stop") || o.Has("step");
  const bool has_values = o.Has("values");
  if (has_range && has_values) {
    throw InputError("give either \"" + o.FieldName("values") + "\" or \"" +
                     o.FieldName("start") + "\"/\"stop\"/\"step\", not both");
  }
  if (has_values) {
    a.values = k.values;
    if (a.values.empty()) {
      throw InputError("field \"" + o.FieldName("values") +
                       "\" is empty: nothing to sweep");
    }
    if (static_cast<double>(a.values.size()) > kMaxSweepPoints) {
      throw InputError("field \"" + o.FieldName("values") + "\" lists more than " +
                       FormatNumber(kMaxSweepPoints) + " values");
    }
    for (size_t i = 0; i < a.values.size(); ++i) {
      CheckValue(base, name, a.values[i],
                 o.FieldName("values") + "[" + std::to_string(i) + "]");
    }
  } else {
    for (const char* key : {"start", "stop", "step"}) {
      if (!o.Has(key)) {
        o.CheckNoUnknownKeys();
        throw InputError("field \"" + o.FieldName(key) + "\" is required (a range needs start, stop and step; or give \"values\")");
      }
    }
    const double start = k.start, stop = k.stop, step = k.step;
    if (!(step > 0.0)) {
      throw InputError(o.FieldName("step") + " = " + FormatNumber(step) +
                       ": must be > 0 (empty sweep range)");
    }
    if (start > stop) {
      throw InputError(o.FieldName("start") + " = " + FormatNumber(start) +
                       " > " + o.FieldName("stop") + " = " + FormatNumber(stop) +
                       ": empty sweep range");
    }
    if (!((stop - start) / step + 1.0 <= kMaxSweepPoints)) {
      throw InputError(o.FieldName("step") + " = " + FormatNumber(step) + ": more than " +
                       FormatNumber(kMaxSweepPoints) + " points from " + FormatNumber(start) +
                       " to " + FormatNumber(stop));
    }
    a.values = RangeValues(start, stop, step);
    for (double& v : a.values) v = SnapToShortDecimal(v, 1e-10 * step);
    if (a.values.empty()) {
      throw InputError(o.FieldName("start") + " = " + FormatNumber(start) + ", " +
                       o.FieldName("stop") + " = " + FormatNumber(stop) + ", " +
                       o.FieldName("step") + " = " + FormatNumber(step) +
                       ": empty sweep range");
    }
    // Validity bounds are intervals, so the two ends decide.
    CheckValue(base, name, a.values.front(), o.FieldName("start"));
    CheckValue(base, name, a.values.back(), o.FieldName("stop"));
  }
  spec->axes.push_back(std::move(a));
  spec->axis_specs.push_back(FieldsToJson(table, k));
}

FieldTable<PoincareOptions> PoincareTable() {
  using P = PoincareOptions;
  Field<P> t_skip = Number("t_skip", &P::t_skip, "s", Ge(0),
                           "the transient left out; must be < t_a (default t_a / 3)");
  t_skip.no_schema_default = true;
  return {t_skip,
          Number("period", &P::period, "s", Ge(0),
                 "strobe period T; 0 = the voltage's period (2π/ω_v, or a periodic table's)")};
}

// "poincare": true (all defaults) or {"t_skip", "period"}; t_skip defaults
// to a third of the base horizon.
void ReadPoincare(JsonObject& s, const Scenario& base, PoincareOptions* p) {
  const Json* v = s.Get("poincare");
  if (v == nullptr) return;
  p->t_skip = base.t_a / 3.0;
  if (v->is_boolean()) {
    p->enabled = v->get<bool>();
  } else {
    p->enabled = true;
    ReadObjectFields(s, "poincare", PoincareTable(), p);
  }
  if (!p->enabled) return;
  Validate(*p, "sweep.");
  if (!(StrobePeriod(base, *p) > 0.0)) {
    throw InputError("sweep.poincare: the " + std::string(base.voltage.KindName()) +
                     " voltage has no period; give \"sweep.poincare.period\" [s]");
  }
  if (p->t_skip >= base.t_a) {
    throw InputError("sweep.poincare.t_skip = " + FormatNumber(p->t_skip) + " >= t_a = " +
                     FormatNumber(base.t_a) + ": no stroboscopic sample would be taken");
  }
}

// poincare.csv has a row per stroboscopic sample of every point, and the
// samples are held in memory until the outputs are written: their total is
// bounded like any output table's rows. Counted point by point (the period
// and t_a may be swept), stopping once past the bound.
void CheckPoincareRows(const SweepSpec& spec, const Scenario& base) {
  const PoincareOptions& p = spec.options.poincare;
  if (!p.enabled) return;
  const std::vector<SweepAxis>& axes = spec.axes;
  const long points = SweepSize(axes);
  Scenario sc = base;
  double rows = 0.0;
  for (long i = 0; i < points && rows <= kMaxOutputRows; ++i) {
    const std::vector<double> v = SweepValues(axes, i);
    for (size_t a = 0; a < axes.size(); ++a) sc.Set(axes[a].name, v[a]);
    const double period = StrobePeriod(sc, p);
    if (sc.t_a >= p.t_skip && period > 0.0) rows += std::floor((sc.t_a - p.t_skip) / period) + 1.0;
  }
  if (rows > kMaxOutputRows) {
    throw InputError("sweep.poincare: more than " + FormatNumber(kMaxOutputRows) +
                     " stroboscopic samples (rows of poincare.csv) over the sweep's " +
                     std::to_string(points) + " points, t_skip = " + FormatNumber(p.t_skip) +
                     " s, period = " + FormatNumber(StrobePeriod(base, p)) +
                     " s: strobe less often, later or at fewer points");
  }
}

FieldTable<SweepOptions> SweepTable(const Scenario& base) {
  using O = SweepOptions;
  using S = SensitivityOptions;
  return {Integer("threads", &O::threads, 0, 4096, "worker threads, 0 = all cores (`--threads` overrides)"),
          Bool("check_convergence", &O::check_convergence,
               "also run every point at rtol / tight_factor and mark it not converged if the stick times differ by more than `convergence_threshold`"),
          Lift(&O::sensitivity, Number("convergence_threshold", &S::converged_threshold, "s", Gt(0),
                                       "checked even without `check_convergence`")),
          Lift(&O::sensitivity, Number("tight_factor", &S::tight_factor, "", Gt(1),
                                       "the convergence check's rtol divisor")),
          Custom<O>("poincare",
                    Json{{"oneOf", Json::array({Json{{"type", "boolean"}}, SchemaOf(PoincareTable())})}},
                    "stroboscopic samples of every point: ω, α mod 2π and c at t = t_skip + k·T, to `poincare.csv`; `true` takes the defaults",
                    [base](JsonObject& s, O* o) { ReadPoincare(s, base, &o->poincare); },
                    [](const O& o, Json* j) {
                      if (o.poincare.enabled) (*j)["poincare"] = FieldsToJson(PoincareTable(), o.poincare);
                    }),
          Custom<O>("lyapunov", LyapunovSchema(),
                    "also estimate the largest Lyapunov exponent λ [1/s] of every point and its standard error (`true`: the defaults)",
                    [](JsonObject& s, O* o) {
                      ReadLyapunovOptions(s, "lyapunov", &o->lyapunov, &o->sensitivity.lyapunov);
                    },
                    [](const O& o, Json* j) {
                      if (o.lyapunov) (*j)["lyapunov"] = LyapunovOptionsToJson(o.sensitivity.lyapunov);
                    })};
}

}  // namespace

Json SweepSchema() {
  Json axis = SchemaOf(AxisTable());
  axis["oneOf"] = ValuesOrRange();
  Json s = SchemaOf(SweepTable(Scenario{}));
  Json props = axis["properties"];
  props["grid"] = Json{{"type", "array"}, {"minItems", 2}, {"maxItems", 2}, {"items", axis},
                       {"description", "two axes of different parameters: every pair of their values"}};
  for (const auto& [key, value] : s["properties"].items()) props[key] = value;
  s["properties"] = props;
  s["oneOf"] = Json::array({Json{{"required", {"grid"}}},
                            Json{{"required", {"parameter"}}, {"oneOf", ValuesOrRange()}}});
  return s;
}

SweepSpec ReadSweep(JsonObject& s, const Scenario& base) {
  SweepSpec spec;
  // The sweep's own settings, known before an axis is read from the same
  // object (see ReadAxis).
  const FieldTable<SweepOptions> table = SweepTable(base);
  for (const Field<SweepOptions>& f : table) s.Has(f.key);
  const std::vector<SweepAxis>& axes = spec.axes;
  if (const Json* grid = s.Get("grid")) {
    for (const Field<AxisKeys>& f : AxisTable()) {
      if (s.Has(f.key)) {
        throw InputError("give either \"sweep.grid\" or \"sweep." + f.key + "\", not both");
      }
    }
    if (!grid->is_array()) s.TypeError("grid", "an array of two axis objects");
    if (grid->size() != 2) {
      throw InputError("field \"sweep.grid\" must list exactly 2 axes, got " +
                       std::to_string(grid->size()) +
                       " (a 1-D sweep puts \"parameter\" in \"sweep\" itself)");
    }
    for (size_t i = 0; i < grid->size(); ++i) {
      JsonObject axis((*grid)[i], "sweep.grid[" + std::to_string(i) + "]");
      ReadAxis(axis, base, &spec);
      axis.CheckNoUnknownKeys();
    }
    if (axes[0].name == axes[1].name) {
      throw InputError("sweep.grid[1].parameter = \"" + axes[1].name +
                       "\": the same parameter as sweep.grid[0]");
    }
    // The bound is on the grid's points, not on each axis.
    const double n0 = static_cast<double>(axes[0].values.size());
    const double n1 = static_cast<double>(axes[1].values.size());
    if (n0 * n1 > kMaxSweepPoints) {
      throw InputError("sweep.grid: " + FormatNumber(n0) + " x " + FormatNumber(n1) + " = " +
                       FormatNumber(n0 * n1) + " points, more than " +
                       FormatNumber(kMaxSweepPoints));
    }
  } else {
    ReadAxis(s, base, &spec);
  }
  SweepOptions& sweep = spec.options;
  ReadFields(s, table, &sweep);
  s.CheckNoUnknownKeys();
  // The Lyapunov estimate is asked for by "lyapunov" (SweepOptions::lyapunov).
  sweep.sensitivity.estimate_lyapunov = false;
  std::string error;
  // Checked whether or not check_convergence uses them, under the sweep's
  // names: SensitivityOptions::converged_threshold is convergence_threshold.
  if (!sweep.sensitivity.IsValid(&error)) {
    const std::string library = "converged_threshold";
    if (error.rfind(library, 0) == 0) {
      error = "convergence_threshold" + error.substr(library.size());
    }
    throw InputError("sweep." + error);
  }
  if (!sweep.IsValid(&error)) throw InputError("sweep: " + error);
  CheckPoincareRows(spec, base);
  if (sweep.lyapunov) CheckLyapunovIntervals("sweep.lyapunov", base.t_a, sweep.sensitivity.lyapunov);
  return spec;
}

Json SweepToJson(const SweepSpec& spec, int threads) {
  Json s = spec.axis_specs.size() == 1 ? spec.axis_specs[0] : Json{{"grid", spec.axis_specs}};
  WriteFields(SweepTable(Scenario{}), spec.options, &s);
  s["threads"] = threads;
  return s;
}

Json SweepPointResultJson(const SweepPoint& x, const std::vector<SweepAxis>& axes) {
  Json j{STICKSLIP_MEMBERS(index)};
  for (size_t k = 0; k < axes.size(); ++k) j[axes[k].name] = x.values[k];
  j.update(Json{STICKSLIP_MEMBERS(stick_time, ok, stick_episodes, reversals, steps)});
  if (x.convergence_checked) j.update(Json{STICKSLIP_MEMBERS(stick_time_tight, converged)});
  if (x.lyapunov_estimated) j.update(Json{STICKSLIP_MEMBERS(lyapunov_exponent, lyapunov_std_error)});
  if (!x.ok) j["message"] = x.message;
  return j;
}

Json SweepPointToJson(const SweepPoint& x) {
  Json strobe = Json::array();
  for (const StrobeSample& s : x.strobe) strobe.push_back(Json::array({s.t, s.omega, s.alpha_mod, s.c}));
  return Json{STICKSLIP_MEMBERS(values, ok, message, stick_time, stick_episodes, reversals, steps,
                                convergence_checked, stick_time_tight, converged)
              {"strobe", std::move(strobe)},
              STICKSLIP_MEMBERS(lyapunov_estimated, lyapunov_exponent, lyapunov_std_error, wall_seconds)};
}

bool SweepPointFromJson(long index, const Json& j, SweepPoint* p) {
  if (!j.is_object()) return false;
  try {
    SweepPoint q;
    q.index = index;
    q.values = j.at("values").get<std::vector<double>>();
    q.ok = j.at("ok").get<bool>();
    q.message = j.at("message").get<std::string>();
    q.stick_time = NumberOrNaN(j.at("stick_time"));
    q.stick_episodes = j.at("stick_episodes").get<int>();
    q.reversals = j.at("reversals").get<int>();
    q.steps = j.at("steps").get<long>();
    q.convergence_checked = j.at("convergence_checked").get<bool>();
    q.stick_time_tight = NumberOrNaN(j.at("stick_time_tight"));
    q.converged = j.at("converged").get<bool>();
    for (const Json& x : j.at("strobe")) {
      if (!x.is_array() || x.size() != 4) return false;
      q.strobe.push_back({x[0].get<double>(), x[1].get<double>(), x[2].get<double>(),
                          x[3].get<double>()});
    }
    q.lyapunov_estimated = j.at("lyapunov_estimated").get<bool>();
    q.lyapunov_exponent = NumberOrNaN(j.at("lyapunov_exponent"));
    q.lyapunov_std_error = NumberOrNaN(j.at("lyapunov_std_error"));
    q.wall_seconds = NumberOrNaN(j.at("wall_seconds"));
    *p = std::move(q);
    return true;
  } catch (const Json::exception&) {
    return false;
  }
}

}  // namespace stickslip::cli
