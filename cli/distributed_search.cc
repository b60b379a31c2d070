#include "distributed_search.h"

#include <cmath>
#include <limits>

namespace stickslip::cli {

namespace {

// A double as JSON, exactly (see the header).
Json Exact(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0.0 ? "inf" : "-inf";
  return x;
}

double ExactDouble(const Json& j) {
  if (!j.is_string()) return j.get<double>();
  const std::string& s = j.get_ref<const std::string&>();
  if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  if (s == "inf") return std::numeric_limits<double>::infinity();
  if (s == "-inf") return -std::numeric_limits<double>::infinity();
  throw std::runtime_error("not a number: \"" + s + "\"");
}

Json ExactVector(const std::vector<double>& v) {
  Json a = Json::array();
  for (double x : v) a.push_back(Exact(x));
  return a;
}

std::vector<double> ExactVectorFrom(const Json& j) {
  std::vector<double> v;
  for (const Json& x : j) v.push_back(ExactDouble(x));
  return v;
}

Json StageToJson(const identify::StageReport& s) {
  return Json{{"horizon", Exact(s.horizon)},         {"iterations", s.iterations},
              {"simulations", s.simulations},         {"cost", Exact(s.cost)},
              {"wall_seconds", Exact(s.wall_seconds)}};
}

identify::StageReport StageFromJson(const Json& j) {
  identify::StageReport s;
  s.horizon = ExactDouble(j.at("horizon"));
  s.iterations = j.at("iterations").get<int>();
  s.simulations = j.at("simulations").get<long>();
  s.cost = ExactDouble(j.at("cost"));
  s.wall_seconds = ExactDouble(j.at("wall_seconds"));
  return s;
}

Json ScoreToPayload(const optimize::Score& s) {
  const optimize::ConstraintValues& c = s.constraints;
  return Json{{"ok", s.ok},
              {"message", s.message},
              {"objective", Exact(s.objective)},
              {"stick_time", Exact(s.stick_time)},
              {"stick_time_total", Exact(s.stick_time_total)},
              {"stick_episodes", s.stick_episodes},
              {"log_det", Exact(s.log_det)},
              {"relative_std_errors", ExactVector(s.relative_std_errors)},
              {"constraints", Json{{"peak", Exact(c.peak)},
                                   {"rms", Exact(c.rms)},
                                   {"power", Exact(c.power)},
                                   {"feasible", c.feasible},
                                   {"violation", Exact(c.violation)}}}};
}

optimize::Score ScoreFromPayload(const Json& j) {
  optimize::Score s;
  s.ok = j.at("ok").get<bool>();
  s.message = j.at("message").get<std::string>();
  s.objective = ExactDouble(j.at("objective"));
  s.stick_time = ExactDouble(j.at("stick_time"));
  s.stick_time_total = ExactDouble(j.at("stick_time_total"));
  s.stick_episodes = j.at("stick_episodes").get<int>();
  s.log_det = ExactDouble(j.at("log_det"));
  s.relative_std_errors = ExactVectorFrom(j.at("relative_std_errors"));
  const Json& c = j.at("constraints");
  s.constraints.peak = ExactDouble(c.at("peak"));
  s.constraints.rms = ExactDouble(c.at("rms"));
  s.constraints.power = ExactDouble(c.at("power"));
  s.constraints.feasible = c.at("feasible").get<bool>();
  s.constraints.violation = ExactDouble(c.at("violation"));
  return s;
}

}  // namespace

Json StartOutcomeToJson(const identify::StartOutcome& o) {
  const identify::StartReport& r = o.report;
  Json stages = Json::array();
  for (const identify::StageReport& s : r.stages) stages.push_back(StageToJson(s));
  return Json{{"index", r.index},
              {"from_initial_guess", r.from_initial_guess},
              {"initial", ExactVector(r.initial)},
              {"ok", r.ok},
              {"message", r.message},
              {"estimate", ExactVector(r.estimate)},
              {"cost", Exact(r.cost)},
              {"iterations", r.iterations},
              {"simulations", r.simulations},
              {"wall_seconds", Exact(r.wall_seconds)},
              {"stages", stages},
              {"unpredictable", r.unpredictable},
              {"screened_out", r.screened_out},
              {"check", Json{{"requested", static_cast<int>(r.check.requested)},
                             {"checked", r.check.checked},
                             {"lyapunov_exponent", Exact(r.check.lyapunov_exponent)},
                             {"growth", Exact(r.check.growth)},
                             {"record_length", Exact(r.check.record_length)},
                             {"at", r.check.at},
                             {"horizon", Exact(r.check.horizon)},
                             {"reason", r.check.reason}}},
              {"z", ExactVector(o.z)}};
}

identify::StartOutcome StartOutcomeFromJson(const Json& j) {
  identify::StartOutcome o;
  identify::StartReport& r = o.report;
  r.index = j.at("index").get<int>();
  r.from_initial_guess = j.at("from_initial_guess").get<bool>();
  r.initial = ExactVectorFrom(j.at("initial"));
  r.ok = j.at("ok").get<bool>();
  r.message = j.at("message").get<std::string>();
  r.estimate = ExactVectorFrom(j.at("estimate"));
  r.cost = ExactDouble(j.at("cost"));
  r.iterations = j.at("iterations").get<int>();
  r.simulations = j.at("simulations").get<long>();
  r.wall_seconds = ExactDouble(j.at("wall_seconds"));
  for (const Json& s : j.at("stages")) r.stages.push_back(StageFromJson(s));
  r.unpredictable = j.at("unpredictable").get<bool>();
  r.screened_out = j.at("screened_out").get<bool>();
  const Json& c = j.at("check");
  r.check.requested = static_cast<identify::FitMethod>(c.at("requested").get<int>());
  r.check.checked = c.at("checked").get<bool>();
  r.check.lyapunov_exponent = ExactDouble(c.at("lyapunov_exponent"));
  r.check.growth = ExactDouble(c.at("growth"));
  r.check.record_length = ExactDouble(c.at("record_length"));
  r.check.at = c.at("at").get<std::string>();
  r.check.horizon = ExactDouble(c.at("horizon"));
  r.check.reason = c.at("reason").get<std::string>();
  o.z = ExactVectorFrom(j.at("z"));
  return o;
}

Json PointEvaluationToJson(const optimize::PointEvaluation& e) {
  return Json{{"x", ExactVector(e.x)},
              {"params", ExactVector(e.params)},
              {"score", ScoreToPayload(e.score)},
              {"feasible", e.feasible},
              {"value", Exact(e.value)},
              {"simulations", e.simulations}};
}

optimize::PointEvaluation PointEvaluationFromJson(const Json& j) {
  optimize::PointEvaluation e;
  e.x = ExactVectorFrom(j.at("x"));
  e.params = ExactVectorFrom(j.at("params"));
  e.score = ScoreFromPayload(j.at("score"));
  e.feasible = j.at("feasible").get<bool>();
  e.value = ExactDouble(j.at("value"));
  e.simulations = j.at("simulations").get<long>();
  return e;
}

namespace {

// One RunWorkItems stage of n items whose payloads rank 0 turns back into
// T (by `decode`) at (*out)[index]. True on rank 0 when all came back;
// false on a worker, or if rank 0 could not keep one.
template <typename T>
bool RunStage(Processes& processes, const SearchStage& stage, const char* noun, long n,
              bool in_parallel, std::function<Json(long, HybridSimulator&)> compute,
              T (*decode)(const Json&), std::vector<T>* out) {
  WorkItems work;
  work.noun = noun;
  work.items = n;
  work.threads = stage.threads;
  work.items_in_parallel = in_parallel;
  work.label = stage.label;
  work.stats = stage.stats;
  work.compute = std::move(compute);
  for (long i = 0; i < n; ++i) work.todo.push_back(i);
  work.on_result = [&](long index, const Json& payload) {
    (*out)[static_cast<size_t>(index)] = decode(payload);
    return true;
  };
  const bool done = RunWorkItems(processes, work);
  return processes.root() && done;
}

}  // namespace

SearchStage StageOfRun(const std::string& job_file, const RunContext& ctx, int threads) {
  SearchStage stage;
  stage.label = job_file;
  stage.threads = threads;
  if (!ctx.quiet) stage.stats = ctx.err;
  return stage;
}

identify::StartRunner DistributedStarts(Processes& processes, const SearchStage& stage) {
  return [&processes, stage](int n, const identify::StartFitter& fit_one,
                             std::vector<identify::StartOutcome>* outcomes) {
    // One start at a time per process: the starts share the fit's problem,
    // whose Jacobian runs on the process's threads.
    return RunStage<identify::StartOutcome>(
        processes, stage, "starts", n, /*in_parallel=*/false,
        [&fit_one](long index, HybridSimulator&) {
          return StartOutcomeToJson(fit_one(static_cast<int>(index)));
        },
        StartOutcomeFromJson, outcomes);
  };
}

optimize::PointRunner DistributedPoints(Processes& processes, const SearchStage& stage) {
  return [&processes, stage](long n, const optimize::PointEvaluator& evaluate,
                             std::vector<optimize::PointEvaluation>* out) {
    return RunStage<optimize::PointEvaluation>(
        processes, stage, "global points", n, /*in_parallel=*/true,
        [&evaluate](long index, HybridSimulator& simulator) {
          return PointEvaluationToJson(evaluate(index, simulator));
        },
        PointEvaluationFromJson, out);
  };
}

}  // namespace stickslip::cli
