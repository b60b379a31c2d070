// Ensembles of simulations: the input contract (the draws are the stated
// function of seed and index), cases with closed-form answers (mu above the
// upper threshold sticks throughout, mu below the onset never sticks),
// determinism across thread counts, validation, and randomised QMC against
// Monte Carlo on the stick time itself.
#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "run_all.h"
#include "stickslip/uq/ensemble.h"
#include "stickslip/uq/random_stream.h"
#include "stickslip/uq/statistics.h"

namespace stickslip::uq {
namespace {

EnsembleProblem MuProblem(const Distribution& mu, double t_a, long n) {
  EnsembleProblem p;
  p.base.t_a = t_a;
  p.parameters = {{"mu", mu}};
  p.design.samples = n;
  p.design.seed = 42;
  return p;
}

using testing::RunAll;

TEST(Ensemble, MonteCarloInputsAreTheQuantilesOfTheSamplesOwnStream) {
  EnsembleProblem p = MuProblem(Distribution::Lognormal(1.0, 0.2), 1.0, 10);
  p.parameters.push_back({"v1", Distribution::Uniform(3, 5)});
  ASSERT_TRUE(p.IsValid(nullptr));
  for (long k : {0L, 7L, 123456L}) {
    std::vector<double> values;
    const Scenario s = SampleScenario(p, k, &values);
    // Parameter j is the quantile of word j of Philox({0, kInputStream, 0, 0}, {seed, k}).
    const auto block = Philox4x64({0, kInputStream, 0, 0}, {42, static_cast<std::uint64_t>(k)});
    ASSERT_EQ(values.size(), 2u);
    EXPECT_EQ(values[0], Distribution::Lognormal(1.0, 0.2).Quantile(BitsToUniform(block[0])));
    EXPECT_EQ(values[1], 3 + 2 * BitsToUniform(block[1]));
    EXPECT_EQ(s.model.mu, values[0]);
    EXPECT_EQ(s.voltage.v1, values[1]);
  }
}

TEST(Ensemble, QmcSamplesInterleaveTheReplicates) {
  EnsembleProblem p = MuProblem(Distribution::Uniform(0, 1), 1.0, 12);
  p.design.method = SamplingMethod::kQuasiMonteCarlo;
  p.design.replicates = 4;
  ASSERT_TRUE(p.IsValid(nullptr));
  for (long k = 0; k < 12; ++k) {
    std::vector<double> values;
    SampleScenario(p, k, &values);
    const RandomizedQmc qmc(QmcSequence::kSobol, 1, 42, static_cast<std::uint64_t>(k % 4));
    EXPECT_EQ(values[0], qmc.Point(static_cast<std::uint64_t>(k / 4))[0]) << k;
    EXPECT_EQ(p.Replicate(k), k % 4);
  }
}

double UpperThreshold(const Scenario& s) {
  // mu_upper = k_e (v0/r + v1/sqrt(r^2 + (l omega_v)^2)) / (m g d): above it
  // the largest motor torque cannot overcome static friction at alpha = pi/2.
  const ModelParameters& m = s.model;
  const VoltageProfile& v = s.voltage;
  return m.k_e * (v.v0 / m.r + v.v1 / std::hypot(m.r, m.l * v.omega_v)) / (m.m * m.g * m.d);
}

TEST(Ensemble, AboveTheUpperThresholdEverySampleSticksThroughout) {
  const EnsembleProblem p = MuProblem(Distribution::Uniform(2.9, 3.4), 2.0, 40);
  ASSERT_NEAR(UpperThreshold(p.base), 2.8314, 1e-4);
  ASSERT_TRUE(p.IsValid(nullptr));
  for (const auto& [k, r] : RunAll(p, 2)) {
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_GT(r.inputs[0], UpperThreshold(p.base));
    EXPECT_EQ(r.stick_time, 2.0);  // one episode [0, t_a]: exact
    ASSERT_EQ(r.episodes, 1);
    EXPECT_EQ(r.episode_list[0].start, 0.0);
    EXPECT_EQ(r.episode_list[0].end, 2.0);
    // The cart stands at x = d cos(pi/2) = 0: the middle of the rail.
    EXPECT_NEAR(r.episode_list[0].position, 0.0, 1e-17);
  }
}

TEST(Ensemble, BelowTheOnsetNoSampleEverSticks) {
  // The paper's curve has no stick below mu = 0.5 over 30 s (Fig. 3).
  const EnsembleProblem p = MuProblem(Distribution::TruncatedNormal(0.3, 0.1, 0.0, 0.45), 30, 24);
  ASSERT_TRUE(p.IsValid(nullptr));
  for (const auto& [k, r] : RunAll(p, 2)) {
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.stick_time, 0.0) << "mu = " << r.inputs[0];
    EXPECT_EQ(r.episodes, 0);
  }
}

TEST(Ensemble, RecordsAreTheSameForOneAndTwoThreadsAndForSingleRuns) {
  EnsembleProblem p = MuProblem(Distribution::Gamma(1.2, 0.3), 3.0, 16);
  p.parameters.push_back({"omega_v", Distribution::Normal(30, 2)});
  const std::map<long, SampleRecord> one = RunAll(p, 1), two = RunAll(p, 2);
  ASSERT_EQ(one.size(), 16u);
  ASSERT_EQ(two.size(), 16u);
  HybridSimulator fresh;
  for (const auto& [k, r] : one) {
    const SampleRecord& s = two.at(k);
    const SampleRecord single = RunSample(p, k, fresh);
    for (const SampleRecord* q : {&s, &single}) {
      EXPECT_EQ(q->inputs, r.inputs);
      EXPECT_EQ(q->stick_time, r.stick_time);
      EXPECT_EQ(q->episodes, r.episodes);
      EXPECT_EQ(q->reversals, r.reversals);
      EXPECT_EQ(q->steps, r.steps);
      ASSERT_EQ(q->episode_list.size(), r.episode_list.size());
      for (size_t e = 0; e < r.episode_list.size(); ++e) {
        EXPECT_EQ(q->episode_list[e].start, r.episode_list[e].start);
        EXPECT_EQ(q->episode_list[e].position, r.episode_list[e].position);
      }
    }
  }
}

TEST(Ensemble, SkippedAndOutOfRangeSamplesAreNotRun) {
  const EnsembleProblem p = MuProblem(Distribution::Uniform(1, 2), 0.5, 10);
  SimulatorPool pool(2);
  std::vector<long> seen;
  RunSamples(p, 2, 8, [](long k) { return k % 2 == 1; }, pool,
             [&](const SampleRecord& r) { seen.push_back(r.index); });
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<long>{2, 4, 6}));
}

TEST(Ensemble, InvalidProblemsAreNamed) {
  auto message = [](const EnsembleProblem& p) {
    std::string e;
    EXPECT_FALSE(p.IsValid(&e));
    return e;
  };
  EnsembleProblem p = MuProblem(Distribution::Normal(0.5, 0.1), 1, 10);
  // normal(0.5, 0.1) reaches 0.5 - 8.3 * 0.1 < 0 at the smallest draw.
  EXPECT_NE(message(p).find("parameters.mu: normal(mean 0.5, sd 0.1) draws values down to -0.3"),
            std::string::npos)
      << message(p);
  EXPECT_NE(message(p).find("mu = -0.3"), std::string::npos);
  p.parameters = {{"muu", Distribution::Uniform(0, 1)}};
  EXPECT_EQ(message(p), "parameters.muu: not a scalar parameter of this scenario");
  p.parameters = {{"mu", Distribution::Uniform(1, 0.5)}};
  EXPECT_EQ(message(p), "parameters.mu.lower = 1 >= upper = 0.5: lower must be < upper");
  p.parameters = {{"mu", Distribution::Uniform(0, 1)}, {"mu", Distribution::Uniform(0, 1)}};
  EXPECT_EQ(message(p), "parameters.mu: listed twice");
  p.parameters = {{"mu", Distribution::Uniform(0, 1)}};
  p.design.method = SamplingMethod::kQuasiMonteCarlo;
  p.design.replicates = 3;
  EXPECT_EQ(message(p), "samples = 10: must be a multiple of replicates = 3");
  p.design.replicates = 1;
  EXPECT_NE(message(p).find("replicates = 1: must be >= 2"), std::string::npos);
}

TEST(Ensemble, QmcMeanStickTimeHasASmallerErrorThanMonteCarloAtEqualN) {
  // mu uniform on [0.9, 1.3] over a 2 s horizon, where the stick time is a
  // piecewise smooth function of mu: 16 randomised-QMC replicates of 64
  // points against 16 independent Monte Carlo ensembles of 64 samples. A
  // one-dimensional function of bounded variation V has QMC error ~ V / n,
  // against sd / sqrt(n) for MC.
  const long n = 64;
  const int reps = 16;
  EnsembleProblem qmc = MuProblem(Distribution::Uniform(0.9, 1.3), 2.0, n * reps);
  qmc.design.method = SamplingMethod::kQuasiMonteCarlo;
  qmc.design.replicates = reps;
  EnsembleProblem mc = MuProblem(Distribution::Uniform(0.9, 1.3), 2.0, n * reps);
  std::vector<RunningMoments> q(reps), m(reps);
  for (const auto& [k, r] : RunAll(qmc, 2)) q[static_cast<size_t>(r.replicate)].Add(r.stick_time);
  for (const auto& [k, r] : RunAll(mc, 2)) m[static_cast<size_t>(k % reps)].Add(r.stick_time);
  RunningMoments q_means, m_means;
  for (int r = 0; r < reps; ++r) {
    q_means.Add(q[static_cast<size_t>(r)].mean());
    m_means.Add(m[static_cast<size_t>(r)].mean());
  }
  // Both estimate the same mean: within 4 combined standard errors.
  EXPECT_NEAR(q_means.mean(), m_means.mean(),
              4 * std::hypot(q_means.sd(), m_means.sd()) / std::sqrt(reps));
  // The spread of QMC replicate means is well below that of MC ensembles
  // (measured: sd 0.0015 against 0.0142 s, ratio 0.10); the F test at 16/16 replicates puts a ratio of
  // sds above 0.5 for equal spreads with probability < 0.4%.
  EXPECT_LT(q_means.sd(), 0.5 * m_means.sd()) << q_means.sd() << " vs " << m_means.sd();
}

}  // namespace
}  // namespace stickslip::uq
