#include "uncertainty.h"

#include "stickslip/format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

namespace stickslip::identify::internal {

namespace {

constexpr double kZ95 = 1.959963984540054;  // two-sided 95% normal quantile
const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Coordinate(const Slot& s) {
  return s.log_space ? "ln(" + s.name + ")" : s.name + "/" + FormatNumber(s.scale, 3);
}

}  // namespace

std::vector<double> StandardErrorsZ(const std::vector<double>& jacobian, int n, int p,
                                    const std::vector<int>& rows, double s2) {
  (void)n;
  Eigen::MatrixXd j(static_cast<int>(rows.size()), p);
  for (size_t i = 0; i < rows.size(); ++i) {
    for (int k = 0; k < p; ++k) j(static_cast<int>(i), k) = jacobian[static_cast<size_t>(rows[i]) * p + k];
  }
  const Eigen::VectorXd norms = j.colwise().norm();
  std::vector<double> se(static_cast<size_t>(p), kInf);
  for (int k = 0; k < p; ++k) {
    if (!(norms(k) > 0.0)) return se;
    j.col(k) /= norms(k);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (sv.size() < p || !(sv(p - 1) > 0.0)) return se;
  const Eigen::MatrixXd v = svd.matrixV();
  for (int k = 0; k < p; ++k) {
    double var = 0.0;
    for (int i = 0; i < p; ++i) var += v(k, i) * v(k, i) / (sv(i) * sv(i));
    se[static_cast<size_t>(k)] = std::sqrt(s2 * var) / norms(k);
  }
  return se;
}

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The combination named by singular vector i of the column-normalised
// Jacobian: a warning, and in_null set for the live columns it involves.
void WarnNullDirection(const std::vector<Slot>& slots, const std::vector<int>& live,
                       const Eigen::MatrixXd& v, double sigma, const FitOptions& options,
                       int i, std::vector<bool>* in_null, FitReport* report) {
  const int m = static_cast<int>(live.size());
  // Name the combination: the components of the singular vector.
  std::vector<std::pair<double, int>> parts;
  for (int c = 0; c < m; ++c) {
    if (std::fabs(v(c, i)) >= 0.1) parts.emplace_back(v(c, i), c);
  }
  std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) {
    return std::fabs(a.first) > std::fabs(b.first);
  });
  if (!parts.empty() && parts[0].first < 0) {
    for (auto& part : parts) part.first = -part.first;
  }
  std::ostringstream combo, names;
  for (size_t q = 0; q < parts.size(); ++q) {
    const Slot& s = slots[static_cast<size_t>(live[static_cast<size_t>(parts[q].second)])];
    combo << (q == 0 ? (parts[q].first < 0 ? "-" : "")
                     : (parts[q].first < 0 ? " - " : " + "))
          << FormatNumber(std::fabs(parts[q].first), 3) << " " << Coordinate(s);
    names << (q == 0 ? "" : (q + 1 == parts.size() ? " and " : ", ")) << s.name;
    (*in_null)[static_cast<size_t>(parts[q].second)] = true;
  }
  report->warnings.push_back(
      "rank-deficient Jacobian: the data cannot separate " + names.str() +
      "; only combinations orthogonal to " + combo.str() +
      " are determined (singular value " + FormatNumber(sigma, 3) +
      " of the column-normalised Jacobian, below rank_tolerance " +
      FormatNumber(options.rank_tolerance, 3) + "; collinearity index " +
      FormatNumber(sigma > 0 ? 1.0 / sigma : kInf, 3) + ")");
}

// Covariance of z from the live (nonzero) columns: s2 times the
// pseudo-inverse of Jn^T Jn without its null directions, Jn the Jacobian
// with unit-norm columns. Fills singular values, collinearity index and
// warnings; marks the null-space parameters "not identifiable".
Eigen::MatrixXd CovarianceZ(const std::vector<Slot>& slots, const Eigen::Ref<const RowMajor>& j,
                            const Eigen::VectorXd& norms, const std::vector<int>& live,
                            double s2, const FitOptions& options,
                            std::vector<std::string>* status, FitReport* report) {
  const int p = static_cast<int>(slots.size());
  const int n = static_cast<int>(j.rows());
  const int m = static_cast<int>(live.size());
  Eigen::MatrixXd cov_z = Eigen::MatrixXd::Constant(p, p, kNaN);
  report->singular_values.clear();
  report->collinearity_index = kInf;
  if (m == 0) return cov_z;
  Eigen::MatrixXd jn(n, m);
  for (int c = 0; c < m; ++c) jn.col(c) = j.col(live[static_cast<size_t>(c)]) / norms(live[static_cast<size_t>(c)]);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jn, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const Eigen::MatrixXd v = svd.matrixV();
  for (int i = 0; i < m; ++i) report->singular_values.push_back(sv(i));
  report->collinearity_index = sv(m - 1) > 0.0 ? 1.0 / sv(m - 1) : kInf;
  Eigen::MatrixXd inv = Eigen::MatrixXd::Zero(m, m);
  std::vector<bool> in_null(static_cast<size_t>(m), false);
  for (int i = 0; i < m; ++i) {
    if (sv(i) < options.rank_tolerance) {
      WarnNullDirection(slots, live, v, sv(i), options, i, &in_null, report);
    } else {
      inv += v.col(i) * v.col(i).transpose() / (sv(i) * sv(i));
    }
  }
  for (int a = 0; a < m; ++a) {
    for (int b = 0; b < m; ++b) {
      const int ka = live[static_cast<size_t>(a)], kb = live[static_cast<size_t>(b)];
      cov_z(ka, kb) = s2 * inv(a, b) / (norms(ka) * norms(kb));
    }
    if (in_null[static_cast<size_t>(a)]) {
      const int ka = live[static_cast<size_t>(a)];
      (*status)[static_cast<size_t>(ka)] = "not identifiable";
      for (int k = 0; k < p; ++k) cov_z(ka, k) = cov_z(k, ka) = kNaN;
      cov_z(ka, ka) = kInf;
    }
  }
  if (report->collinearity_index > 1.0 / options.rank_tolerance) {
    // Warned above, per null direction.
  } else if (report->collinearity_index > 1e3) {
    report->warnings.push_back(
        "badly conditioned Jacobian (collinearity index " +
        FormatNumber(report->collinearity_index, 3) +
        "): the parameters are strongly correlated; see the correlation matrix");
  }
  return cov_z;
}

// Estimate, SE, interval and status of slot k from var = cov_z(k, k).
ParameterEstimate Estimate(const Slot& s, double zk, double var, const FitOptions& options,
                           std::string* status, FitReport* report) {
  ParameterEstimate est;
  est.name = s.name;
  est.scenario_name = s.scenario_name;
  est.experiment = s.experiment;
  est.log_space = s.log_space;
  est.lower = s.lower;
  est.upper = s.upper;
  est.estimate = s.ToPhysical(zk);
  est.at_bound = zk <= s.z_lower + 1e-9 * (1.0 + std::fabs(zk)) ||
                 zk >= s.z_upper - 1e-9 * (1.0 + std::fabs(zk));
  const double se_z = std::isnan(var) ? kInf : std::sqrt(std::max(var, 0.0));
  if (s.log_space) {
    est.std_error = std::isfinite(se_z) ? est.estimate * se_z : kInf;
    est.ci95_low = std::isfinite(se_z) ? std::exp(zk - kZ95 * se_z) : 0.0;
    est.ci95_high = std::isfinite(se_z) ? std::exp(zk + kZ95 * se_z) : kInf;
  } else {
    est.std_error = se_z * s.scale;
    est.ci95_low = std::isfinite(se_z) ? est.estimate - kZ95 * est.std_error : -kInf;
    est.ci95_high = std::isfinite(se_z) ? est.estimate + kZ95 * est.std_error : kInf;
  }
  const double relative =
      s.log_space    ? se_z
      : s.unit_scale ? est.std_error / std::max(std::fabs(est.estimate), s.scale)
      : (est.estimate != 0.0 ? est.std_error / std::fabs(est.estimate) : se_z);
  if (*status == "ok" && relative > options.poor_relative_se) {
    *status = "poor";
    report->warnings.push_back(
        "parameter " + s.name + " is poorly identified: its standard error is " +
        FormatNumber(100.0 * relative, 3) + "% of its value (threshold " +
        FormatNumber(100.0 * options.poor_relative_se, 3) + "%)");
  }
  if (est.at_bound) {
    report->warnings.push_back("parameter " + s.name +
                               " is at a bound: its standard error and interval "
                               "ignore the bound and are not reliable");
  }
  est.identifiability = *status;
  return est;
}

}  // namespace

void ComputeUncertainty(const std::vector<Slot>& slots, const std::vector<double>& z,
                        const std::vector<double>& residuals,
                        const std::vector<double>& jacobian, const FitOptions& options,
                        FitReport* report) {
  const int p = static_cast<int>(slots.size());
  const int n = static_cast<int>(residuals.size());
  const Eigen::Map<const Eigen::VectorXd> r(residuals.data(), n);
  const double s2 = n > p ? r.squaredNorm() / (n - p) : kNaN;
  ComputeUncertaintyWith(slots, z, jacobian, n, s2, options, report);
}

void ComputeUncertaintyWith(const std::vector<Slot>& slots, const std::vector<double>& z,
                            const std::vector<double>& jacobian, int n, double s2,
                            const FitOptions& options, FitReport* report) {
  const int p = static_cast<int>(slots.size());
  const Eigen::Map<const RowMajor> j(jacobian.data(), n, p);
  report->residual_variance = s2;

  std::vector<std::string> status(static_cast<size_t>(p), "ok");
  // Columns the data do not see at all.
  Eigen::VectorXd norms = j.colwise().norm();
  const double largest = norms.size() > 0 ? norms.maxCoeff() : 0.0;
  std::vector<int> live;  // columns with a nonzero norm
  for (int k = 0; k < p; ++k) {
    if (!(norms(k) > 1e-14 * largest) || largest == 0.0) {
      status[static_cast<size_t>(k)] = "not identifiable";
      report->warnings.push_back(
          "parameter " + slots[static_cast<size_t>(k)].name +
          " is not identifiable: the simulated traces do not depend on it "
          "(its Jacobian column is zero), so its value is only the starting guess");
    } else {
      live.push_back(k);
    }
  }
  const Eigen::MatrixXd cov_z =
      CovarianceZ(slots, j, norms, live, s2, options, &status, report);

  report->parameters.clear();
  report->covariance.assign(static_cast<size_t>(p), std::vector<double>(static_cast<size_t>(p), kNaN));
  report->correlation.assign(static_cast<size_t>(p), std::vector<double>(static_cast<size_t>(p), kNaN));
  for (int k = 0; k < p; ++k) {
    report->parameters.push_back(Estimate(slots[static_cast<size_t>(k)], z[static_cast<size_t>(k)],
                                          cov_z(k, k), options, &status[static_cast<size_t>(k)],
                                          report));
  }
  for (int a = 0; a < p; ++a) {
    const double ga = slots[static_cast<size_t>(a)].log_space ? report->parameters[static_cast<size_t>(a)].estimate : slots[static_cast<size_t>(a)].scale;
    for (int b = 0; b < p; ++b) {
      const double gb = slots[static_cast<size_t>(b)].log_space ? report->parameters[static_cast<size_t>(b)].estimate : slots[static_cast<size_t>(b)].scale;
      const double c = cov_z(a, b);
      report->covariance[static_cast<size_t>(a)][static_cast<size_t>(b)] = ga * gb * c;
      const double d = std::sqrt(cov_z(a, a) * cov_z(b, b));
      report->correlation[static_cast<size_t>(a)][static_cast<size_t>(b)] =
          std::isfinite(d) && d > 0.0 ? c / d : (a == b ? 1.0 : kNaN);
    }
  }
  report->identifiable = std::all_of(status.begin(), status.end(),
                                     [](const std::string& x) { return x == "ok"; });
}

void CheckStageConsistency(const TraceProblem& problem, const std::vector<double>& jacobian,
                           const FitOptions& options, FitReport* report) {
  // Consistency with a shorter horizon. Where the flow is regular, the
  // information grows about linearly with the trace, so the SE from the
  // samples t <= H_{n-1} exceeds the final SE by about sqrt(N / N_{n-1}).
  // Where it is chaotic over the trace, the sensitivity and hence the
  // information grow exponentially: the cost has many narrow minima of equal
  // depth (each as good a fit), and the SE at any one of them describes that
  // well, not the uncertainty (docs/identification.md, "Chaotic traces").
  // The shorter-horizon SEs come from the rows of the
  // same Jacobian, so this costs no simulation. Only checked when the
  // residuals are noise (residual variance > 0.1), not integration error.
  const int p = problem.num_parameters();
  const int n = problem.num_residuals();
  double worst_growth = 0.0, worst_horizon = 0.0;
  std::string poor_names;
  for (size_t hi = 0; hi + 1 < report->horizons.size() && report->residual_variance > 0.1; ++hi) {
    const double h_prev = report->horizons[hi];
    // Only stages of at least 1/8 of the trace and 0.5 s: over the first
    // 0.1-0.5 s the initial state, the offsets, the delay and a start-up
    // transient take most of the information and inflate the early SEs
    // beyond sqrt(N / N_stage) without any chaos (docs/identification.md,
    // Method, "Chaotic traces"); a chaotic fit's growth shows over the later
    // doublings too, and the predictability bound (MethodChoice) judges
    // short records.
    if (h_prev < std::max(report->horizons.back() / 8.0, 0.5)) continue;
    std::vector<int> rows;
    for (int e = 0; e < static_cast<int>(problem.experiments().size()); ++e) {
      const ExperimentData& x = problem.experiments()[static_cast<size_t>(e)];
      const std::vector<double>& t = x.trace->t;
      const int ns = problem.samples(e);
      const int m = static_cast<int>(std::upper_bound(t.begin(), t.begin() + ns, h_prev * (1 + 1e-12)) - t.begin());
      int block = problem.offset(e);
      for (int c = 0; c < 3; ++c) {
        if (!x.fit_channel[c]) continue;
        for (int i = 0; i < m; ++i) rows.push_back(block + i);
        block += ns;
      }
    }
    if (static_cast<int>(rows.size()) <= p) continue;
    const std::vector<double> se_prev =
        StandardErrorsZ(jacobian, n, p, rows, report->residual_variance);
    const double expected = std::sqrt(static_cast<double>(n) / rows.size());
    for (int k = 0; k < p; ++k) {
      ParameterEstimate& est = report->parameters[static_cast<size_t>(k)];
      const Slot& sl = problem.slots()[static_cast<size_t>(k)];
      // A frequency's information grows like T^3, not T, in any flow: its
      // SE shrinks faster than sqrt(N) by nature.
      if (sl.scenario_name == "omega_v") continue;
      const double se_z = sl.log_space ? est.std_error / est.estimate : est.std_error / sl.scale;
      if (!(se_z > 0.0) || !std::isfinite(se_z) || !std::isfinite(se_prev[static_cast<size_t>(k)])) continue;
      const double growth = se_prev[static_cast<size_t>(k)] / se_z / expected;
      if (growth > worst_growth) worst_growth = growth, worst_horizon = h_prev;
      if (growth > options.stage_consistency && est.identifiability == "ok") {
        est.identifiability = "poor";
        poor_names += (poor_names.empty() ? "" : ", ") + est.name;
      }
    }
  }
  if (poor_names.empty()) return;
  report->warnings.push_back(
      "standard errors not trustworthy for " + poor_names + ": from " +
      FormatNumber(worst_horizon, 3) + " s to " + FormatNumber(report->horizons.back(), 3) +
      " s of data they shrink " + FormatNumber(worst_growth, 3) +
      " times faster than the amount of data explains; the trajectory is too sensitive to "
      "the parameters over this trace (chaotic stick-slip), so the cost has many equally "
      "good narrow minima: fit it with \"fit\": {\"method\": \"multiple_shooting\"} (or "
      "\"auto\")");
  report->identifiable = false;
  report->se_shrink_too_fast = true;
}

}  // namespace stickslip::identify::internal
