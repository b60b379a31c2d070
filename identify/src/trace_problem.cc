#include "trace_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stickslip::identify::internal {

double Slot::ToPhysical(double z) const { return log_space ? std::exp(z) : z * scale; }
double Slot::ToInternal(double x) const {
  if (!log_space) return x / scale;
  return x > 0.0 ? std::log(x) : -std::numeric_limits<double>::infinity();
}

estimation::DifferenceOptions Differences(const FitOptions& o, double step_target) {
  estimation::DifferenceOptions d;
  d.method = o.derivative;
  d.relative_step = o.relative_step;
  d.step_target = step_target;
  d.ridders_initial_step = o.ridders_initial_step;
  d.ridders_levels = o.ridders_levels;
  return d;
}

TraceProblem::TraceProblem(std::vector<ExperimentData> experiments,
                           std::vector<Slot> slots, const FitOptions& options)
    : experiments_(std::move(experiments)),
      slots_(std::move(slots)),
      sim_options_(options.simulator),
      pool_(options.threads),
      jacobian_(Differences(options, options.step_target), &pool_) {
  double longest = 0.0;
  for (const ExperimentData& x : experiments_) longest = std::max(longest, x.trace->t.back());
  SetHorizon(longest);
}

TraceProblem::~TraceProblem() = default;

void TraceProblem::SetHorizon(double horizon) {
  horizon_ = horizon;
  samples_.clear();
  offset_.clear();
  total_ = 0;
  for (const ExperimentData& x : experiments_) {
    const std::vector<double>& t = x.trace->t;
    // Samples within a rounding error of the horizon count as inside it.
    const double limit = horizon * (1.0 + 1e-12);
    const int n = static_cast<int>(std::upper_bound(t.begin(), t.end(), limit) - t.begin());
    samples_.push_back(n);
    offset_.push_back(total_);
    total_ += n * (static_cast<int>(x.fit_channel[0]) + static_cast<int>(x.fit_channel[1]));
  }
  last_valid_ = false;
  jacobian_valid_ = false;
  jacobian_.ResetSteps();
}

Scenario SlotScenario(const Scenario& base, int e, const std::vector<Slot>& slots,
                      const double* z) {
  Scenario s = base;
  for (size_t k = 0; k < slots.size(); ++k) {
    if (slots[k].Affects(e)) s.Set(slots[k].scenario_name, slots[k].ToPhysical(z[k]));
  }
  return s;
}

Scenario TraceProblem::ScenarioAt(int e, const double* z) const {
  return SlotScenario(experiments_[static_cast<size_t>(e)].scenario, e, slots_, z);
}

double TraceProblem::StepUnit(int k, const double* z) const {
  return slots_[static_cast<size_t>(k)].log_space ? 1.0 : std::max(std::fabs(z[k]), 1.0);
}

double TraceProblem::SignalNorm2(const double* r) const {
  double y2 = 0.0;
  for (size_t e = 0; e < experiments_.size(); ++e) {
    const ExperimentData& x = experiments_[e];
    int i = offset_[e];
    for (int c = 0; c < 2; ++c) {
      if (!x.fit_channel[c]) continue;
      const std::vector<double>& y = c == 0 ? x.trace->current : x.trace->angle;
      for (int k = 0; k < samples_[e]; ++k, ++i) {
        const double sim = y[static_cast<size_t>(k)] / x.sigma[c] - r[i];
        y2 += sim * sim;
      }
    }
  }
  return y2;
}

bool TraceProblem::EvaluateBlock(HybridSimulator& sim, int e, const double* z, int slot,
                                 double dz, std::vector<double>* out,
                                 std::string* error) const {
  std::vector<double> zz(z, z + slots_.size());
  if (slot >= 0) zz[static_cast<size_t>(slot)] += dz;
  Scenario s = ScenarioAt(e, zz.data());
  const ExperimentData& x = experiments_[static_cast<size_t>(e)];
  const int n = samples_[static_cast<size_t>(e)];
  const std::vector<double>& t = x.trace->t;
  // The run ends at the last sample used (a tiny horizon if that is t = 0).
  s.t_a = n > 0 ? std::max(t[static_cast<size_t>(n - 1)], 1e-9) : 1e-9;
  RecordOptions record = RecordOptions::None();
  record.sample_times.assign(t.begin(), t.begin() + n);
  ++simulations_;
  const SimulationResult result = sim.Run(s, sim_options_, record);
  if (!result.ok) {
    *error = "simulation failed at t = " + std::to_string(result.t_end) + " s: " +
             result.message;
    return false;
  }
  if (static_cast<int>(result.trajectory.size()) != n) {
    *error = "simulation returned " + std::to_string(result.trajectory.size()) +
             " samples, expected " + std::to_string(n);
    return false;
  }
  out->resize(static_cast<size_t>(n) *
              (static_cast<size_t>(x.fit_channel[0]) + static_cast<size_t>(x.fit_channel[1])));
  size_t i = 0;
  for (int c = 0; c < 2; ++c) {
    if (!x.fit_channel[c]) continue;
    const double w = 1.0 / x.sigma[c];
    const std::vector<double>& y = c == 0 ? x.trace->current : x.trace->angle;
    for (int k = 0; k < n; ++k) {
      const Sample& q = result.trajectory[static_cast<size_t>(k)];
      (*out)[i++] = (y[static_cast<size_t>(k)] - (c == 0 ? q.c : q.alpha)) * w;
    }
  }
  return true;
}

bool TraceProblem::Residuals(const double* z, double* r, std::string* error) {
  const size_t p = slots_.size();
  if (last_valid_ && std::equal(z, z + p, last_z_.begin())) {
    std::copy(last_r_.begin(), last_r_.end(), r);
    return true;
  }
  if (!jacobian_.Evaluate(*this, z, r, error)) {
    last_error_ = *error;
    return false;
  }
  last_z_.assign(z, z + p);
  last_r_.assign(r, r + total_);
  last_valid_ = true;
  jacobian_valid_ = false;
  return true;
}

bool TraceProblem::ResidualsAndJacobian(const double* z, double* r, double* jacobian,
                                        std::string* error) {
  const int p = num_parameters();
  const bool have_base = last_valid_ && std::equal(z, z + p, last_z_.begin());
  if (have_base && jacobian_valid_) {
    std::copy(last_r_.begin(), last_r_.end(), r);
    std::copy(last_j_.begin(), last_j_.end(), jacobian);
    return true;
  }
  if (have_base) std::copy(last_r_.begin(), last_r_.end(), r);
  if (!jacobian_.Compute(*this, z, have_base ? last_r_.data() : nullptr,
                         have_base ? nullptr : r, jacobian, error)) {
    last_error_ = *error;
    return false;
  }
  if (!have_base) {
    last_z_.assign(z, z + p);
    last_r_.assign(r, r + total_);
    last_valid_ = true;
  }
  last_j_.assign(jacobian, jacobian + static_cast<size_t>(total_) * p);
  jacobian_valid_ = true;
  return true;
}

void RobustifyResiduals(const ceres::LossFunction* loss, int n, double* residuals,
                        double* factors) {
  if (loss == nullptr) return;
  for (int i = 0; i < n; ++i) {
    const double ri = residuals[i];
    const double s = ri * ri;
    double rho[3];
    loss->Evaluate(s, rho);
    // sqrt(rho(s)) keeps the sign of r; for tiny r, r~ = r and the factor is 1.
    const double rt = s > 0.0 ? std::copysign(std::sqrt(rho[0]), ri) : ri;
    residuals[i] = rt;
    if (factors != nullptr) factors[i] = s > 0.0 ? rho[1] * ri / rt : 1.0;
  }
}

std::unique_ptr<ceres::LossFunction> MakeLoss(Loss loss, double loss_scale) {
  if (loss == Loss::kHuber) return std::make_unique<ceres::HuberLoss>(loss_scale);
  if (loss == Loss::kCauchy) return std::make_unique<ceres::CauchyLoss>(loss_scale);
  return nullptr;
}

TraceCostFunction::TraceCostFunction(TraceProblem* problem, Loss loss, double loss_scale)
    : problem_(problem), loss_(MakeLoss(loss, loss_scale)) {
  set_num_residuals(problem->num_residuals());
  mutable_parameter_block_sizes()->push_back(problem->num_parameters());
}

void TraceCostFunction::ApplyLoss(double* residuals, double* jacobian) const {
  if (!loss_) return;
  const int n = num_residuals();
  const int p = problem_->num_parameters();
  std::vector<double> factors(static_cast<size_t>(n));
  RobustifyResiduals(loss_.get(), n, residuals, factors.data());
  if (jacobian == nullptr) return;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < p; ++k) jacobian[static_cast<size_t>(i) * p + k] *= factors[static_cast<size_t>(i)];
  }
}

bool TraceCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  // Outside the box: a failed evaluation (Ceres rejects the step). Fit()
  // also gives Ceres the bounds, so this only guards the simulator.
  const double* z = parameters[0];
  for (int k = 0; k < problem_->num_parameters(); ++k) {
    const Slot& s = problem_->slots()[static_cast<size_t>(k)];
    if (!(z[k] >= s.z_lower && z[k] <= s.z_upper)) return false;
  }
  std::string error;
  bool ok;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    ok = problem_->ResidualsAndJacobian(parameters[0], residuals, jacobians[0], &error);
    if (ok) ApplyLoss(residuals, jacobians[0]);
  } else {
    ok = problem_->Residuals(parameters[0], residuals, &error);
    if (ok) ApplyLoss(residuals, nullptr);
  }
  return ok;
}

}  // namespace stickslip::identify::internal
