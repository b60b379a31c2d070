// Stage 2 of Optimize(): Ceres L-BFGS refinement from the best distinct
// feasible global points (see design.h, "Search").
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/iteration_callback.h>

#include "designer.h"

namespace stickslip::optimize::internal {

namespace {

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

// Up to search.local_starts feasible evaluations, best first, each at least
// 5% of the box (max norm) from the ones before.
std::vector<std::vector<double>> LocalStarts(const Designer& d, const SearchOptions& search) {
  const size_t n = d.free().size();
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
  return starts;
}

// One L-BFGS run from `start`, evaluations recorded under `stage`.
LocalRun RefineFrom(Designer* d, const SearchOptions& search, const std::vector<double>& start,
                    const std::string& stage) {
  const size_t n = d->free().size();
  auto* objective = new LocalObjective(d, search.fd_relative_step, stage);
  std::vector<double> y(n);
  for (size_t k = 0; k < n; ++k) {
    double u = (start[k] - d->Lower(k)) / (d->Upper(k) - d->Lower(k));
    u = std::clamp(u, 0.01, 0.99);  // sin y has zero slope at the bounds
    y[k] = std::asin(2.0 * u - 1.0);
  }
  ceres::GradientProblem gp(objective);  // takes ownership
  ceres::GradientProblemSolver::Options opts;
  // L-BFGS with a Wolfe line search, which gets past the jumps of the stick
  // time where Armijo does not (docs/design.md, "Search"). Few step-size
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
  EvaluationCap cap(d, search.max_evaluations);
  opts.callbacks.push_back(&cap);
  ceres::GradientProblemSolver::Summary summary;
  LocalRun run;
  run.start = start;
  run.start_objective = d->evaluations()[d->Batch({start}, stage)[0]].value;
  ceres::Solve(opts, gp, y.data(), &summary);
  run.end_objective = summary.final_cost;
  run.iterations = static_cast<int>(summary.iterations.size());
  run.termination = summary.message;
  return run;
}

}  // namespace

void LocalStage(Designer* d, const SearchOptions& search, std::vector<LocalRun>* runs) {
  if (d->free().empty() || search.local_starts <= 0) return;
  const std::vector<std::vector<double>> starts = LocalStarts(*d, search);
  for (size_t s = 0; s < starts.size(); ++s) {
    if (static_cast<long>(d->evaluations().size()) >= search.max_evaluations) break;
    runs->push_back(RefineFrom(d, search, starts[s], "local " + std::to_string(s + 1)));
  }
}

}  // namespace stickslip::optimize::internal
