// Parameter table, validation and named access (stickslip/model.h).
#include "stickslip/model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stickslip/hybrid_simulator.h"
#include "stickslip/sensitivity.h"
#include "stickslip/sweep.h"

namespace stickslip {
namespace {

TEST(ModelParameters, DefaultsAreThePapersValues) {
  // Table 1 and Section 3 of the paper; g = 9.81 is assumed (docs/model.md).
  const ModelParameters p;
  EXPECT_EQ(p.l, 1.880e-4);
  EXPECT_EQ(p.r, 0.307);
  EXPECT_EQ(p.k_e, 5.330e-2);
  EXPECT_EQ(p.j_m, 1.210e-4);
  EXPECT_EQ(p.b_m, 1.545e-4);
  EXPECT_EQ(p.m, 5.0);
  EXPECT_EQ(p.d, 0.01);
  EXPECT_EQ(p.g, 9.81);
  EXPECT_EQ(p.centripetal, Centripetal::kQuadratic);
  const Scenario s;
  EXPECT_EQ(s.voltage.kind, VoltageKind::kSine);
  EXPECT_EQ(s.voltage.v0, 4.0);
  EXPECT_EQ(s.voltage.v1, 4.0);
  EXPECT_EQ(s.voltage.omega_v, 30.0);
  EXPECT_EQ(s.initial.alpha0, M_PI / 2);
  EXPECT_EQ(s.initial.omega0, 0.0);
  double c0 = 0.0;
  ASSERT_TRUE(s.Get("c0", &c0));
  EXPECT_EQ(c0, 4.0 / 0.307);  // c(0) = v0 / r
  EXPECT_EQ(s.t_a, 30.0);
}

TEST(ModelParameters, DefaultsAreValid) {
  std::string error;
  EXPECT_TRUE(ModelParameters{}.IsValid(&error)) << error;
  EXPECT_TRUE(Scenario{}.IsValid(&error)) << error;
  EXPECT_TRUE(SimulatorOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(PaperSimulatorOptions().IsValid(&error)) << error;
  EXPECT_TRUE(SensitivityOptions{}.IsValid(&error)) << error;
  EXPECT_TRUE(SweepOptions{}.IsValid(&error)) << error;
}

TEST(ModelParameters, NonPositiveInductanceIsRejectedNamingFieldAndValue) {
  for (double bad : {0.0, -1.0}) {
    ModelParameters p;
    p.l = bad;
    std::string error;
    EXPECT_FALSE(p.IsValid(&error));
    EXPECT_NE(error.find("l = "), std::string::npos) << error;
    EXPECT_NE(error.find("> 0"), std::string::npos) << error;
  }
}

TEST(ModelParameters, NegativeFrictionAndNaNAreRejected) {
  ModelParameters p;
  p.mu = -0.5;
  std::string error;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("mu = -0.5"), std::string::npos) << error;
  p = ModelParameters{};
  p.mu_static = -1.0;
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("mu_static"), std::string::npos) << error;
  p = ModelParameters{};
  p.b_m = std::nan("");
  EXPECT_FALSE(p.IsValid(&error));
  EXPECT_NE(error.find("b_m"), std::string::npos) << error;
}

TEST(ModelParameters, StaticFrictionDefaultsToKinetic) {
  ModelParameters p;
  p.mu = 1.7;
  EXPECT_EQ(p.EffectiveMuStatic(), 1.7);
  p.mu_static = 2.0;
  EXPECT_EQ(p.EffectiveMuStatic(), 2.0);
}

TEST(Scenario, NamedAccessCoversModelVoltageInitialStateAndHorizon) {
  Scenario s;
  for (const std::string& name : s.ScalarNames()) {
    double v = 0.0;
    ASSERT_TRUE(s.Get(name, &v)) << name;
    ASSERT_TRUE(s.Set(name, 0.25)) << name;
    ASSERT_TRUE(s.Get(name, &v)) << name;
    EXPECT_EQ(v, 0.25) << name;
  }
  double v = 0.0;
  EXPECT_FALSE(s.Get("muu", &v));
  EXPECT_FALSE(s.Set("muu", 1.0));
}

TEST(Scenario, NonPositiveHorizonIsRejected) {
  Scenario s;
  s.t_a = 0.0;
  std::string error;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("t_a = 0"), std::string::npos) << error;
}

TEST(SimulatorOptions, BadTolerancesAreRejected) {
  SimulatorOptions o;
  o.rtol = 0.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("rtol"), std::string::npos);
  RecordOptions rec;
  rec.sample_times = {0.0, 2.0, 1.0};
  EXPECT_FALSE(rec.IsValid(&error));
  EXPECT_NE(error.find("sorted"), std::string::npos);
}

TEST(SimulatorOptions, MethodNamesRoundTrip) {
  for (Method m : {Method::kTaylor, Method::kDop853, Method::kCvodeAdams, Method::kCvodeBdf,
                   Method::kArkodeVerner65, Method::kArkodeDormandPrince54,
                   Method::kArkodeFehlberg78}) {
    Method parsed{};
    ASSERT_TRUE(ParseMethod(MethodName(m), &parsed));
    EXPECT_EQ(parsed, m);
  }
  Method parsed{};
  EXPECT_FALSE(ParseMethod("rk4", &parsed));
}

}  // namespace
}  // namespace stickslip
