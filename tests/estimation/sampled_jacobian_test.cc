// The sampled-trajectory Jacobian on functions with known derivatives
// (truncation orders of forward, central and Ridders differences, one-sided
// steps at a bound, blocks a coordinate does not touch, step calibration on
// a linear function), and on real simulations: the same Jacobian for 1 and 2
// threads, bit for bit. Also the simulator pool's loop.
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stickslip/estimation/sampled_jacobian.h"
#include "stickslip/estimation/simulator_pool.h"

namespace stickslip::estimation {
namespace {

constexpr int kRows = 11;  // rows per block, t_i = i / 10 in [0, 1]

double T(int i) { return i / 10.0; }

// Two blocks of kRows rows, z in R^2:
//   block 0: g_i = exp(z0 t_i) + z1 t_i^2     (both coordinates)
//   block 1: g_i = sin(z0 + t_i)              (z0 only)
class Analytic : public SampledFunction {
 public:
  int num_coordinates() const override { return 2; }
  int num_blocks() const override { return 2; }
  int num_rows() const override { return 2 * kRows; }
  int block_offset(int b) const override { return b * kRows; }
  bool DependsOn(int b, int k) const override { return !(b == 1 && k == 1); }
  double upper(int k) const override { return k == 0 ? z0_upper : SampledFunction::upper(k); }
  bool EvaluateBlock(HybridSimulator&, int b, const double* z, int k, double dz,
                     std::vector<double>* out, std::string*) const override {
    const double z0 = z[0] + (k == 0 ? dz : 0.0), z1 = z[1] + (k == 1 ? dz : 0.0);
    ++runs[b][k + 1];
    out->resize(kRows);
    for (int i = 0; i < kRows; ++i) {
      (*out)[static_cast<size_t>(i)] =
          b == 0 ? std::exp(z0 * T(i)) + z1 * T(i) * T(i) : std::sin(z0 + T(i));
    }
    return true;
  }
  // The exact dg/dz, row-major.
  std::vector<double> Exact(const double* z) const {
    std::vector<double> j(2 * kRows * 2, 0.0);
    for (int i = 0; i < kRows; ++i) {
      j[static_cast<size_t>(2 * i)] = T(i) * std::exp(z[0] * T(i));
      j[static_cast<size_t>(2 * i + 1)] = T(i) * T(i);
      j[static_cast<size_t>(2 * (kRows + i))] = std::cos(z[0] + T(i));
    }
    return j;
  }
  double z0_upper{std::numeric_limits<double>::infinity()};
  mutable std::atomic<int> runs[2][3]{};  // [block][coordinate + 1]
};

double MaxError(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

std::vector<double> Jacobian(const SampledFunction& f, const DifferenceOptions& o,
                             SimulatorPool* pool, const double* z) {
  SampledJacobian jac(o, pool);
  std::vector<double> j(static_cast<size_t>(f.num_rows() * f.num_coordinates()));
  std::vector<double> base(static_cast<size_t>(f.num_rows()));
  std::string error;
  EXPECT_TRUE(jac.Compute(f, z, nullptr, base.data(), j.data(), &error)) << error;
  return j;
}

TEST(SampledJacobian, TruncationOrders) {
  SimulatorPool pool(2);
  Analytic f;
  const double z[2] = {0.5, -0.3};
  const std::vector<double> exact = f.Exact(z);
  DifferenceOptions o;
  o.relative_step = 1e-3;
  // Forward: error <= h/2 max|g''| = h/2 max(t^2 e^{z0 t}, |sin|) <= h/2 x 1.65;
  // rounding ~1e-16 / h = 1e-13 is negligible.
  o.method = Difference::kForward;
  EXPECT_LT(MaxError(Jacobian(f, o, &pool, z), exact), 0.5 * 1e-3 * 1.7);
  EXPECT_GT(MaxError(Jacobian(f, o, &pool, z), exact), 1e-6);  // and it is first order
  // Central: h^2/6 max|g'''| <= 1e-6 / 6 x 1.65 = 2.8e-7.
  o.method = Difference::kCentral;
  EXPECT_LT(MaxError(Jacobian(f, o, &pool, z), exact), 3e-7);
  // Ridders from h = 0.2 (central error there ~7e-3) over 4 levels: the
  // extrapolation removes h^2, h^4, h^6 terms; what remains (h/8)^8 terms
  // and rounding ~1e-16 / 0.025) is below 1e-10.
  o.method = Difference::kRidders;
  o.ridders_initial_step = 0.2;
  o.ridders_levels = 4;
  EXPECT_LT(MaxError(Jacobian(f, o, &pool, z), exact), 1e-10);
  // Runs: 2 levels x 2 sides x (2 blocks for z0 + 1 block for z1), plus
  // the unperturbed run of each block. Block 1 never runs for z1.
  EXPECT_EQ(f.runs[1][2].load(), 0);
}

TEST(SampledJacobian, OneSidedAtABound) {
  SimulatorPool pool(1);
  Analytic f;
  const double z[2] = {0.5, -0.3};
  f.z0_upper = 0.5;  // z0 sits on its upper bound: only z0 - h is allowed
  DifferenceOptions o;
  o.relative_step = 1e-4;
  const std::vector<double> j = Jacobian(f, o, &pool, z);
  // Backward difference: first order, error <= h/2 x 1.65.
  EXPECT_LT(MaxError(j, f.Exact(z)), 0.5 * 1e-4 * 1.7);
  // z1 is unbounded: still central, and the rows of block 1 stay zero.
  for (int i = 0; i < kRows; ++i) {
    EXPECT_EQ(j[static_cast<size_t>(2 * (kRows + i) + 1)], 0.0);
    EXPECT_NEAR(j[static_cast<size_t>(2 * i + 1)], T(i) * T(i), 1e-10);  // linear in z1: exact to rounding
  }
}

// g = A z + c, one block: the calibrated step of coordinate k must be
// step_target ||g(z)|| / ||A_k|| (the change of a linear map is exactly
// proportional to the step).
class Linear : public SampledFunction {
 public:
  int num_coordinates() const override { return 2; }
  int num_blocks() const override { return 1; }
  int num_rows() const override { return 3; }
  int block_offset(int) const override { return 0; }
  bool EvaluateBlock(HybridSimulator&, int, const double* z, int k, double dz,
                     std::vector<double>* out, std::string*) const override {
    const double z0 = z[0] + (k == 0 ? dz : 0.0), z1 = z[1] + (k == 1 ? dz : 0.0);
    *out = {1.0 + 2.0 * z0, 3.0 - 1e-3 * z1, 0.5 * z0 + 4e-3 * z1};
    return true;
  }
};

TEST(SampledJacobian, StepCalibration) {
  SimulatorPool pool(1);
  Linear f;
  const double z[2] = {0.2, 1.0};
  DifferenceOptions o;
  o.step_target = 1e-4;
  SampledJacobian jac(o, &pool);
  std::vector<double> j(6), base(3);
  std::string error;
  ASSERT_TRUE(jac.Compute(f, z, nullptr, base.data(), j.data(), &error)) << error;
  const double g = std::sqrt(1.4 * 1.4 + (3.0 - 1e-3) * (3.0 - 1e-3) + (0.1 + 4e-3) * (0.1 + 4e-3));
  const double a0 = std::sqrt(4.0 + 0.25), a1 = std::sqrt(1e-6 + 16e-6);
  ASSERT_EQ(jac.calibrated_steps().size(), 2u);
  // Rounding of the differences of O(1) values at steps ~1e-5: relative
  // error ~1e-16 / 1e-5 ~ 1e-11 on the measured change.
  EXPECT_NEAR(jac.calibrated_steps()[0] / (1e-4 * g / a0), 1.0, 1e-9);
  // a1 is tiny: the step wants to be 1e-4 x 3.2 / 4.1e-3 = 0.08, clamped at 1e-2.
  EXPECT_EQ(jac.calibrated_steps()[1], 1e-2);
  EXPECT_NEAR(j[0], 2.0, 1e-9);
  EXPECT_NEAR(j[3], -1e-3, 1e-12);
  // Calibration: one perturbed run per coordinate, then 2 per coordinate, and
  // one unperturbed run.
  EXPECT_EQ(jac.simulations(), 2 + 4 + 1);
}

TEST(SampledJacobian, UnperturbedRunOnlyWhenNeeded) {
  SimulatorPool pool(1);
  Linear f;
  const double z[2] = {0.2, 1.0};
  std::vector<double> j(6), base(3);
  std::string error;
  DifferenceOptions o;  // central, fixed step
  SampledJacobian central(o, &pool);
  ASSERT_TRUE(central.Compute(f, z, nullptr, nullptr, j.data(), &error)) << error;
  EXPECT_EQ(central.simulations(), 4);  // +-h per coordinate; g(z) is not needed
  ASSERT_TRUE(central.Compute(f, z, nullptr, base.data(), j.data(), &error)) << error;
  EXPECT_EQ(central.simulations(), 4 + 5);  // g(z) asked for
  EXPECT_EQ(base, (std::vector<double>{1.4, 3.0 - 1e-3, 0.1 + 4e-3}));
  o.method = Difference::kForward;
  SampledJacobian forward(o, &pool);
  ASSERT_TRUE(forward.Compute(f, z, nullptr, nullptr, j.data(), &error)) << error;
  EXPECT_EQ(forward.simulations(), 2 + 1);  // +h per coordinate, and g(z)
  ASSERT_TRUE(forward.Compute(f, z, base.data(), nullptr, j.data(), &error)) << error;
  EXPECT_EQ(forward.simulations(), 3 + 2);  // g(z) given
}

TEST(SampledJacobian, BlocksHoldTheSameNumbersAsTheDenseMatrix) {
  // ComputeBlocks runs the same perturbations and forms the same column
  // entries, so every entry must equal the dense Jacobian's bit for bit;
  // block 1 does not depend on z1, so its matrix has only z0's column.
  SimulatorPool pool(2);
  Analytic f;
  const double z[2] = {0.5, -0.3};
  for (Difference method : {Difference::kForward, Difference::kCentral, Difference::kRidders}) {
    DifferenceOptions o;
    o.method = method;
    o.step_target = method == Difference::kRidders ? 0.0 : 1e-4;
    const std::vector<double> dense = Jacobian(f, o, &pool, z);
    SampledJacobian jac(o, &pool);
    std::vector<BlockJacobian> blocks;
    std::string error;
    ASSERT_TRUE(jac.ComputeBlocks(f, z, nullptr, nullptr, &blocks, &error)) << error;
    ASSERT_EQ(blocks.size(), 2u);
    EXPECT_EQ(blocks[0].coordinates, (std::vector<int>{0, 1}));
    EXPECT_EQ(blocks[1].coordinates, (std::vector<int>{0}));
    for (int b = 0; b < 2; ++b) {
      ASSERT_EQ(blocks[static_cast<size_t>(b)].rows, kRows);
      const size_t m = blocks[static_cast<size_t>(b)].coordinates.size();
      for (int i = 0; i < kRows; ++i) {
        for (size_t c = 0; c < m; ++c) {
          const int k = blocks[static_cast<size_t>(b)].coordinates[c];
          EXPECT_EQ(blocks[static_cast<size_t>(b)].values[static_cast<size_t>(i) * m + c],
                    dense[static_cast<size_t>(b * kRows + i) * 2 + static_cast<size_t>(k)])
              << DifferenceName(method) << " block " << b << " row " << i;
        }
      }
    }
  }
}

// Two blocks of the Linear map, coordinate k moving block k only, with
// local step calibration: the step of coordinate 1 is measured against
// block 1's signal alone.
class LocalLinear : public SampledFunction {
 public:
  int num_coordinates() const override { return 2; }
  int num_blocks() const override { return 2; }
  int num_rows() const override { return 4; }
  int block_offset(int b) const override { return 2 * b; }
  bool DependsOn(int b, int k) const override { return b == k; }
  bool LocalStepCalibration() const override { return local; }
  bool EvaluateBlock(HybridSimulator&, int b, const double* z, int k, double dz,
                     std::vector<double>* out, std::string*) const override {
    const double zb = z[b] + (k == b ? dz : 0.0);
    // Block 0: a large signal; block 1: a small one.
    *out = b == 0 ? std::vector<double>{100.0 + zb, 200.0} : std::vector<double>{1.0 + zb, 2.0};
    return true;
  }
  bool local{true};
};

TEST(SampledJacobian, LocalCalibrationMeasuresABlockAgainstItsOwnSignal) {
  // Linear in each coordinate with slope 1 in one row: the change of a step
  // h is exactly h, so the calibrated step is step_target ||s|| with s the
  // signal it is measured against: block 1's own (|(1.2, 2)|) when local;
  // the whole (|(100.3, 200, 1.2, 2)|) when not, which asks for a step of
  // 0.022 and gets the largest allowed, 1e-2: the local perturbation looks
  // negligible against the other block's signal.
  SimulatorPool pool(1);
  LocalLinear f;
  const double z[2] = {0.3, 0.2};
  DifferenceOptions o;
  o.step_target = 1e-4;
  for (bool local : {true, false}) {
    f.local = local;
    SampledJacobian jac(o, &pool);
    std::vector<BlockJacobian> blocks;
    std::string error;
    ASSERT_TRUE(jac.ComputeBlocks(f, z, nullptr, nullptr, &blocks, &error)) << error;
    const double own1 = std::sqrt(1.2 * 1.2 + 4.0);
    const double all = std::sqrt(100.3 * 100.3 + 200.0 * 200.0 + 1.2 * 1.2 + 4.0);
    // Rounding of differences of O(100) values at steps ~1e-4..1e-2.
    EXPECT_NEAR(jac.calibrated_steps()[1], local ? 1e-4 * own1 : std::min(1e-4 * all, 1e-2), 1e-9)
        << local;
    EXPECT_NEAR(blocks[1].values[0], 1.0, 1e-9);
  }
}

// The paper's set-up over 0.3 s, sampled at 200 Hz: current and angle as
// functions of z = (ln mu, ln k_e).
class Simulated : public SampledFunction {
 public:
  Simulated() {
    scenario.t_a = 0.3;
    for (int i = 0; i <= 60; ++i) record.sample_times.push_back(i / 200.0);
    record.events = false;
  }
  int num_coordinates() const override { return 2; }
  int num_blocks() const override { return 1; }
  int num_rows() const override { return 2 * 61; }
  int block_offset(int) const override { return 0; }
  bool EvaluateBlock(HybridSimulator& sim, int, const double* z, int k, double dz,
                     std::vector<double>* out, std::string* error) const override {
    Scenario s = scenario;
    s.model.mu = scenario.model.mu * std::exp(z[0] + (k == 0 ? dz : 0.0));
    s.model.k_e = scenario.model.k_e * std::exp(z[1] + (k == 1 ? dz : 0.0));
    const SimulationResult r = sim.Run(s, SimulatorOptions{}, record);
    if (!r.ok) {
      *error = r.message;
      return false;
    }
    out->clear();
    for (const Sample& x : r.trajectory) out->push_back(x.c);
    for (const Sample& x : r.trajectory) out->push_back(x.alpha);
    return true;
  }
  Scenario scenario;
  RecordOptions record;
};

TEST(SampledJacobian, SameForAnyThreadCount) {
  Simulated f;
  const double z[2] = {0.0, 0.0};
  DifferenceOptions o;
  o.step_target = 1e-4;
  SimulatorPool one(1), two(2);
  HybridSimulator own;
  SimulatorPool borrowed(&own);
  const std::vector<double> a = Jacobian(f, o, &one, z);
  EXPECT_EQ(Jacobian(f, o, &two, z), a);
  EXPECT_EQ(Jacobian(f, o, &borrowed, z), a);
  double norm = 0.0;
  for (double x : a) norm += x * x;
  EXPECT_GT(norm, 0.0);  // the traces do depend on mu and k_e
}

TEST(SimulatorPool, EveryIndexOnceAndExceptionsRethrown) {
  SimulatorPool pool(2);
  EXPECT_EQ(pool.size(), 2);
  std::vector<std::atomic<int>> hits(100);
  pool.ForEach(100, [&](long i, HybridSimulator&) { ++hits[static_cast<size_t>(i)]; });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
  try {
    pool.ForEach(10, [](long i, HybridSimulator&) {
      if (i == 3 || i == 7) throw std::runtime_error("task " + std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "task 3");  // the lowest index
  }
  EXPECT_GE(SimulatorPool(0).size(), 1);
}

}  // namespace
}  // namespace stickslip::estimation
