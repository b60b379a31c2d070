// Stroboscopic samples and Lyapunov exponents of a sweep: sampling leaves
// the stick times bit for bit as they are, the samples sit at t_skip + k T,
// and in a regular band of the paper's curve (mu = 0.75) the Poincare map
// has a fixed point and a non-positive exponent while in a chaotic band
// (mu = 1.1, inside the paper's 0.96-1.18) the samples never repeat and the
// exponent is clearly positive: two independent indicators that agree.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "stickslip/sensitivity.h"
#include "stickslip/sweep.h"

namespace stickslip {
namespace {

std::map<long, SweepPoint> Sweep(const Scenario& base, const SweepOptions& options,
                                 const std::vector<double>& mu) {
  std::map<long, SweepPoint> out;
  std::string error;
  EXPECT_TRUE(RunSweep(base, SimulatorOptions{}, {{"mu", mu}}, options, {},
                       [&](const SweepPoint& p) { out[p.index] = p; }, &error))
      << error;
  return out;
}

TEST(Poincare, SamplingLeavesTheStickTimesAloneAndSitsAtTheStrobeTimes) {
  Scenario base;
  base.t_a = 4;
  SweepOptions plain;
  plain.threads = 2;
  SweepOptions strobed = plain;
  strobed.poincare.enabled = true;
  strobed.poincare.t_skip = 1.0;
  const auto a = Sweep(base, plain, {0.8, 1.3}), b = Sweep(base, strobed, {0.8, 1.3});
  const double period = 2 * M_PI / 30;
  EXPECT_EQ(StrobePeriod(base, strobed.poincare), period);
  for (const auto& [i, p] : b) {
    EXPECT_EQ(p.stick_time, a.at(i).stick_time);  // recording changes no step
    EXPECT_EQ(p.steps, a.at(i).steps);
    // t_skip + k T <= 4 for k = 0 .. floor(3 / T) = 14.
    ASSERT_EQ(p.strobe.size(), 15u);
    for (size_t k = 0; k < p.strobe.size(); ++k) {
      EXPECT_NEAR(p.strobe[k].t, 1.0 + k * period, 1e-14);
      EXPECT_GE(p.strobe[k].alpha_mod, 0.0);
      EXPECT_LT(p.strobe[k].alpha_mod, 2 * M_PI);
    }
  }
}

TEST(Poincare, RegularAndChaoticBandsOfThePapersCurve) {
  Scenario base;  // the paper's set-up, t_a = 30 s
  SweepOptions o;
  o.threads = 2;
  o.poincare.enabled = true;
  o.poincare.t_skip = 10;
  o.lyapunov = true;
  const auto p = Sweep(base, o, {0.75, 1.1});
  const SweepPoint& regular = p.at(0);
  const SweepPoint& chaotic = p.at(1);
  ASSERT_TRUE(regular.ok && chaotic.ok);
  ASSERT_GT(regular.strobe.size(), 90u);  // (30 - 10) / (2 pi / 30) = 95 periods
  // A fixed point of the Poincare map after the transient: omega repeats to
  // the integration accuracy (rtol 1e-10 on ~10 rad/s, 1e-8 leaves room).
  for (size_t k = 40; k < regular.strobe.size(); ++k) {
    EXPECT_NEAR(regular.strobe[k].omega, regular.strobe[k - 1].omega, 1e-8) << k;
  }
  // The chaotic point: no period up to 8 fits the last 40 samples to 1e-3 rad/s.
  for (size_t period = 1; period <= 8; ++period) {
    double worst = 0;
    for (size_t k = chaotic.strobe.size() - 40; k < chaotic.strobe.size(); ++k) {
      worst = std::fmax(worst, std::fabs(chaotic.strobe[k].omega - chaotic.strobe[k - period].omega));
    }
    EXPECT_GT(worst, 1e-3) << "period " << period;
  }
  ASSERT_TRUE(regular.lyapunov_estimated && chaotic.lyapunov_estimated);
  // A stable periodic orbit contracts, a chaotic band separates: each by
  // more than 3 of its standard errors (0.07 and 0.18 1/s, batch means).
  EXPECT_LT(regular.lyapunov_exponent, -3.0 * regular.lyapunov_std_error);
  EXPECT_GT(chaotic.lyapunov_exponent, 3.0 * chaotic.lyapunov_std_error);
  EXPECT_GT(chaotic.lyapunov_exponent, 0.5);
}

// The state after one forcing period T from x at t = t0 (a multiple of T):
// the stroboscopic (Poincare) map P, at rtol 1e-12.
std::array<double, 3> PeriodMap(const Scenario& base, double t0, double period,
                                const std::array<double, 3>& x) {
  Scenario s = base;
  s.voltage = TimeShifted(base.voltage, t0);
  s.t_a = period;
  s.initial.alpha0 = x[0];
  s.initial.omega0 = x[1];
  s.initial.c0 = x[2];
  SimulatorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const SimulationResult r = Simulate(s, tight, RecordOptions::None());
  EXPECT_TRUE(r.ok) << r.message;
  return {r.final_alpha, r.final_omega, r.final_c};
}

TEST(Lyapunov, StablePeriodicOrbitContractsAtItsFloquetRate) {
  // At mu = 0.8 the paper's rig settles on an orbit of the forcing's period
  // T = 2 pi / 30 (the strobe samples repeat). Its largest Lyapunov exponent
  // is then ln(rho) / T, rho the spectral radius of the Jacobian of the
  // period map P at the orbit's point: Floquet theory, computed here without
  // any renormalisation, by central differences of P (the hybrid switches
  // enter through their moved times, as a saltation matrix would have them).
  Scenario s;
  s.model.mu = 0.8;
  const double period = 2.0 * M_PI / 30.0;
  const double t0 = 143.0 * period;  // ~30 s: past the transient
  s.t_a = t0;
  SimulatorOptions tight;
  tight.rtol = 1e-12;
  tight.atol = 1e-14;
  const SimulationResult settle = Simulate(s, tight, RecordOptions::None());
  ASSERT_TRUE(settle.ok);
  std::array<double, 3> x = {std::fmod(settle.final_alpha, 2.0 * M_PI), settle.final_omega,
                             settle.final_c};
  const std::array<double, 3> px = PeriodMap(s, t0, period, x);
  // A period-1 orbit: P(x) = x, the angle advanced by whole half turns (the
  // field is pi-periodic in alpha: J, sin cos and |sin| are), to far below
  // the differencing step.
  const double half_turns = (px[0] - x[0]) / M_PI;
  ASSERT_NEAR(half_turns, std::round(half_turns), 1e-7);
  ASSERT_NEAR(px[1], x[1], 1e-7);
  double jac[3][3];
  const double scale[3] = {1.0, 10.0, 1.0};
  for (int j = 0; j < 3; ++j) {
    const double h = 1e-6 * scale[j];  // differencing error ~h^2, rounding ~1e-12 / h: ~1e-6
    std::array<double, 3> xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const std::array<double, 3> fp = PeriodMap(s, t0, period, xp);
    const std::array<double, 3> fm = PeriodMap(s, t0, period, xm);
    for (int i = 0; i < 3; ++i) jac[i][j] = (fp[i] - fm[i]) / (2.0 * h);
  }
  // Spectral radius by repeated squaring: rho = lim |J^(2^k)|^(1 / 2^k).
  double m[3][3];
  std::copy(&jac[0][0], &jac[0][0] + 9, &m[0][0]);
  double log_norm = 0.0;  // ln of the scaling taken out of m so far
  int power = 1;
  for (int k = 0; k < 10; ++k) {
    double sq[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l) sq[i][j] += m[i][l] * m[l][j];
    double norm = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) norm = std::max(norm, std::fabs(sq[i][j]));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = sq[i][j] / norm;
    log_norm = 2.0 * log_norm + std::log(norm);
    power *= 2;
  }
  const double floquet = log_norm / power / period;  // ln(rho) / T [1/s]
  EXPECT_LT(floquet, -1.0);  // clearly contracting: the orbit is stable
  LyapunovOptions o;
  o.transient = 0.0;  // start on the orbit: t0 above is past the transient
  Scenario on_orbit = s;
  on_orbit.voltage = TimeShifted(s.voltage, t0);
  on_orbit.initial.alpha0 = x[0];
  on_orbit.initial.omega0 = x[1];
  on_orbit.initial.c0 = x[2];
  on_orbit.t_a = 30.0;
  const LyapunovEstimate e = EstimateLyapunov(on_orbit, {}, o);
  ASSERT_TRUE(e.ok) << e.message;
  // The renormalised estimate over 50 s of the orbit against Floquet's rate:
  // 3 of its standard errors (its own scatter from the interval's phase on
  // the orbit) plus 2% (the directions other than the leading one are still
  // present in the first intervals).
  EXPECT_NEAR(e.exponent, floquet, 3.0 * e.std_error + 0.02 * std::fabs(floquet))
      << "Floquet " << floquet << ", estimate " << e.exponent << " +- " << e.std_error;
}

TEST(Poincare, InvalidOptionsAndAVoltageWithoutPeriod) {
  PoincareOptions o;
  o.enabled = true;
  o.t_skip = -1;
  std::string e;
  EXPECT_FALSE(o.IsValid(&e));
  EXPECT_EQ(e, "poincare.t_skip = -1: must be >= 0 [s]");
  Scenario constant;
  constant.voltage = VoltageProfile::Constant(4);
  EXPECT_EQ(StrobePeriod(constant, PoincareOptions{}), 0.0);
  PoincareOptions given;
  given.period = 0.5;
  EXPECT_EQ(StrobePeriod(constant, given), 0.5);
}

}  // namespace
}  // namespace stickslip
