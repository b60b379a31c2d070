#include "json_optimize.h"

#include <cctype>
#include <cmath>
#include <iterator>
#include <limits>

#include "errors.h"
#include "fields.h"
#include "input_limits.h"
#include "json_libsim.h"
#include "stickslip/format.h"

// The report structs written whole, as nlohmann's to_json (found by ADL).
namespace stickslip::optimize {

using cli::Json;

void to_json(Json& j, const ConstraintValues& x) {
  j = Json{STICKSLIP_MEMBERS(peak, rms, power, feasible, violation)};
}

void to_json(Json& j, const LocalRun& x) {
  j = Json{STICKSLIP_MEMBERS(start, start_objective, end_objective, iterations, termination)};
}

void to_json(Json& j, const HistoryEntry& x) {
  j = Json{STICKSLIP_MEMBERS(evaluation, stage, objective, best)};
}

}  // namespace stickslip::optimize

namespace stickslip::cli {

namespace fs = std::filesystem;
using optimize::DesignProblem;
using optimize::DesignResult;
using optimize::FamilyKind;
using optimize::ObjectiveKind;
using optimize::ProfileFamily;
using optimize::Score;
using optimize::SearchOptions;

namespace {

// "name": [lower, upper]
void ReadBound(JsonObject& bounds, const std::string& key, double* lower, double* upper) {
  std::vector<double> pair;
  if (!bounds.ReadNumberArray(key, &pair)) return;
  const std::string field = bounds.FieldName(key);
  if (pair.size() != 2) {
    throw InputError("field \"" + field + "\" must be [lower, upper], got " +
                     std::to_string(pair.size()) + " numbers");
  }
  if (pair[0] > pair[1]) {
    throw InputError(field + " = [" + FormatNumber(pair[0]) + ", " + FormatNumber(pair[1]) +
                     "]: lower bound " + FormatNumber(pair[0]) + " > upper bound " +
                     FormatNumber(pair[1]));
  }
  *lower = pair[0];
  *upper = pair[1];
}

// {"type": type, the keys of that type's table}.
template <typename T>
Json TypedToJson(const TypedTables<T>& tables, const std::string& type, const T& t) {
  Json j{{"type", type}};
  for (const auto& [name, table] : tables) {
    if (name == type) WriteFields(table, t, &j);
  }
  return j;
}

// Reads the object `o` of a type of `tables` (ReadType) into *t, whose
// *kind becomes kinds[type]; `what` names it in messages.
template <typename T, typename K>
void ReadTyped(JsonObject& o, const TypedTables<T>& tables, bool required, const K* kinds,
               K* kind, const std::string& what, T* t) {
  const size_t type = ReadType(o, tables, required);
  *kind = kinds[type];
  ReadFields(o, tables[type].second, t);
  CheckOtherTypes(o, tables, type, what, false);
  o.CheckNoUnknownKeys();
}

constexpr FamilyKind kFamilyKinds[] = {FamilyKind::kSine, FamilyKind::kFourier,
                                       FamilyKind::kPiecewiseLinear};

// The keys of each family type, in kFamilyKinds order. Reading "bounds"
// (always, after the size key) sets the default bounds of the family's
// size for a supply of `v_max` volts, then the bounds given: group keys
// first ("a", "b", "knot": every a_k, b_k, knot_i), then single
// parameters, which override them.
TypedTables<ProfileFamily> FamilyTables(double v_max) {
  using F = ProfileFamily;
  auto read = [v_max](JsonObject& f, F* family) {
    *family = F::Default(family->kind, v_max,
                         family->kind == FamilyKind::kFourier ? family->harmonics : family->knots);
    std::optional<JsonObject> b = f.ReadObject("bounds");
    if (!b) return;
    const std::vector<std::string> names = family->Names();
    auto group = [&](const std::string& key, const std::string& prefix) {
      if (!b->Has(key)) return;
      double lo = std::numeric_limits<double>::quiet_NaN(), hi = 0.0;
      ReadBound(*b, key, &lo, &hi);
      for (size_t i = 0; i < names.size(); ++i) {
        if (names[i].rfind(prefix, 0) == 0 && names[i].size() > prefix.size() &&
            std::isdigit(static_cast<unsigned char>(names[i][prefix.size()]))) {
          family->lower[i] = lo;
          family->upper[i] = hi;
        }
      }
    };
    if (family->kind == FamilyKind::kFourier) {
      group("a", "a");
      group("b", "b");
    }
    if (family->kind == FamilyKind::kPiecewiseLinear) group("knot", "knot");
    for (size_t i = 0; i < names.size(); ++i) ReadBound(*b, names[i], &family->lower[i], &family->upper[i]);
    b->CheckNoUnknownKeys();
  };
  const Json pair{{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2},
                  {"maxItems", 2}, {"description", "[lower, upper]"}};
  Field<F> bounds = Custom<F>(
      "bounds", Json{{"type", "object"}, {"additionalProperties", pair}},
      "[lower, upper] of each parameter, or of a group (\"a\", \"b\", \"knot\"); absent: defaults from the budget",
      read, [](const F& f, Json* j) {
        Json& bounds = (*j)["bounds"] = Json::object();
        const std::vector<std::string> names = f.Names();
        for (size_t i = 0; i < f.lower.size(); ++i) bounds[names[i]] = Json::array({f.lower[i], f.upper[i]});
      });
  bounds.no_schema_default = true;
  const FieldTable<F> tables[] = {
      {bounds},
      {Integer("harmonics", &F::harmonics, 1, 50, "fourier: K"), bounds},
      {Integer("knots", &F::knots, 2, 200, "piecewise_linear: knots per period"), bounds}};
  TypedTables<F> typed;
  for (size_t i = 0; i < std::size(kFamilyKinds); ++i) {
    typed.push_back({optimize::FamilyKindName(kFamilyKinds[i]), tables[i]});
  }
  return typed;
}

ProfileFamily ReadFamily(JsonObject& top, double v_max) {
  std::optional<JsonObject> f = top.ReadObject("family");
  if (!f) {
    throw InputError("field \"family\" is required: {\"type\": \"sine\" | \"fourier\" | \"piecewise_linear\", ...}");
  }
  ProfileFamily family;
  ReadTyped(*f, FamilyTables(v_max), true, kFamilyKinds, &family.kind, "family", &family);
  Validate(family, "family: ");
  return family;
}

// The keys of each objective type, stick_time first.
TypedTables<DesignProblem> ObjectiveTables() {
  using P = DesignProblem;
  using F = optimize::FisherOptions;
  return {
      {optimize::ObjectiveKindName(ObjectiveKind::kStickTime),
       {Number("t_skip", &P::t_skip, "s", Ge(0), "stick_time: count stick only in [t_skip, t_a]")}},
      {optimize::ObjectiveKindName(ObjectiveKind::kDOptimal),
       {Lift(&P::fisher,
             Custom<F>("parameters", Json{{"type", "array"}, {"items", {{"type", "string"}}}},
                       "d_optimal: model parameters, in log coordinates",
                       [](JsonObject& o, F* f) { o.ReadNames("parameters", &f->parameters); },
                       [](const F& f, Json* j) { (*j)["parameters"] = f.parameters; })),
        Lift(&P::fisher, Number("sample_rate", &F::sample_rate, "Hz", Gt(0), "d_optimal: sampling rate")),
        Lift(&P::fisher, Number("sigma_current", &F::sigma_current, "A", Ge(0),
                                "d_optimal: current noise; 0 = not measured")),
        Lift(&P::fisher, Number("sigma_angle", &F::sigma_angle, "rad", Ge(0),
                                "d_optimal: angle noise; 0 = not measured")),
        Lift(&P::fisher, Number("relative_step", &F::relative_step, "", Gt(0).Lt(0.1),
                                "d_optimal: finite-difference step in ln θ"))}}};
}

constexpr ObjectiveKind kObjectiveKinds[] = {ObjectiveKind::kStickTime, ObjectiveKind::kDOptimal};

// The "objective" object (absent: least stick time).
void ReadObjective(JsonObject& top, DesignProblem* out) {
  if (std::optional<JsonObject> o = top.ReadObject("objective")) {
    ReadTyped(*o, ObjectiveTables(), /*required=*/false, kObjectiveKinds, &out->objective,
              "objective", out);
  }
}

Json RobustnessToJson(const optimize::Robustness& x, const SearchOptions& search) {
  return Json{STICKSLIP_MEMBERS(passed, rtol, tight_rtol, objective, objective_tight, relative_change)
              {"tolerance", search.robust_tolerance}, {"fd_step_change", x.step_change},
              {"fd_step_tolerance", search.robust_step_tolerance}, STICKSLIP_MEMBERS(candidates_tried)};
}

// A profile's score under problem `p` (stick times; ln det and standard
// errors for d_optimal; the budget's constraint values).
Json ScoreToJson(const DesignProblem& p, const Score& x) {
  Json j{STICKSLIP_MEMBERS(ok, objective, stick_time, stick_time_total, stick_episodes)};
  if (p.objective == ObjectiveKind::kDOptimal) {
    j["log_det_fisher"] = NumberOrNull(x.log_det);
    Json se = Json::object(), abs = Json::object();
    for (size_t i = 0; i < x.relative_std_errors.size() && i < p.fisher.parameters.size(); ++i) {
      double theta = 0.0;
      GetModelParameter(p.scenario.model, p.fisher.parameters[i], &theta);
      se[p.fisher.parameters[i]] = NumberOrNull(x.relative_std_errors[i]);
      abs[p.fisher.parameters[i]] = NumberOrNull(theta * x.relative_std_errors[i]);
    }
    j["relative_std_errors"] = std::move(se);
    j["std_errors"] = std::move(abs);
  }
  j["constraints"] = x.constraints;
  return j;
}

}  // namespace

DesignProblem ReadDesignProblem(JsonObject& top, const fs::path& job_dir) {
  DesignProblem problem;
  problem.scenario = ReadScenario(top, job_dir);
  problem.simulator = ReadSolverOptions(top);

  if (ReadObjectFields(top, "budget", BudgetTable(), &problem.budget)) {
    Validate(problem.budget, "budget.");
  }
  if (!problem.budget.HasAny()) {
    throw InputError(
        "no supply budget: give \"budget\" with at least one of \"v_peak\" [V], \"v_rms\" [V], \"p_mean\" [W]; without a limit on what the supply can give the answer is trivially full voltage all the time");
  }
  const double v_max = std::isfinite(problem.budget.v_peak)  ? problem.budget.v_peak
                       : std::isfinite(problem.budget.v_rms) ? 2.0 * problem.budget.v_rms
                                                             : 24.0;
  problem.family = ReadFamily(top, v_max);

  ReadObjective(top, &problem);
  // A D-optimal design samples each candidate's sensitivities at
  // sample_rate over the horizon: a table like a trace's, bounded the same.
  if (problem.objective == ObjectiveKind::kDOptimal &&
      !(problem.scenario.t_a * problem.fisher.sample_rate <= kMaxOutputRows)) {
    throw InputError("objective.sample_rate = " + FormatNumber(problem.fisher.sample_rate) +
                     ": more than " + FormatNumber(kMaxOutputRows) + " samples for t_a = " +
                     FormatNumber(problem.scenario.t_a) + " s");
  }
  return problem;
}

FieldTable<SearchOptions> SearchTable() {
  using S = SearchOptions;
  return {Integer("seed", &S::seed, 0, 9007199254740992L, "Halton shift seed"),
          Integer("global_samples", &S::global_samples, 1, 100000, "global stage points (under `mpirun`: spread over the processes, one point per work item)"),
          Integer("local_starts", &S::local_starts, 0, 1000,
                  "Ceres L-BFGS starts from the best global points; 0 = global stage only"),
          Integer("max_iterations", &S::max_iterations, 1, 100000,
                  "Ceres iterations per local start"),
          // Each evaluation is a row of history.csv and of result.json's history.
          Integer("max_evaluations", &S::max_evaluations, 1, static_cast<long>(kMaxOutputRows),
                  "no new local iteration beyond this many evaluations"),
          Number("fd_relative_step", &S::fd_relative_step, "", Gt(0).Le(0.1),
                 "gradient step, × (upper − lower)"),
          Integer("threads", &S::threads, 0, 1024, "0 = all cores; `--threads` overrides; results do not depend on it"),
          Number("robust_tight_factor", &S::robust_tight_factor, "", Gt(1),
                 "robustness re-check of the optimum at rtol / this"),
          Number("robust_tolerance", &S::robust_tolerance, "", Gt(0),
                 "robustness: largest relative change of the objective at the tight rtol"),
          Integer("robust_candidates", &S::robust_candidates, 1, 1000,
                  "robustness: candidates tried"),
          Number("robust_step_tolerance", &S::robust_step_tolerance, "", Gt(0),
                 "robustness, d_optimal: largest change of ln det per parameter at a 10× smaller step"),
          Number("penalty_scale", &S::penalty_scale, "", Ge(0),
                 "objective added to infeasible points; 0 = automatic")};
}

FieldTable<optimize::SupplyBudget> BudgetTable() {
  using B = optimize::SupplyBudget;
  return {FiniteNumber("v_peak", &B::v_peak, "V", Gt(0), "peak \\|v\\| over [0, t_a]; at least one of the budget keys is required"),
          FiniteNumber("v_rms", &B::v_rms, "V", Gt(0), "RMS voltage over [0, t_a]"),
          FiniteNumber("p_mean", &B::p_mean, "W", Gt(0), "mean input power ∫ v c dt / t_a")};
}

SearchOptions ReadSearchOptions(JsonObject& top) {
  SearchOptions search;
  if (ReadObjectFields(top, "search", SearchTable(), &search)) Validate(search, "search.");
  return search;
}

Json FamilyToJson(const ProfileFamily& f) {
  return TypedToJson(FamilyTables(0.0), optimize::FamilyKindName(f.kind), f);
}

Json FamilySchema() { return TypedSchema(FamilyTables(0.0), "the profile family searched"); }

Json ObjectiveToJson(const DesignProblem& p) {
  return TypedToJson(ObjectiveTables(), optimize::ObjectiveKindName(p.objective), p);
}

Json ObjectiveSchema() {
  Json s = TypedSchema(ObjectiveTables(), "what the design optimises");
  s["oneOf"][0].erase("required");  // least stick time: "type" may be left out
  return s;
}

void WriteDesignResult(const DesignProblem& problem, const SearchOptions& search,
                       const DesignResult& r, Json* out) {
  Json& j = *out;
  if (r.ok) {
    j["profile"] = VoltageToJson(r.profile);
    Json params = Json::object();
    for (size_t i = 0; i < r.names.size(); ++i) params[r.names[i]] = r.best_parameters[i];
    j["best_parameters"] = std::move(params);
    j["objective"] = ObjectiveToJson(problem);
    j["objective"]["value"] = NumberOrNull(r.best.objective);
    j["objective"]["baseline"] = NumberOrNull(r.baseline.objective);
    if (problem.objective == ObjectiveKind::kStickTime && r.baseline.stick_time > 0.0) {
      j["objective"]["reduction"] = 1.0 - r.best.stick_time / r.baseline.stick_time;
    }
    j["best"] = ScoreToJson(problem, r.best);
    j["constraints"] = j["best"]["constraints"];
    j["constraints"]["limits"] = FieldsToJson(BudgetTable(), problem.budget);
    j["baseline"] = ScoreToJson(problem, r.baseline);
    j["baseline"]["profile"] = VoltageToJson(problem.scenario.voltage);
    j["robustness"] = RobustnessToJson(r.robustness, search);
  }
  j["evaluations"] = r.evaluations;
  j["simulations"] = r.simulations;
  j["wall_seconds"] = r.wall_seconds;
  j["threads"] = r.threads;
  j["local_runs"] = r.local_runs;
  j["history"] = r.history;
}

}  // namespace stickslip::cli
