#include "trace_problem.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace stickslip::identify::internal {

double Slot::ToPhysical(double z) const { return log_space ? std::exp(z) : z * scale; }
double Slot::ToInternal(double x) const {
  if (!log_space) return x / scale;
  return x > 0.0 ? std::log(x) : -std::numeric_limits<double>::infinity();
}

TraceProblem::TraceProblem(std::vector<ExperimentData> experiments,
                           std::vector<Slot> slots, const FitOptions& options)
    : experiments_(std::move(experiments)),
      slots_(std::move(slots)),
      options_(options),
      sim_options_(options.simulator) {
  threads_ = options.threads > 0 ? options.threads : omp_get_num_procs();
  threads_ = std::max(threads_, 1);
  for (int i = 0; i < threads_; ++i) {
    simulators_.push_back(std::make_unique<HybridSimulator>());
  }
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
  steps_.clear();
}

Scenario TraceProblem::ScenarioAt(int e, const double* z) const {
  Scenario s = experiments_[static_cast<size_t>(e)].scenario;
  for (size_t k = 0; k < slots_.size(); ++k) {
    if (slots_[k].Affects(e)) s.Set(slots_[k].scenario_name, slots_[k].ToPhysical(z[k]));
  }
  return s;
}

bool TraceProblem::RunOne(HybridSimulator* sim, int e, const double* z, int slot,
                          double dz, std::vector<double>* out, std::string* error) {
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
  const SimulationResult result = sim->Run(s, sim_options_, record);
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
  if (x.fit_channel[0]) {
    const double w = 1.0 / x.sigma[0];
    for (int k = 0; k < n; ++k) {
      (*out)[i++] = (x.trace->current[static_cast<size_t>(k)] -
                     result.trajectory[static_cast<size_t>(k)].c) * w;
    }
  }
  if (x.fit_channel[1]) {
    const double w = 1.0 / x.sigma[1];
    for (int k = 0; k < n; ++k) {
      (*out)[i++] = (x.trace->angle[static_cast<size_t>(k)] -
                     result.trajectory[static_cast<size_t>(k)].alpha) * w;
    }
  }
  return true;
}

bool TraceProblem::RunTasks(const double* z, std::vector<Task>* tasks,
                            std::string* error) {
  const int n = static_cast<int>(tasks->size());
  // Each task owns its output; the thread that runs it does not matter.
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_)
  for (int i = 0; i < n; ++i) {
    Task& task = (*tasks)[static_cast<size_t>(i)];
    HybridSimulator* sim = simulators_[static_cast<size_t>(omp_get_thread_num())].get();
    task.ok = RunOne(sim, task.experiment, z, task.slot, task.dz, &task.out, &task.error);
  }
  for (const Task& task : *tasks) {
    if (!task.ok) {
      *error = task.error;
      last_error_ = task.error;
      return false;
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
  std::vector<Task> tasks(experiments_.size());
  for (size_t e = 0; e < tasks.size(); ++e) tasks[e].experiment = static_cast<int>(e);
  if (!RunTasks(z, &tasks, error)) return false;
  for (size_t e = 0; e < tasks.size(); ++e) {
    std::copy(tasks[e].out.begin(), tasks[e].out.end(), r + offset_[e]);
  }
  last_z_.assign(z, z + p);
  last_r_.assign(r, r + total_);
  last_valid_ = true;
  jacobian_valid_ = false;
  return true;
}

double TraceProblem::Step(int k, const double* z) const {
  const Slot& s = slots_[static_cast<size_t>(k)];
  if (options_.derivative == Derivative::kRidders) {
    const double h = options_.ridders_initial_step;
    return s.log_space ? h : h * std::max(std::fabs(z[k]), 1.0);
  }
  if (!steps_.empty()) return steps_[static_cast<size_t>(k)];
  const double h = options_.relative_step;
  return s.log_space ? h : h * std::max(std::fabs(z[k]), 1.0);
}

bool TraceProblem::CalibrateSteps(const double* z, const double* r, std::string* error) {
  const int p = num_parameters();
  const int ne = static_cast<int>(experiments_.size());
  // Size of the simulated traces in the weighted units of r: y/sigma.
  double y2 = 0.0;
  for (int e = 0; e < ne; ++e) {
    const ExperimentData& x = experiments_[static_cast<size_t>(e)];
    int i = offset_[static_cast<size_t>(e)];
    for (int c = 0; c < 2; ++c) {
      if (!x.fit_channel[c]) continue;
      const std::vector<double>& y = c == 0 ? x.trace->current : x.trace->angle;
      for (int k = 0; k < samples_[static_cast<size_t>(e)]; ++k, ++i) {
        const double sim = y[static_cast<size_t>(k)] / x.sigma[c] - r[i];
        y2 += sim * sim;
      }
    }
  }
  std::vector<Task> tasks;
  for (int k = 0; k < p; ++k) {
    for (int e = 0; e < ne; ++e) {
      if (!slots_[static_cast<size_t>(k)].Affects(e)) continue;
      Task t;
      t.experiment = e, t.slot = k, t.dz = Step(k, z);
      if (z[k] + t.dz > slots_[static_cast<size_t>(k)].z_upper) t.dz = -t.dz;
      tasks.push_back(std::move(t));
    }
  }
  if (!RunTasks(z, &tasks, error)) return false;
  std::vector<double> d2(static_cast<size_t>(p), 0.0);
  for (const Task& t : tasks) {
    const int off = offset_[static_cast<size_t>(t.experiment)];
    for (size_t i = 0; i < t.out.size(); ++i) {
      const double d = t.out[i] - r[off + static_cast<int>(i)];
      d2[static_cast<size_t>(t.slot)] += d * d;
    }
  }
  std::vector<double> steps(static_cast<size_t>(p));
  for (int k = 0; k < p; ++k) {
    const double h = std::fabs(Step(k, z));
    const double change = std::sqrt(d2[static_cast<size_t>(k)] / std::max(y2, 1e-300));
    const Slot& s = slots_[static_cast<size_t>(k)];
    const double unit = s.log_space ? 1.0 : std::max(std::fabs(z[k]), 1.0);
    double next = change > 0.0 ? h * options_.step_target / change : h;
    // Keep the step within [1e-8, 1e-2] relative: below, integration noise
    // dominates whatever the sensitivity; above, nothing is linear.
    next = std::min(std::max(next, 1e-8 * unit), 1e-2 * unit);
    steps[static_cast<size_t>(k)] = next;
  }
  steps_ = steps;
  return true;
}

bool TraceProblem::ResidualsAndJacobian(const double* z, double* r, double* jacobian,
                                        std::string* error) {
  const int p = num_parameters();
  const int ne = static_cast<int>(experiments_.size());
  const bool have_base = last_valid_ && std::equal(z, z + p, last_z_.begin());
  if (have_base && jacobian_valid_) {
    std::copy(last_r_.begin(), last_r_.end(), r);
    std::copy(last_j_.begin(), last_j_.end(), jacobian);
    return true;
  }
  if (steps_.empty() && options_.step_target > 0.0 &&
      options_.derivative != Derivative::kRidders) {
    if (!have_base && !Residuals(z, r, error)) return false;
    if (!CalibrateSteps(z, last_r_.data(), error)) return false;
    return ResidualsAndJacobian(z, r, jacobian, error);
  }
  const int levels =
      options_.derivative == Derivative::kRidders ? std::max(options_.ridders_levels, 1) : 1;

  // Perturbations per (slot, experiment): +h and -h (central, Ridders at
  // each level), +h only (forward), or one-sided at a bound.
  struct Column {
    int slot, experiment;
    bool plus, minus;  // which sides are run
    double h;
    int first_task;
  };
  std::vector<Column> columns;
  std::vector<Task> tasks;
  if (!have_base) {
    for (int e = 0; e < ne; ++e) {
      Task t;
      t.experiment = e;
      tasks.push_back(std::move(t));
    }
  }
  for (int k = 0; k < p; ++k) {
    const Slot& s = slots_[static_cast<size_t>(k)];
    const double h = Step(k, z);
    bool plus = true, minus = options_.derivative != Derivative::kForward;
    if (z[k] + h > s.z_upper) plus = false, minus = true;
    if (z[k] - h < s.z_lower) minus = false, plus = true;
    for (int e = 0; e < ne; ++e) {
      if (!s.Affects(e)) continue;
      Column c{k, e, plus, minus, h, static_cast<int>(tasks.size())};
      const int lv = plus && minus ? levels : 1;
      for (int l = 0; l < lv; ++l) {
        const double hl = h / std::pow(2.0, l);
        if (plus) {
          Task t;
          t.experiment = e, t.slot = k, t.dz = hl;
          tasks.push_back(std::move(t));
        }
        if (minus) {
          Task t;
          t.experiment = e, t.slot = k, t.dz = -hl;
          tasks.push_back(std::move(t));
        }
      }
      columns.push_back(c);
    }
  }
  if (!RunTasks(z, &tasks, error)) return false;
  if (have_base) {
    std::copy(last_r_.begin(), last_r_.end(), r);
  } else {
    for (int e = 0; e < ne; ++e) {
      std::copy(tasks[static_cast<size_t>(e)].out.begin(),
                tasks[static_cast<size_t>(e)].out.end(), r + offset_[static_cast<size_t>(e)]);
    }
    last_z_.assign(z, z + p);
    last_r_.assign(r, r + total_);
    last_valid_ = true;
  }
  jacobian_valid_ = false;
  std::fill(jacobian, jacobian + static_cast<size_t>(total_) * p, 0.0);
  for (const Column& c : columns) {
    const int off = offset_[static_cast<size_t>(c.experiment)];
    const int rows = static_cast<int>(tasks[static_cast<size_t>(c.first_task)].out.size());
    std::vector<double> d(static_cast<size_t>(rows));
    if (c.plus && c.minus) {
      const int lv = levels;
      // D[l] = central difference at h / 2^l.
      std::vector<std::vector<double>> table(static_cast<size_t>(lv));
      for (int l = 0; l < lv; ++l) {
        const std::vector<double>& rp = tasks[static_cast<size_t>(c.first_task + 2 * l)].out;
        const std::vector<double>& rm = tasks[static_cast<size_t>(c.first_task + 2 * l + 1)].out;
        const double hl = c.h / std::pow(2.0, l);
        table[static_cast<size_t>(l)].resize(static_cast<size_t>(rows));
        for (int i = 0; i < rows; ++i) {
          table[static_cast<size_t>(l)][static_cast<size_t>(i)] =
              (rp[static_cast<size_t>(i)] - rm[static_cast<size_t>(i)]) / (2.0 * hl);
        }
      }
      if (lv == 1) {
        d = table[0];
      } else {
        // Ridders / Neville: A[l][j] = (4^j A[l][j-1] - A[l-1][j-1]) / (4^j - 1);
        // keep the entry whose change from its two parents is smallest.
        std::vector<std::vector<std::vector<double>>> a(static_cast<size_t>(lv));
        double best_error = std::numeric_limits<double>::infinity();
        d = table[0];
        auto norm_diff = [rows](const std::vector<double>& x, const std::vector<double>& y) {
          double m = 0.0;
          for (int i = 0; i < rows; ++i)
            m = std::max(m, std::fabs(x[static_cast<size_t>(i)] - y[static_cast<size_t>(i)]));
          return m;
        };
        for (int l = 0; l < lv; ++l) {
          a[static_cast<size_t>(l)].push_back(table[static_cast<size_t>(l)]);
          double factor = 1.0;
          for (int j = 1; j <= l; ++j) {
            factor *= 4.0;
            const std::vector<double>& up = a[static_cast<size_t>(l)][static_cast<size_t>(j - 1)];
            const std::vector<double>& diag = a[static_cast<size_t>(l - 1)][static_cast<size_t>(j - 1)];
            std::vector<double> next(static_cast<size_t>(rows));
            for (int i = 0; i < rows; ++i) {
              next[static_cast<size_t>(i)] =
                  (factor * up[static_cast<size_t>(i)] - diag[static_cast<size_t>(i)]) / (factor - 1.0);
            }
            const double err = std::max(norm_diff(next, up), norm_diff(next, diag));
            if (err < best_error) {
              best_error = err;
              d = next;
            }
            a[static_cast<size_t>(l)].push_back(std::move(next));
          }
        }
      }
    } else {
      const std::vector<double>& rs = tasks[static_cast<size_t>(c.first_task)].out;
      const double sign = c.plus ? 1.0 : -1.0;
      for (int i = 0; i < rows; ++i) {
        d[static_cast<size_t>(i)] =
            sign * (rs[static_cast<size_t>(i)] - r[off + i]) / c.h;
      }
    }
    for (int i = 0; i < rows; ++i) {
      jacobian[static_cast<size_t>(off + i) * p + c.slot] = d[static_cast<size_t>(i)];
    }
  }
  last_j_.assign(jacobian, jacobian + static_cast<size_t>(total_) * p);
  jacobian_valid_ = true;
  return true;
}

TraceCostFunction::TraceCostFunction(TraceProblem* problem, Loss loss, double loss_scale)
    : problem_(problem) {
  set_num_residuals(problem->num_residuals());
  mutable_parameter_block_sizes()->push_back(problem->num_parameters());
  if (loss == Loss::kHuber) loss_ = std::make_unique<ceres::HuberLoss>(loss_scale);
  if (loss == Loss::kCauchy) loss_ = std::make_unique<ceres::CauchyLoss>(loss_scale);
}

void TraceCostFunction::ApplyLoss(double* residuals, double* jacobian) const {
  if (!loss_) return;
  const int n = num_residuals();
  const int p = problem_->num_parameters();
  for (int i = 0; i < n; ++i) {
    const double ri = residuals[i];
    const double s = ri * ri;
    double rho[3];
    loss_->Evaluate(s, rho);
    // sqrt(rho(s)) keeps the sign of r; for tiny r, r~ = r and the factor is 1.
    const double rt = s > 0.0 ? std::copysign(std::sqrt(rho[0]), ri) : ri;
    const double factor = s > 0.0 ? rho[1] * ri / rt : 1.0;
    residuals[i] = rt;
    if (jacobian != nullptr) {
      for (int k = 0; k < p; ++k) jacobian[static_cast<size_t>(i) * p + k] *= factor;
    }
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
