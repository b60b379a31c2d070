// identify on the independent reference corpus (tests/reference/README.md):
// recordings made by a second implementation of the rig with the effects of a
// real lab (encoder, sensor offset and gain, delay, unknown start, time
// origin, noisy voltage, spikes, unmodelled friction). Each is fitted through
// the real `stickslip` binary with the default job and only what a lab user
// knows (the manifest's "known": the current sensor's sigma, the encoder's
// counts and quantizer or the angle sensor's sigma) plus the voltage they
// commanded; guesses 20-30% off the truth for mu, b_m and k_e.
//
// Criteria (the corpus' truth is the manifest's): mu, b_m and k_e within 3 SE
// and 5% of the truth on every seed, and their 95% intervals covering the
// truth for at least 4 of the 5 seeds. With SEs of 0.02-1% and 5 seeds,
// either can fail for a biased fit; a correct one keeps |z| <= 3 with
// probability 0.997 per parameter and misses coverage on more than one of
// five seeds with probability 0.023 (binomial, 0.05 per seed).
#include <cmath>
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

// Every seed of `case_name` within 3 SE and 5%, coverage >= 4 of 5, adequate.
void ExpectRecovered(const std::string& case_name, const json& extra = json::object()) {
  const std::vector<json> recs = Recordings(case_name);
  ASSERT_EQ(recs.size(), 5u) << case_name;
  std::map<std::string, int> covered;
  for (const json& r : recs) {
    SCOPED_TRACE(r["name"].get<std::string>());
    const json res = RunCorpusFit(r, extra);
    ASSERT_TRUE(res.value("ok", false)) << res.dump();
    EXPECT_TRUE(res["adequate"].get<bool>()) << res["warnings"].dump();
    for (const std::string name : {"mu", "b_m", "k_e"}) {
      const json& p = res["parameters"][name];
      const double truth = CorpusTruth(r, name), est = p["estimate"].get<double>();
      const double se = p["std_error"].get<double>();
      EXPECT_LE(std::fabs(est - truth), 3.0 * se) << name << " = " << est << " +- " << se;
      EXPECT_LE(std::fabs(est - truth), 0.05 * truth) << name << " = " << est;
      if (p["ci95"][0].get<double>() <= truth && truth <= p["ci95"][1].get<double>()) {
        ++covered[name];
      }
    }
  }
  for (const std::string name : {"mu", "b_m", "k_e"}) EXPECT_GE(covered[name], 4) << name;
}

TEST(LabCorpus, EncoderFloor) { ExpectRecovered("a_encoder"); }
TEST(LabCorpus, CurrentOffset) { ExpectRecovered("b_current_offset"); }
TEST(LabCorpus, Delay) { ExpectRecovered("c_delay"); }
TEST(LabCorpus, FractionalDelay) { ExpectRecovered("c2_delay_fractional"); }
TEST(LabCorpus, UnknownStart) { ExpectRecovered("d_unknown_start"); }
TEST(LabCorpus, TimeOrigin) { ExpectRecovered("e_time_origin"); }
TEST(LabCorpus, GainAndSpikes) { ExpectRecovered("i_gain_spikes"); }
TEST(LabCorpus, Combined) { ExpectRecovered("j_combined"); }
TEST(LabCorpus, NoisyRecordedVoltage) {
  ExpectRecovered("h_voltage_noise", json{{"use_recorded_voltage", true}});
}

TEST(LabCorpus, UnknownStartIsEstimatedAndSaidSo) {
  const json r = Recordings("d_unknown_start").front();
  const json res = RunCorpusFit(r, json::object());
  ASSERT_TRUE(res.value("ok", false));
  // The record starts at 44 rad/s: alpha0, omega0, c0 are fitted and the
  // truth (the manifest's state at the first sample) is within 3 SE.
  const json& s = r["truth"]["state_at_first_sample"];
  for (const auto& [name, key] : {std::pair{"alpha0", "alpha"}, {"omega0", "omega"}, {"c0", "c"}}) {
    const json& p = res["parameters"][name];
    EXPECT_LE(std::fabs(p["estimate"].get<double>() - s[key].get<double>()),
              3.0 * p["std_error"].get<double>()) << name;
  }
  EXPECT_NE(res["notes"].dump().find("initial state estimated"), std::string::npos);
}

// mu_s = 1.3 mu_k in the data: the Coulomb model (mu alone) is not
// adequate; the comparison picks the candidate with mu_static, which
// recovers mu and mu_static within 3 SE.
TEST(LabCorpus, StaticFrictionIsFoundMissingAndChosen) {
  const json r = Recordings("g_static_friction").front();
  const json cands = json::array({{{"name", "coulomb"}, {"add", json::array()}},
                                  {{"name", "static"}, {"add", {"mu_static"}}}});
  const json res = RunCorpusFit(r, json{{"fit", {{"candidates", cands}}}});
  ASSERT_TRUE(res.value("ok", false));
  const json& c = res["comparison"];
  EXPECT_EQ(c["chosen"], "static") << c["reason"];
  EXPECT_FALSE(c["candidates"][0]["adequate"].get<bool>());
  EXPECT_TRUE(c["candidates"][1]["adequate"].get<bool>()) << c["candidates"][1]["warnings"];
  ASSERT_EQ(c["likelihood_ratio_tests"].size(), 1u);
  EXPECT_LT(c["likelihood_ratio_tests"][0]["p_value"].get<double>(), 1e-6);
  for (const std::string name : {"mu", "mu_static"}) {
    const json& p = res["parameters"][name];
    EXPECT_LE(std::fabs(p["estimate"].get<double>() - CorpusTruth(r, name)),
              3.0 * p["std_error"].get<double>()) << name;
  }
}

// c_v = 2 N s/m in the data: the Coulomb model is not adequate; the
// comparison picks the candidate that fits c_v, which recovers c_v, mu, b_m
// and k_e within 3 SE (the recording is the independent rig's, whose viscous
// term is the force -c_v xdot that libsim models).
TEST(LabCorpus, ViscousCartFrictionIsFoundMissingAndChosen) {
  const json r = Recordings("f_viscous_cart").front();
  const json cands = json::array({{{"name", "coulomb"}, {"add", json::array()}},
                                  {{"name", "viscous"}, {"add", {"c_v"}}}});
  const json res = RunCorpusFit(r, json{{"c_v", 1.0}, {"fit", {{"candidates", cands}}}});
  ASSERT_TRUE(res.value("ok", false));
  const json& c = res["comparison"];
  EXPECT_EQ(c["chosen"], "viscous") << c["reason"];
  EXPECT_FALSE(c["candidates"][0]["adequate"].get<bool>());
  EXPECT_TRUE(c["candidates"][1]["adequate"].get<bool>()) << c["candidates"][1]["warnings"];
  ASSERT_EQ(c["likelihood_ratio_tests"].size(), 1u);
  EXPECT_LT(c["likelihood_ratio_tests"][0]["p_value"].get<double>(), 1e-6);
  for (const std::string name : {"c_v", "mu", "b_m", "k_e"}) {
    const json& p = res["parameters"][name];
    EXPECT_LE(std::fabs(p["estimate"].get<double>() - CorpusTruth(r, name)),
              3.0 * p["std_error"].get<double>()) << name << " = " << p["estimate"];
  }
}

// The same recording fitted without c_v: not adequate, and the warning
// names unmodelled friction among the causes.
TEST(LabCorpus, ViscousCartFrictionIsReportedAsAMisfit) {
  const json r = Recordings("f_viscous_cart").front();
  const json res = RunCorpusFit(r, json::object());
  ASSERT_TRUE(res.value("ok", false));
  EXPECT_FALSE(res["adequate"].get<bool>());
  EXPECT_NE(res["warnings"].dump().find("unmodelled friction"), std::string::npos);
  EXPECT_NE(res["message"].get<std::string>().find("does not explain"), std::string::npos);
}

}  // namespace
}  // namespace stickslip::cli::testing
