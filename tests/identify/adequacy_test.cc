// The adequacy tests of an encoder's angle channel, whose null is the exact
// quantiser applied to the fitted angle (identify/src/adequacy.h): a
// correctly modelled chaotic encoder record is adequate although its
// quantisation error is serially correlated, and records with an effect
// the fit does not model are still inadequate, on the angle channel
// itself. Records made by Synthesize: mu = 2.5 (chaotic), 5 s at 1 kHz,
// 0.05 A current noise, a 1000-count floor encoder; fitted by multiple
// shooting from the truth with the default nuisances.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "stickslip/identify/fit.h"
#include "stickslip/identify/synthesize.h"

namespace stickslip::identify {
namespace {

constexpr long kCounts = 1000;
const double kQ = 2.0 * M_PI / kCounts;  // a count [rad]

Scenario Rig() {
  Scenario s;
  s.model.mu = 2.5;
  s.t_a = 5.0;
  return s;
}

// The rig's record with the angle read from alpha + eccentricity sin(alpha)
// (an encoder disc mounted off-centre; 0 = none). The job states the
// paper's model (no c_v) and the encoder.
Experiment Record(const Scenario& rig, double eccentricity) {
  SynthesisOptions o;
  o.sigma_current = 0.05;
  o.seed = 3;
  const SynthesisResult syn = Synthesize(rig, {}, o);
  EXPECT_TRUE(syn.ok) << syn.message;
  Experiment x;
  x.scenario = rig;
  x.scenario.model.c_v = 0.0;
  x.trace = syn.trace;
  for (double& a : x.trace.angle) a = kQ * std::floor((a + eccentricity * std::sin(a)) / kQ);
  x.sensors.counts_per_rev = kCounts;
  x.sensors.quantizer = Quantizer::kFloor;
  x.sigma_current = 0.05;
  return x;
}

FitReport FitFromTruth(const Experiment& x) {
  FitOptions o;
  o.method = FitMethod::kMultipleShooting;
  o.parameters = DefaultFitParameters();
  o.parameters[0].initial = 2.5;
  const FitReport r = Fit({x}, o);
  EXPECT_TRUE(r.ok) << r.message;
  return r;
}

const ChannelFit& Of(const FitReport& r, Channel c) {
  for (const ChannelFit& ch : r.channels) {
    if (ch.channel == c) return ch;
  }
  ADD_FAILURE() << "channel not fitted";
  static const ChannelFit none;
  return none;
}

TEST(EncoderAdequacy, ACorrectlyModelledChaoticEncoderRecordIsAdequate) {
  // The control of the two misfits below: the same record without the
  // effect. Its quantisation error is correlated where the angle advances
  // by nearly whole counts per sample: the replicates' runs z sits well
  // below the i.i.d. null's 0 (measured -3.4; 2 is 2 i.i.d. sd), and the
  // data's z is judged against it.
  const FitReport r = FitFromTruth(Record(Rig(), 0.0));
  EXPECT_TRUE(r.adequate) << r.BriefReport();
  const ChannelFit& angle = Of(r, Channel::kAngle);
  EXPECT_EQ(angle.null_replicates, 200);
  EXPECT_LT(angle.runs_z_null_mean, -2.0);
  EXPECT_EQ(Of(r, Channel::kCurrent).null_replicates, 0);  // Gaussian: the i.i.d. null
}

TEST(EncoderAdequacy, AnOffCentreEncoderDiscIsInadequateOnTheAngle) {
  // An unmodelled sensor effect seen by the angle alone: the disc's
  // eccentricity puts a quarter count (1.6e-3 rad, below the quantisation
  // sd 1.8e-3) of once-per-revolution error on the angle. The current
  // channel does not see it and stays adequate; the angle's tests against
  // the quantiser's null do (measured runs z -11.8 against the null's -3.5
  // +- 1, Ljung-Box Q 4.1e3 against 29 +- 8: both far beyond alpha 1e-4).
  const FitReport r = FitFromTruth(Record(Rig(), 0.25 * kQ));
  EXPECT_FALSE(r.adequate) << r.BriefReport();
  EXPECT_FALSE(r.IsUsable());
  const ChannelFit& angle = Of(r, Channel::kAngle);
  EXPECT_FALSE(angle.adequate);
  EXPECT_LT(angle.runs_p, 1e-4) << angle.runs_z;
  EXPECT_LT(angle.ljung_box_p, 1e-4) << angle.ljung_box;
  EXPECT_TRUE(Of(r, Channel::kCurrent).adequate) << r.BriefReport();
}

TEST(EncoderAdequacy, ViscousCartFrictionTheFitDoesNotModelIsInadequateOnTheAngle) {
  // A different friction law: c_v = 0.5 N s/m on the cart (a quarter of the
  // reference corpus' f_viscous_cart), not in the fitted model. The angle
  // channel alone calls it: Ljung-Box Q measured 465 against the quantiser
  // null's 23 +- 8 (p ~ 1e-55, alpha 1e-4).
  Scenario rig = Rig();
  rig.model.c_v = 0.5;
  const FitReport r = FitFromTruth(Record(rig, 0.0));
  EXPECT_FALSE(r.adequate) << r.BriefReport();
  const ChannelFit& angle = Of(r, Channel::kAngle);
  EXPECT_FALSE(angle.adequate) << r.BriefReport();
  EXPECT_LT(angle.ljung_box_p, 1e-4) << angle.ljung_box;
  EXPECT_NE(r.warnings.front().find("unmodelled friction"), std::string::npos);
}

}  // namespace
}  // namespace stickslip::identify
