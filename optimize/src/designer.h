// optimize/src/designer.h — the evaluation machinery behind Optimize():
// scoring a profile, projecting a search point onto the budget, and a
// memoised batch of evaluations run in parallel on a simulator pool.
#ifndef STICKSLIP_OPTIMIZE_SRC_DESIGNER_H_
#define STICKSLIP_OPTIMIZE_SRC_DESIGNER_H_

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "stickslip/estimation/simulator_pool.h"
#include "stickslip/optimize/design.h"

namespace stickslip::optimize::internal {

// Scores one profile at the given options: the run on pool.simulator(0); a
// Fisher information's perturbed runs on the whole pool. Adds the runs to
// *simulations.
Score ScoreWith(estimation::SimulatorPool& pool, const DesignProblem& problem,
                const SimulatorOptions& options, const VoltageProfile& v, long* simulations);

// One evaluated search point (design.h).
using Evaluation = PointEvaluation;

class Designer {
 public:
  Designer(const DesignProblem& problem, const SearchOptions& search);

  int threads() const { return pool_.size(); }
  estimation::SimulatorPool& pool() { return pool_; }
  const std::vector<size_t>& free() const { return free_; }
  const std::vector<Evaluation>& evaluations() const { return evals_; }
  const std::vector<HistoryEntry>& history() const { return history_; }
  long simulations() const { return simulations_; }
  double penalty() const { return penalty_; }

  double Lower(size_t k) const { return problem_.family.lower[free_[k]]; }
  double Upper(size_t k) const { return problem_.family.upper[free_[k]]; }

  // Evaluates the points not seen before, in parallel (or by `runner`, if
  // not empty: SearchOptions::run_global); returns the index in
  // evaluations() of every point, in order. Each evaluation is appended to
  // the history under `stage`. If the runner returns false: nothing is
  // added, stopped() is true and the result is empty. Throws
  // std::runtime_error if it returns an evaluation of another point.
  std::vector<size_t> Batch(const std::vector<std::vector<double>>& xs,
                            const std::string& stage, const PointRunner& runner = nullptr);
  bool stopped() const { return stopped_; }

  // Scores the parameters at the given options (no projection), for
  // `problem` (the design's, or a variant of it), on one simulator.
  Score Rescore(HybridSimulator& sim, const DesignProblem& problem,
                const std::vector<double>& params, const SimulatorOptions& options,
                long* sims) const;

 private:
  // Projection onto the budget, score and penalty of one search point.
  Evaluation Evaluate(HybridSimulator& sim, const std::vector<double>& x) const;
  // Mean power over budget at e->params = p scaled by s: up to two further
  // scalings of p towards the limit (see design.h), each one simulation.
  void ScaleToPower(estimation::SimulatorPool& one, const std::vector<double>& p, double s,
                    Evaluation* e) const;
  std::vector<double> Scaled(const std::vector<double>& p, double factor) const;

  const DesignProblem& problem_;
  std::vector<size_t> free_;
  std::vector<double> full_;
  std::vector<bool> voltage_;
  double penalty_{1.0};
  estimation::SimulatorPool pool_;
  SimulatorOptions options_;
  std::vector<Evaluation> evals_;
  std::map<std::vector<double>, size_t> memo_;
  std::vector<HistoryEntry> history_;
  long simulations_{0};
  double best_{std::numeric_limits<double>::infinity()};
  bool stopped_{false};
};

// Stage 2 of Optimize() (local_search.cc): from the best distinct feasible
// evaluations, Ceres L-BFGS in the sin-mapped coordinates (design.h,
// "Search"), one LocalRun per start; nothing when no parameter is free or
// search.local_starts is 0.
void LocalStage(Designer* d, const SearchOptions& search, std::vector<LocalRun>* runs);

}  // namespace stickslip::optimize::internal

#endif  // STICKSLIP_OPTIMIZE_SRC_DESIGNER_H_
