// The public entry points of optimize/'s design (design.h). Optimize() runs
// the stages global (here), local (local_search.cc) and robustness (here)
// on a Designer (designer.h).
#include "stickslip/optimize/design.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <limits>
#include <sstream>

#include "designer.h"
#include "format.h"
#include "stickslip/estimation/start_design.h"

namespace stickslip::optimize {

namespace {

using internal::Designer;
using internal::Evaluation;

constexpr double kInf = std::numeric_limits<double>::infinity();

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

// Stage 1: the baseline profile (when the family represents it inside the
// bounds), then Halton points over the box of the free parameters.
void GlobalStage(const DesignProblem& problem, const SearchOptions& search, Designer* d) {
  const std::vector<size_t>& free = d->free();
  const size_t n = free.size();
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
  const int designed = search.global_samples - static_cast<int>(points.size());
  for (const std::vector<double>& u :
       estimation::HaltonPoints(designed, static_cast<int>(n), search.seed)) {
    std::vector<double> x(n);
    for (size_t k = 0; k < n; ++k) x[k] = d->Lower(k) + (d->Upper(k) - d->Lower(k)) * u[k];
    points.push_back(x);
  }
  if (n == 0) points.resize(1);  // everything fixed: one evaluation
  d->Batch(points, "global", search.run_global);
}

// The feasible evaluations in order of objective, at most
// search.robust_candidates, distinct in their parameters.
std::vector<size_t> RobustCandidates(const Designer& d, const SearchOptions& search) {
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
  return candidates;
}

// Stage 3: candidates re-simulated at the tight tolerance (and, for
// d_optimal, with a 10x smaller Fisher step), a block of threads() at a
// time, until one passes. Fills out->best_parameters, profile, best and
// robustness; returns the simulations run.
long RobustnessStage(const DesignProblem& problem, const SearchOptions& search,
                     const std::vector<size_t>& candidates, Designer* d, DesignResult* out) {
  const auto& ev = d->evaluations();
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
  const size_t block = static_cast<size_t>(d->threads());
  for (size_t begin = 0; begin < candidates.size() && chosen < 0; begin += block) {
    const size_t end = std::min(candidates.size(), begin + block);
    std::vector<long> sims(end - begin, 0);
    d->pool().ForEach(static_cast<long>(end - begin), [&](long i, HybridSimulator& sim) {
      const size_t k = begin + static_cast<size_t>(i);
      const std::vector<double>& params = ev[candidates[k]].params;
      tight_scores[k] = d->Rescore(sim, problem, params, tight, &sims[static_cast<size_t>(i)]);
      if (dopt) {
        step_scores[k] = d->Rescore(sim, fine_step, params, problem.simulator,
                                    &sims[static_cast<size_t>(i)]);
      }
    });
    for (long s : sims) robust_sims += s;
    for (size_t k = begin; k < end && chosen < 0; ++k) {
      const Score& score = ev[candidates[k]].score;
      const double change =
          tight_scores[k].ok ? RelativeChange(problem, score, tight_scores[k]) : kInf;
      if (dopt) {
        step_changes[k] =
            step_scores[k].ok ? RelativeChange(problem, score, step_scores[k]) : kInf;
      }
      if (change < search.robust_tolerance && step_changes[k] < search.robust_step_tolerance)
        chosen = static_cast<int>(k);
    }
  }
  const bool passed = chosen >= 0;
  if (!passed) chosen = 0;
  const size_t c = static_cast<size_t>(chosen);
  const Evaluation& best = ev[candidates[c]];
  out->best_parameters = best.params;
  out->profile = problem.family.ToProfile(best.params);
  out->best = best.score;
  Robustness& r = out->robustness;
  r.checked = true;
  r.passed = passed;
  r.rtol = problem.simulator.rtol;
  r.tight_rtol = tight.rtol;
  r.objective = best.score.objective;
  r.objective_tight = tight_scores[c].objective;
  r.relative_change =
      tight_scores[c].ok ? RelativeChange(problem, best.score, tight_scores[c]) : kInf;
  r.step_change = step_changes[c];
  r.candidates_tried = passed ? chosen + 1 : static_cast<int>(candidates.size());
  return robust_sims;
}

// The one-line summary of a design.
std::string Summary(const DesignProblem& problem, const SearchOptions& search,
                    const DesignResult& out, size_t candidates) {
  std::ostringstream msg;
  msg << ObjectiveKindName(problem.objective) << " design, " << FamilyKindName(problem.family.kind)
      << " family: objective " << FormatNumber(out.best.objective) << " (baseline "
      << FormatNumber(out.baseline.objective) << ")";
  if (!out.robustness.passed)
    msg << "; WARNING: none of the " << candidates
        << " best profiles is robust to a " << FormatNumber(search.robust_tight_factor)
        << "x tighter rtol (the flow is sensitive there); reporting the best anyway";
  return msg.str();
}

// The term evaluations of v(t) one budget measurement takes at the
// family's fastest profile (see DesignProblem::IsValid), against
// kMaxVoltageEvaluations.
bool BudgetEvaluationsWithinLimit(const ProfileFamily& family, double t_a, std::string* error) {
  double evaluations = 0.0;
  std::string what;
  const int omega = family.IndexOf("omega_v");
  const int period = family.IndexOf("period");
  if (omega >= 0) {
    const double k = family.kind == FamilyKind::kFourier ? family.harmonics : 1.0;
    const double fastest = family.upper[static_cast<size_t>(omega)];
    // 64 samples per period of the highest harmonic, each a sum over k.
    evaluations = 64.0 * t_a * k * fastest / internal::kTwoPi * k;
    what = "omega_v up to " + FormatNumber(fastest) + " rad/s" +
           (k > 1.0 ? " with " + FormatNumber(k) + " harmonics" : "");
  } else if (period >= 0) {
    const double shortest = family.lower[static_cast<size_t>(period)];
    evaluations = t_a * family.knots / shortest;  // one per knot
    what = "a period down to " + FormatNumber(shortest) + " s with " +
           FormatNumber(family.knots) + " knots";
  }
  if (evaluations <= kMaxVoltageEvaluations) return true;
  if (error) {
    *error = "t_a = " + FormatNumber(t_a) + " s and " + what +
             ": a budget check evaluates terms of the voltage " + FormatNumber(evaluations, 2) +
             " times, at most " + FormatNumber(kMaxVoltageEvaluations, 2) +
             " (shorten t_a, narrow the bounds or use fewer harmonics)";
  }
  return false;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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
  if (!BudgetEvaluationsWithinLimit(family, scenario.t_a, error)) return false;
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
  if (global_samples < 1 || global_samples > 100000)
    return fail("global_samples = " + std::to_string(global_samples) + ": must be in 1..100000");
  if (local_starts < 0 || local_starts > 1000)
    return fail("local_starts = " + std::to_string(local_starts) + ": must be in 0..1000");
  if (max_iterations < 1 || max_iterations > 100000)
    return fail("max_iterations = " + std::to_string(max_iterations) + ": must be in 1..100000");
  if (max_evaluations < 1) return fail("max_evaluations = " + std::to_string(max_evaluations) + ": must be >= 1");
  if (!(fd_relative_step > 0.0 && fd_relative_step <= 0.1))
    return fail("fd_relative_step = " + FormatNumber(fd_relative_step) + ": must be in (0, 0.1]");
  if (threads < 0 || threads > 1024)
    return fail("threads = " + std::to_string(threads) + ": must be in 0..1024 (0 = all cores)");
  if (!(robust_tight_factor > 1.0))
    return fail("robust_tight_factor = " + FormatNumber(robust_tight_factor) + ": must be > 1");
  if (!(robust_step_tolerance > 0.0))
    return fail("robust_step_tolerance = " + FormatNumber(robust_step_tolerance) + ": must be > 0");
  if (!(robust_tolerance > 0.0))
    return fail("robust_tolerance = " + FormatNumber(robust_tolerance) + ": must be > 0");
  if (robust_candidates < 1 || robust_candidates > 1000)
    return fail("robust_candidates = " + std::to_string(robust_candidates) + ": must be in 1..1000");
  if (!(penalty_scale >= 0.0)) return fail("penalty_scale = " + FormatNumber(penalty_scale) + ": must be >= 0");
  return true;
}

Score ScoreProfile(const DesignProblem& problem, const VoltageProfile& v,
                   const SimulatorOptions& options) {
  estimation::SimulatorPool one(1);
  long sims = 0;
  return internal::ScoreWith(one, problem, options, v, &sims);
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
    GlobalStage(problem, search, &d);
    if (d.stopped()) {
      out.message = "stopped: the global stage's evaluations were not returned";
      out.wall_seconds = SecondsSince(start);
      return out;
    }
    internal::LocalStage(&d, search, &out.local_runs);
    const std::vector<size_t> candidates = RobustCandidates(d, search);
    out.evaluations = static_cast<long>(d.evaluations().size());
    out.history = d.history();
    if (candidates.empty()) {
      out.message = "no evaluated profile met the budget (" +
                    std::to_string(d.evaluations().size()) +
                    " evaluations); widen the bounds or the budget";
      out.simulations = d.simulations();
      out.wall_seconds = SecondsSince(start);
      return out;
    }
    const long robust_sims = RobustnessStage(problem, search, candidates, &d, &out);
    long baseline_sims = 0;
    out.baseline = internal::ScoreWith(d.pool(), problem, problem.simulator,
                                       problem.scenario.voltage, &baseline_sims);
    out.simulations = d.simulations() + robust_sims + baseline_sims;
    out.ok = true;
    out.message = Summary(problem, search, out, candidates.size());
  } catch (const std::exception& e) {
    out.ok = false;
    out.message = std::string("design failed: ") + e.what();
  }
  out.wall_seconds = SecondsSince(start);
  return out;
}

}  // namespace stickslip::optimize
