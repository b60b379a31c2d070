#include "stickslip/optimize/fisher.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>

namespace stickslip::optimize {

bool FisherOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (parameters.empty()) return fail("fisher.parameters: empty");
  ModelParameters probe;
  for (const std::string& name : parameters) {
    double v = 0.0;
    if (!GetModelParameter(probe, name, &v))
      return fail("fisher.parameters: \"" + name + "\" is not a model parameter");
  }
  if (!(sample_rate > 0.0) || !std::isfinite(sample_rate))
    return fail("sample_rate = " + std::to_string(sample_rate) + ": must be > 0 [Hz]");
  if (!(sigma_current >= 0.0) || !(sigma_angle >= 0.0) ||
      !std::isfinite(sigma_current) || !std::isfinite(sigma_angle))
    return fail("sigma_current, sigma_angle: must be finite and >= 0");
  if (sigma_current == 0.0 && sigma_angle == 0.0)
    return fail("sigma_current = sigma_angle = 0: no channel measured (give a noise level > 0 for at least one)");
  if (!(relative_step > 0.0 && relative_step < 0.1))
    return fail("relative_step = " + std::to_string(relative_step) + ": must be in (0, 0.1)");
  return true;
}

std::vector<double> FisherSampleTimes(double t_a, double sample_rate) {
  std::vector<double> t;
  const long n = static_cast<long>(std::floor(t_a * sample_rate + 1e-9));
  t.reserve(static_cast<size_t>(n) + 1);
  for (long i = 0; i <= n; ++i) t.push_back(std::min(i / sample_rate, t_a));
  return t;
}

namespace {
FisherResult FisherAtStep(HybridSimulator& simulator, const Scenario& scenario,
                          const SimulatorOptions& options, const FisherOptions& fisher);
}  // namespace

FisherResult FisherInformation(HybridSimulator& simulator, const Scenario& scenario,
                               const SimulatorOptions& options,
                               const FisherOptions& fisher) {
  FisherResult a = FisherAtStep(simulator, scenario, options, fisher);
  if (!fisher.conservative || !a.ok) return a;
  FisherOptions fine = fisher;
  fine.relative_step = fisher.relative_step / 10.0;
  FisherResult b = FisherAtStep(simulator, scenario, options, fine);
  const long sims = a.simulations + b.simulations;
  FisherResult& keep = (b.ok && b.log_det < a.log_det) ? b : a;
  keep.simulations = sims;
  return keep;
}

namespace {
FisherResult FisherAtStep(HybridSimulator& simulator, const Scenario& scenario,
                          const SimulatorOptions& options, const FisherOptions& fisher) {
  FisherResult out;
  std::string error;
  if (!fisher.IsValid(&error)) {
    out.message = error;
    return out;
  }
  RecordOptions record = RecordOptions::None();
  record.sample_times = FisherSampleTimes(scenario.t_a, fisher.sample_rate);
  const size_t n = record.sample_times.size();
  const size_t p = fisher.parameters.size();
  out.samples = static_cast<long>(n);
  const double h = fisher.relative_step;
  // D(:, j) = d y / d ln theta_j, current rows then angle rows, weighted by 1/sigma.
  const bool use_c = fisher.sigma_current > 0.0, use_a = fisher.sigma_angle > 0.0;
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero((use_c ? n : 0) + (use_a ? n : 0), p);
  for (size_t j = 0; j < p; ++j) {
    double theta = 0.0;
    GetModelParameter(scenario.model, fisher.parameters[j], &theta);
    if (!(theta > 0.0)) {
      out.message = fisher.parameters[j] + " = " + std::to_string(theta) +
                    ": must be > 0 for log coordinates";
      return out;
    }
    std::vector<Sample> side[2];
    for (int s = 0; s < 2; ++s) {
      Scenario sc = scenario;
      SetModelParameter(&sc.model, fisher.parameters[j],
                        theta * std::exp(s == 0 ? h : -h));
      SimulationResult r = simulator.Run(sc, options, record);
      ++out.simulations;
      if (!r.ok || r.trajectory.size() != n) {
        out.message = "simulation at " + fisher.parameters[j] + " perturbed failed: " +
                      r.message;
        return out;
      }
      side[s] = std::move(r.trajectory);
    }
    size_t row = 0;
    if (use_c)
      for (size_t i = 0; i < n; ++i)
        d(row++, j) = (side[0][i].c - side[1][i].c) / (2.0 * h) / fisher.sigma_current;
    if (use_a)
      for (size_t i = 0; i < n; ++i)
        d(row++, j) = (side[0][i].alpha - side[1][i].alpha) / (2.0 * h) / fisher.sigma_angle;
  }
  const Eigen::MatrixXd f = d.transpose() * d;
  out.information.assign(p, std::vector<double>(p, 0.0));
  for (size_t a = 0; a < p; ++a)
    for (size_t b = 0; b < p; ++b) out.information[a][b] = f(a, b);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(f);
  const Eigen::VectorXd lambda = eig.eigenvalues();
  if (!(lambda.minCoeff() > 0.0)) {
    out.log_det = -std::numeric_limits<double>::infinity();
    out.relative_std_errors.assign(p, std::numeric_limits<double>::infinity());
    out.ok = true;
    out.message = "Fisher information is singular: some parameter combination is not identifiable";
    return out;
  }
  out.log_det = lambda.array().log().sum();
  const Eigen::MatrixXd cov =
      eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  for (size_t a = 0; a < p; ++a) out.relative_std_errors.push_back(std::sqrt(cov(a, a)));
  out.ok = true;
  out.message = "ok";
  return out;
}
}  // namespace

}  // namespace stickslip::optimize
