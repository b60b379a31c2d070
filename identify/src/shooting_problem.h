// identify/src/shooting_problem.h — the least-squares problem of a
// multiple-shooting fit (stickslip/identify/shooting.h): coordinates, window
// simulations, their block-sparse finite-difference Jacobian, and the Ceres
// residual blocks that read them.
//
// Coordinates: x = (z, s_0, s_1, ...): z the fitted parameters as in single
// shooting (Slot), s_w window w's start state in units of the state scales
// about its data value: alpha = alpha_data + s_alpha u_alpha, omega likewise
// (slip starts only), c = c_data + s_c u_c.
//
// Rows of g (the SampledFunction): window by window, the weighted data
// residuals of its samples (current, then angle, as in TraceProblem: the
// sensor model applied to the window's simulation, the encoder's run
// weights; the delay as a delayed voltage, WindowScenario), then,
// if the window has a successor, its end state as e = (x(t_end) - data
// state of the next window) / scales (3 values). The continuity residual of
// window w is (e_w - s_{w+1}) / kappa, formed by ContinuityCost (with
// omega's s = 0 for a successor that starts in stick).
#ifndef STICKSLIP_IDENTIFY_SRC_SHOOTING_PROBLEM_H_
#define STICKSLIP_IDENTIFY_SRC_SHOOTING_PROBLEM_H_

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "shooting_windows.h"
#include "stickslip/estimation/sampled_jacobian.h"
#include "stickslip/estimation/simulator_pool.h"
#include "stickslip/identify/fit_options.h"
#include "stickslip/identify/sensors.h"
#include "stickslip/identify/shooting.h"
#include "trace_problem.h"

namespace stickslip::identify::internal {

struct Window {
  WindowPlan plan;
  int experiment{0};
  double t0{0.0}, t1{0.0};  // simulated span [s]
  int samples{0};           // residual samples
  int data_rows{0};         // samples x fitted channels
  bool has_next{false};     // continuity into the next window
  int state_offset{0};      // first state coordinate in x
  int state_size{3};        // 2 (stick start: alpha, c) or 3
  int block_offset{0};      // first row of g
  // Index of component j (0 alpha, 1 omega, 2 c) in the window's state
  // block, -1 for omega of a stick start.
  int Component(int j) const { return state_size == 3 ? j : (j == 0 ? 0 : (j == 2 ? 1 : -1)); }
};

// State scales (alpha [rad], omega [rad/s], c [A]) of an experiment: the
// angle's noise sd (1e-3 rad if the angle is not fitted), that sd over
// 10 ms, the current's noise sd (1e-2 A if not fitted).
std::array<double, 3> StateScales(const ExperimentData& x);

// How stick is recognised in experiment x's angle (shooting.h): runs of
// stick_min_duration, the range of 6 noise sd.
StuckOptions StuckOptionsFor(const ExperimentData& x, const MultipleShootingOptions& options);

// The windows of every experiment at nominal length `window` [s] (or at
// the nominal boundaries (*boundaries)[e] if given), initial states from
// the data; a channel that is not recorded (or not fitted) is taken from a
// simulation of the experiment at z. False with *error if that simulation
// fails.
bool PlanAllWindows(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                    const std::vector<double>& z, double window, const FitOptions& options,
                    std::vector<std::vector<WindowPlan>>* plans, std::string* error,
                    const std::vector<std::vector<double>>* boundaries = nullptr);

class ShootingProblem : public estimation::SampledFunction {
 public:
  // windows[e]: the plans of experiment e; scales[e]: its state scales.
  ShootingProblem(std::vector<ExperimentData> experiments, std::vector<Slot> slots,
                  const std::vector<std::vector<WindowPlan>>& windows,
                  const std::vector<std::array<double, 3>>& scales, const FitOptions& options);
  ~ShootingProblem() override;

  int num_parameters() const { return static_cast<int>(slots_.size()); }
  int num_windows() const { return static_cast<int>(windows_.size()); }
  int num_states() const { return states_; }
  int num_data_rows() const { return data_rows_; }
  int num_continuity_rows() const;
  const std::vector<Window>& windows() const { return windows_; }
  const std::vector<Slot>& slots() const { return slots_; }
  const std::vector<ExperimentData>& experiments() const { return experiments_; }
  const std::array<double, 3>& scales(int e) const { return scales_[static_cast<size_t>(e)]; }
  void set_sigma(int e, int channel, double sigma);
  // Residual weight of sample i of a channel (0 drops it: an outlier).
  void set_weight(int e, int channel, int i, double w);

  // The state of window w at x: alpha, omega, c.
  void StateAt(int w, const double* x, double state[3]) const;
  // The sensor model of experiment e at x.
  SensorModel SensorsAt(int e, const double* x) const;
  // The scenario of window w at x: its experiment's at z, the voltage
  // delayed by the sensors' delay and shifted to the window's start, the
  // window's start state, t_a its span.
  Scenario WindowScenario(int w, const double* x) const;

  // g(x) (num_rows) and, if asked, its Jacobian by window, cached for the
  // last x. False with *error if a simulation failed.
  bool Evaluate(const double* x, bool jacobian, std::string* error);
  const std::vector<double>& g() const { return g_; }
  const std::vector<estimation::BlockJacobian>& jacobian() const { return blocks_; }
  const std::vector<double>& evaluated_at() const { return last_x_; }
  bool evaluated() const { return last_valid_; }
  // Forgets the calibrated steps (every continuity solve calibrates anew).
  void ResetSteps() { jacobian_.ResetSteps(); }

  long simulations() const { return simulations_.load(); }

  // estimation::SampledFunction: window w is block w.
  int num_coordinates() const override { return num_parameters() + states_; }
  int num_blocks() const override { return num_windows(); }
  int num_rows() const override { return rows_; }
  int block_offset(int w) const override { return windows_[static_cast<size_t>(w)].block_offset; }
  bool DependsOn(int w, int k) const override;
  double lower(int k) const override;
  double upper(int k) const override;
  double StepUnit(int k, const double* x) const override;
  double SignalNorm2(const double* g) const override;
  bool LocalStepCalibration() const override { return true; }
  double BlockSignalNorm2(int w, const double* g_block) const override;
  // The offsets and the current gain act on the readings only (as in
  // TraceProblem): their columns follow from the residuals.
  bool ColumnFromBase(int w, int k) const override;
  void BaseColumn(int w, int k, const double* x, const double* base,
                  double* column) const override;
  bool EvaluateBlock(HybridSimulator& sim, int w, const double* x, int k, double dx,
                     std::vector<double>* out, std::string* error) const override;

  // The states (alpha, omega, c) of the joined window trajectories at x of
  // experiment e at `times` (increasing, inside the trace): each from the
  // window that holds it. False with *error on failure.
  bool TrajectoryStates(int e, const std::vector<double>& times, const double* x,
                        std::vector<std::array<double, 3>>* states, std::string* error) const;

  // The simulation of window w at x at its sample times, appended: the
  // sensed readings (current, angle; the voltage that drives it) to *trace,
  // the states (time from the trace's origin) to *samples. False with
  // *error on failure.
  bool AppendWindowTrace(HybridSimulator& sim, int w, const double* x, Trace* trace,
                         std::vector<Sample>* samples, std::string* error) const;

 private:
  // Window w at x (with x[k] += dx), sampled at its sample times (or at
  // `times`, relative to the window's start, if given) and, if with_end, at
  // its end.
  bool RunWindow(HybridSimulator& sim, int w, const double* x, int k, double dx,
                 bool with_end, SimulationResult* result, std::string* error,
                 const std::vector<double>* times = nullptr) const;

  std::vector<ExperimentData> experiments_;
  std::vector<Slot> slots_;
  std::vector<std::array<double, 3>> scales_;
  std::vector<Window> windows_;
  int states_{0};
  int rows_{0};
  int data_rows_{0};
  SimulatorOptions sim_options_;
  estimation::SimulatorPool pool_;
  estimation::SampledJacobian jacobian_;
  mutable std::atomic<long> simulations_{0};
  bool last_valid_{false};
  bool blocks_valid_{false};
  std::vector<double> last_x_, g_;
  std::vector<estimation::BlockJacobian> blocks_;
};

// The Ceres problem over a ShootingProblem: parameter blocks z (the fitted
// parameters) and one per window state, pointing into x; one residual block
// per window (its data) and one per continuity. The simulations of every
// window run together in the evaluation callback, before Ceres asks the
// blocks.
class ShootingCeres : public ceres::EvaluationCallback {
 public:
  // x: the full coordinate vector (kept by the caller; Ceres writes the
  // current point into it before each evaluation). `fixed`: a parameter
  // index held constant (profile likelihood), -1 none.
  ShootingCeres(ShootingProblem* problem, std::vector<double>* x, double kappa, Loss loss,
                double loss_scale, int fixed);
  ~ShootingCeres() override;
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;
  ceres::Problem& problem() { return *problem_; }
  bool failed() const { return failed_; }
  const std::string& error() const { return error_; }

 private:
  ShootingProblem* shooting_;
  std::vector<double>* x_;
  std::unique_ptr<ceres::LossFunction> loss_;
  std::unique_ptr<ceres::Problem> problem_;
  bool failed_{false};
  std::string error_;
};

}  // namespace stickslip::identify::internal

#endif  // STICKSLIP_IDENTIFY_SRC_SHOOTING_PROBLEM_H_
