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
    total_ += n * x.num_channels();
  }
  last_valid_ = false;
  jacobian_valid_ = false;
  jacobian_.ResetSteps();
}

Scenario SlotScenario(const Scenario& base, int e, const std::vector<Slot>& slots,
                      const double* z) {
  Scenario s = base;
  for (size_t k = 0; k < slots.size(); ++k) {
    if (slots[k].Affects(e) && !slots[k].sensor) {
      s.Set(slots[k].scenario_name, slots[k].ToPhysical(z[k]));
    }
  }
  return s;
}

bool StaticBelowKinetic(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                        const double* z) {
  const bool fitted = std::any_of(slots.begin(), slots.end(),
                                  [](const Slot& s) { return s.scenario_name == "mu_static"; });
  for (size_t e = 0; fitted && e < data.size(); ++e) {
    const ModelParameters m = SlotScenario(data[e].scenario, static_cast<int>(e), slots, z).model;
    if (!m.stribeck() && !m.friction_field.active() && m.EffectiveMuStatic() < m.mu) return true;
  }
  return false;
}

SensorModel SlotSensors(const SensorModel& base, int e, const std::vector<Slot>& slots,
                        const double* z) {
  SensorModel m = base;
  for (size_t k = 0; k < slots.size(); ++k) {
    if (slots[k].Affects(e) && slots[k].sensor) {
      m.Set(slots[k].scenario_name, slots[k].ToPhysical(z[k]));
    }
  }
  return m;
}

Scenario TraceProblem::ScenarioAt(int e, const double* z) const {
  return SlotScenario(experiments_[static_cast<size_t>(e)].scenario, e, slots_, z);
}

SensorModel TraceProblem::SensorsAt(int e, const double* z) const {
  return SlotSensors(experiments_[static_cast<size_t>(e)].sensors, e, slots_, z);
}

double TraceProblem::StepUnit(int k, const double* z) const {
  return slots_[static_cast<size_t>(k)].log_space ? 1.0 : std::max(std::fabs(z[k]), 1.0);
}

double TraceProblem::SignalNorm2(const double* r) const {
  double y2 = 0.0;
  for (size_t e = 0; e < experiments_.size(); ++e) {
    const ExperimentData& x = experiments_[e];
    int i = offset_[e];
    for (int c = 0; c < 3; ++c) {
      if (!x.fit_channel[c]) continue;
      const std::vector<double>& y = x.trace->Of(static_cast<Channel>(c));
      for (int k = 0; k < samples_[e]; ++k, ++i) {
        const double sim =
            y[static_cast<size_t>(k)] * x.Weight(c, k) / x.sigma[c] - r[i];
        y2 += sim * sim;
      }
    }
  }
  return y2;
}

bool TraceProblem::ColumnFromBase(int e, int k) const {
  const Slot& s = slots_[static_cast<size_t>(k)];
  return s.sensor && s.Affects(e) && s.scenario_name != "delay";
}

void TraceProblem::BaseColumn(int e, int k, const double* z, const double* base,
                              double* column) const {
  const Slot& s = slots_[static_cast<size_t>(k)];
  SensorColumn(s, SensorsAt(e, z), s.log_space ? s.ToPhysical(z[k]) : s.scale,
               experiments_[static_cast<size_t>(e)], 0, samples_[static_cast<size_t>(e)], base,
               column);
}

void SensorColumn(const Slot& s, const SensorModel& m, double dx_dz, const ExperimentData& x,
                  int first, int count, const double* base, double* column) {
  size_t i = 0;
  for (int c = 0; c < 3; ++c) {
    if (!x.fit_channel[c]) continue;
    const std::vector<double>& y = x.trace->Of(static_cast<Channel>(c));
    const bool acts = c < 2 && (c == 0) == (s.scenario_name != "angle_offset");
    for (int j = first; j < first + count; ++j, ++i) {
      const double w = x.Weight(c, j) / x.sigma[c];
      double d = 0.0;
      if (acts && w > 0.0) {
        if (s.scenario_name == "current_gain") {
          // The simulated current c_j from the prediction gain c + offset.
          const double predicted = y[static_cast<size_t>(j)] - base[i] / w;
          d = -w * (predicted - m.current_offset) / m.current_gain;
        } else {
          d = -w;
        }
      }
      column[i] = d * dx_dz;
    }
  }
}

VoltageProfile DelayedVoltage(const VoltageProfile& v, double tau) {
  return TimeShifted(v, -tau);
}

bool SimulateSensed(HybridSimulator& sim, const Scenario& scenario, const SensorModel& sensors,
                    const std::vector<double>& times, int n, const SimulatorOptions& options,
                    bool delay_voltage, Sensed* out, std::string* error) {
  // The sensors show the rig at times[i] - delay; those before the start
  // see the initial state. With delay_voltage the run starts at the first
  // sensed instant instead (start = times[0], the initial state is the
  // one it shows), on a clock that reads times[i] - start, driven by the
  // delayed voltage seen from that clock.
  const double shift = delay_voltage ? 0.0 : sensors.delay;
  const double start = delay_voltage && n > 0 ? times[0] : 0.0;
  int before = 0;
  while (before < n && times[static_cast<size_t>(before)] - shift < 0.0 && !delay_voltage) {
    ++before;
  }
  Scenario s = scenario;
  if (delay_voltage) {
    s.voltage = TimeShifted(DelayedVoltage(scenario.voltage, sensors.delay), start);
  }
  RecordOptions record = RecordOptions::None();
  record.sample_times.reserve(static_cast<size_t>(n - before));
  for (int i = before; i < n; ++i) {
    record.sample_times.push_back(times[static_cast<size_t>(i)] - shift - start);
  }
  // The run ends at the last sample used (a tiny horizon if that is t = 0).
  s.t_a = record.sample_times.empty() ? 1e-9 : std::max(record.sample_times.back(), 1e-9);
  SimulationResult result;
  if (!record.sample_times.empty()) {
    result = sim.Run(s, options, record);
    if (!result.ok) {
      *error = "simulation failed at t = " + std::to_string(result.t_end) + " s: " +
               result.message;
      return false;
    }
    if (static_cast<int>(result.trajectory.size()) != n - before) {
      *error = "simulation returned " + std::to_string(result.trajectory.size()) +
               " samples, expected " + std::to_string(n - before);
      return false;
    }
  }
  Sample initial;
  initial.alpha = s.initial.alpha0;
  initial.omega = s.initial.omega0;
  initial.c = InitialCurrent(s);
  initial.v = s.voltage(0.0);
  initial.mode = s.initial.omega0 > 0.0 ? Mode::kSlipPositive
                 : s.initial.omega0 < 0.0 ? Mode::kSlipNegative
                                          : Mode::kStick;
  out->samples.resize(static_cast<size_t>(n));
  out->current.resize(static_cast<size_t>(n));
  out->angle.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    Sample x = initial;
    if (i >= before) x = result.trajectory[static_cast<size_t>(i - before)];
    x.t = times[static_cast<size_t>(i)] - shift;
    out->samples[static_cast<size_t>(i)] = x;
    out->current[static_cast<size_t>(i)] = SensedCurrent(sensors, x.c);
    out->angle[static_cast<size_t>(i)] = SensedAngle(sensors, x.alpha);
  }
  return true;
}

bool TraceProblem::EvaluateBlock(HybridSimulator& sim, int e, const double* z, int slot,
                                 double dz, std::vector<double>* out,
                                 std::string* error) const {
  std::vector<double> zz(z, z + slots_.size());
  if (slot >= 0) zz[static_cast<size_t>(slot)] += dz;
  const ExperimentData& x = experiments_[static_cast<size_t>(e)];
  const int n = samples_[static_cast<size_t>(e)];
  ++simulations_;
  Sensed sensed;
  const Scenario scenario = ScenarioAt(e, zz.data());
  if (!SimulateSensed(sim, scenario, SensorsAt(e, zz.data()), x.trace->t, n, sim_options_,
                      x.start == StartState::kEstimate, &sensed, error)) {
    return false;
  }
  if (x.fit_channel[2]) {
    // The voltage channel: the profile at the logger's times (no delay).
    sensed.voltage.resize(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) {
      sensed.voltage[static_cast<size_t>(k)] = scenario.voltage(x.trace->t[static_cast<size_t>(k)]);
    }
  }
  out->resize(static_cast<size_t>(n) * static_cast<size_t>(x.num_channels()));
  size_t i = 0;
  for (int c = 0; c < 3; ++c) {
    if (!x.fit_channel[c]) continue;
    const double w = 1.0 / x.sigma[c];
    const std::vector<double>& y = x.trace->Of(static_cast<Channel>(c));
    const std::vector<double>& p = c == 0 ? sensed.current : c == 1 ? sensed.angle : sensed.voltage;
    for (int k = 0; k < n; ++k) {
      (*out)[i++] = (y[static_cast<size_t>(k)] - p[static_cast<size_t>(k)]) * w * x.Weight(c, k);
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
