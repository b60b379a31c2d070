// The automatic method (FitOptions::method kAuto, method_choice.h): a
// record over which perturbations do not grow is fitted by single shooting;
// one beyond the predictability bound by multiple shooting; a forced single
// shooting beyond it keeps its estimate but does not vouch for it.
//
// The records are made by Synthesize with the paper's set-up, so the
// regimes are known from the libsim Lyapunov estimates (docs/ensembles.md):
// at mu = 1.5 the 2 s record from rest stays within a growth of e^1 (the
// attractor's exponent is -0.08 1/s); at mu = 2.5 the exponent is ~3.5 1/s
// and 4 s of record give a growth of ~e^14, beyond max_growth = 6.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "made_experiment.h"
#include "stickslip/identify/fit.h"
#include "stickslip/identify/method_choice.h"

namespace stickslip::identify {
namespace {

const ModelParameters kTruth;  // the paper's values (mu set per test)

double Truth(const std::string& name, double mu) {
  if (name == "mu") return mu;
  double v = 0.0;
  EXPECT_TRUE(GetModelParameter(kTruth, name, &v)) << name;
  return v;
}

FitOptions Guesses(double mu, double factor) {
  FitOptions o;
  o.sensor_parameters = false;
  o.parameters.resize(3);
  o.parameters[0].name = "mu";
  o.parameters[0].initial = mu * factor;
  o.parameters[1].name = "b_m";
  o.parameters[1].initial = kTruth.b_m / factor;
  o.parameters[2].name = "k_e";
  o.parameters[2].initial = kTruth.k_e * factor;
  return o;
}

// Every estimate within 3 of its standard errors of the truth (a correct
// fit misses this with probability 0.003 per parameter).
void ExpectWithinThreeSe(const FitReport& r, double mu) {
  for (const ParameterEstimate& p : r.parameters) {
    EXPECT_LE(std::fabs(p.estimate - Truth(p.name, mu)), 3.0 * p.std_error)
        << p.name << "\n" << r.BriefReport();
  }
}

TEST(MethodChoice, ARegularRecordIsFittedBySingleShooting) {
  const Made m = MakeExperiment(1.5, 2.0, 500, 0.05, 2e-3, 31);
  const FitReport r = Fit({m.experiment}, Guesses(1.5, 1.1));
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.method, FitMethod::kSingleShooting);
  EXPECT_EQ(r.method_choice.requested, FitMethod::kAuto);
  ASSERT_TRUE(r.method_choice.checked);
  EXPECT_EQ(r.method_choice.at, "estimate");
  EXPECT_LT(r.method_choice.growth, 6.0);
  EXPECT_NE(r.method_choice.reason.find("single shooting: the record is predictable"),
            std::string::npos)
      << r.method_choice.reason;
  EXPECT_TRUE(r.adequate && r.identifiable) << r.BriefReport();
  ExpectWithinThreeSe(r, 1.5);
}

TEST(MethodChoice, AChaoticRecordIsFittedByMultipleShootingFromAStageEstimate) {
  const Made m = MakeExperiment(2.5, 4.0, 500, 0.05, 2e-3, 32);
  const FitReport r = Fit({m.experiment}, Guesses(2.5, 1.1));
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.method, FitMethod::kMultipleShooting);
  ASSERT_TRUE(r.method_choice.checked);
  // Decided at a growing-horizon stage, before single shooting reached
  // the whole record.
  EXPECT_EQ(r.method_choice.at, "stage");
  EXPECT_LT(r.method_choice.horizon, 4.0);
  EXPECT_GT(r.method_choice.growth, 6.0);
  EXPECT_GT(r.method_choice.lyapunov_exponent, 0.5);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_EQ(r.notes[0], r.method_choice.reason);
  EXPECT_NE(r.BriefReport().find("method: multiple shooting"), std::string::npos);
  EXPECT_TRUE(r.adequate) << r.BriefReport();
  ExpectWithinThreeSe(r, 2.5);
}

TEST(MethodChoice, MultipleShootingFromTheEstimateIsOneStartWhateverTheStarts) {
  // Single shooting's starts searched the box; the refit by windows starts
  // once, from their best estimate (a random start fitted by windows can
  // take minutes), and says so as its one start.
  const Made m = MakeExperiment(2.5, 4.0, 500, 0.05, 2e-3, 32);
  FitOptions o = Guesses(2.5, 1.1);
  o.starts = 4;
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.method, FitMethod::kMultipleShooting);
  ASSERT_EQ(r.starts.size(), 1u);
  EXPECT_TRUE(r.starts[0].from_initial_guess);
  EXPECT_EQ(r.best_start, 0);
  EXPECT_TRUE(r.adequate) << r.BriefReport();
  ExpectWithinThreeSe(r, 2.5);
}

TEST(MethodChoice, ForcedSingleShootingBeyondTheHorizonDoesNotVouchForItsIntervals) {
  const Made m = MakeExperiment(2.5, 4.0, 500, 0.05, 2e-3, 32);
  FitOptions o = Guesses(2.5, 1.1);
  o.method = FitMethod::kSingleShooting;
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.method, FitMethod::kSingleShooting);
  ASSERT_TRUE(r.method_choice.checked);
  EXPECT_GT(r.method_choice.growth, o.max_growth);
  EXPECT_FALSE(r.identifiable);
  EXPECT_FALSE(r.adequate);
  for (const ParameterEstimate& p : r.parameters) EXPECT_NE(p.identifiability, "ok") << p.name;
  bool remedy = false;
  for (const std::string& w : r.warnings) {
    remedy = remedy || w.find("\"method\": \"multiple_shooting\"") != std::string::npos;
  }
  EXPECT_TRUE(remedy) << r.BriefReport();
}

TEST(MethodChoice, ForcedMultipleShootingIsReportedAsAsked) {
  const Made m = MakeExperiment(1.5, 1.0, 500, 0.05, 2e-3, 33);
  FitOptions o = Guesses(1.5, 1.1);
  o.method = FitMethod::kMultipleShooting;
  const FitReport r = Fit({m.experiment}, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.method, FitMethod::kMultipleShooting);
  EXPECT_EQ(r.method_choice.requested, FitMethod::kMultipleShooting);
  EXPECT_EQ(r.method_choice.reason, "multiple shooting, as asked");
  ExpectWithinThreeSe(r, 1.5);
}

TEST(MethodChoice, MaxGrowthMustBePositive) {
  FitOptions o;
  o.max_growth = 0.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "max_growth = 0: must be > 0");
  EXPECT_TRUE(FitOptions{}.IsValid(&error)) << error;
  EXPECT_EQ(FitOptions{}.method, FitMethod::kAuto);
}

}  // namespace
}  // namespace stickslip::identify
