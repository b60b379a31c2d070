#include "shooting_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stickslip::identify::internal {

namespace {

const double kInf = std::numeric_limits<double>::infinity();

int FittedChannels(const ExperimentData& x) {
  return static_cast<int>(x.fit_channel[0]) + static_cast<int>(x.fit_channel[1]);
}

// The simulation of experiment x at z from its initial state, at the trace
// times (for the channels the data lack).
bool FallbackFor(const ExperimentData& x, int e, const std::vector<Slot>& slots,
                 const std::vector<double>& z, const SimulatorOptions& options,
                 FallbackStates* out, std::string* error) {
  Scenario s = SlotScenario(x.scenario, e, slots, z.data());
  s.t_a = std::max(x.trace->t.back(), 1e-9);
  RecordOptions record = RecordOptions::None();
  record.sample_times = x.trace->t;
  const SimulationResult r = Simulate(s, options, record);
  if (!r.ok || r.trajectory.size() != x.trace->t.size()) {
    *error = "simulation at the start point failed: " + r.message;
    return false;
  }
  for (const Sample& q : r.trajectory) {
    out->alpha.push_back(q.alpha);
    out->omega.push_back(q.omega);
    out->c.push_back(q.c);
  }
  return true;
}

}  // namespace

std::array<double, 3> StateScales(const ExperimentData& x) {
  const double s_alpha = x.fit_channel[1] ? x.sigma[1] : 1e-3;
  return {s_alpha, s_alpha / 0.01, x.fit_channel[0] ? x.sigma[0] : 1e-2};
}

StuckOptions StuckOptionsFor(const ExperimentData& x, const MultipleShootingOptions& options) {
  const std::vector<double>& t = x.trace->t;
  const double dt = t.size() > 1 ? (t.back() - t.front()) / static_cast<double>(t.size() - 1) : 1.0;
  StuckOptions o;
  o.min_samples = std::max(2, static_cast<int>(std::lround(options.stick_min_duration / dt)));
  double scale = 0.0;
  for (double a : x.trace->angle) scale = std::max(scale, std::fabs(a));
  o.range = StuckRange(
      StuckNoiseSigma(x.trace->angle, x.fit_channel[1] ? x.sigma[1] : 0.0), scale);
  return o;
}

bool PlanAllWindows(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                    const std::vector<double>& z, double window, const FitOptions& options,
                    std::vector<std::vector<WindowPlan>>* plans, std::string* error,
                    const std::vector<std::vector<double>>* boundaries) {
  plans->clear();
  for (size_t e = 0; e < data.size(); ++e) {
    const ExperimentData& x = data[e];
    // The channels the fit uses, read back into states through the
    // sensors at z: c = (reading - offset) / gain, alpha = reading - offset
    // - bias.
    const SensorModel m = SlotSensors(x.sensors, static_cast<int>(e), slots, z.data());
    Trace seen;
    seen.t = x.trace->t;
    if (x.fit_channel[0]) {
      for (double y : x.trace->current) seen.current.push_back((y - m.current_offset) / m.current_gain);
    }
    if (x.fit_channel[1]) {
      for (double y : x.trace->angle) seen.angle.push_back(y - SensedAngle(m, 0.0));
    }
    FallbackStates fallback;
    if (!(x.fit_channel[0] && x.fit_channel[1]) &&
        !FallbackFor(x, static_cast<int>(e), slots, z, options.simulator, &fallback, error)) {
      return false;
    }
    WindowPlanOptions wo;
    wo.window = window;
    if (boundaries != nullptr) wo.boundaries = (*boundaries)[e];
    wo.stuck = StuckOptionsFor(x, options.shooting);
    wo.margin = wo.stuck.min_samples;
    plans->push_back(PlanWindows(seen, wo, fallback));
  }
  return true;
}

ShootingProblem::ShootingProblem(std::vector<ExperimentData> experiments,
                                 std::vector<Slot> slots,
                                 const std::vector<std::vector<WindowPlan>>& windows,
                                 const std::vector<std::array<double, 3>>& scales,
                                 const FitOptions& options)
    : experiments_(std::move(experiments)),
      slots_(std::move(slots)),
      scales_(scales),
      sim_options_(options.simulator),
      pool_(options.threads),
      jacobian_(Differences(options, options.shooting.step_target), &pool_) {
  int offset = static_cast<int>(slots_.size());
  for (size_t e = 0; e < experiments_.size(); ++e) {
    const ExperimentData& x = experiments_[e];
    const std::vector<double>& t = x.trace->t;
    const std::vector<WindowPlan>& plans = windows[e];
    for (size_t k = 0; k < plans.size(); ++k) {
      Window w;
      w.plan = plans[k];
      w.experiment = static_cast<int>(e);
      w.has_next = k + 1 < plans.size();
      w.t0 = t[static_cast<size_t>(w.plan.first)];
      w.t1 = w.has_next ? t[static_cast<size_t>(w.plan.end)] : t.back();
      w.samples = w.plan.end - w.plan.first;
      w.data_rows = w.samples * FittedChannels(x);
      w.state_size = w.plan.stick ? 2 : 3;
      w.state_offset = offset;
      offset += w.state_size;
      w.block_offset = rows_;
      rows_ += w.data_rows + (w.has_next ? 3 : 0);
      data_rows_ += w.data_rows;
      windows_.push_back(w);
    }
  }
  states_ = offset - static_cast<int>(slots_.size());
}

ShootingProblem::~ShootingProblem() = default;

int ShootingProblem::num_continuity_rows() const { return rows_ - data_rows_; }

void ShootingProblem::set_sigma(int e, int channel, double sigma) {
  experiments_[static_cast<size_t>(e)].sigma[channel] = sigma;
  last_valid_ = false;
  blocks_valid_ = false;
}

void ShootingProblem::set_weight(int e, int channel, int i, double w) {
  ExperimentData& x = experiments_[static_cast<size_t>(e)];
  std::vector<double>& weights = x.weight[channel];
  if (weights.empty()) weights.assign(x.trace->size(), 1.0);
  weights[static_cast<size_t>(i)] = w;
  last_valid_ = false;
  blocks_valid_ = false;
}

void ShootingProblem::StateAt(int w, const double* x, double state[3]) const {
  const Window& win = windows_[static_cast<size_t>(w)];
  const std::array<double, 3>& s = scales_[static_cast<size_t>(win.experiment)];
  const double data[3] = {win.plan.alpha, win.plan.omega, win.plan.c};
  for (int j = 0; j < 3; ++j) {
    const int c = win.Component(j);
    state[j] = c < 0 ? 0.0 : data[j] + s[static_cast<size_t>(j)] * x[win.state_offset + c];
  }
}

Scenario ShootingProblem::WindowScenario(int w, const double* x) const {
  const Window& win = windows_[static_cast<size_t>(w)];
  Scenario s = SlotScenario(experiments_[static_cast<size_t>(win.experiment)].scenario,
                            win.experiment, slots_, x);
  // The sensors' delay: the state the samples show is driven by the
  // voltage `delay` earlier (as for an estimated start, SimulateSensed).
  s.voltage = ShiftedVoltage(DelayedVoltage(s.voltage, SensorsAt(win.experiment, x).delay),
                             win.t0, win.t1);
  double state[3];
  StateAt(w, x, state);
  s.initial.alpha0 = state[0];
  s.initial.omega0 = state[1];
  s.initial.c0 = state[2];
  s.t_a = std::max(win.t1 - win.t0, 1e-9);
  return s;
}

SensorModel ShootingProblem::SensorsAt(int e, const double* x) const {
  return SlotSensors(experiments_[static_cast<size_t>(e)].sensors, e, slots_, x);
}

bool ShootingProblem::ColumnFromBase(int w, int k) const {
  const Slot& s = slots_[static_cast<size_t>(k)];
  return k < num_parameters() && s.sensor &&
         s.Affects(windows_[static_cast<size_t>(w)].experiment) && s.scenario_name != "delay";
}

void ShootingProblem::BaseColumn(int w, int k, const double* x, const double* base,
                                 double* column) const {
  const Window& win = windows_[static_cast<size_t>(w)];
  const Slot& s = slots_[static_cast<size_t>(k)];
  SensorColumn(s, SensorsAt(win.experiment, x), s.log_space ? s.ToPhysical(x[k]) : s.scale,
               experiments_[static_cast<size_t>(win.experiment)], win.plan.first, win.samples,
               base, column);
  // The end state is the simulation's, which the sensors do not touch.
  for (int j = 0; win.has_next && j < 3; ++j) column[win.data_rows + j] = 0.0;
}

bool ShootingProblem::DependsOn(int w, int k) const {
  const Window& win = windows_[static_cast<size_t>(w)];
  if (k < num_parameters()) return slots_[static_cast<size_t>(k)].Affects(win.experiment);
  return k >= win.state_offset && k < win.state_offset + win.state_size;
}

double ShootingProblem::lower(int k) const {
  return k < num_parameters() ? slots_[static_cast<size_t>(k)].z_lower : -kInf;
}

double ShootingProblem::upper(int k) const {
  return k < num_parameters() ? slots_[static_cast<size_t>(k)].z_upper : kInf;
}

double ShootingProblem::StepUnit(int k, const double* x) const {
  if (k >= num_parameters()) return 1.0;  // one state scale
  return slots_[static_cast<size_t>(k)].log_space ? 1.0 : std::max(std::fabs(x[k]), 1.0);
}

double ShootingProblem::BlockSignalNorm2(int w, const double* g_block) const {
  // The simulated traces in weighted units, y / sigma - r (the end-state
  // rows are not signal).
  const Window& win = windows_[static_cast<size_t>(w)];
  const ExperimentData& x = experiments_[static_cast<size_t>(win.experiment)];
  double y2 = 0.0;
  int i = 0;
  for (int c = 0; c < 2; ++c) {
    if (!x.fit_channel[c]) continue;
    const std::vector<double>& y = c == 0 ? x.trace->current : x.trace->angle;
    for (int k = win.plan.first; k < win.plan.end; ++k, ++i) {
      const double sim = y[static_cast<size_t>(k)] * x.Weight(c, k) / x.sigma[c] - g_block[i];
      y2 += sim * sim;
    }
  }
  return y2;
}

double ShootingProblem::SignalNorm2(const double* g) const {
  double y2 = 0.0;
  for (int w = 0; w < num_windows(); ++w) y2 += BlockSignalNorm2(w, g + block_offset(w));
  return y2;
}

bool ShootingProblem::RunWindow(HybridSimulator& sim, int w, const double* x, int k,
                                double dx, bool with_end, SimulationResult* result,
                                std::string* error, const std::vector<double>* times) const {
  const Window& win = windows_[static_cast<size_t>(w)];
  // Only the coordinates this window reads: z, then its state.
  std::vector<double> xx(x, x + num_coordinates());
  if (k >= 0) xx[static_cast<size_t>(k)] += dx;
  const Scenario s = WindowScenario(w, xx.data());
  const std::vector<double>& t = experiments_[static_cast<size_t>(win.experiment)].trace->t;
  RecordOptions record = RecordOptions::None();
  record.sample_times.reserve(static_cast<size_t>(win.samples) + 1);
  for (int i = win.plan.first; times == nullptr && i < win.plan.end; ++i) {
    record.sample_times.push_back(t[static_cast<size_t>(i)] - win.t0);
  }
  if (times != nullptr) record.sample_times = *times;
  if (with_end) record.sample_times.push_back(s.t_a);
  ++simulations_;
  *result = sim.Run(s, sim_options_, record);
  const size_t expected = record.sample_times.size();
  if (!result->ok) {
    *error = "window at t = " + std::to_string(win.t0) + " s: simulation failed at t = " +
             std::to_string(win.t0 + result->t_end) + " s: " + result->message;
    return false;
  }
  if (result->trajectory.size() != expected) {
    *error = "window at t = " + std::to_string(win.t0) + " s: simulation returned " +
             std::to_string(result->trajectory.size()) + " samples, expected " +
             std::to_string(expected);
    return false;
  }
  return true;
}

bool ShootingProblem::EvaluateBlock(HybridSimulator& sim, int w, const double* x, int k,
                                    double dx, std::vector<double>* out,
                                    std::string* error) const {
  const Window& win = windows_[static_cast<size_t>(w)];
  SimulationResult result;
  if (!RunWindow(sim, w, x, k, dx, win.has_next, &result, error)) return false;
  const ExperimentData& data = experiments_[static_cast<size_t>(win.experiment)];
  std::vector<double> xx(x, x + num_parameters());
  if (k >= 0 && k < num_parameters()) xx[static_cast<size_t>(k)] += dx;
  const SensorModel m = SensorsAt(win.experiment, xx.data());
  out->resize(static_cast<size_t>(win.data_rows + (win.has_next ? 3 : 0)));
  size_t i = 0;
  for (int c = 0; c < 2; ++c) {
    if (!data.fit_channel[c]) continue;
    const double inv = 1.0 / data.sigma[c];
    const std::vector<double>& y = c == 0 ? data.trace->current : data.trace->angle;
    for (int j = 0; j < win.samples; ++j) {
      const Sample& q = result.trajectory[static_cast<size_t>(j)];
      const int at = win.plan.first + j;
      const double reading = c == 0 ? SensedCurrent(m, q.c) : SensedAngle(m, q.alpha);
      (*out)[i++] = (y[static_cast<size_t>(at)] - reading) * inv * data.Weight(c, at);
    }
  }
  if (win.has_next) {
    const Window& next = windows_[static_cast<size_t>(w + 1)];
    const std::array<double, 3>& s = scales_[static_cast<size_t>(win.experiment)];
    const Sample& end = result.trajectory.back();
    (*out)[i++] = (end.alpha - next.plan.alpha) / s[0];
    (*out)[i++] = (end.omega - next.plan.omega) / s[1];
    (*out)[i++] = (end.c - next.plan.c) / s[2];
  }
  return true;
}

bool ShootingProblem::Evaluate(const double* x, bool jacobian, std::string* error) {
  const size_t n = static_cast<size_t>(num_coordinates());
  const bool same = last_valid_ && std::equal(x, x + n, last_x_.begin());
  if (same && (!jacobian || blocks_valid_)) return true;
  if (!jacobian) {
    g_.resize(static_cast<size_t>(rows_));
    last_valid_ = false;
    if (!jacobian_.Evaluate(*this, x, g_.data(), error)) return false;
    last_x_.assign(x, x + n);
    last_valid_ = true;
    blocks_valid_ = false;
    return true;
  }
  if (!same) g_.resize(static_cast<size_t>(rows_));
  std::vector<double> base = same ? g_ : std::vector<double>(static_cast<size_t>(rows_));
  last_valid_ = false;
  if (!jacobian_.ComputeBlocks(*this, x, same ? base.data() : nullptr,
                               same ? nullptr : base.data(), &blocks_, error)) {
    return false;
  }
  g_ = std::move(base);
  last_x_.assign(x, x + n);
  last_valid_ = true;
  blocks_valid_ = true;
  return true;
}

bool ShootingProblem::TrajectoryStates(int e, const std::vector<double>& times,
                                       const double* x,
                                       std::vector<std::array<double, 3>>* states,
                                       std::string* error) const {
  HybridSimulator sim;
  states->clear();
  size_t i = 0;
  for (int w = 0; w < num_windows() && i < times.size(); ++w) {
    const Window& win = windows_[static_cast<size_t>(w)];
    if (win.experiment != e) continue;
    std::vector<double> local;
    while (i < times.size() && (times[i] < win.t1 || !win.has_next)) {
      local.push_back(std::max(times[i] - win.t0, 0.0));
      ++i;
    }
    if (local.empty()) continue;
    SimulationResult r;
    if (!RunWindow(sim, w, x, -1, 0.0, false, &r, error, &local)) return false;
    for (const Sample& q : r.trajectory) states->push_back({q.alpha, q.omega, q.c});
  }
  return states->size() == times.size();
}

bool ShootingProblem::AppendWindowTrace(HybridSimulator& sim, int w, const double* x,
                                        Trace* trace, std::vector<Sample>* samples,
                                        std::string* error) const {
  const Window& win = windows_[static_cast<size_t>(w)];
  SimulationResult result;
  if (!RunWindow(sim, w, x, -1, 0.0, false, &result, error)) return false;
  const SensorModel m = SensorsAt(win.experiment, x);
  for (Sample q : result.trajectory) {
    trace->t.push_back(q.t + win.t0);
    trace->current.push_back(SensedCurrent(m, q.c));
    trace->angle.push_back(SensedAngle(m, q.alpha));
    trace->voltage.push_back(q.v);
    q.t += win.t0;
    samples->push_back(q);
  }
  return true;
}

// ---- Ceres -------------------------------------------------------------------

namespace {

// Window w's data residuals over (z, s_w).
class WindowCost : public ceres::CostFunction {
 public:
  WindowCost(const ShootingProblem* problem, const ShootingCeres* owner, int w,
             const ceres::LossFunction* loss)
      : problem_(problem), owner_(owner), w_(w), loss_(loss) {
    const Window& win = problem->windows()[static_cast<size_t>(w)];
    set_num_residuals(win.data_rows);
    mutable_parameter_block_sizes()->push_back(problem->num_parameters());
    mutable_parameter_block_sizes()->push_back(win.state_size);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (owner_->failed() || !problem_->evaluated()) return false;
    const Window& win = problem_->windows()[static_cast<size_t>(w_)];
    const int p = problem_->num_parameters();
    const std::vector<double>& at = problem_->evaluated_at();
    // The callback evaluated every window at the point Ceres now asks for.
    if (!std::equal(parameters[0], parameters[0] + p, at.begin()) ||
        !std::equal(parameters[1], parameters[1] + win.state_size,
                    at.begin() + win.state_offset)) {
      return false;
    }
    const int n = win.data_rows;
    std::copy(problem_->g().begin() + win.block_offset,
              problem_->g().begin() + win.block_offset + n, residuals);
    std::vector<double> factors(static_cast<size_t>(n), 1.0);
    RobustifyResiduals(loss_, n, residuals, factors.data());
    if (jacobians == nullptr) return true;
    const estimation::BlockJacobian& bj = problem_->jacobian()[static_cast<size_t>(w_)];
    const size_t m = bj.coordinates.size();
    for (int b = 0; b < 2; ++b) {
      if (jacobians[b] == nullptr) continue;
      const int cols = b == 0 ? p : win.state_size;
      std::fill(jacobians[b], jacobians[b] + static_cast<size_t>(n) * cols, 0.0);
      for (size_t c = 0; c < m; ++c) {
        const int k = bj.coordinates[c];
        const int col = b == 0 ? k : k - win.state_offset;
        if ((b == 0) != (k < p) || col < 0 || col >= cols) continue;
        for (int i = 0; i < n; ++i) {
          jacobians[b][static_cast<size_t>(i) * cols + col] =
              bj.values[static_cast<size_t>(i) * m + c] * factors[static_cast<size_t>(i)];
        }
      }
    }
    return true;
  }

 private:
  const ShootingProblem* problem_;
  const ShootingCeres* owner_;
  int w_;
  const ceres::LossFunction* loss_;
};

// Continuity of window w into w + 1 over (z, s_w, s_{w+1}):
// (e_w - s_{w+1}) / kappa.
class ContinuityCost : public ceres::CostFunction {
 public:
  ContinuityCost(const ShootingProblem* problem, const ShootingCeres* owner, int w, double kappa)
      : problem_(problem), owner_(owner), w_(w), kappa_(kappa) {
    set_num_residuals(3);
    mutable_parameter_block_sizes()->push_back(problem->num_parameters());
    mutable_parameter_block_sizes()->push_back(problem->windows()[static_cast<size_t>(w)].state_size);
    mutable_parameter_block_sizes()->push_back(
        problem->windows()[static_cast<size_t>(w + 1)].state_size);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (owner_->failed() || !problem_->evaluated()) return false;
    const Window& win = problem_->windows()[static_cast<size_t>(w_)];
    const Window& next = problem_->windows()[static_cast<size_t>(w_ + 1)];
    const int p = problem_->num_parameters();
    const std::vector<double>& at = problem_->evaluated_at();
    if (!std::equal(parameters[0], parameters[0] + p, at.begin()) ||
        !std::equal(parameters[1], parameters[1] + win.state_size,
                    at.begin() + win.state_offset) ||
        !std::equal(parameters[2], parameters[2] + next.state_size,
                    at.begin() + next.state_offset)) {
      return false;
    }
    const int e0 = win.block_offset + win.data_rows;
    for (int j = 0; j < 3; ++j) {
      const int c = next.Component(j);
      const double s_next = c < 0 ? 0.0 : parameters[2][c];
      residuals[j] = (problem_->g()[static_cast<size_t>(e0 + j)] - s_next) / kappa_;
    }
    if (jacobians == nullptr) return true;
    const estimation::BlockJacobian& bj = problem_->jacobian()[static_cast<size_t>(w_)];
    const size_t m = bj.coordinates.size();
    const int sizes[3] = {p, win.state_size, next.state_size};
    for (int b = 0; b < 3; ++b) {
      if (jacobians[b] != nullptr) std::fill(jacobians[b], jacobians[b] + 3 * sizes[b], 0.0);
    }
    for (size_t c = 0; c < m; ++c) {
      const int k = bj.coordinates[c];
      const int b = k < p ? 0 : 1;
      const int col = k < p ? k : k - win.state_offset;
      if (jacobians[b] == nullptr) continue;
      for (int j = 0; j < 3; ++j) {
        jacobians[b][j * sizes[b] + col] =
            bj.values[static_cast<size_t>(win.data_rows + j) * m + c] / kappa_;
      }
    }
    if (jacobians[2] != nullptr) {
      for (int j = 0; j < 3; ++j) {
        const int c = next.Component(j);
        if (c >= 0) jacobians[2][j * sizes[2] + c] = -1.0 / kappa_;
      }
    }
    return true;
  }

 private:
  const ShootingProblem* problem_;
  const ShootingCeres* owner_;
  int w_;
  double kappa_;
};

}  // namespace

ShootingCeres::ShootingCeres(ShootingProblem* problem, std::vector<double>* x, double kappa,
                             Loss loss, double loss_scale, int fixed)
    : shooting_(problem), x_(x) {
  ceres::Problem::Options po;
  po.evaluation_callback = this;
  problem_ = std::make_unique<ceres::Problem>(po);
  // The loss acts per residual inside WindowCost (as in TraceCostFunction),
  // not through Ceres, which would apply it to a whole residual block.
  loss_ = MakeLoss(loss, loss_scale);
  const int p = problem->num_parameters();
  double* z = x->data();
  problem_->AddParameterBlock(z, p);
  for (const Window& w : problem->windows()) {
    problem_->AddParameterBlock(z + w.state_offset, w.state_size);
  }
  for (int w = 0; w < problem->num_windows(); ++w) {
    const Window& win = problem->windows()[static_cast<size_t>(w)];
    problem_->AddResidualBlock(new WindowCost(problem, this, w, loss_.get()), nullptr,
                               z, z + win.state_offset);
    if (win.has_next) {
      const Window& next = problem->windows()[static_cast<size_t>(w + 1)];
      problem_->AddResidualBlock(new ContinuityCost(problem, this, w, kappa), nullptr, z,
                                 z + win.state_offset, z + next.state_offset);
    }
  }
  if (fixed >= 0 && p == 1) {
    problem_->SetParameterBlockConstant(z);
  } else if (fixed >= 0) {
    problem_->SetManifold(z, new ceres::SubsetManifold(p, {fixed}));
  }
}

ShootingCeres::~ShootingCeres() = default;

void ShootingCeres::PrepareForEvaluation(bool evaluate_jacobians, bool /*new_point*/) {
  failed_ = false;
  const int p = shooting_->num_parameters();
  for (int k = 0; k < p; ++k) {
    const Slot& s = shooting_->slots()[static_cast<size_t>(k)];
    const double zk = (*x_)[static_cast<size_t>(k)];
    if (!(zk >= s.z_lower && zk <= s.z_upper)) {
      failed_ = true;
      error_ = "outside the bounds";
      return;
    }
  }
  if (StaticBelowKinetic(shooting_->experiments(), shooting_->slots(), x_->data())) {
    // Rejected like a point outside the bounds: Ceres shrinks its step.
    failed_ = true;
    error_ = "mu_static below mu";
    return;
  }
  if (!shooting_->Evaluate(x_->data(), evaluate_jacobians, &error_)) failed_ = true;
}

}  // namespace stickslip::identify::internal
