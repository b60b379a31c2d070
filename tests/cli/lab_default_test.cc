// The first identify job a lab user writes, on the independent reference
// corpus (tests/reference/README.md: recordings made by a second simulator
// with lab effects, across the rig's regimes): no "method", "window" or
// "start" key, only what the user knows (the current sensor's sigma, the
// encoder's counts and quantizer or the angle sensor's sigma, the commanded
// voltage, its time origin) and guesses 20-50% off (mu 1.2, b_m 1.2e-4,
// k_e 0.065). The fit chooses its method (docs/identification.md,
// "Choosing the method").
//
// Criteria. A case whose model holds the data's effects: mu, b_m, k_e
// within 3 SE and 5% of the truth with "adequate": true on every seed
// (a correct fit keeps |z| <= 3 with probability 0.997 per parameter).
// A case whose model lacks an effect: "adequate": false and a warning that
// names the job key that adds it; never |z| > 3 with "adequate": true.
// Coverage: the 95% intervals of 20 noise seeds (noise drawn afresh in both
// channels) cover the truth for 17-20 of them per parameter: binomial(20,
// 0.95) puts P(< 17) at 1.6%, while intervals half as wide as they should
// be would cover ~68% (13-14 of 20).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "corpus_jobs.h"
#include "test_util.h"

namespace stickslip::cli::testing {
namespace {

using nlohmann::json;

const std::vector<std::string> kPhysical = {"mu", "b_m", "k_e"};

// Seeds `seeds` (1-based, all when empty) of `case_name`: within 3 SE and
// 5%, adequate; returns the coverage count per parameter.
std::map<std::string, int> ExpectRecovered(const std::string& case_name,
                                           const json& extra = json::object(),
                                           std::vector<int> seeds = {}) {
  std::map<std::string, int> covered;
  const std::vector<json> recs = Recordings(case_name);
  EXPECT_FALSE(recs.empty()) << case_name;
  for (const json& r : recs) {
    if (!seeds.empty() && std::find(seeds.begin(), seeds.end(), r["seed"].get<int>()) == seeds.end()) {
      continue;
    }
    SCOPED_TRACE(r["name"].get<std::string>());
    const json res = RunCorpusFit(r, extra);
    if (!res.value("ok", false)) {
      ADD_FAILURE() << res.dump().substr(0, 2000);
      continue;
    }
    EXPECT_TRUE(res["adequate"].get<bool>()) << res["warnings"].dump();
    for (const std::string& name : kPhysical) {
      const json& p = res["parameters"][name];
      const double truth = CorpusTruth(r, name), est = p["estimate"].get<double>();
      const double se = p["std_error"].get<double>();
      EXPECT_LE(std::fabs(est - truth), 3.0 * se)
          << name << " = " << est << " +- " << se << "; " << res["method_choice"].dump();
      EXPECT_LE(std::fabs(est - truth), 0.05 * truth) << name << " = " << est;
      if (p["ci95"][0].get<double>() <= truth && truth <= p["ci95"][1].get<double>()) {
        ++covered[name];
      }
    }
  }
  return covered;
}

TEST(FirstJob, ChaoticEncoderRecordWithSpikesAndANoisyVoltageColumn) {
  // mu = 1.1 (a chaotic band), 5 s, 1000-count floor encoder, spikes.
  const auto covered = ExpectRecovered("k_mu11_encoder_spikes");
  for (const std::string& name : kPhysical) EXPECT_GE(covered.at(name), 4) << name;
}

TEST(FirstJob, AMovingRecordAfterTheTimeOrigin) {
  // The voltage generator starts at logger time 35.2 s, the record at 37.2
  // s (rig time 2 s, mid-motion): the job states the generator's sine and
  // its time origin, the fit estimates the state at the first sample.
  ExpectRecovered("p_origin_moving",
                  {{"time_origin", 35.2},
                   {"voltage", {{"type", "sine"}, {"v0", 4}, {"v1", 4}, {"omega_v", 30}}}});
}

TEST(FirstJob, AStableOrbitAtOneHundredHertz) {
  // mu = 0.8 (lambda = -3.3 1/s), 20 s at 100 Hz: predictable, so single
  // shooting, which fits it.
  for (const json& r : Recordings("o_mu08_100hz")) {
    const json res = RunCorpusFit(r, json::object());
    ASSERT_TRUE(res.value("ok", false));
    EXPECT_EQ(res["method_used"], "single_shooting") << res["method_choice"].dump();
  }
  ExpectRecovered("o_mu08_100hz");
}

TEST(FirstJob, ChaoticRoundingEncoderOverTenSeconds) {
  // mu = 1.8, 2048-count round encoder, 10 s: multiple shooting.
  ExpectRecovered("m_mu18_encoder2048_round", json::object(), {1, 2});
}

TEST(FirstJob, TwentySecondsInAChaoticBand) {
  ExpectRecovered("n_mu11_20s", json::object(), {1});
}

TEST(FirstJob, ViscousCartFrictionTheModelLacksIsAMisfitThatNamesItsKey) {
  // mu = 1.6 with c_v = 1 N s/m: the default model has no c_v. The fit
  // must say misfit (never |z| > 3 with adequate), and name "c_v" as the
  // key to add; with c_v fitted the same records are recovered.
  for (const json& r : Recordings("l_mu16_viscous")) {
    if (r["seed"].get<int>() > 2) continue;
    SCOPED_TRACE(r["name"].get<std::string>());
    const json res = RunCorpusFit(r, json::object());
    ASSERT_TRUE(res.value("ok", false));
    EXPECT_FALSE(res["adequate"].get<bool>()) << res["parameters"].dump();
    bool named = false;
    for (const json& w : res["warnings"]) {
      named = named || w.get<std::string>().find("add \"c_v\" to \"fit.parameters\"") !=
                           std::string::npos;
    }
    EXPECT_TRUE(named) << res["warnings"].dump();
  }
  ExpectRecovered("l_mu16_viscous", {{"fit", {{"parameters", {"mu", "b_m", "k_e", "c_v"}}}}},
                  {1, 2});
}

// 20 seeds of 10 s at mu (the case): each within 3 SE and 5%, adequate,
// and 17-20 of the 95% intervals covering the truth per parameter.
void ExpectCoverage(const std::string& case_name) {
  ASSERT_EQ(Recordings(case_name).size(), 20u);
  const auto covered = ExpectRecovered(case_name);
  for (const std::string& name : kPhysical) {
    const int c = covered.count(name) ? covered.at(name) : 0;
    EXPECT_GE(c, 17) << name;
    std::printf("%s coverage %s: %d of 20\n", case_name.c_str(), name.c_str(), c);
  }
}

TEST(FirstJobCoverage, TwentySeedsAtMu1_1) { ExpectCoverage("cov_mu11_10s"); }
TEST(FirstJobCoverage, TwentySeedsAtMu2_5) { ExpectCoverage("cov_mu25_10s"); }

}  // namespace
}  // namespace stickslip::cli::testing
