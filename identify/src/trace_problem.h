// identify/src/trace_problem.h — the least-squares problem behind Fit():
// fitted coordinates z -> scenarios -> simulations -> weighted residuals,
// and their finite-difference Jacobian, run in parallel.
//
// Residual layout: experiment by experiment; inside one, the current samples
// then the angle samples, each restricted to t_i <= horizon:
//   r = (y_measured - y_simulated) / sigma_channel.
#ifndef STICKSLIP_IDENTIFY_SRC_TRACE_PROBLEM_H_
#define STICKSLIP_IDENTIFY_SRC_TRACE_PROBLEM_H_

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "stickslip/estimation/sampled_jacobian.h"
#include "stickslip/estimation/simulator_pool.h"
#include "stickslip/identify/fit.h"

namespace stickslip::identify::internal {

// One fitted coordinate.
struct Slot {
  std::string name;           // as reported: "mu", "c0[1]"
  std::string scenario_name;  // as Scenario::Set takes it
  int experiment{-1};         // -1: shared by all experiments
  bool log_space{false};
  // Linear space: z = x / scale, scale = |initial| (1 if the guess is 0), so
  // that every z is of order 1 whatever the unit (b_m ~ 1e-4, mu ~ 1).
  double scale{1.0};
  double lower{0.0}, upper{0.0};      // physical bounds (may be infinite)
  double z_lower{0.0}, z_upper{0.0};  // the same in z
  double initial{0.0};                // physical
  bool Affects(int e) const { return experiment < 0 || experiment == e; }
  double ToPhysical(double z) const;
  double ToInternal(double x) const;
};

// The finite differences of a fit's options, with the given step target.
estimation::DifferenceOptions Differences(const FitOptions& o, double step_target);

// `base` (experiment e's scenario) with the slots that affect e set from z.
Scenario SlotScenario(const Scenario& base, int e, const std::vector<Slot>& slots,
                      const double* z);

// One experiment as the problem sees it.
struct ExperimentData {
  Scenario scenario;     // voltage already replaced by a recorded one
  const Trace* trace{nullptr};
  bool fit_channel[2]{false, false};  // current, angle
  double sigma[2]{1.0, 1.0};          // current [A], angle [rad]
};

// The residual vector as a SampledFunction: one block per experiment, the
// finite-difference Jacobian from estimation::SampledJacobian (perturbed runs
// in parallel on one simulator per thread, steps calibrated per horizon).
class TraceProblem : public estimation::SampledFunction {
 public:
  TraceProblem(std::vector<ExperimentData> experiments, std::vector<Slot> slots,
               const FitOptions& options);
  ~TraceProblem() override;

  // Uses the samples with t_i <= horizon (every experiment) from now on.
  void SetHorizon(double horizon);
  double horizon() const { return horizon_; }
  int num_parameters() const { return static_cast<int>(slots_.size()); }
  int num_residuals() const { return total_; }
  // Offset and count of experiment e's residuals; samples of a channel.
  int offset(int e) const { return offset_[static_cast<size_t>(e)]; }
  int samples(int e) const { return samples_[static_cast<size_t>(e)]; }
  const std::vector<ExperimentData>& experiments() const { return experiments_; }
  const std::vector<Slot>& slots() const { return slots_; }
  void set_sigma(int e, int channel, double sigma) {
    experiments_[static_cast<size_t>(e)].sigma[channel] = sigma;
    last_valid_ = false;
    jacobian_valid_ = false;
  }

  // The scenario of experiment e at z (t_a not set).
  Scenario ScenarioAt(int e, const double* z) const;

  // Weighted residuals at z (size num_residuals()). False with *error if a
  // simulation failed.
  bool Residuals(const double* z, double* r, std::string* error);
  // Residuals and the row-major N x P Jacobian dr/dz.
  bool ResidualsAndJacobian(const double* z, double* r, double* jacobian,
                            std::string* error);

  long simulations() const { return simulations_.load(); }
  const std::string& last_error() const { return last_error_; }

  // estimation::SampledFunction: experiment e is block e.
  int num_coordinates() const override { return num_parameters(); }
  int num_blocks() const override { return static_cast<int>(experiments_.size()); }
  int num_rows() const override { return total_; }
  int block_offset(int e) const override { return offset(e); }
  bool DependsOn(int e, int k) const override {
    return slots_[static_cast<size_t>(k)].Affects(e);
  }
  double lower(int k) const override { return slots_[static_cast<size_t>(k)].z_lower; }
  double upper(int k) const override { return slots_[static_cast<size_t>(k)].z_upper; }
  // 1 in log space (z = ln theta is relative already), max(|z|, 1) in
  // linear space (z = x / |initial|).
  double StepUnit(int k, const double* z) const override;
  // The simulated traces in weighted units: y / sigma - r.
  double SignalNorm2(const double* r) const override;
  // Simulates experiment e at z (with z[k] += dz) into out: its residuals.
  bool EvaluateBlock(HybridSimulator& sim, int e, const double* z, int k, double dz,
                     std::vector<double>* out, std::string* error) const override;

 private:
  std::vector<ExperimentData> experiments_;
  std::vector<Slot> slots_;
  SimulatorOptions sim_options_;
  estimation::SimulatorPool pool_;
  estimation::SampledJacobian jacobian_;
  double horizon_{0.0};
  std::vector<int> samples_;  // per experiment: samples with t <= horizon
  std::vector<int> offset_;   // per experiment: first residual
  int total_{0};
  mutable std::atomic<long> simulations_{0};
  std::string last_error_;
  // Cache of the last unperturbed evaluation (Ceres evaluates the cost at a
  // trial point, then the Jacobian at the same point if the step is taken).
  bool last_valid_{false};
  bool jacobian_valid_{false};  // last_j_ belongs to last_z_
  std::vector<double> last_z_, last_r_, last_j_;
};

// The robust loss per residual: r~ = sgn(r) sqrt(rho(r^2)) in place, and
// factors[i] = dr~/dr (rho'(r^2) r / r~; 1 for r = 0), by which row i of a
// Jacobian is scaled. factors may be nullptr. Nothing when loss is nullptr.
void RobustifyResiduals(const ceres::LossFunction* loss, int n, double* residuals,
                        double* factors);

// The loss function of a FitOptions::loss (nullptr for kNone).
std::unique_ptr<ceres::LossFunction> MakeLoss(Loss loss, double loss_scale);

// The Ceres view of a TraceProblem: one residual block over all samples,
// one parameter block z. The robust loss is applied per residual here (a
// Ceres LossFunction would act on the whole block): r~ = sgn(r) sqrt(rho(r^2)),
// dr~/dz = rho'(r^2) r / r~ dr/dz, so that 1/2 sum r~^2 = 1/2 sum rho(r^2).
class TraceCostFunction : public ceres::CostFunction {
 public:
  TraceCostFunction(TraceProblem* problem, Loss loss, double loss_scale);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  void ApplyLoss(double* residuals, double* jacobian) const;
  TraceProblem* problem_;
  std::unique_ptr<ceres::LossFunction> loss_;
};

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_TRACE_PROBLEM_H_
