#include "stickslip/estimation/sampled_jacobian.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace stickslip::estimation {

const char* DifferenceName(Difference d) {
  static const char* const kNames[] = {"forward", "central", "ridders"};
  const auto i = static_cast<size_t>(d);
  return i < sizeof kNames / sizeof kNames[0] ? kNames[i] : "?";
}

double SampledFunction::SignalNorm2(const double* base) const {
  double s = 0.0;
  for (int i = 0; i < num_rows(); ++i) s += base[i] * base[i];
  return s;
}

double SampledFunction::BlockSignalNorm2(int block, const double* base_block) const {
  double s = 0.0;
  const int rows = BlockRows(*this, block);
  for (int i = 0; i < rows; ++i) s += base_block[i] * base_block[i];
  return s;
}

int BlockRows(const SampledFunction& f, int block) {
  const int end = block + 1 < f.num_blocks() ? f.block_offset(block + 1) : f.num_rows();
  return end - f.block_offset(block);
}

// One simulation: block `block` at z + dz e_coordinate (coordinate -1: at z).
struct SampledJacobian::Task {
  int block{0};
  int coordinate{-1};
  double dz{0.0};
  std::vector<double> out;
  bool ok{false};
  std::string error;
};

namespace {

using Vector = std::vector<double>;

double MaxAbsDifference(const Vector& x, const Vector& y) {
  double m = 0.0;
  for (size_t i = 0; i < x.size(); ++i) m = std::max(m, std::fabs(x[i] - y[i]));
  return m;
}

// Ridders / Neville on the central differences table[l] at h / 2^l:
// A[l][j] = (4^j A[l][j-1] - A[l-1][j-1]) / (4^j - 1); the entry whose
// change from its two parents is smallest is kept (table[0] if none).
Vector RiddersExtrapolate(const std::vector<Vector>& table) {
  const size_t levels = table.size();
  std::vector<std::vector<Vector>> a(levels);
  double best_error = std::numeric_limits<double>::infinity();
  Vector best = table[0];
  for (size_t l = 0; l < levels; ++l) {
    a[l].push_back(table[l]);
    double factor = 1.0;
    for (size_t j = 1; j <= l; ++j) {
      factor *= 4.0;
      const Vector& up = a[l][j - 1];
      const Vector& diag = a[l - 1][j - 1];
      Vector next(up.size());
      for (size_t i = 0; i < next.size(); ++i) {
        next[i] = (factor * up[i] - diag[i]) / (factor - 1.0);
      }
      const double err = std::max(MaxAbsDifference(next, up), MaxAbsDifference(next, diag));
      if (err < best_error) {
        best_error = err;
        best = next;
      }
      a[l].push_back(std::move(next));
    }
  }
  return best;
}

// Perturbations of one (coordinate, block) pair: +h and -h at each level
// (central, Ridders), +h only (forward), or one side at a bound.
struct Column {
  int coordinate, block;
  bool plus, minus;
  double h;
  int levels;      // central differences at h / 2^l, l < levels (two-sided only)
  int first_task;  // plus then minus, level by level
};

// The column's entries from its runs; base = g(z) of the block.
Vector ColumnEntries(const Column& c, const std::vector<Vector>& outs, const double* base) {
  const Vector& first = outs[static_cast<size_t>(c.first_task)];
  const size_t rows = first.size();
  if (!(c.plus && c.minus)) {
    Vector d(rows);
    const double sign = c.plus ? 1.0 : -1.0;
    for (size_t i = 0; i < rows; ++i) d[i] = sign * (first[i] - base[i]) / c.h;
    return d;
  }
  std::vector<Vector> table(static_cast<size_t>(c.levels));
  for (int l = 0; l < c.levels; ++l) {
    const Vector& rp = outs[static_cast<size_t>(c.first_task + 2 * l)];
    const Vector& rm = outs[static_cast<size_t>(c.first_task + 2 * l + 1)];
    const double hl = c.h / std::pow(2.0, l);
    Vector& t = table[static_cast<size_t>(l)];
    t.resize(rows);
    for (size_t i = 0; i < rows; ++i) t[i] = (rp[i] - rm[i]) / (2.0 * hl);
  }
  return c.levels == 1 ? table[0] : RiddersExtrapolate(table);
}

}  // namespace

SampledJacobian::SampledJacobian(const DifferenceOptions& options, SimulatorPool* pool)
    : options_(options), pool_(pool) {}

bool SampledJacobian::RunTasks(const SampledFunction& f, const double* z,
                               std::vector<Task>* tasks, std::string* error) {
  const long n = static_cast<long>(tasks->size());
  // The lowest failing index so far (n: none); only with stop_at_failure_.
  std::atomic<long> first_failure{n};
  // Each task owns its output; the thread that runs it does not matter.
  pool_->ForEach(n, [&](long i, HybridSimulator& sim) {
    if (stop_at_failure_ && i > first_failure.load()) return;
    Task& t = (*tasks)[static_cast<size_t>(i)];
    t.ok = f.EvaluateBlock(sim, t.block, z, t.coordinate, t.dz, &t.out, &t.error);
    if (t.ok || !stop_at_failure_) return;
    long seen = first_failure.load();
    while (i < seen && !first_failure.compare_exchange_weak(seen, i)) {
    }
  });
  simulations_ += stop_at_failure_ ? std::min(first_failure.load() + 1, n) : n;
  for (const Task& t : *tasks) {
    if (!t.ok) {
      if (error) *error = t.error;
      return false;
    }
  }
  return true;
}

bool SampledJacobian::Evaluate(const SampledFunction& f, const double* z, double* g,
                               std::string* error) {
  std::vector<Task> tasks(static_cast<size_t>(f.num_blocks()));
  for (size_t b = 0; b < tasks.size(); ++b) tasks[b].block = static_cast<int>(b);
  if (!RunTasks(f, z, &tasks, error)) return false;
  for (const Task& t : tasks) std::copy(t.out.begin(), t.out.end(), g + f.block_offset(t.block));
  return true;
}

double SampledJacobian::Step(const SampledFunction& f, int k, const double* z) const {
  if (options_.method == Difference::kRidders) {
    return options_.ridders_initial_step * f.StepUnit(k, z);
  }
  if (!steps_.empty()) return steps_[static_cast<size_t>(k)];
  return options_.relative_step * f.StepUnit(k, z);
}

bool SampledJacobian::NeedsCalibration() const {
  return steps_.empty() && options_.step_target > 0.0 &&
         options_.method != Difference::kRidders;
}

bool SampledJacobian::Calibrate(const SampledFunction& f, const double* z,
                                const double* base, std::string* error) {
  const int p = f.num_coordinates();
  const double y2 = f.LocalStepCalibration() ? 0.0 : f.SignalNorm2(base);
  std::vector<Task> tasks;
  for (int k = 0; k < p; ++k) {
    for (int b = 0; b < f.num_blocks(); ++b) {
      if (!f.DependsOn(b, k) || f.ColumnFromBase(b, k)) continue;
      Task t;
      t.block = b, t.coordinate = k, t.dz = Step(f, k, z);
      if (z[k] + t.dz > f.upper(k)) t.dz = -t.dz;
      tasks.push_back(std::move(t));
    }
  }
  if (!RunTasks(f, z, &tasks, error)) return false;
  std::vector<double> d2(static_cast<size_t>(p), 0.0);
  // With local calibration: the signal of the blocks each coordinate moves.
  std::vector<double> local_y2(static_cast<size_t>(p), 0.0);
  for (const Task& t : tasks) {
    const double* r = base + f.block_offset(t.block);
    for (size_t i = 0; i < t.out.size(); ++i) {
      const double d = t.out[i] - r[i];
      d2[static_cast<size_t>(t.coordinate)] += d * d;
    }
    if (f.LocalStepCalibration()) {
      local_y2[static_cast<size_t>(t.coordinate)] += f.BlockSignalNorm2(t.block, r);
    }
  }
  std::vector<double> steps(static_cast<size_t>(p));
  for (int k = 0; k < p; ++k) {
    const double h = std::fabs(Step(f, k, z));
    const double signal = f.LocalStepCalibration() ? local_y2[static_cast<size_t>(k)] : y2;
    const double change = std::sqrt(d2[static_cast<size_t>(k)] / std::max(signal, 1e-300));
    const double unit = f.StepUnit(k, z);
    double next = change > 0.0 ? h * options_.step_target / change : h;
    next = std::min(std::max(next, options_.min_relative_step * unit),
                    options_.max_relative_step * unit);
    steps[static_cast<size_t>(k)] = next;
  }
  steps_ = steps;
  return true;
}

bool SampledJacobian::Compute(const SampledFunction& f, const double* z, const double* base,
                              double* base_out, double* jacobian, std::string* error) {
  const int p = f.num_coordinates();
  std::fill(jacobian, jacobian + static_cast<size_t>(f.num_rows()) * p, 0.0);
  return ComputeColumns(
      f, z, base, base_out,
      [&](int coordinate, int block, const Vector& d) {
        const size_t off = static_cast<size_t>(f.block_offset(block));
        for (size_t i = 0; i < d.size(); ++i) {
          jacobian[(off + i) * p + static_cast<size_t>(coordinate)] = d[i];
        }
      },
      error);
}

bool SampledJacobian::ComputeBlocks(const SampledFunction& f, const double* z,
                                    const double* base, double* base_out,
                                    std::vector<BlockJacobian>* blocks, std::string* error) {
  const int p = f.num_coordinates();
  const int nb = f.num_blocks();
  blocks->assign(static_cast<size_t>(nb), BlockJacobian{});
  // Column index of coordinate k in block b's matrix.
  std::vector<std::vector<int>> where(static_cast<size_t>(nb));
  for (int b = 0; b < nb; ++b) {
    BlockJacobian& bj = (*blocks)[static_cast<size_t>(b)];
    bj.rows = BlockRows(f, b);
    where[static_cast<size_t>(b)].assign(static_cast<size_t>(p), -1);
    for (int k = 0; k < p; ++k) {
      if (!f.DependsOn(b, k)) continue;
      where[static_cast<size_t>(b)][static_cast<size_t>(k)] =
          static_cast<int>(bj.coordinates.size());
      bj.coordinates.push_back(k);
    }
    bj.values.assign(static_cast<size_t>(bj.rows) * bj.coordinates.size(), 0.0);
  }
  return ComputeColumns(
      f, z, base, base_out,
      [&](int coordinate, int block, const Vector& d) {
        BlockJacobian& bj = (*blocks)[static_cast<size_t>(block)];
        const size_t m = bj.coordinates.size();
        const size_t c = static_cast<size_t>(
            where[static_cast<size_t>(block)][static_cast<size_t>(coordinate)]);
        for (size_t i = 0; i < d.size(); ++i) bj.values[i * m + c] = d[i];
      },
      error);
}

bool SampledJacobian::ComputeColumns(const SampledFunction& f, const double* z,
                                     const double* base, double* base_out,
                                     const ColumnSink& sink, std::string* error) {
  const int p = f.num_coordinates();
  const int nb = f.num_blocks();
  std::vector<double> computed_base;
  if (base == nullptr && NeedsCalibration()) {
    computed_base.resize(static_cast<size_t>(f.num_rows()));
    if (!Evaluate(f, z, computed_base.data(), error)) return false;
    if (base_out != nullptr) std::copy(computed_base.begin(), computed_base.end(), base_out);
    base = computed_base.data();
  }
  if (NeedsCalibration() && !Calibrate(f, z, base, error)) return false;

  const int levels =
      options_.method == Difference::kRidders ? std::max(options_.ridders_levels, 1) : 1;
  std::vector<Column> columns;
  std::vector<std::pair<int, int>> from_base;  // (coordinate, block)
  std::vector<Task> tasks;
  for (int k = 0; k < p; ++k) {
    const double h = Step(f, k, z);
    bool plus = true, minus = options_.method != Difference::kForward;
    if (z[k] + h > f.upper(k)) plus = false, minus = true;
    if (z[k] - h < f.lower(k)) minus = false, plus = true;
    for (int b = 0; b < nb; ++b) {
      if (!f.DependsOn(b, k)) continue;
      if (f.ColumnFromBase(b, k)) {
        from_base.emplace_back(k, b);
        continue;
      }
      const int lv = plus && minus ? levels : 1;
      columns.push_back(Column{k, b, plus, minus, h, lv, static_cast<int>(tasks.size())});
      for (int l = 0; l < lv; ++l) {
        const double hl = h / std::pow(2.0, l);
        for (int side = 0; side < 2; ++side) {
          if (!(side == 0 ? plus : minus)) continue;
          Task t;
          t.block = b, t.coordinate = k, t.dz = side == 0 ? hl : -hl;
          tasks.push_back(std::move(t));
        }
      }
    }
  }
  // g(z) is run (first, in the same batch) when it is unknown and either
  // asked for or needed by a one-sided column.
  const bool one_sided = !from_base.empty() ||
                         std::any_of(columns.begin(), columns.end(),
                                     [](const Column& c) { return !(c.plus && c.minus); });
  const int base_runs = base == nullptr && (base_out != nullptr || one_sided) ? nb : 0;
  if (base_runs > 0) {
    std::vector<Task> all(static_cast<size_t>(base_runs));
    for (int b = 0; b < nb; ++b) all[static_cast<size_t>(b)].block = b;
    for (Column& c : columns) c.first_task += base_runs;
    all.insert(all.end(), std::make_move_iterator(tasks.begin()),
               std::make_move_iterator(tasks.end()));
    tasks = std::move(all);
  }
  if (!RunTasks(f, z, &tasks, error)) return false;
  if (base_runs > 0) {
    computed_base.resize(static_cast<size_t>(f.num_rows()));
    for (int b = 0; b < nb; ++b) {
      const Vector& out = tasks[static_cast<size_t>(b)].out;
      std::copy(out.begin(), out.end(), computed_base.begin() + f.block_offset(b));
    }
    if (base_out != nullptr) std::copy(computed_base.begin(), computed_base.end(), base_out);
    base = computed_base.data();
  }
  std::vector<Vector> outs(tasks.size());
  for (size_t i = 0; i < tasks.size(); ++i) outs[i] = std::move(tasks[i].out);
  for (const Column& c : columns) {
    // base is null when no column is one-sided and g(z) was not asked for:
    // central columns never read it.
    const double* block_base = base == nullptr ? nullptr : base + f.block_offset(c.block);
    sink(c.coordinate, c.block, ColumnEntries(c, outs, block_base));
  }
  for (const auto& [k, b] : from_base) {
    const int off = f.block_offset(b);
    Vector d(static_cast<size_t>(BlockRows(f, b)));
    f.BaseColumn(b, k, z, base + off, d.data());
    sink(k, b, d);
  }
  return true;
}

}  // namespace stickslip::estimation
