#include "stickslip/optimize/fisher.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "stickslip/estimation/sampled_jacobian.h"
#include "stickslip/format.h"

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
    return fail("sample_rate = " + FormatNumber(sample_rate) + ": must be > 0 [Hz]");
  if (!(sigma_current >= 0.0) || !(sigma_angle >= 0.0) ||
      !std::isfinite(sigma_current) || !std::isfinite(sigma_angle))
    return fail("sigma_current, sigma_angle: must be finite and >= 0");
  if (sigma_current == 0.0 && sigma_angle == 0.0)
    return fail("sigma_current = sigma_angle = 0: no channel measured (give a noise level > 0 for at least one)");
  if (!(relative_step > 0.0 && relative_step < 0.1))
    return fail("relative_step = " + FormatNumber(relative_step) + ": must be in (0, 0.1)");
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

// The sampled outputs g(z), z = ln theta: the current samples (if measured)
// then the angle samples (if measured), unweighted, from one simulation.
class SampledOutputs : public estimation::SampledFunction {
 public:
  SampledOutputs(const Scenario& scenario, const SimulatorOptions& options,
                 const FisherOptions& fisher, std::vector<double> theta)
      : scenario_(scenario), options_(options), fisher_(fisher), theta_(std::move(theta)) {
    record_ = RecordOptions::None();
    record_.sample_times = FisherSampleTimes(scenario.t_a, fisher.sample_rate);
  }
  size_t samples() const { return record_.sample_times.size(); }
  bool use_current() const { return fisher_.sigma_current > 0.0; }
  bool use_angle() const { return fisher_.sigma_angle > 0.0; }

  int num_coordinates() const override { return static_cast<int>(theta_.size()); }
  int num_blocks() const override { return 1; }
  int num_rows() const override {
    return static_cast<int>(samples()) * (int{use_current()} + int{use_angle()});
  }
  int block_offset(int) const override { return 0; }
  bool EvaluateBlock(HybridSimulator& simulator, int, const double*, int k, double dz,
                     std::vector<double>* out, std::string* error) const override {
    Scenario sc = scenario_;
    if (k >= 0) {
      SetModelParameter(&sc.model, fisher_.parameters[static_cast<size_t>(k)],
                        theta_[static_cast<size_t>(k)] * std::exp(dz));
    }
    const SimulationResult r = simulator.Run(sc, options_, record_);
    const size_t n = samples();
    if (!r.ok || r.trajectory.size() != n) {
      *error = "simulation at " +
               (k >= 0 ? fisher_.parameters[static_cast<size_t>(k)] + " perturbed" : "the design") +
               " failed: " + r.message;
      return false;
    }
    out->clear();
    if (use_current())
      for (const Sample& s : r.trajectory) out->push_back(s.c);
    if (use_angle())
      for (const Sample& s : r.trajectory) out->push_back(s.alpha);
    return true;
  }

 private:
  const Scenario& scenario_;
  const SimulatorOptions& options_;
  const FisherOptions& fisher_;
  std::vector<double> theta_;
  RecordOptions record_;
};

// F = D^T D from the weighted Jacobian D, its ln det and the standard errors.
FisherResult FromJacobian(const Eigen::MatrixXd& d, FisherResult out) {
  const size_t p = static_cast<size_t>(d.cols());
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

FisherResult FisherAtStep(estimation::SimulatorPool& pool, const Scenario& scenario,
                          const SimulatorOptions& options, const FisherOptions& fisher) {
  FisherResult out;
  std::string error;
  if (!fisher.IsValid(&error)) {
    out.message = error;
    return out;
  }
  const size_t p = fisher.parameters.size();
  std::vector<double> theta(p);
  for (size_t j = 0; j < p; ++j) {
    GetModelParameter(scenario.model, fisher.parameters[j], &theta[j]);
    if (!(theta[j] > 0.0)) {
      out.message = fisher.parameters[j] + " = " + FormatNumber(theta[j]) +
                    ": must be > 0 for log coordinates";
      return out;
    }
  }
  const SampledOutputs g(scenario, options, fisher, theta);
  out.samples = static_cast<long>(g.samples());
  // Central differences in ln theta at the fixed step relative_step (see
  // fisher.h: no calibration, the step rule of a D-optimal design).
  estimation::DifferenceOptions diff;
  diff.method = estimation::Difference::kCentral;
  diff.relative_step = fisher.relative_step;
  estimation::SampledJacobian jacobian(diff, &pool);
  jacobian.set_stop_at_failure(true);  // a failed run fails the design point
  const size_t rows = static_cast<size_t>(g.num_rows());
  std::vector<double> j(rows * p);
  const bool ok = jacobian.Compute(g, std::vector<double>(p, 0.0).data(), nullptr, nullptr,
                                   j.data(), &error);
  out.simulations = jacobian.simulations();
  if (!ok) {
    out.message = error;
    return out;
  }
  // D(:, j) = d y / d ln theta_j, current rows then angle rows, weighted by 1/sigma.
  Eigen::MatrixXd d(rows, p);
  const size_t n = g.samples();
  for (size_t i = 0; i < rows; ++i) {
    const double sigma =
        g.use_current() && i < n ? fisher.sigma_current : fisher.sigma_angle;
    for (size_t k = 0; k < p; ++k) d(i, k) = j[i * p + k] / sigma;
  }
  return FromJacobian(d, out);
}

}  // namespace

FisherResult FisherInformation(estimation::SimulatorPool& pool, const Scenario& scenario,
                               const SimulatorOptions& options,
                               const FisherOptions& fisher) {
  FisherResult a = FisherAtStep(pool, scenario, options, fisher);
  if (!fisher.conservative || !a.ok) return a;
  FisherOptions fine = fisher;
  fine.relative_step = fisher.relative_step / 10.0;
  FisherResult b = FisherAtStep(pool, scenario, options, fine);
  const long sims = a.simulations + b.simulations;
  FisherResult& keep = (b.ok && b.log_det < a.log_det) ? b : a;
  keep.simulations = sims;
  return keep;
}

FisherResult FisherInformation(HybridSimulator& simulator, const Scenario& scenario,
                               const SimulatorOptions& options,
                               const FisherOptions& fisher) {
  estimation::SimulatorPool one(&simulator);
  return FisherInformation(one, scenario, options, fisher);
}

}  // namespace stickslip::optimize
