// Ceres solves of a multiple-shooting fit and its re-weighting
// (multiple_shooting.h).
#include <algorithm>
#include <cmath>
#include <limits>

#include "fit_stages.h"
#include "multiple_shooting.h"

namespace stickslip::identify::internal {

namespace {

// Sparse normal Cholesky with the first sparse library Ceres was built
// with; dense QR if it has none.
void ChooseLinearSolver(ceres::Solver::Options* so) {
  for (ceres::SparseLinearAlgebraLibraryType lib :
       {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE, ceres::CX_SPARSE}) {
    if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(lib)) {
      so->linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      so->sparse_linear_algebra_library_type = lib;
      return;
    }
  }
  so->linear_solver_type = ceres::DENSE_QR;
}

}  // namespace

ShootingSolve SolveShooting(ShootingProblem* problem, std::vector<double>* x, double kappa,
                            const FitOptions& options, bool final_stage, bool all_bounds,
                            int fixed, const FitProgress& where) {
  ShootingSolve out;
  ShootingCeres sc(problem, x, kappa, options.loss, options.loss_scale, fixed);
  SetSlotBounds(problem->slots(), all_bounds, x->data(), &sc.problem());
  ceres::Solver::Options so;
  ChooseLinearSolver(&so);
  ConfigureSolver(options, final_stage, &so);
  ceres::Solver::Summary summary;
  RunCeresSolve(options, where, &so, &sc.problem(), &summary);
  out.iterations = std::max(static_cast<int>(summary.iterations.size()) - 1, 0);
  out.cost = summary.final_cost;
  out.termination = summary.message;
  out.ok = summary.IsSolutionUsable();
  if (!out.ok) {
    out.message = summary.message;
    if (!sc.error().empty()) out.message += " (" + sc.error() + ")";
  }
  return out;
}

bool ShootingObjective(ShootingProblem* problem, const std::vector<double>& x, double kappa,
                       const FitOptions& options, double* objective, double* data_cost,
                       double* continuity_cost, std::string* error) {
  if (!problem->Evaluate(x.data(), false, error)) return false;
  const std::unique_ptr<ceres::LossFunction> loss = MakeLoss(options.loss, options.loss_scale);
  double robust = 0.0, plain = 0.0, cont = 0.0;
  for (int w = 0; w < problem->num_windows(); ++w) {
    const Window& win = problem->windows()[static_cast<size_t>(w)];
    std::vector<double> r(problem->g().begin() + win.block_offset,
                          problem->g().begin() + win.block_offset + win.data_rows);
    for (double v : r) plain += v * v;
    RobustifyResiduals(loss.get(), win.data_rows, r.data(), nullptr);
    for (double v : r) robust += v * v;
    if (!win.has_next) continue;
    const Window& next = problem->windows()[static_cast<size_t>(w + 1)];
    for (int j = 0; j < 3; ++j) {
      const int c = next.Component(j);
      const double s = c < 0 ? 0.0 : x[static_cast<size_t>(next.state_offset + c)];
      const double d = (problem->g()[static_cast<size_t>(win.block_offset + win.data_rows + j)] - s) / kappa;
      cont += d * d;
    }
  }
  *objective = 0.5 * (robust + cont);
  if (data_cost) *data_cost = 0.5 * plain;
  if (continuity_cost) *continuity_cost = 0.5 * cont;
  return true;
}

double ShootingChannelRms(const ShootingProblem& problem, int e, int c) {
  const ExperimentData& x = problem.experiments()[static_cast<size_t>(e)];
  double ss = 0.0, ww = 0.0;
  for (const Window& win : problem.windows()) {
    if (win.experiment != e) continue;
    const int first = win.block_offset + (c == 1 && x.fit_channel[0] ? win.samples : 0);
    for (int i = 0; i < win.samples; ++i) {
      const double r = problem.g()[static_cast<size_t>(first + i)];
      const double w = x.Weight(c, win.plan.first + i);
      ss += r * r;
      ww += w * w;
    }
  }
  // Weighted: a run of identical encoder readings counts once (ChannelRms).
  return std::sqrt(ss / std::max(ww, 1.0)) * x.sigma[c];
}

bool ReweightShooting(ShootingProblem* problem, const FitOptions& options, double kappa,
                      std::vector<double>* x, FitReport* report, std::string* error) {
  if (!problem->Evaluate(x->data(), false, error)) return false;
  const bool any_estimated = std::any_of(report->channels.begin(), report->channels.end(),
                                         [](const ChannelFit& c) { return c.sigma_estimated; });
  if (!any_estimated) return true;
  // Degrees of freedom: every residual (data and continuity) against every
  // coordinate (parameters and window states).
  const double n = problem->num_data_rows();
  const double dof = (n + problem->num_continuity_rows() - problem->num_coordinates()) / n;
  double lowest = std::numeric_limits<double>::infinity(), highest = 0.0;
  std::vector<double> sigma(report->channels.size());
  for (size_t i = 0; i < report->channels.size(); ++i) {
    const ChannelFit& ch = report->channels[i];
    const int c = static_cast<int>(ch.channel);
    sigma[i] = ch.sigma;
    if (ch.sigma_estimated) {
      sigma[i] = ShootingChannelRms(*problem, ch.experiment, c) / std::sqrt(std::max(dof, 1e-12));
      if (!(sigma[i] > 0.0)) sigma[i] = ch.sigma;
    }
    lowest = std::min(lowest, sigma[i] / ch.sigma);
    highest = std::max(highest, sigma[i] / ch.sigma);
  }
  for (size_t i = 0; i < report->channels.size(); ++i) {
    ChannelFit& ch = report->channels[i];
    problem->set_sigma(ch.experiment, static_cast<int>(ch.channel), sigma[i]);
    ch.sigma = sigma[i];
  }
  if (!(highest > 1.5 * lowest)) return true;
  return ResolveLastStage(problem, x, kappa, options, "re-weighted fit", report, error);
}

bool ResolveLastStage(ShootingProblem* problem, std::vector<double>* x, double kappa,
                      const FitOptions& options, const std::string& what, FitReport* report,
                      std::string* error) {
  FitProgress where;
  where.start = report->best_start;
  where.stage = -1;
  where.horizon = 0.0;
  problem->ResetSteps();
  const ShootingSolve s = SolveShooting(problem, x, kappa, options, true, false, -1, where);
  report->iterations += s.iterations;
  if (!s.ok) {
    *error = what + " failed: " + s.message;
    return false;
  }
  report->termination = s.termination;
  return true;
}

}  // namespace stickslip::identify::internal
