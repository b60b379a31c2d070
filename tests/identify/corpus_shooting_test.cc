// Multiple shooting on long chaotic records made by the independent
// reference simulator (tests/reference/, CTest fixture reference_corpus):
// mu = 2.5 in the paper's set-up, largest Lyapunov exponent 4.4 /s, so that
// no single simulation follows a record past a few seconds. The truth is
// the corpus manifest's.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "stickslip/identify/fit.h"
#include "trace_csv.h"

namespace stickslip::identify {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = STICKSLIP_REFERENCE_CORPUS_DIR;

struct Recording {
  Experiment experiment;
  double mu{0.0}, b_m{0.0}, k_e{0.0};  // the truth
};

// A recording of the corpus with its truth; the fit's scenario is the
// paper's set-up with the recording's voltage (the truth of the parameters
// that are not fitted), its initial state the first sample's.
Recording Load(const std::string& name) {
  std::ifstream in(kCorpus / "manifest.json");
  EXPECT_TRUE(in.good()) << "no corpus at " << kCorpus << " (CTest fixture reference_corpus)";
  const nlohmann::json manifest = nlohmann::json::parse(in);
  Recording r;
  for (const nlohmann::json& e : manifest["recordings"]) {
    if (e["name"] != name) continue;
    const nlohmann::json& params = e["truth"]["model"]["params"];
    r.mu = e["truth"]["model"]["friction"]["mu"].get<double>();
    r.b_m = params["b_m"].get<double>();
    r.k_e = params["k_e"].get<double>();
    Scenario& s = r.experiment.scenario;
    s.model.mu = r.mu;
    const nlohmann::json& v = e["truth"]["voltage_from_first_sample"];
    s.voltage = VoltageProfile::Sine(v["v0"].get<double>(), v["v1"].get<double>(),
                                     v["omega_v"].get<double>());
    const nlohmann::json& x0 = e["truth"]["state_at_first_sample"];
    s.initial.alpha0 = x0["alpha"].get<double>();
    s.initial.omega0 = x0["omega"].get<double>();
    s.initial.c0 = x0["c"].get<double>();
    r.experiment.trace = cli::ReadTraceCsv(kCorpus / e["file"].get<std::string>(), name, {});
    const double sc = e["known"]["sigma_current"].get<double>();
    const nlohmann::json& angle = e["known"]["angle"];
    // Noise-free records get fixed weight scales that make both channels
    // count (as tests/identify/fit_test.cc does for noise-free data).
    r.experiment.sigma_current = sc > 0.0 ? sc : 1e-2;
    r.experiment.sigma_angle = angle["sensor"] == "gaussian" ? angle["sigma"].get<double>() : 1e-3;
    if (angle["sensor"] == "encoder") {
      // What the lab knows of its encoder: counts and quantizer; its
      // quantisation is the angle's only error (no Gaussian noise before it).
      r.experiment.sensors.counts_per_rev = angle["counts_per_rev"].get<long>();
      r.experiment.sensors.quantizer =
          angle["quantizer"] == "round" ? Quantizer::kRound : Quantizer::kFloor;
      r.experiment.sigma_angle = 0.0;
    }
    return r;
  }
  ADD_FAILURE() << "no recording " << name << " in the manifest";
  return r;
}

FitOptions Options(const Recording& r, double mu_factor, FitMethod method) {
  FitOptions o;
  o.method = method;
  o.parameters = DefaultFitParameters();
  o.parameters[0].initial = r.mu * mu_factor;
  o.parameters[1].initial = r.b_m;
  o.parameters[2].initial = r.k_e;
  return o;
}

double Digits(double estimate, double truth) {
  const double rel = std::fabs(estimate / truth - 1.0);
  return rel == 0.0 ? 17.0 : -std::log10(rel);
}

TEST(CorpusExact, MultipleShootingRecoversSixDigitsWhereSingleShootingCannotFollow) {
  // Noise-free mu = 2.5 record, 10 s: beyond ~5.5 s no double-precision run
  // follows the stored orbit from its initial state (manifest reliable_for),
  // so single shooting cannot fit it. Multiple shooting follows it window
  // by window. Guesses: mu 5% off (a guess that still moves).
  const Recording r = Load("exact_mu25_10s");
  const FitReport ms = Fit({r.experiment}, Options(r, 1.05, FitMethod::kMultipleShooting));
  ASSERT_TRUE(ms.ok) << ms.message;
  const double truth[3] = {r.mu, r.b_m, r.k_e};
  for (size_t k = 0; k < 3; ++k) {
    // The data are another simulator's at rtol 1e-12; the fit's runs are at
    // rtol 1e-10 over one window each (a growth of ~10 over a window):
    // measured 8 digits in b_m (its torque is ~1% of the friction's), 9.6 in
    // mu and k_e. 6 digits is the requirement, with room for the tolerance.
    EXPECT_GE(Digits(ms.parameters[k].estimate, truth[k]), 6.0)
        << ms.parameters[k].name << "\n" << ms.BriefReport();
  }
  EXPECT_TRUE(ms.IsUsable()) << ms.BriefReport();
  // The residuals are integration error: orders of magnitude below the
  // weights (1e-2 A, 1e-3 rad).
  EXPECT_LT(ms.residual_variance, 1e-6) << ms.BriefReport();

  const FitReport ss = Fit({r.experiment}, Options(r, 1.05, FitMethod::kSingleShooting));
  ASSERT_TRUE(ss.ok) << ss.message;
  // One simulation over 10 s leaves the record after ~6 s: residuals of
  // radians and amperes, residual variance far above the weights' scale
  // (measured 3e3-5e3), and the fit flags its own SEs as not trustworthy.
  EXPECT_GT(ss.residual_variance, 100.0) << ss.BriefReport();
  EXPECT_FALSE(ss.IsUsable()) << ss.BriefReport();
}

// Within 3 SE and every parameter "ok" (the window-consistency check
// passed: the fit calls its SEs trustworthy); the residual variance that of
// a model that explains the data: with the noise sd given it is 1 up to its
// sampling error (sqrt(2 / N) ~ 0.01 for 2e4 residuals), and 1.1 would be
// 10 sampling sd. And the adequacy tests pass (chi^2, Ljung-Box, runs,
// stick exits at alpha 1e-4 each: an adequate model fails one of the ~8
// tests of a record about once in a thousand records).
void ExpectTrustworthy(const Recording& r, const FitReport& f) {
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_TRUE(f.identifiable) << f.BriefReport();
  EXPECT_TRUE(f.adequate) << f.BriefReport();
  const double truth[3] = {r.mu, r.b_m, r.k_e};
  for (size_t k = 0; k < 3; ++k) {
    const ParameterEstimate& p = f.parameters[k];
    EXPECT_LE(std::fabs(p.estimate - truth[k]), 3.0 * p.std_error) << p.name << "\n"
                                                                     << f.BriefReport();
  }
  EXPECT_LT(f.residual_variance, 1.1) << f.BriefReport();
}

bool Covers(const ParameterProfile& p, double truth) {
  return !p.low_open && !p.high_open && p.ci95_low <= truth && truth <= p.ci95_high;
}

TEST(CorpusChaotic, TenSecondRecordsOfFiveSeeds) {
  // Five independent noise draws on the same orbit, fitted from the truth's
  // guesses. mu, b_m and k_e are 0.999-correlated, so one profile (mu's)
  // stands for them: its 95% interval covers the truth in 5 of 5 with
  // probability 0.77 and in 4 or more with 0.977 if it is right.
  int covered = 0;
  for (int seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Recording r = Load("chaos_mu25_10s_gauss_s" + std::to_string(seed));
    FitOptions o = Options(r, 1.0, FitMethod::kMultipleShooting);
    o.profile.parameters = {"mu"};
    const FitReport f = Fit({r.experiment}, o);
    ExpectTrustworthy(r, f);
    EXPECT_FALSE(f.start_search.triggered);
    ASSERT_EQ(f.profiles.size(), 1u);
    covered += Covers(f.profiles[0], r.mu);
  }
  EXPECT_GE(covered, 4);
}

TEST(CorpusChaotic, TwentySecondsFromAGuessThatNeverMoves) {
  // mu guessed 30% high: 3.25 is above the breakaway threshold (2.83), the
  // rig never leaves its initial stick, and single shooting would return
  // the guess. The start search must say so and find the basin; the fit
  // then covers the truth with its profile intervals (seed 1, the first).
  const Recording r = Load("chaos_mu25_20s_gauss_s1");
  FitOptions o = Options(r, 1.3, FitMethod::kMultipleShooting);
  o.profile.parameters = {"mu", "b_m", "k_e"};
  const FitReport f = Fit({r.experiment}, o);
  ExpectTrustworthy(r, f);
  EXPECT_TRUE(f.start_search.triggered) << f.start_search.reason;
  EXPECT_EQ(f.start_search.guess_moving, 0.0);
  EXPECT_EQ(f.notes.size(), 1u);
  const double truth[3] = {r.mu, r.b_m, r.k_e};
  ASSERT_EQ(f.profiles.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_TRUE(Covers(f.profiles[k], truth[k])) << f.profiles[k].name;
    // Chaotic or not, over +-2 SE the cost is quadratic here (measured
    // disagreement below 1%): profile and covariance intervals agree.
    EXPECT_TRUE(f.profiles[k].agrees) << f.profiles[k].name;
  }
}

// The encoder records: the same orbit read by a 1000-count floor encoder.
// On this chaotic record the angle advances by nearly whole counts per
// sample often enough that the quantisation error is serially correlated
// (runs z about -4.5 of a correctly modelled encoder); the adequacy tests
// judge the residuals against the quantiser's own null (adequacy.h), so a
// correct fit is adequate. Within 3 SE, SEs trustworthy, profiles covering
// the truth: ExpectTrustworthy and Covers.
void ExpectEncoderFit(const Recording& r, double mu_factor, bool searched) {
  FitOptions o = Options(r, mu_factor, FitMethod::kMultipleShooting);
  o.profile.parameters = {"mu", "b_m", "k_e"};
  const FitReport f = Fit({r.experiment}, o);
  ExpectTrustworthy(r, f);
  EXPECT_EQ(f.start_search.triggered, searched) << f.start_search.reason;
  const double truth[3] = {r.mu, r.b_m, r.k_e};
  ASSERT_EQ(f.profiles.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_TRUE(Covers(f.profiles[k], truth[k])) << f.profiles[k].name;
  // The angle channel's null is the quantiser's, with its replicates
  // counted: its runs z far below the i.i.d. null's 0 (measured -4.70 on
  // the 10 s record, -4.62 on the 20 s; -2 is 2 i.i.d. sd from 0).
  for (const ChannelFit& c : f.channels) {
    if (c.channel != Channel::kAngle) continue;
    EXPECT_EQ(c.null_replicates, 200);
    EXPECT_LT(c.runs_z_null_mean, -2.0);
  }
}

TEST(CorpusChaotic, EncoderTenSecondsFromTheTruthAndFromAGuessThatNeverMoves) {
  const Recording r = Load("chaos_mu25_10s_encoder_s1");
  {
    SCOPED_TRACE("from the truth");
    ExpectEncoderFit(r, 1.0, false);
  }
  {
    SCOPED_TRACE("mu x 1.3");
    ExpectEncoderFit(r, 1.3, true);
  }
}

TEST(CorpusChaotic, EncoderTwentySecondsFromAGuessThatNeverMoves) {
  ExpectEncoderFit(Load("chaos_mu25_20s_encoder_s1"), 1.3, true);
}

}  // namespace
}  // namespace stickslip::identify
