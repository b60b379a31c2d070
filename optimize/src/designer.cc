#include "designer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "format.h"
#include "stickslip/optimize/fisher.h"

namespace stickslip::optimize::internal {

namespace {

// Stick time inside [t_skip, t_a].
double WindowedStickTime(const SimulationResult& r, double t_skip, double t_a) {
  double total = 0.0;
  for (const StickEpisode& e : r.stick_episodes) {
    total += std::max(0.0, std::min(e.end, t_a) - std::max(e.start, t_skip));
  }
  return total;
}

}  // namespace

Score ScoreWith(estimation::SimulatorPool& pool, const DesignProblem& problem,
                const SimulatorOptions& base, const VoltageProfile& v, long* simulations) {
  Score s;
  Scenario sc = problem.scenario;
  sc.voltage = v;
  const VoltageMeasures m = MeasureVoltage(v, sc.t_a);
  s.constraints.peak = m.peak;
  s.constraints.rms = m.rms;
  RecordOptions record = RecordOptions::None();
  record.energy = std::isfinite(problem.budget.p_mean);
  const SimulationResult r = pool.simulator(0).Run(sc, base, record);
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
    const FisherResult f = FisherInformation(pool, sc, base, problem.fisher);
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

Designer::Designer(const DesignProblem& problem, const SearchOptions& search)
    : problem_(problem), pool_(search.threads) {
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
  options_ = problem.simulator;
}

std::vector<size_t> Designer::Batch(const std::vector<std::vector<double>>& xs,
                                    const std::string& stage, const PointRunner& runner) {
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
  const PointEvaluator evaluate = [&](long k, HybridSimulator& sim) {
    return Evaluate(sim, todo[static_cast<size_t>(k)]);
  };
  if (!runner) {
    pool_.ForEach(static_cast<long>(todo.size()), [&](long k, HybridSimulator& sim) {
      done[static_cast<size_t>(k)] = evaluate(k, sim);
    });
  } else if (!runner(static_cast<long>(todo.size()), evaluate, &done)) {
    stopped_ = true;
    return {};
  } else {
    for (size_t k = 0; k < todo.size(); ++k) {
      if (done.size() != todo.size() || done[k].x != todo[k]) {
        throw std::runtime_error("run_global returned no evaluation of point " +
                                 std::to_string(k));
      }
    }
  }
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

Score Designer::Rescore(HybridSimulator& sim, const DesignProblem& problem,
                        const std::vector<double>& params, const SimulatorOptions& options,
                        long* sims) const {
  estimation::SimulatorPool one(&sim);
  return ScoreWith(one, problem, options, problem_.family.ToProfile(params), sims);
}

std::vector<double> Designer::Scaled(const std::vector<double>& p, double factor) const {
  std::vector<double> q = p;
  for (size_t i = 0; i < q.size(); ++i)
    if (voltage_[i]) q[i] *= factor;
  return q;
}

void Designer::ScaleToPower(estimation::SimulatorPool& one, const std::vector<double>& p,
                            double s, Evaluation* e) const {
  double k = 2.0;
  double s_prev = s, p_prev = e->score.constraints.power;
  for (int step = 0; step < 2 && e->score.constraints.power > problem_.budget.p_mean; ++step) {
    const double target = problem_.budget.p_mean * (1.0 - 1e-6);
    const double s_next = s_prev * std::pow(target / p_prev, 1.0 / k);
    std::vector<double> q = Scaled(p, s_next);
    Score next = ScoreWith(one, problem_, options_, problem_.family.ToProfile(q),
                           &e->simulations);
    if (!next.ok || !(next.constraints.power > 0.0)) break;
    if (next.constraints.power != p_prev && s_next != s_prev) {
      const double k_secant = std::log(next.constraints.power / p_prev) /
                              std::log(s_next / s_prev);
      if (std::isfinite(k_secant) && k_secant > 0.2) k = k_secant;
    }
    s_prev = s_next;
    p_prev = next.constraints.power;
    e->params = q;
    e->score = next;
  }
}

Evaluation Designer::Evaluate(HybridSimulator& sim, const std::vector<double>& x) const {
  estimation::SimulatorPool one(&sim);
  Evaluation e;
  e.x = x;
  std::vector<double> p = full_;
  for (size_t k = 0; k < free_.size(); ++k) p[free_[k]] = x[k];
  // Once the job's budget has stopped the runs, every evaluation left fails
  // at once (measuring a profile can cost as much as simulating it).
  if (options_.budget != nullptr && options_.budget->stop.load(std::memory_order_relaxed)) {
    e.params = p;
    e.score.message = "stopped: the job's budget is exhausted";
    e.feasible = false;
    e.value = 100.0 * penalty_;
    return e;
  }
  // Exact projection onto the peak and RMS limits (homogeneous of degree 1).
  const VoltageMeasures m = MeasureVoltage(problem_.family.ToProfile(p), problem_.scenario.t_a);
  double s = 1.0;
  if (m.peak > 0.0 && std::isfinite(problem_.budget.v_peak))
    s = std::min(s, problem_.budget.v_peak / m.peak);
  if (m.rms > 0.0 && std::isfinite(problem_.budget.v_rms))
    s = std::min(s, problem_.budget.v_rms / m.rms);
  e.params = Scaled(p, s);
  e.score = ScoreWith(one, problem_, options_, problem_.family.ToProfile(e.params),
                      &e.simulations);
  // Mean power: scale towards the limit, P ~ s^k (k = 2, then the secant).
  if (e.score.ok && std::isfinite(problem_.budget.p_mean) &&
      e.score.constraints.power > problem_.budget.p_mean) {
    ScaleToPower(one, p, s, &e);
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

}  // namespace stickslip::optimize::internal
