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

template <class F>
void Fields(identify::StageReport& x, F& f) {
  Each(f STICKSLIP_EACH(horizon, iterations, simulations, cost, wall_seconds));
}

template <class F>
void Fields(identify::MethodChoice& x, F& f) {
  Each(f STICKSLIP_EACH(requested, checked, lyapunov_exponent, growth, record_length, at, horizon,
                        reason));
}

template <class F>
void Fields(identify::StartOutcome& o, F& f) {
  identify::StartReport& x = o.report;
  Each(f STICKSLIP_EACH(index, from_initial_guess, initial, ok, message, estimate, cost, iterations,
                        simulations, wall_seconds, stages, unpredictable, screened_out, check),
       "z", o.z);
}

template <class F>
void Fields(optimize::ConstraintValues& x, F& f) {
  Each(f STICKSLIP_EACH(peak, rms, power, feasible, violation));
}

template <class F>
void Fields(optimize::Score& x, F& f) {
  Each(f STICKSLIP_EACH(ok, message, objective, stick_time, stick_time_total, stick_episodes,
                        log_det, relative_std_errors, constraints));
}

template <class F>
void Fields(optimize::PointEvaluation& x, F& f) {
  Each(f STICKSLIP_EACH(x, params, score, feasible, value, simulations));
}

template <class T>
constexpr bool kPlain = std::is_arithmetic_v<T> || std::is_same_v<T, std::string>;

template <class T>
Json Encode(T x);
template <class T>
T Decode(const Json& j);

struct Writer {
  Json j = Json::object();
  void operator()(const char* key, double& x) { j[key] = Exact(x); }
  template <class T>
  void operator()(const char* key, std::vector<T>& v) {
    Json a = Json::array();
    for (T& x : v) {
      if constexpr (std::is_same_v<T, double>) a.push_back(Exact(x));
      else a.push_back(Encode(x));
    }
    j[key] = std::move(a);
  }
  template <class T>
  void operator()(const char* key, T& x) {
    if constexpr (std::is_enum_v<T>) j[key] = static_cast<int>(x);
    else if constexpr (kPlain<T>) j[key] = x;
    else j[key] = Encode(x);
  }
};

struct Reader {
  const Json& j;
  void operator()(const char* key, double& x) { x = ExactDouble(j.at(key)); }
  template <class T>
  void operator()(const char* key, std::vector<T>& v) {
    v.clear();
    for (const Json& x : j.at(key)) {
      if constexpr (std::is_same_v<T, double>) v.push_back(ExactDouble(x));
      else v.push_back(Decode<T>(x));
    }
  }
  template <class T>
  void operator()(const char* key, T& x) {
    if constexpr (std::is_enum_v<T>) x = static_cast<T>(j.at(key).get<int>());
    else if constexpr (kPlain<T>) x = j.at(key).get<T>();
    else x = Decode<T>(j.at(key));
  }
};

template <class T>
Json Encode(T x) {
  Writer w;
  Fields(x, w);
  return std::move(w.j);
}

template <class T>
T Decode(const Json& j) {
  T x;
  Reader r{j};
  Fields(x, r);
  return x;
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

// What every runner needs besides its items.
struct SearchStage {
  Processes* processes;
  std::string label;    // the job file, for messages
  int threads;          // each process's threads (0 = all processors)
  std::ostream* stats;  // WorkItems::stats (rank 0), or nullptr
};

SearchStage StageOf(const RunContext& ctx, const std::string& label, int threads) {
  return {ctx.processes, label, threads, ctx.quiet ? nullptr : ctx.err};
}

// One RunWorkItems stage of n items whose payloads rank 0 decodes into
// (*out)[index]. True on rank 0 when all came back;
// false on a worker, or if rank 0 could not keep one.
template <typename T>
bool RunStage(const SearchStage& stage, const char* noun, long n, bool in_parallel,
              std::function<Json(long, HybridSimulator&)> compute, std::vector<T>* out) {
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
    (*out)[static_cast<size_t>(index)] = Decode<T>(payload);
    return true;
  };
  const bool done = RunWorkItems(*stage.processes, work);
  return stage.processes->root() && done;
}

}  // namespace

identify::StartRunner DistributedStarts(const RunContext& ctx, const std::string& label,
                                        int threads) {
  return [stage = StageOf(ctx, label, threads)](int n, const identify::StartFitter& fit_one,
                                                std::vector<identify::StartOutcome>* outcomes) {
    // One start at a time per process: the starts share the fit's problem,
    // whose Jacobian runs on the process's threads.
    return RunStage<identify::StartOutcome>(
        stage, "starts", n, /*in_parallel=*/false,
        [&fit_one](long index, HybridSimulator&) {
          return Encode(fit_one(static_cast<int>(index)));
        },
        outcomes);
  };
}

optimize::PointRunner DistributedPoints(const RunContext& ctx, const std::string& label,
                                        int threads) {
  return [stage = StageOf(ctx, label, threads)](long n, const optimize::PointEvaluator& evaluate,
                                                std::vector<optimize::PointEvaluation>* out) {
    return RunStage<optimize::PointEvaluation>(
        stage, "global points", n, /*in_parallel=*/true,
        [&evaluate](long index, HybridSimulator& simulator) {
          return Encode(evaluate(index, simulator));
        },
        out);
  };
}

}  // namespace stickslip::cli
