// The adequacy tests of an encoder's angle channel, whose null is the exact
// quantiser applied to the fitted angle (identify/src/adequacy.h): a
// correctly modelled chaotic encoder record is adequate although its
// quantisation error is serially correlated, and records with an effect
// the fit does not model are still inadequate, on the angle channel
// itself. Records made by Synthesize: mu = 2.5 (chaotic), 5 s at 1 kHz,
// 0.05 A current noise, a 1000-count floor encoder; fitted by multiple
// shooting from the truth with the default nuisances.
#include <cmath>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "stickslip/identify/fit.h"
#include "stickslip/identify/fit_parameter.h"
#include "stickslip/identify/sensors.h"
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

// The rig's record (current noise seed `seed`) with the angle read from
// alpha + phase + eccentricity sin(alpha): the encoder's zero `phase` [rad]
// from the rig's, stated to the fit as angle_offset, and a disc mounted
// off-centre (eccentricity [rad], 0 = none). The job states the paper's
// model (no c_v) and the encoder.
Experiment Record(const Scenario& rig, double eccentricity, double phase = 0.0,
                  std::uint64_t seed = 3) {
  SynthesisOptions o;
  o.sigma_current = 0.05;
  o.seed = seed;
  const SynthesisResult syn = Synthesize(rig, {}, o);
  EXPECT_TRUE(syn.ok) << syn.message;
  Experiment x;
  x.scenario = rig;
  x.scenario.model.c_v = 0.0;
  x.trace = syn.trace;
  for (double& a : x.trace.angle) {
    a = kQ * std::floor((a + phase + eccentricity * std::sin(a)) / kQ);
  }
  x.sensors.counts_per_rev = kCounts;
  x.sensors.quantizer = Quantizer::kFloor;
  x.sensors.angle_offset = phase;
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

TEST(EncoderAdequacy, CorrectlyModelledChaoticEncoderRecordsAreAdequateAtAnyPhase) {
  // The control of the two misfits below, and the null's calibration: the
  // record without an effect, at six encoder phases (golden-ratio fractions
  // of a count) and current-noise seeds. The quantisation error is
  // correlated where the angle advances by nearly whole counts per sample:
  // the replicates' runs z sits well below the i.i.d. null's 0 (measured
  // -3.42 to -3.46; -2 is 2 i.i.d. sd from 0). If that null is right, the
  // data's z - null mean has mean 0 over the phases: measured over 20
  // phases mean -0.04, sd 0.60, so the mean of six is within
  // 3 x 0.60 / sqrt(6) = 0.73 of 0 (3 sd), where the i.i.d. null's offset
  // would be 3.4. Each record adequate: 6 x 3 structure tests at alpha
  // 1e-4 fail by chance with probability 2e-3.
  double sum = 0.0;
  for (int k = 1; k <= 6; ++k) {
    SCOPED_TRACE("phase " + std::to_string(k));
    const double golden = 0.6180339887498949 * k;
    const FitReport r =
        FitFromTruth(Record(Rig(), 0.0, kQ * (golden - std::floor(golden)), 100 + k));
    EXPECT_TRUE(r.adequate) << r.BriefReport();
    const ChannelFit& angle = Of(r, Channel::kAngle);
    EXPECT_EQ(angle.null_replicates, 200);
    EXPECT_LT(angle.runs_z_null_mean, -2.0);
    sum += angle.runs_z - angle.runs_z_null_mean;
    EXPECT_EQ(Of(r, Channel::kCurrent).null_replicates, 0);  // Gaussian: the i.i.d. null
  }
  EXPECT_LT(std::fabs(sum / 6.0), 0.73);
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
