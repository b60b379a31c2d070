// Standard errors of a multiple-shooting fit (multiple_shooting.h): the
// window states are nuisance coordinates, eliminated from the normal matrix
// by its Schur complement; the rest is uncertainty.h's.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "multiple_shooting.h"
#include "stickslip/format.h"
#include "uncertainty.h"

namespace stickslip::identify::internal {

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

// J^T J over the parameters and the states of the windows in `use` (data
// rows unrobustified, continuity rows between used windows), with the
// number of rows and the residual sum of squares.
struct Normal {
  Eigen::MatrixXd h;
  std::vector<int> index;  // coordinate -> row of h, -1 if not used
  long rows{0};
  double rss{0.0};
};

Normal BuildNormal(const ShootingProblem& problem, const std::vector<double>& x, double kappa,
                   const std::vector<char>& use) {
  const int p = problem.num_parameters();
  Normal n;
  n.index.assign(static_cast<size_t>(problem.num_coordinates()), -1);
  int size = 0;
  for (int k = 0; k < p; ++k) n.index[static_cast<size_t>(k)] = size++;
  for (int w = 0; w < problem.num_windows(); ++w) {
    const Window& win = problem.windows()[static_cast<size_t>(w)];
    if (!use[static_cast<size_t>(w)]) continue;
    for (int c = 0; c < win.state_size; ++c) n.index[static_cast<size_t>(win.state_offset + c)] = size++;
  }
  n.h = Eigen::MatrixXd::Zero(size, size);
  const std::vector<double>& g = problem.g();
  for (int w = 0; w < problem.num_windows(); ++w) {
    if (!use[static_cast<size_t>(w)]) continue;
    const Window& win = problem.windows()[static_cast<size_t>(w)];
    const estimation::BlockJacobian& bj = problem.jacobian()[static_cast<size_t>(w)];
    const int m = static_cast<int>(bj.coordinates.size());
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        b(bj.values.data(), bj.rows, m);
    std::vector<int> at;
    for (int k : bj.coordinates) at.push_back(n.index[static_cast<size_t>(k)]);
    const Eigen::MatrixXd gram = b.topRows(win.data_rows).transpose() * b.topRows(win.data_rows);
    for (int a = 0; a < m; ++a) {
      for (int c = 0; c < m; ++c) n.h(at[static_cast<size_t>(a)], at[static_cast<size_t>(c)]) += gram(a, c);
    }
    for (int i = 0; i < win.data_rows; ++i) {
      n.rss += g[static_cast<size_t>(win.block_offset + i)] * g[static_cast<size_t>(win.block_offset + i)];
    }
    n.rows += win.data_rows;
    if (!win.has_next || !use[static_cast<size_t>(w + 1)]) continue;
    // Continuity rows: (e_w - s_{w+1}) / kappa.
    const Window& next = problem.windows()[static_cast<size_t>(w + 1)];
    for (int j = 0; j < 3; ++j) {
      std::vector<std::pair<int, double>> row;
      for (int a = 0; a < m; ++a) row.emplace_back(at[static_cast<size_t>(a)], b(win.data_rows + j, a) / kappa);
      const int c = next.Component(j);
      if (c >= 0) row.emplace_back(n.index[static_cast<size_t>(next.state_offset + c)], -1.0 / kappa);
      for (const auto& [ia, va] : row) {
        for (const auto& [ib, vb] : row) n.h(ia, ib) += va * vb;
      }
      const double s = c < 0 ? 0.0 : x[static_cast<size_t>(next.state_offset + c)];
      const double d = (g[static_cast<size_t>(win.block_offset + win.data_rows + j)] - s) / kappa;
      n.rss += d * d;
      ++n.rows;
    }
  }
  return n;
}

// The information about the parameters with the states eliminated:
// H_zz - H_zs H_ss^+ H_sz.
Eigen::MatrixXd ReducedInformation(const Normal& n, int p) {
  const int s = static_cast<int>(n.h.rows()) - p;
  if (s == 0) return n.h;
  const Eigen::MatrixXd hss = n.h.bottomRightCorner(s, s);
  const Eigen::MatrixXd hsz = n.h.bottomLeftCorner(s, p);
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(hss);
  return n.h.topLeftCorner(p, p) - hsz.transpose() * cod.solve(hsz);
}

// Row-major R (p x p) with R^T R = G (eigen-decomposition; negative
// eigenvalues, rounding of a singular G, as 0).
std::vector<double> SquareRoot(const Eigen::MatrixXd& g) {
  const int p = static_cast<int>(g.rows());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (g + g.transpose()));
  const Eigen::MatrixXd r = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
                            eig.eigenvectors().transpose();
  std::vector<double> out(static_cast<size_t>(p) * p);
  for (int i = 0; i < p; ++i) {
    for (int k = 0; k < p; ++k) out[static_cast<size_t>(i) * p + k] = r(i, k);
  }
  return out;
}

// The first half (rounded up) of each experiment's windows.
std::vector<char> FirstHalf(const ShootingProblem& problem, bool* any_split) {
  std::vector<int> count(problem.experiments().size(), 0), seen(problem.experiments().size(), 0);
  for (const Window& w : problem.windows()) ++count[static_cast<size_t>(w.experiment)];
  std::vector<char> use;
  *any_split = false;
  for (const Window& w : problem.windows()) {
    const size_t e = static_cast<size_t>(w.experiment);
    use.push_back(seen[e]++ < (count[e] + 1) / 2);
    *any_split = *any_split || count[e] > 1;
  }
  return use;
}

// As CheckStageConsistency (uncertainty.h), between the first half of the
// windows and all of them.
void CheckWindowConsistency(const ShootingProblem& problem, const std::vector<double>& x,
                            double kappa, long rows, const FitOptions& options,
                            FitReport* report) {
  bool split = false;
  const std::vector<char> half = FirstHalf(problem, &split);
  if (!split || !(report->residual_variance > 0.1)) return;
  const int p = problem.num_parameters();
  const Normal nh = BuildNormal(problem, x, kappa, half);
  const std::vector<double> r = SquareRoot(ReducedInformation(nh, p));
  std::vector<int> all(static_cast<size_t>(p));
  for (int k = 0; k < p; ++k) all[static_cast<size_t>(k)] = k;
  const std::vector<double> se_half = StandardErrorsZ(r, p, p, all, report->residual_variance);
  const double expected = std::sqrt(static_cast<double>(rows) / static_cast<double>(nh.rows));
  double worst = 0.0;
  std::string poor;
  for (int k = 0; k < p; ++k) {
    ParameterEstimate& est = report->parameters[static_cast<size_t>(k)];
    const Slot& sl = problem.slots()[static_cast<size_t>(k)];
    const double se_z = sl.log_space ? est.std_error / est.estimate : est.std_error / sl.scale;
    if (!(se_z > 0.0) || !std::isfinite(se_z) || !std::isfinite(se_half[static_cast<size_t>(k)])) continue;
    const double growth = se_half[static_cast<size_t>(k)] / se_z / expected;
    worst = std::max(worst, growth);
    if (growth > options.stage_consistency && est.identifiability == "ok") {
      est.identifiability = "poor";
      poor += (poor.empty() ? "" : ", ") + est.name;
    }
  }
  if (poor.empty()) return;
  report->warnings.push_back(
      "standard errors not trustworthy for " + poor + ": from the first half of the windows "
      "to all of them they shrink " + FormatNumber(worst, 3) +
      " times faster than the amount of data explains; the windows are too long for the "
      "sensitivity of the flow (set a shorter fit.window)");
  report->identifiable = false;
}

}  // namespace

std::vector<double> ShootingProfileDirection(const ShootingProblem& problem,
                                             const std::vector<double>& x, double kappa, int k) {
  const std::vector<char> every(static_cast<size_t>(problem.num_windows()), 1);
  const Normal n = BuildNormal(problem, x, kappa, every);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(n.h.rows());
  e(n.index[static_cast<size_t>(k)]) = 1.0;
  const Eigen::VectorXd y = n.h.ldlt().solve(e);
  std::vector<double> d(x.size(), 0.0);
  const double yk = y(n.index[static_cast<size_t>(k)]);
  if (!(std::fabs(yk) > 0.0) || !y.allFinite()) return {};
  for (size_t i = 0; i < d.size(); ++i) {
    if (n.index[i] >= 0) d[i] = y(n.index[i]) / yk;
  }
  return d;
}

bool ShootingUncertainty(ShootingProblem* problem, const std::vector<double>& x, double kappa,
                         const FitOptions& options, FitReport* report, std::string* error) {
  if (!problem->Evaluate(x.data(), true, error)) {
    *error = "Jacobian at the estimate failed: " + *error;
    return false;
  }
  const int p = problem->num_parameters();
  const std::vector<char> every(static_cast<size_t>(problem->num_windows()), 1);
  const Normal n = BuildNormal(*problem, x, kappa, every);
  report->cost = 0.5 * n.rss;
  const long dof = n.rows - problem->num_coordinates();
  const double s2 = dof > 0 ? n.rss / static_cast<double>(dof) : kNaN;
  const std::vector<double> z(x.begin(), x.begin() + p);
  ComputeUncertaintyWith(problem->slots(), z, SquareRoot(ReducedInformation(n, p)), p, s2,
                         options, report);
  CheckWindowConsistency(*problem, x, kappa, n.rows, options, report);
  return true;
}

}  // namespace stickslip::identify::internal
