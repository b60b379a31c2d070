// Multiple shooting on records made by the independent reference simulator
// (tests/reference/, CTest fixture reference_corpus). The long chaotic ones:
// mu = 2.5 in the paper's set-up, largest Lyapunov exponent 4.4 /s, so that
// no single simulation follows a record past a few seconds. And the job a
// lab user writes where single shooting works too: a 100 Hz record, static,
// viscous and Stribeck friction fitted, two records as two experiments, a
// guess far enough off to need the start search. The truth is the corpus
// manifest's.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/sensors.h"
#include "trace_csv.h"

namespace stickslip::identify {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = STICKSLIP_REFERENCE_CORPUS_DIR;

struct Recording {
  Experiment experiment;
  double mu{0.0}, b_m{0.0}, k_e{0.0};  // the truth
  // The truth of every model parameter a test may fit, by name (mu, b_m,
  // k_e, mu_static, c_v, v_stribeck).
  std::map<std::string, double> truth;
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
    const nlohmann::json& friction = e["truth"]["model"]["friction"];
    r.truth = {{"mu", r.mu}, {"b_m", r.b_m}, {"k_e", r.k_e},
               {"mu_static", friction.value("mu_s", r.mu)},
               {"c_v", params["c_v"].get<double>()},
               {"v_stribeck", friction.value("stribeck_velocity", 0.0)}};
    Scenario& s = r.experiment.scenario;
    s.model.mu = r.mu;
    s.model.c_v = r.truth["c_v"];
    if (r.truth["mu_static"] != r.mu) s.model.mu_static = r.truth["mu_static"];
    s.model.v_stribeck = r.truth["v_stribeck"];
    s.model.stribeck_exponent = friction.value("stribeck_exponent", 2.0);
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

// ---- The job a lab user writes, by multiple shooting -----------------------------
//
// The guesses of the lab jobs (docs/identification.md, "On the independent
// corpus"): mu 1.2, b_m 1.2e-4, k_e 0.065, put in the scenario as an
// identify job's top-level keys put them (a fitted parameter without a guess
// starts at the scenario's value: mu_static unset starts at mu's guess, c_v
// at 0), the default nuisances (current offset and gain, delay), multiple
// shooting forced. `extra`: fitted parameters beyond mu, b_m, k_e;
// v_stribeck: the Stribeck velocity the job states (0: no Stribeck law).
FitOptions LabJob(Recording* r, const std::vector<std::string>& extra = {},
                  double v_stribeck = 0.0) {
  ModelParameters& m = r->experiment.scenario.model;
  m.mu = 1.2;
  m.b_m = 1.2e-4;
  m.k_e = 0.065;
  m.mu_static.reset();
  m.c_v = 0.0;
  m.v_stribeck = v_stribeck;
  FitOptions o;
  o.method = FitMethod::kMultipleShooting;
  o.parameters = DefaultFitParameters();
  for (const std::string& name : extra) {
    FitParameter p;
    p.name = name;
    o.parameters.push_back(p);
  }
  return o;
}

// Every fitted model parameter within 3 SE of the truth, and mu, b_m, k_e
// within 5% (the acceptance of docs/identification.md; the SEs of c_v,
// mu_static and v_stribeck are 0.5-5% of their values, so 3 SE is the
// tighter bound there); adequate and identifiable (ExpectTrustworthy's
// reasons). One line with the worst |z| for the docs' tables.
void ExpectRecovered(const Recording& r, const FitReport& f, const std::string& what) {
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_TRUE(f.identifiable) << f.BriefReport();
  EXPECT_TRUE(f.adequate) << f.BriefReport();
  double worst = 0.0;
  std::string worst_name;
  for (const ParameterEstimate& p : f.parameters) {
    const auto it = r.truth.find(p.name);
    if (it == r.truth.end()) continue;
    const double z = std::fabs(p.estimate - it->second) / p.std_error;
    EXPECT_LE(z, 3.0) << p.name << "\n" << f.BriefReport();
    if (p.name == "mu" || p.name == "b_m" || p.name == "k_e") {
      EXPECT_LE(std::fabs(p.estimate / it->second - 1.0), 0.05) << p.name << "\n"
                                                                 << f.BriefReport();
    }
    if (!(z <= worst)) worst = z, worst_name = p.name;
  }
  std::printf("%s: worst |z| %.2f (%s), adequate %d, %d windows, %ld simulations, %.1f s\n",
              what.c_str(), worst, worst_name.c_str(), f.adequate ? 1 : 0, f.shooting.windows,
              f.simulations, f.wall_seconds);
}

// The lab job with `extra` fitted (and v_stribeck stated) on seeds 1 ..
// `seeds` of corpus case `name`, each recovered (ExpectRecovered).
void ExpectSeedsRecovered(const std::string& name, int seeds,
                          const std::vector<std::string>& extra, double v_stribeck = 0.0) {
  for (int seed = 1; seed <= seeds; ++seed) {
    const std::string record = name + "_s" + std::to_string(seed);
    SCOPED_TRACE(record);
    Recording r = Load(record);
    const FitReport f = Fit({r.experiment}, LabJob(&r, extra, v_stribeck));
    std::string fitted;
    for (const std::string& x : extra) fitted += " " + x;
    ExpectRecovered(r, f, record + " with" + fitted);
  }
}

TEST(CorpusLowRate, HundredHertzRecordFromTheTruthAndFromLabGuesses) {
  // mu = 0.8, a stable periodic orbit, 20 s at 100 Hz. Its stick episodes
  // last 6-19 ms (0-2 samples), and at 10 ms sampling the angle's second
  // differences are the motion's (0.044 rad against a stated 2e-3): a stick
  // test from them takes slips up to ~26 rad/s for stick and starts every
  // window in stick with omega = 0 while the rig moves; the windows then
  // cannot join (b_m -> 0, residuals 12-40 times the noise) even from the
  // truth.
  Recording r = Load("o_mu08_100hz_s1");
  {
    SCOPED_TRACE("from the truth, sensors fixed");
    FitOptions o = Options(r, 1.0, FitMethod::kMultipleShooting);
    o.sensor_parameters = false;
    const FitReport f = Fit({r.experiment}, o);
    ExpectRecovered(r, f, "o_mu08_100hz_s1 from the truth");
    // No window may start in stick: none is resolved at 100 Hz.
    for (const WindowReport& w : f.shooting.window_list) EXPECT_FALSE(w.stick_start) << w.t_start;
    // Joined to the continuity weight's 1% of the state scales (shooting.h).
    EXPECT_LT(f.shooting.max_defect, 0.1) << f.BriefReport();
  }
  {
    SCOPED_TRACE("from the lab guesses, default nuisances");
    const FitReport f = Fit({r.experiment}, LabJob(&r));
    ExpectRecovered(r, f, "o_mu08_100hz_s1 from the lab guesses");
    EXPECT_LT(f.shooting.max_defect, 0.1) << f.BriefReport();
  }
}

// Every k-th sample of a trace (a 1 kHz record read at 1/k of the rate).
Trace Decimated(const Trace& t, size_t k) {
  Trace d;
  for (size_t i = 0; i < t.size(); i += k) {
    d.t.push_back(t.t[i]);
    if (t.has_current()) d.current.push_back(t.current[i]);
    if (t.has_angle()) d.angle.push_back(t.angle[i]);
    if (t.has_voltage()) d.voltage.push_back(t.voltage[i]);
  }
  return d;
}

TEST(CorpusLowRate, AChaoticRecordReadAtOneHundredHertz) {
  // mu = 1.1 (lambda ~ 1.8 1/s: a perturbation grows e^18-fold over the
  // 10 s), the 1 kHz coverage record read at every tenth sample: a record
  // that needs multiple shooting, at 100 Hz. A stick test on the second
  // differences starts every window in stick (the fit then ends at b_m = 0,
  // 22 SE off, not adequate).
  Recording r = Load("cov_mu11_10s_s1");
  r.experiment.trace = Decimated(r.experiment.trace, 10);
  const FitReport f = Fit({r.experiment}, LabJob(&r));
  ExpectRecovered(r, f, "cov_mu11_10s_s1 at 100 Hz from the lab guesses");
  EXPECT_LT(f.shooting.max_defect, 0.1) << f.BriefReport();
}

TEST(CorpusStaticFriction, MuStaticByMultipleShootingOnFiveSeeds) {
  // mu_k = 1.5, mu_s = 1.95, 5 s. mu_static starts at mu's guess, where its
  // column is zero on one side: a step below mu (every mu_s <= mu is the
  // same model), unless rejected, takes it to its bound 0 in the first
  // iteration, and b_m ends -95%.
  ExpectSeedsRecovered("g_static_friction", 5, {"mu_static"});
}

TEST(CorpusStartSearch, AGuessSixTenthsOffOnA2048CountRecordTriggersTheSearch) {
  // mu = 1.8, a 2048-count rounding encoder, 10 s, mu, b_m, k_e guessed x 0.6:
  // the guess moves on 99% of the samples, the data on 62%; they disagree
  // on 38% (StartSearchOptions::mismatch says where the threshold comes
  // from). The search must run and the fit land within 3 SE.
  Recording r = Load("m_mu18_encoder2048_round_s1");
  FitOptions o = Options(r, 0.6, FitMethod::kMultipleShooting);
  o.parameters[1].initial = 0.6 * r.b_m;
  o.parameters[2].initial = 0.6 * r.k_e;
  const FitReport f = Fit({r.experiment}, o);
  ExpectRecovered(r, f, "m_mu18_encoder2048_round_s1 from x 0.6");
  EXPECT_TRUE(f.start_search.triggered) << f.start_search.reason;
  EXPECT_GT(f.start_search.mismatch, StartSearchOptions{}.mismatch);
}

TEST(CorpusFriction, ViscousCartByMultipleShooting) {
  // c_v fitted on the viscous-cart record (mu = 1.6, c_v = 1 N s/m), seeds 1
  // and 2.
  ExpectSeedsRecovered("l_mu16_viscous", 2, {"c_v"});
}

TEST(CorpusFriction, StribeckByMultipleShooting) {
  // mu_static and v_stribeck fitted on the Stribeck record (mu = 1.2,
  // mu_s = 1.6, v_s = 0.01 m/s, stated as a guess of 0.02; exponent 2, as
  // the truth), seeds 1 and 2.
  ExpectSeedsRecovered("stribeck", 2, {"mu_static", "v_stribeck"}, 0.02);
}

TEST(CorpusExperiments, TwoRecordsAsTwoExperiments) {
  // The mu = 1.5 orbit read twice, by a Gaussian angle sensor and by a
  // 1000-count floor encoder (the base and a_encoder cases, seed 1): the
  // physical parameters are shared, the sensor nuisances per experiment.
  // Recovered, and every SE of mu, b_m, k_e below that of the first record
  // alone (twice the data of the same orbit).
  Recording a = Load("base_s1");
  Recording b = Load("a_encoder_s1");
  const FitOptions o = LabJob(&a);
  LabJob(&b);
  const FitReport both = Fit({a.experiment, b.experiment}, o);
  ExpectRecovered(a, both, "base_s1 + a_encoder_s1");
  const FitReport one = Fit({a.experiment}, o);
  ASSERT_TRUE(one.ok) << one.message;
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_LT(both.parameters[k].std_error, one.parameters[k].std_error)
        << both.parameters[k].name;
  }
}

}  // namespace
}  // namespace stickslip::identify
