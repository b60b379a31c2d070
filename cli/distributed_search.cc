#include "distributed_search.h"

#include <cmath>
#include <limits>
#include <type_traits>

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

// Every field a payload carries, once for both directions: f(key, member)
// for each (key, member) pair. STICKSLIP_EACH(a, b) is `, "a", x.a, "b", x.b`
// of the value named `x`.
template <class F, class T, class... Rest>
void Each(F& f, const char* key, T& member, Rest&... rest) {
  f(key, member);
  if constexpr (sizeof...(rest) > 0) Each(f, rest...);
}
#define STICKSLIP_EACH_(m) , #m, x.m
#define STICKSLIP_EACH(...) NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(STICKSLIP_EACH_, __VA_ARGS__))

// Fields(x, f) of a payload type whose keys are the members named.
#define STICKSLIP_FIELDS(Type, ...)      \
  template <class F>                     \
  void Fields(Type& x, F& f) {           \
    Each(f STICKSLIP_EACH(__VA_ARGS__)); \
  }
STICKSLIP_FIELDS(identify::StageReport, horizon, iterations, simulations, cost, wall_seconds)
STICKSLIP_FIELDS(identify::MethodChoice, requested, checked, lyapunov_exponent, growth,
                 record_length, at, horizon, reason)
STICKSLIP_FIELDS(optimize::ConstraintValues, peak, rms, power, feasible, violation)
STICKSLIP_FIELDS(optimize::Score, ok, message, objective, stick_time, stick_time_total,
                 stick_episodes, log_det, relative_std_errors, constraints)
STICKSLIP_FIELDS(optimize::PointEvaluation, x, params, score, feasible, value, simulations)

// A start's report, flat, and its "z".
template <class F>
void Fields(identify::StartOutcome& o, F& f) {
  identify::StartReport& x = o.report;
  Each(f STICKSLIP_EACH(index, from_initial_guess, initial, ok, message, estimate, cost, iterations,
                        simulations, wall_seconds, stages, unpredictable, screened_out, check),
       "z", o.z);
}

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

template <class T>
Json Encode(T x) {
  if constexpr (std::is_same_v<T, double>) {
    return Exact(x);
  } else if constexpr (std::is_enum_v<T>) {
    return static_cast<int>(x);
  } else if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
    return x;
  } else if constexpr (IsVector<T>::value) {
    Json a = Json::array();
    for (const auto& e : x) a.push_back(Encode(e));
    return a;
  } else {
    Json j = Json::object();
    auto write = [&j](const char* key, auto& member) { j[key] = Encode(member); };
    Fields(x, write);
    return j;
  }
}

template <class T>
T Decode(const Json& j) {
  if constexpr (std::is_same_v<T, double>) {
    return ExactDouble(j);
  } else if constexpr (std::is_enum_v<T>) {
    return static_cast<T>(j.get<int>());
  } else if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
    return j.get<T>();
  } else if constexpr (IsVector<T>::value) {
    T v;
    for (const Json& e : j) v.push_back(Decode<typename T::value_type>(e));
    return v;
  } else {
    T x;
    auto read = [&j](const char* key, auto& member) {
      member = Decode<std::decay_t<decltype(member)>>(j.at(key));
    };
    Fields(x, read);
    return x;
  }
}

}  // namespace

Json StartOutcomeToJson(const identify::StartOutcome& o) { return Encode(o); }
identify::StartOutcome StartOutcomeFromJson(const Json& j) {
  return Decode<identify::StartOutcome>(j);
}
Json PointEvaluationToJson(const optimize::PointEvaluation& e) { return Encode(e); }
optimize::PointEvaluation PointEvaluationFromJson(const Json& j) {
  return Decode<optimize::PointEvaluation>(j);
}

namespace {

// A stage of the job file `label` run with `ctx`, `threads` per process.
WorkItems StageOf(const RunContext& ctx, const std::string& label, int threads,
                  const char* noun, bool in_parallel) {
  WorkItems work;
  work.noun = noun;
  work.threads = threads;
  work.items_in_parallel = in_parallel;
  work.label = label;
  work.stats = ctx.quiet ? nullptr : ctx.err;
  return work;
}

// Runs `work` with n items whose payloads rank 0 decodes into
// (*out)[index]. True on rank 0 when all came back;
// false on a worker, or if rank 0 could not keep one.
template <typename T>
bool RunStage(Processes& processes, WorkItems work, long n,
              std::function<Json(long, HybridSimulator&)> compute, std::vector<T>* out) {
  work.items = n;
  work.compute = std::move(compute);
  for (long i = 0; i < n; ++i) work.todo.push_back(i);
  work.on_result = [&](long index, const Json& payload) {
    (*out)[static_cast<size_t>(index)] = Decode<T>(payload);
    return true;
  };
  return RunWorkItems(processes, work) && processes.root();
}

}  // namespace

identify::StartRunner DistributedStarts(const RunContext& ctx, const std::string& label,
                                        int threads) {
  // One start at a time per process: the starts share the fit's problem,
  // whose Jacobian runs on the process's threads.
  return [work = StageOf(ctx, label, threads, "starts", /*in_parallel=*/false),
          processes = ctx.processes](int n, const identify::StartFitter& fit_one,
                                     std::vector<identify::StartOutcome>* outcomes) {
    return RunStage<identify::StartOutcome>(
        *processes, work, n,
        [&fit_one](long index, HybridSimulator&) {
          return Encode(fit_one(static_cast<int>(index)));
        },
        outcomes);
  };
}

optimize::PointRunner DistributedPoints(const RunContext& ctx, const std::string& label,
                                        int threads) {
  return [work = StageOf(ctx, label, threads, "global points", /*in_parallel=*/true),
          processes = ctx.processes](long n, const optimize::PointEvaluator& evaluate,
                                     std::vector<optimize::PointEvaluation>* out) {
    return RunStage<optimize::PointEvaluation>(
        *processes, work, n,
        [&evaluate](long index, HybridSimulator& simulator) {
          return Encode(evaluate(index, simulator));
        },
        out);
  };
}

}  // namespace stickslip::cli
