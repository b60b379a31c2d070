// stickslip/estimation/sampled_jacobian.h — finite-difference Jacobians of
// simulated trajectories sampled at fixed times.
//
// A fit (identify/) needs d(weighted residuals)/d(parameters) for its
// trust-region steps and its standard errors; a D-optimal design (optimize/)
// needs d(samples)/d(ln theta) for the Fisher information. Both are the
// Jacobian of a vector function g(z), z in R^P, whose entries are trajectory
// samples at fixed times (dense output, so the samples do not move with z)
// and whose evaluation is a simulation. There is no derivative of the hybrid
// flow to differentiate through the stick/slip events, so the Jacobian is
// taken by differences of perturbed runs.
//
// The library. This code, the simulator pool and the start designs form
// stickslip::estimation, a library of its own above libsim: libsim stays the
// simulator (plain structs in, plain structs out), and the estimation
// machinery is shared by identify and optimize without either depending on
// the other. Like libsim it uses OpenMP and no Ceres or Eigen.
//
// Blocks. g is cut into blocks, each computed by one simulation (an
// experiment of a fit, the one scenario of a Fisher information); a
// coordinate may leave some blocks unchanged (a per-experiment initial
// state), and their rows of its column are zero without a run.
//
// Parallelism and determinism. Every perturbed run of one Jacobian (and the
// unperturbed runs it needs) is one task of a SimulatorPool::ForEach; each
// task writes its own output vector, and columns are formed afterwards in a
// fixed order, so the Jacobian does not depend on the thread count.
//
// Differences, per coordinate k with step h_k (see DifferenceOptions):
//   forward  (g(z + h e_k) - g(z)) / h                 error ~h + noise/h
//   central  (g(z + h e_k) - g(z - h e_k)) / (2h)      error ~h^2 + noise/h
//   Ridders  central differences at h / 2^l, l = 0 .. levels-1, extrapolated
//            (Neville, ratio 4); the entry whose change from its two parents
//            is smallest (max norm over the rows) is kept.
// where noise is the integration error of a run (~rtol). A step that would
// leave the coordinate's bounds is taken on the other side only (one-sided
// difference against g(z)).
//
// Sparsity. Compute fills the dense num_rows x P matrix. ComputeBlocks gives
// the same numbers block by block, each block only over the coordinates it
// depends on: for a function with many blocks that each see a few
// coordinates of their own (the windows of a multiple-shooting fit, each
// with its initial state) that is what a sparse solver takes, and the dense
// matrix would be mostly zeros.
#ifndef STICKSLIP_ESTIMATION_SAMPLED_JACOBIAN_H_
#define STICKSLIP_ESTIMATION_SAMPLED_JACOBIAN_H_

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "stickslip/estimation/simulator_pool.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip::estimation {

enum class Difference { kForward, kCentral, kRidders };
const char* DifferenceName(Difference d);  // "forward", "central", "ridders"

struct DifferenceOptions {
  Difference method{Difference::kCentral};
  // Step h_k = relative_step x unit_k (unit_k from SampledFunction::StepUnit:
  // 1 for a coordinate that is already relative, such as ln theta), until
  // calibrated. In (0, 0.1).
  double relative_step{1e-5};
  // Step calibration (forward and central; 0 = never): at the first Jacobian
  // after construction or ResetSteps(), every coordinate is perturbed once
  // by its step h_k and the step is rescaled to
  //   h_k step_target / change_k,  change_k = ||g(z + h_k e_k) - g(z)|| / ||s||,
  // s the simulated signal (SampledFunction::SignalNorm2), so that every
  // perturbation changes the output by step_target relative to its size:
  // too small a change drowns in the integration noise of the perturbed
  // runs, too large a one is not linear. The calibrated step is kept within
  // [min_relative_step, max_relative_step] x unit_k; it stays in force until
  // ResetSteps(). In [0, 0.1).
  double step_target{0.0};
  double min_relative_step{1e-8};
  double max_relative_step{1e-2};
  // Ridders: initial step ridders_initial_step x unit_k (calibration does not
  // apply) and ridders_levels >= 1 halvings: 2 ridders_levels runs per
  // coordinate and block.
  double ridders_initial_step{1e-3};
  int ridders_levels{3};
};

// The function g. Implementations are called from several threads at once
// (EvaluateBlock with distinct simulators): everything but the output must
// be read-only there.
class SampledFunction {
 public:
  virtual ~SampledFunction() = default;
  virtual int num_coordinates() const = 0;  // P
  virtual int num_blocks() const = 0;
  virtual int num_rows() const = 0;         // size of g
  // Block b fills rows [block_offset(b), block_offset(b) + its size).
  virtual int block_offset(int block) const = 0;
  // Whether block b changes with coordinate k (default: every block).
  virtual bool DependsOn(int /*block*/, int /*coordinate*/) const { return true; }
  // Bounds of coordinate k: perturbations stay within [lower, upper].
  virtual double lower(int /*coordinate*/) const {
    return -std::numeric_limits<double>::infinity();
  }
  virtual double upper(int /*coordinate*/) const {
    return std::numeric_limits<double>::infinity();
  }
  // Scale of coordinate k's steps at z (see DifferenceOptions::relative_step).
  virtual double StepUnit(int /*coordinate*/, const double* /*z*/) const { return 1.0; }
  // ||s||^2 of the simulated signal whose relative change step calibration
  // measures, given base = g(z) (default: ||g(z)||^2, for a g that is the
  // signal itself).
  virtual double SignalNorm2(const double* base) const;
  // Whether step calibration measures the change caused by a coordinate
  // against the signal of the blocks that depend on it (true), or against
  // the whole signal (false, the default). With many blocks each depending
  // on coordinates of its own, the whole signal would make every local
  // perturbation look negligible and push its step to the largest allowed.
  virtual bool LocalStepCalibration() const { return false; }
  // ||s_b||^2 of block b's signal given its rows `base_block` of g(z), for
  // LocalStepCalibration (default: the squared norm of those rows).
  virtual double BlockSignalNorm2(int block, const double* base_block) const;
  // Whether column k of block b follows from g(z) alone, without a run (a
  // coordinate that only scales or shifts the output, such as a sensor's
  // gain or offset): then BaseColumn fills it, and it takes no perturbed
  // runs and no step calibration. Default: none.
  virtual bool ColumnFromBase(int /*block*/, int /*coordinate*/) const { return false; }
  // Rows of block b of column k at z, given base = that block of g(z);
  // `column` has the block's rows.
  virtual void BaseColumn(int /*block*/, int /*coordinate*/, const double* /*z*/,
                          const double* /*base*/, double* /*column*/) const {}
  // Block b of g at z + dz e_k (coordinate -1: at z), run on `simulator`,
  // into *out (resized to the block's rows). False with *error on failure.
  virtual bool EvaluateBlock(HybridSimulator& simulator, int block, const double* z,
                             int coordinate, double dz, std::vector<double>* out,
                             std::string* error) const = 0;
};

// One block's part of the Jacobian: its rows, and the columns of the
// coordinates the block depends on.
struct BlockJacobian {
  int rows{0};
  std::vector<int> coordinates;  // increasing
  std::vector<double> values;    // row-major rows x coordinates.size()
};

// Rows of block b of f (from the block offsets).
int BlockRows(const SampledFunction& f, int block);

class SampledJacobian {
 public:
  // The pool runs the simulations; it must outlive this object.
  SampledJacobian(const DifferenceOptions& options, SimulatorPool* pool);

  const DifferenceOptions& options() const { return options_; }

  // g(z) into g (size num_rows), its blocks in parallel. False with *error
  // (that of the first failing block) if a run failed.
  bool Evaluate(const SampledFunction& f, const double* z, double* g, std::string* error);

  // The row-major num_rows x P Jacobian dg/dz at z. `base` is g(z) if known,
  // else nullptr: then g(z) is computed too if base_out is given (size
  // num_rows) or a difference needs it (forward, one-sided, calibration),
  // in the same parallel batch as the perturbations (before them in task
  // order), or before the step calibration. Calibrates the steps first when
  // asked for and not done yet. False with *error (that of the first
  // failing run in task order) if a run failed.
  bool Compute(const SampledFunction& f, const double* z, const double* base,
               double* base_out, double* jacobian, std::string* error);
  // The same Jacobian (same runs, same numbers) by blocks: (*blocks)[b] for
  // block b, resized to num_blocks.
  bool ComputeBlocks(const SampledFunction& f, const double* z, const double* base,
                     double* base_out, std::vector<BlockJacobian>* blocks,
                     std::string* error);

  // Step of coordinate k at z (calibrated, if done; signed positive).
  double Step(const SampledFunction& f, int k, const double* z) const;
  // Forgets calibrated steps: the next Compute calibrates again.
  void ResetSteps() { steps_.clear(); }
  const std::vector<double>& calibrated_steps() const { return steps_; }
  // Simulations run by this object so far (see set_stop_at_failure).
  long simulations() const { return simulations_; }
  // Whether a batch stops at its first failing run in task order: runs after
  // it are skipped (one-simulator pool) or, if they ran already in parallel,
  // not counted; simulations() then counts the runs up to and including the
  // failure, whatever the thread count. Default false: every run of a batch
  // is made and counted.
  void set_stop_at_failure(bool stop) { stop_at_failure_ = stop; }

 private:
  struct Task;
  // Entries of one column of one block, in the order Compute forms them.
  using ColumnSink =
      std::function<void(int coordinate, int block, const std::vector<double>& entries)>;
  bool ComputeColumns(const SampledFunction& f, const double* z, const double* base,
                      double* base_out, const ColumnSink& sink, std::string* error);
  bool NeedsCalibration() const;
  bool Calibrate(const SampledFunction& f, const double* z, const double* base,
                 std::string* error);
  bool RunTasks(const SampledFunction& f, const double* z, std::vector<Task>* tasks,
                std::string* error);

  DifferenceOptions options_;
  SimulatorPool* pool_;
  std::vector<double> steps_;  // calibrated, per coordinate; empty = not yet
  long simulations_{0};
  bool stop_at_failure_{false};
};

}  // namespace stickslip::estimation

#endif  // STICKSLIP_ESTIMATION_SAMPLED_JACOBIAN_H_
