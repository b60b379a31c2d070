#include "stickslip/optimize/design.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>

#include "format.h"

namespace stickslip::optimize {


namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();


// Stick time inside [t_skip, t_a].
double WindowedStickTime(const SimulationResult& r, double t_skip, double t_a) {
  double total = 0.0;
  for (const StickEpisode& e : r.stick_episodes) {
    total += std::max(0.0, std::min(e.end, t_a) - std::max(e.start, t_skip));
  }
  return total;
}

// Scores one profile with a given simulator and options.
Score ScoreWith(HybridSimulator& sim, const DesignProblem& problem,
                const SimulatorOptions& base, const VoltageProfile& v,
                long* simulations) {
  Score s;
  Scenario sc = problem.scenario;
  sc.voltage = v;
  const VoltageMeasures m = MeasureVoltage(v, sc.t_a);
  s.constraints.peak = m.peak;
  s.constraints.rms = m.rms;
  RecordOptions record = RecordOptions::None();
  record.energy = std::isfinite(problem.budget.p_mean);
  const SimulationResult r = sim.Run(sc, base, record);
  ++*simulations;
  if (!r.ok) {
    s.message = "simulation failed at t = " + FormatNumber(r.t_end) + " s: " + r.message;
    CheckBudget(problem.budget, &s.constraints);
    return s;
  }
  s.stick_time_total = r.stick_time;
  s.stick_time = WindowedStickTime(r, problem.t_skip, sc.t_a);
  s.stick_episodes = static_cast<int>(r.stick_episodes.size());
  if (record.energy) s.constraints.power = r.energy.input / sc.t_a;
  CheckBudget(problem.budget, &s.constraints);
  if (problem.objective == ObjectiveKind::kStickTime) {
    s.objective = s.stick_time;
  } else {
    const FisherResult f = FisherInformation(sim, sc, base, problem.fisher);
    *simulations += f.simulations;
    if (!f.ok) {
      s.message = f.message;
      return s;
    }
    s.log_det = f.log_det;
    s.relative_std_errors = f.relative_std_errors;
    s.objective = -f.log_det;
  }
  s.ok = std::isfinite(s.objective);
  s.message = s.ok ? "ok" : "Fisher information is singular";
  return s;
}

// One evaluated search point.
struct Evaluation {
  std::vector<double> x;       // free coordinates, as searched
  std::vector<double> params;  // all parameters, after budget projection
  Score score;
  bool feasible{false};
  double value{0.0};           // penalised objective, what the search sees
  long simulations{0};
};

class Designer {
 public:
  Designer(const DesignProblem& problem, const SearchOptions& search)
      : problem_(problem), search_(search) {
    const size_t n = problem.family.size();
    full_.assign(n, 0.0);
    voltage_ = problem.family.VoltageParameters();
    for (size_t i = 0; i < n; ++i) {
      if (problem.family.lower[i] < problem.family.upper[i]) {
        free_.push_back(i);
        full_[i] = 0.5 * (problem.family.lower[i] + problem.family.upper[i]);
      } else {
        full_[i] = problem.family.lower[i];
      }
    }
    penalty_ = search.penalty_scale > 0.0
                   ? search.penalty_scale
                   : (problem.objective == ObjectiveKind::kStickTime ? problem.scenario.t_a
                                                                     : 10.0);
    threads_ = search.threads > 0 ? search.threads : omp_get_num_procs();
    for (int t = 0; t < threads_; ++t) sims_.push_back(std::make_unique<HybridSimulator>());
    options_ = problem.simulator;
  }

  int threads() const { return threads_; }
  const std::vector<size_t>& free() const { return free_; }
  const std::vector<Evaluation>& evaluations() const { return evals_; }
  const std::vector<HistoryEntry>& history() const { return history_; }
  long simulations() const { return simulations_; }
  double penalty() const { return penalty_; }
  HybridSimulator& simulator(int i) { return *sims_[static_cast<size_t>(i)]; }

  double Lower(size_t k) const { return problem_.family.lower[free_[k]]; }
  double Upper(size_t k) const { return problem_.family.upper[free_[k]]; }

  // Evaluates the points not seen before, in parallel; returns the index in
  // evaluations() of every point, in order.
  std::vector<size_t> Batch(const std::vector<std::vector<double>>& xs,
                            const std::string& stage) {
    std::vector<size_t> index(xs.size());
    std::vector<std::vector<double>> todo;
    std::vector<size_t> slot(xs.size());
    std::map<std::vector<double>, size_t> pending;
    for (size_t i = 0; i < xs.size(); ++i) {
      auto it = memo_.find(xs[i]);
      if (it != memo_.end()) {
        index[i] = it->second;
        slot[i] = static_cast<size_t>(-1);
        continue;
      }
      auto p = pending.find(xs[i]);
      if (p != pending.end()) {
        slot[i] = p->second;
      } else {
        slot[i] = todo.size();
        pending.emplace(xs[i], todo.size());
        todo.push_back(xs[i]);
      }
    }
    std::vector<Evaluation> done(todo.size());
    const long n = static_cast<long>(todo.size());
    std::vector<std::string> failures(todo.size());
#pragma omp parallel for num_threads(threads_) schedule(dynamic, 1)
    for (long k = 0; k < n; ++k) {
      try {
        done[k] = Evaluate(*sims_[static_cast<size_t>(omp_get_thread_num())], todo[k]);
      } catch (const std::exception& e) {
        failures[k] = e.what();
      }
    }
    for (const std::string& f : failures)
      if (!f.empty()) throw std::runtime_error(f);
    std::vector<size_t> base(todo.size());
    for (size_t k = 0; k < todo.size(); ++k) {
      base[k] = evals_.size();
      memo_.emplace(todo[k], evals_.size());
      simulations_ += done[k].simulations;
      if (done[k].feasible) best_ = std::min(best_, done[k].value);
      HistoryEntry h;
      h.evaluation = static_cast<long>(evals_.size()) + 1;
      h.stage = stage;
      h.objective = done[k].value;
      h.best = best_;
      history_.push_back(h);
      evals_.push_back(std::move(done[k]));
    }
    for (size_t i = 0; i < xs.size(); ++i)
      if (slot[i] != static_cast<size_t>(-1)) index[i] = base[slot[i]];
    return index;
  }

  // Scores the parameters at the given options (no projection), for
  // `problem` (the design's, or a variant of it).
  Score Rescore(HybridSimulator& sim, const DesignProblem& problem,
                const std::vector<double>& params, const SimulatorOptions& options,
                long* sims) const {
    return ScoreWith(sim, problem, options, problem_.family.ToProfile(params), sims);
  }

 private:
  Evaluation Evaluate(HybridSimulator& sim, const std::vector<double>& x) const {
    Evaluation e;
    e.x = x;
    std::vector<double> p = full_;
    for (size_t k = 0; k < free_.size(); ++k) p[free_[k]] = x[k];
    // Exact projection onto the peak and RMS limits (homogeneous of degree 1).
    const VoltageMeasures m = MeasureVoltage(problem_.family.ToProfile(p), problem_.scenario.t_a);
    double s = 1.0;
    if (m.peak > 0.0 && std::isfinite(problem_.budget.v_peak))
      s = std::min(s, problem_.budget.v_peak / m.peak);
    if (m.rms > 0.0 && std::isfinite(problem_.budget.v_rms))
      s = std::min(s, problem_.budget.v_rms / m.rms);
    auto scaled = [&](double factor) {
      std::vector<double> q = p;
      for (size_t i = 0; i < q.size(); ++i)
        if (voltage_[i]) q[i] *= factor;
      return q;
    };
    e.params = scaled(s);
    e.score = ScoreWith(sim, problem_, options_, problem_.family.ToProfile(e.params),
                        &e.simulations);
    // Mean power: scale towards the limit, P ~ s^k (k = 2, then the secant).
    if (e.score.ok && std::isfinite(problem_.budget.p_mean) &&
        e.score.constraints.power > problem_.budget.p_mean) {
      double k = 2.0;
      double s_prev = s, p_prev = e.score.constraints.power;
      for (int step = 0; step < 2 && e.score.constraints.power > problem_.budget.p_mean;
           ++step) {
        const double target = problem_.budget.p_mean * (1.0 - 1e-6);
        const double s_next = s_prev * std::pow(target / p_prev, 1.0 / k);
        std::vector<double> q = scaled(s_next);
        Score next = ScoreWith(sim, problem_, options_, problem_.family.ToProfile(q),
                               &e.simulations);
        if (!next.ok || !(next.constraints.power > 0.0)) break;
        if (next.constraints.power != p_prev && s_next != s_prev) {
          const double k_secant = std::log(next.constraints.power / p_prev) /
                                  std::log(s_next / s_prev);
          if (std::isfinite(k_secant) && k_secant > 0.2) k = k_secant;
        }
        s_prev = s_next;
        p_prev = next.constraints.power;
        e.params = q;
        e.score = next;
      }
    }
    // A scaled voltage parameter outside its bounds is infeasible.
    double box = 0.0;
    for (size_t i = 0; i < e.params.size(); ++i) {
      const double lo = problem_.family.lower[i], hi = problem_.family.upper[i];
      const double width = std::max(hi - lo, 1e-12);
      if (e.params[i] < lo - 1e-12 * width) box = std::max(box, (lo - e.params[i]) / width);
      if (e.params[i] > hi + 1e-12 * width) box = std::max(box, (e.params[i] - hi) / width);
    }
    if (!e.score.ok) {
      e.feasible = false;
      e.value = 100.0 * penalty_;
      return e;
    }
    e.feasible = e.score.constraints.feasible && box == 0.0;
    const double violation = std::max({e.score.constraints.violation, box, 0.0});
    e.value = e.score.objective + (e.feasible ? 0.0 : penalty_ * (1.0 + 10.0 * violation));
    return e;
  }

  const DesignProblem& problem_;
  const SearchOptions& search_;
  std::vector<size_t> free_;
  std::vector<double> full_;
  std::vector<bool> voltage_;
  double penalty_{1.0};
  int threads_{1};
  std::vector<std::unique_ptr<HybridSimulator>> sims_;
  SimulatorOptions options_;
  std::vector<Evaluation> evals_;
  std::map<std::vector<double>, size_t> memo_;
  std::vector<HistoryEntry> history_;
  long simulations_{0};
  double best_{kInf};
};

// Halton radical inverse of i in base b.
double RadicalInverse(unsigned long i, unsigned b) {
  double f = 1.0, r = 0.0;
  while (i > 0) {
    f /= b;
    r += f * static_cast<double>(i % b);
    i /= b;
  }
  return r;
}

constexpr unsigned kPrimes[] = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29, 31, 37, 41,
                                43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97, 101,
                                103, 107, 109, 113, 127, 131, 137, 139, 149, 151, 157,
                                163, 167, 173, 179, 181, 191, 193, 197, 199, 211, 223,
                                227, 229, 233, 239, 241, 251, 257, 263, 269, 271, 277,
                                281, 283, 293, 307, 311, 313, 317, 331, 337, 347, 349,
                                353, 359, 367, 373, 379, 383, 389, 397, 401, 409, 419,
                                421, 431, 433, 439, 443, 449, 457, 461, 463, 467, 479,
                                487, 491, 499, 503, 509, 521, 523, 541, 547, 557, 563,
                                569, 571, 577, 587, 593, 599, 601, 607, 613, 617, 619,
                                631, 641, 643, 647, 653, 659, 661, 673, 677, 683, 691,
                                701, 709, 719, 727, 733, 739, 743, 751, 757, 761, 769,
                                773, 787, 797, 809, 811, 821, 823, 827, 829, 839, 853,
                                857, 859, 863, 877, 881, 883, 887, 907, 911, 919, 929,
                                937, 941, 947, 953, 967, 971, 977, 983, 991, 997};

// Local refinement objective in y, x = lo + (hi - lo) (1 + sin y) / 2.
class LocalObjective : public ceres::FirstOrderFunction {
 public:
  LocalObjective(Designer* d, double fd_step, std::string stage)
      : d_(d), fd_step_(fd_step), stage_(std::move(stage)) {}

  int NumParameters() const override { return static_cast<int>(d_->free().size()); }

  std::vector<double> ToX(const double* y) const {
    std::vector<double> x(d_->free().size());
    for (size_t k = 0; k < x.size(); ++k) {
      const double lo = d_->Lower(k), hi = d_->Upper(k);
      x[k] = std::clamp(lo + (hi - lo) * 0.5 * (1.0 + std::sin(y[k])), lo, hi);
    }
    return x;
  }

  bool Evaluate(const double* y, double* cost, double* gradient) const override {
    const std::vector<double> x = ToX(y);
    const size_t n = x.size();
    if (gradient == nullptr) {
      *cost = d_->evaluations()[d_->Batch({x}, stage_)[0]].value;
      return std::isfinite(*cost);
    }
    std::vector<std::vector<double>> points = {x};
    std::vector<double> step_plus(n), step_minus(n);
    for (size_t k = 0; k < n; ++k) {
      const double lo = d_->Lower(k), hi = d_->Upper(k);
      const double h = fd_step_ * (hi - lo);
      std::vector<double> plus = x, minus = x;
      plus[k] = std::min(hi, x[k] + h);
      minus[k] = std::max(lo, x[k] - h);
      step_plus[k] = plus[k];
      step_minus[k] = minus[k];
      points.push_back(plus);
      points.push_back(minus);
    }
    const std::vector<size_t> idx = d_->Batch(points, stage_);
    const auto& ev = d_->evaluations();
    *cost = ev[idx[0]].value;
    for (size_t k = 0; k < n; ++k) {
      const double lo = d_->Lower(k), hi = d_->Upper(k);
      const double fp = ev[idx[1 + 2 * k]].value, fm = ev[idx[2 + 2 * k]].value;
      const double span = step_plus[k] - step_minus[k];
      const double gx = span > 0.0 ? (fp - fm) / span : 0.0;
      gradient[k] = gx * (hi - lo) * 0.5 * std::cos(y[k]);
    }
    return std::isfinite(*cost);
  }

 private:
  Designer* d_;
  double fd_step_;
  std::string stage_;
};

class EvaluationCap : public ceres::IterationCallback {
 public:
  EvaluationCap(const Designer* d, long cap) : d_(d), cap_(cap) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return static_cast<long>(d_->evaluations().size()) >= cap_
               ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
               : ceres::SOLVER_CONTINUE;
  }

 private:
  const Designer* d_;
  long cap_;
};

double RelativeChange(const DesignProblem& problem, const Score& a, const Score& b) {
  if (problem.objective == ObjectiveKind::kStickTime) {
    // |dT| <= tol T + 1e-9 s  <=>  (|dT| - 1e-9) / T <= tol
    const double d = std::fabs(a.stick_time - b.stick_time);
    if (d <= 1e-9) return 0.0;
    return a.stick_time > 0.0 ? (d - 1e-9) / a.stick_time : kInf;
  }
  return std::fabs(a.log_det - b.log_det) /
         static_cast<double>(problem.fisher.parameters.size());
}

}  // namespace

const char* ObjectiveKindName(ObjectiveKind kind) {
  return kind == ObjectiveKind::kStickTime ? "stick_time" : "d_optimal";
}

bool ParseObjectiveKind(const std::string& name, ObjectiveKind* kind) {
  if (name == "stick_time") {
    *kind = ObjectiveKind::kStickTime;
    return true;
  }
  if (name == "d_optimal") {
    *kind = ObjectiveKind::kDOptimal;
    return true;
  }
  return false;
}

bool DesignProblem::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!budget.HasAny())
    return fail(
        "no budget: give at least one of v_peak, v_rms, p_mean. Without a limit on "
        "what the supply can give, the answer is trivially full voltage all the time");
  if (!scenario.IsValid(error) || !simulator.IsValid(error) || !family.IsValid(error) ||
      !budget.IsValid(error))
    return false;
  if (!(t_skip >= 0.0) || !(t_skip < scenario.t_a))
    return fail("t_skip = " + FormatNumber(t_skip) + ": must be in [0, t_a = " +
                FormatNumber(scenario.t_a) + ") [s]");
  if (objective == ObjectiveKind::kDOptimal) {
    if (!fisher.IsValid(error)) return false;
    for (const std::string& name : fisher.parameters) {
      double v = 0.0;
      GetModelParameter(scenario.model, name, &v);
      if (!(v > 0.0))
        return fail(name + " = " + FormatNumber(v) +
                    ": a D-optimal design needs it > 0 (log coordinates)");
    }
  }
  return true;
}

bool CheckBudgetReachable(const DesignProblem& problem, std::string* error) {
  const ProfileFamily& f = problem.family;
  const std::vector<bool> voltage = f.VoltageParameters();
  const std::vector<std::string> names = f.Names();
  std::vector<double> p(f.size());
  for (size_t i = 0; i < p.size(); ++i) {
    p[i] = voltage[i] ? std::clamp(0.0, f.lower[i], f.upper[i])
                      : 0.5 * (f.lower[i] + f.upper[i]);
  }
  const VoltageProfile v = f.ToProfile(p);
  const VoltageMeasures m = MeasureVoltage(v, problem.scenario.t_a);
  std::string smallest;
  for (size_t i = 0; i < p.size(); ++i)
    if (voltage[i] && p[i] != 0.0)
      smallest += (smallest.empty() ? "" : ", ") + names[i] + " = " + FormatNumber(p[i]);
  const std::string why = " (the smallest voltage the " +
                          std::string(FamilyKindName(f.kind)) +
                          " family's bounds allow" +
                          (smallest.empty() ? "" : ", " + smallest) + ")";
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (m.peak > problem.budget.v_peak * (1.0 + 1e-12))
    return fail("v_peak = " + FormatNumber(problem.budget.v_peak) +
                " V: no profile of the family can meet it; the lowest peak is " +
                FormatNumber(m.peak) + " V" + why);
  if (m.rms > problem.budget.v_rms * (1.0 + 1e-12))
    return fail("v_rms = " + FormatNumber(problem.budget.v_rms) +
                " V: no profile of the family can meet it; the lowest RMS is " +
                FormatNumber(m.rms) + " V" + why);
  if (std::isfinite(problem.budget.p_mean)) {
    Scenario sc = problem.scenario;
    sc.voltage = v;
    RecordOptions record = RecordOptions::None();
    record.energy = true;
    const SimulationResult r = Simulate(sc, problem.simulator, record);
    if (r.ok && r.energy.input / sc.t_a > problem.budget.p_mean * (1.0 + 1e-12))
      return fail("p_mean = " + FormatNumber(problem.budget.p_mean) +
                  " W: no profile of the family can meet it; the lowest mean power is " +
                  FormatNumber(r.energy.input / sc.t_a) + " W" + why);
  }
  return true;
}

bool SearchOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (global_samples < 1) return fail("global_samples = " + std::to_string(global_samples) + ": must be >= 1");
  if (local_starts < 0) return fail("local_starts = " + std::to_string(local_starts) + ": must be >= 0");
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + ": must be >= 1");
  if (max_evaluations < 1) return fail("max_evaluations = " + std::to_string(max_evaluations) + ": must be >= 1");
  if (!(fd_relative_step > 0.0 && fd_relative_step <= 0.1))
    return fail("fd_relative_step = " + FormatNumber(fd_relative_step) + ": must be in (0, 0.1]");
  if (threads < 0) return fail("threads = " + std::to_string(threads) + ": must be >= 0 (0 = all cores)");
  if (!(robust_tight_factor > 1.0))
    return fail("robust_tight_factor = " + FormatNumber(robust_tight_factor) + ": must be > 1");
  if (!(robust_step_tolerance > 0.0))
    return fail("robust_step_tolerance = " + FormatNumber(robust_step_tolerance) + ": must be > 0");
  if (!(robust_tolerance > 0.0))
    return fail("robust_tolerance = " + FormatNumber(robust_tolerance) + ": must be > 0");
  if (robust_candidates < 1)
    return fail("robust_candidates = " + std::to_string(robust_candidates) + ": must be >= 1");
  if (!(penalty_scale >= 0.0)) return fail("penalty_scale = " + FormatNumber(penalty_scale) + ": must be >= 0");
  return true;
}

Score ScoreProfile(const DesignProblem& problem, const VoltageProfile& v,
                   const SimulatorOptions& options) {
  HybridSimulator sim;
  long sims = 0;
  return ScoreWith(sim, problem, options, v, &sims);
}

std::string DesignResult::BriefReport() const {
  std::ostringstream os;
  os << message << "\n";
  if (!ok) return os.str();
  os << "best:";
  for (size_t i = 0; i < names.size(); ++i) os << " " << names[i] << " = " << FormatNumber(best_parameters[i]);
  os << "\nobjective " << FormatNumber(best.objective) << " (baseline " << FormatNumber(baseline.objective)
     << "), peak " << FormatNumber(best.constraints.peak) << " V, rms " << FormatNumber(best.constraints.rms)
     << " V\nrobustness: " << (robustness.passed ? "passed" : "FAILED") << ", relative change "
     << FormatNumber(robustness.relative_change) << " at rtol " << FormatNumber(robustness.tight_rtol)
     << "\n" << evaluations << " evaluations, " << simulations << " simulations, "
     << std::fixed << std::setprecision(2) << wall_seconds << " s on " << threads << " threads\n";
  return os.str();
}

DesignResult Optimize(const DesignProblem& problem, const SearchOptions& search) {
  const auto start = std::chrono::steady_clock::now();
  DesignResult out;
  std::string error;
  if (!problem.IsValid(&error) || !search.IsValid(&error)) {
    out.message = error;
    return out;
  }
  out.names = problem.family.Names();
  try {
    Designer d(problem, search);
    out.threads = d.threads();
    const std::vector<size_t>& free = d.free();
    const size_t n = free.size();

    // 1. Global stage.
    std::vector<std::vector<double>> points;
    std::vector<double> baseline_params;
    if (problem.family.ParametersOf(problem.scenario.voltage, &baseline_params)) {
      bool inside = true;
      std::vector<double> x;
      for (size_t i = 0; i < baseline_params.size(); ++i) {
        const double lo = problem.family.lower[i], hi = problem.family.upper[i];
        if (baseline_params[i] < lo || baseline_params[i] > hi) inside = false;
      }
      for (size_t k = 0; k < n; ++k) x.push_back(baseline_params[free[k]]);
      if (inside) points.push_back(x);
    }
    std::mt19937_64 engine(search.seed);
    std::vector<double> shift(n);
    for (size_t k = 0; k < n; ++k)
      shift[k] = static_cast<double>(engine() >> 11) * 0x1.0p-53;
    for (unsigned long i = 1; static_cast<int>(points.size()) < search.global_samples; ++i) {
      std::vector<double> x(n);
      for (size_t k = 0; k < n; ++k) {
        double u = RadicalInverse(i, kPrimes[k % (sizeof kPrimes / sizeof kPrimes[0])]) + shift[k];
        u -= std::floor(u);
        x[k] = d.Lower(k) + (d.Upper(k) - d.Lower(k)) * u;
      }
      points.push_back(x);
    }
    if (n == 0) points.resize(1);  // everything fixed: one evaluation
    d.Batch(points, "global");

    // 2. Local stage from the best distinct feasible global points.
    if (n > 0 && search.local_starts > 0) {
      std::vector<size_t> order(d.evaluations().size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return d.evaluations()[a].value < d.evaluations()[b].value;
      });
      std::vector<std::vector<double>> starts;
      for (size_t i : order) {
        if (static_cast<int>(starts.size()) >= search.local_starts) break;
        const Evaluation& e = d.evaluations()[i];
        if (!e.feasible) continue;
        bool distinct = true;
        for (const auto& s : starts) {
          double dist = 0.0;
          for (size_t k = 0; k < n; ++k)
            dist = std::max(dist, std::fabs(s[k] - e.x[k]) / (d.Upper(k) - d.Lower(k)));
          if (dist < 0.05) distinct = false;
        }
        if (distinct) starts.push_back(e.x);
      }
      for (size_t s = 0; s < starts.size(); ++s) {
        if (static_cast<long>(d.evaluations().size()) >= search.max_evaluations) break;
        const std::string stage = "local " + std::to_string(s + 1);
        auto* objective = new LocalObjective(&d, search.fd_relative_step, stage);
        std::vector<double> y(n);
        for (size_t k = 0; k < n; ++k) {
          double u = (starts[s][k] - d.Lower(k)) / (d.Upper(k) - d.Lower(k));
          u = std::clamp(u, 0.01, 0.99);  // sin y has zero slope at the bounds
          y[k] = std::asin(2.0 * u - 1.0);
        }
        ceres::GradientProblem gp(objective);  // takes ownership
        ceres::GradientProblemSolver::Options opts;
        // L-BFGS with a Wolfe line search. Measured on the mu = 2 sine
        // design: Armijo + nonlinear CG fails its first line search at the
        // jumps of the stick time; Wolfe makes progress. Few step-size
        // iterations: each needs a gradient (2n + 1 evaluations).
        opts.line_search_direction_type = ceres::LBFGS;
        opts.line_search_type = ceres::WOLFE;
        opts.max_num_line_search_step_size_iterations = 4;
        opts.max_num_iterations = search.max_iterations;
        opts.function_tolerance = 1e-9;
        opts.gradient_tolerance = 1e-12;
        opts.parameter_tolerance = 1e-10;
        opts.logging_type = ceres::SILENT;
        opts.minimizer_progress_to_stdout = false;
        EvaluationCap cap(&d, search.max_evaluations);
        opts.callbacks.push_back(&cap);
        ceres::GradientProblemSolver::Summary summary;
        LocalRun run;
        run.start = starts[s];
        run.start_objective = d.evaluations()[d.Batch({starts[s]}, stage)[0]].value;
        ceres::Solve(opts, gp, y.data(), &summary);
        run.end_objective = summary.final_cost;
        run.iterations = static_cast<int>(summary.iterations.size());
        run.termination = summary.message;
        out.local_runs.push_back(run);
      }
    }

    // 3. Robustness: best feasible evaluations, re-simulated at a tighter rtol.
    const auto& ev = d.evaluations();
    std::vector<size_t> order;
    for (size_t i = 0; i < ev.size(); ++i)
      if (ev[i].feasible) order.push_back(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return ev[a].value < ev[b].value; });
    std::vector<size_t> candidates;
    for (size_t i : order) {
      if (static_cast<int>(candidates.size()) >= search.robust_candidates) break;
      bool repeat = false;
      for (size_t c : candidates) repeat = repeat || ev[c].params == ev[i].params;
      if (!repeat) candidates.push_back(i);
    }
    out.evaluations = static_cast<long>(ev.size());
    out.history = d.history();
    if (candidates.empty()) {
      out.message = "no evaluated profile met the budget (" + std::to_string(ev.size()) +
                    " evaluations); widen the bounds or the budget";
      out.simulations = d.simulations();
      out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return out;
    }
    SimulatorOptions tight = problem.simulator;
    tight.rtol = problem.simulator.rtol / search.robust_tight_factor;
    tight.atol = problem.simulator.atol / search.robust_tight_factor;
    const bool dopt = problem.objective == ObjectiveKind::kDOptimal;
    DesignProblem fine_step = problem;
    fine_step.fisher.relative_step = problem.fisher.relative_step / 10.0;
    long robust_sims = 0;
    int chosen = -1;
    std::vector<Score> tight_scores(candidates.size()), step_scores(candidates.size());
    std::vector<double> step_changes(candidates.size(), 0.0);
    for (size_t begin = 0; begin < candidates.size() && chosen < 0;
         begin += static_cast<size_t>(d.threads())) {
      const size_t end = std::min(candidates.size(), begin + static_cast<size_t>(d.threads()));
      std::vector<long> sims(end - begin, 0);
#pragma omp parallel for num_threads(d.threads()) schedule(dynamic, 1)
      for (long k = static_cast<long>(begin); k < static_cast<long>(end); ++k) {
        HybridSimulator& sim = d.simulator(omp_get_thread_num());
        tight_scores[k] = d.Rescore(sim, problem, ev[candidates[k]].params, tight, &sims[k - begin]);
        if (dopt) {
          step_scores[k] = d.Rescore(sim, fine_step, ev[candidates[k]].params,
                                     problem.simulator, &sims[k - begin]);
        }
      }
      for (long s : sims) robust_sims += s;
      for (size_t k = begin; k < end && chosen < 0; ++k) {
        const double change = tight_scores[k].ok ? RelativeChange(problem, ev[candidates[k]].score,
                                                                  tight_scores[k])
                                                 : kInf;
        if (dopt) {
          step_changes[k] = step_scores[k].ok
                                ? RelativeChange(problem, ev[candidates[k]].score, step_scores[k])
                                : kInf;
        }
        if (change < search.robust_tolerance && step_changes[k] < search.robust_step_tolerance)
          chosen = static_cast<int>(k);
      }
    }
    const bool passed = chosen >= 0;
    if (!passed) chosen = 0;
    const Evaluation& best = ev[candidates[static_cast<size_t>(chosen)]];
    out.best_parameters = best.params;
    out.profile = problem.family.ToProfile(best.params);
    out.best = best.score;
    out.robustness.checked = true;
    out.robustness.passed = passed;
    out.robustness.rtol = problem.simulator.rtol;
    out.robustness.tight_rtol = tight.rtol;
    out.robustness.objective = best.score.objective;
    out.robustness.objective_tight = tight_scores[static_cast<size_t>(chosen)].objective;
    out.robustness.relative_change =
        tight_scores[static_cast<size_t>(chosen)].ok
            ? RelativeChange(problem, best.score, tight_scores[static_cast<size_t>(chosen)])
            : kInf;
    out.robustness.step_change = step_changes[static_cast<size_t>(chosen)];
    out.robustness.candidates_tried = passed ? chosen + 1 : static_cast<int>(candidates.size());

    long baseline_sims = 0;
    out.baseline = ScoreWith(d.simulator(0), problem, problem.simulator,
                             problem.scenario.voltage, &baseline_sims);
    out.simulations = d.simulations() + robust_sims + baseline_sims;
    out.ok = true;
    std::ostringstream msg;
    msg << ObjectiveKindName(problem.objective) << " design, " << FamilyKindName(problem.family.kind)
        << " family: objective " << FormatNumber(out.best.objective) << " (baseline "
        << FormatNumber(out.baseline.objective) << ")";
    if (!passed)
      msg << "; WARNING: none of the " << candidates.size()
          << " best profiles is robust to a " << FormatNumber(search.robust_tight_factor)
          << "x tighter rtol (the flow is sensitive there); reporting the best anyway";
    out.message = msg.str();
  } catch (const std::exception& e) {
    out.ok = false;
    out.message = std::string("design failed: ") + e.what();
  }
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace stickslip::optimize
