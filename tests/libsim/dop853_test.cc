// The native methods' building blocks, checked against independent facts:
// the DOP853 table against the Runge-Kutta order conditions, the fast sincos
// against libm, the closed-form stick current against its differential
// equation, and whole runs of both native methods (dop853 and taylor, the
// NativeMethod tests) against the SUNDIALS methods. The Taylor method's own
// building blocks are in taylor_test.cc.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fast_trig.h"
#include "integrators/dop853_table.h"
#include "integrators/stick_arc.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip {
namespace {

namespace tab = internal::dop853;

// A transcription error in one of the ~150 coefficients breaks one of these
// identities by far more than rounding: the table's values have 30 digits,
// so the sums hold to a few ulp of the largest term (|a_ij| < 50).
constexpr double kTableTol = 1e-13;

TEST(Dop853Table, RowSumsAreTheNodes) {
  for (int i = 2; i <= tab::kStages; ++i) {
    double s = 0.0;
    for (int j = 1; j < i; ++j) s += tab::a[i][j];
    EXPECT_NEAR(s, tab::c[i], kTableTol) << "stage " << i;
  }
}

TEST(Dop853Table, WeightsIntegratePolynomialsToDegreeSeven) {
  // Bushy-tree conditions sum_j b_j c_j^(k-1) = 1/k, k = 1..8: necessary for order 8.
  for (int k = 1; k <= 8; ++k) {
    double s = 0.0;
    for (int j = 1; j <= 12; ++j) s += tab::b[j] * std::pow(tab::c[j], k - 1);
    EXPECT_NEAR(s, 1.0 / k, kTableTol) << "k = " << k;
  }
}

TEST(Dop853Table, ErrorEstimatorsVanishOnLowDegreePolynomials) {
  // e5 = b - (5th-order weights): annihilates c^(k-1) for k = 1..5.
  for (int k = 1; k <= 5; ++k) {
    double s = 0.0;
    for (int j = 1; j <= 12; ++j) s += tab::e5[j] * std::pow(tab::c[j], k - 1);
    EXPECT_NEAR(s, 0.0, kTableTol) << "k = " << k;
  }
  // The 3rd-order weights on stages 1, 9, 12 integrate 1, c, c^2 exactly.
  for (int k = 1; k <= 3; ++k) {
    const double s = tab::bhh1 * std::pow(tab::c[1], k - 1) +
                     tab::bhh2 * std::pow(tab::c[9], k - 1) +
                     tab::bhh3 * std::pow(tab::c[12], k - 1);
    EXPECT_NEAR(s, 1.0 / k, kTableTol) << "k = " << k;
  }
}

TEST(FastTrig, MatchesLibmOverTheAnglesARunVisits) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> angle(-5000.0, 5000.0);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i < 1000 ? (i - 500) * 0.7853981633974483 : angle(rng);  // k pi/4 too
    double s, c;
    internal::SinCos(x, &s, &c);
    worst = std::max({worst, std::fabs(s - std::sin(x)), std::fabs(c - std::cos(x))});
  }
  // fdlibm's kernels are < 1 ulp on the reduced argument (~1e-16 absolute
  // for values in [-1, 1]); the two-part reduction adds < 4e-21 for
  // |x| < 2^19 (fast_trig.h). 4e-16 allows one ulp each from libm and from us.
  EXPECT_LT(worst, 4e-16);
  double s, c;
  internal::SinCos(1e7, &s, &c);  // beyond the reduction's range: libm
  EXPECT_EQ(s, std::sin(1e7));
  EXPECT_EQ(c, std::cos(1e7));
}

TEST(FastTrig, AngleAdditionForSmallOffsetsMatchesLongDoubleLibm) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-2000.0, 2000.0), offset(-0.125, 0.125);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x0 = angle(rng), d = offset(rng);
    double s0, c0, s, c;
    internal::SinCos(x0, &s0, &c0);
    internal::SinCosNear(s0, c0, d, &s, &c);
    const long double x = static_cast<long double>(x0) + d;  // exact sum
    worst = std::max({worst, std::fabs(s - static_cast<double>(std::sin(x))),
                      std::fabs(c - static_cast<double>(std::cos(x)))});
  }
  // s0, c0 carry <= 2.2e-16 each (measured, as the result's worst); the
  // combination adds a few roundings of terms <= 1 and the truncated series
  // < 3e-18: 6e-16 is a bound with room, not a fit to the measurement.
  EXPECT_LT(worst, 6e-16);
}

TEST(StickArc, ClosedFormCurrentSolvesTheStickEquation) {
  // l c' + r c = v(t) (paper Eq. 12), checked with a central difference
  // for the sine and a two-harmonic Fourier voltage.
  const ModelParameters p;
  VoltageProfile sine;
  VoltageProfile fourier;
  fourier.kind = VoltageKind::kFourier;
  fourier.v0 = 5.0;
  fourier.omega_v = 20.0;
  fourier.a = {1.0, 0.0};
  fourier.b = {3.0, 1.5};
  for (const VoltageProfile& v : {sine, fourier}) {
    internal::StickCurrent cur;
    ASSERT_TRUE(internal::StickCurrent::For(v, p.l, p.r, &cur));
    for (double t : {0.0, 0.123, 1.0, 7.77, 29.9}) {
      const double h = 1e-5;
      const double dc = (cur.Particular(t + h) - cur.Particular(t - h)) / (2 * h);
      const double residual = p.l * dc + p.r * cur.Particular(t) - v(t);
      // Central difference: error h^2/6 c''' l ~ 1e-10 * (80 rad/s)^3 * 1 A * 2e-4 H
      // ~ 1e-8 V, plus rounding 1e-16 * 20 A / h * l ~ 4e-14 V.
      EXPECT_NEAR(residual, 0.0, 1e-7) << "t = " << t;
    }
  }
  VoltageProfile table;
  table.kind = VoltageKind::kPiecewiseLinear;
  internal::StickCurrent cur;
  EXPECT_FALSE(internal::StickCurrent::For(table, p.l, p.r, &cur));  // per-step form instead
}

Scenario PaperAt(double mu) {
  Scenario s;
  s.model.mu = mu;
  return s;
}

// The independent reference of these tests: CVODE Adams (SUNDIALS, which
// integrates every stick arc and the |sin alpha| kink) at rtol 1e-12.
SimulatorOptions AdamsReference() {
  SimulatorOptions o;
  o.method = Method::kCvodeAdams;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return o;
}

// Whole runs of each native method (DOP853 and the Taylor series) at their
// defaults otherwise; the bounds hold for both (each states what was
// measured).
class NativeMethod : public ::testing::TestWithParam<Method> {
 protected:
  SimulatorOptions Native() const {
    SimulatorOptions o;
    o.method = GetParam();
    return o;
  }
};

INSTANTIATE_TEST_SUITE_P(Methods, NativeMethod,
                         ::testing::Values(Method::kDop853, Method::kTaylor),
                         [](const ::testing::TestParamInfo<Method>& info) {
                           return std::string(MethodName(info.param));
                         });

TEST_P(NativeMethod, AgreesWithCvodeAdamsOnTracesAndEvents) {
  // 3 s at mu = 1.5 (not chaotic), samples every 1 ms by dense output.
  // Reference: CVODE Adams at rtol 1e-12. The method at its default 1e-10.
  Scenario s = PaperAt(1.5);
  s.t_a = 3.0;
  SimulatorOptions ref_o = AdamsReference();
  SimulatorOptions o = Native();
  RecordOptions rec;
  for (int i = 0; i <= 3000; ++i) rec.sample_times.push_back(i * 1e-3);
  const SimulationResult ref = Simulate(s, ref_o, rec);
  const SimulationResult r = Simulate(s, o, rec);
  ASSERT_TRUE(ref.ok && r.ok) << r.message;
  ASSERT_EQ(r.events.size(), ref.events.size());
  for (size_t k = 0; k < r.events.size(); ++k) {
    EXPECT_EQ(r.events[k].kind, ref.events[k].kind) << k;
    // Event times: measured 9.4e-11 s apart at most; 1e-8 s leaves a factor
    // 100 for other compilers / libm (the SUNDIALS reference uses libm sin).
    EXPECT_NEAR(r.events[k].t, ref.events[k].t, 1e-8) << k;
  }
  ASSERT_EQ(r.trajectory.size(), ref.trajectory.size());
  double worst_c = 0.0, worst_a = 0.0;
  for (size_t i = 0; i < r.trajectory.size(); ++i) {
    worst_c = std::max(worst_c, std::fabs(r.trajectory[i].c - ref.trajectory[i].c));
    worst_a = std::max(worst_a, std::fabs(r.trajectory[i].alpha - ref.trajectory[i].alpha));
  }
  // The current changes at up to ~1e4 A/s just after a stick exit, so an
  // event-time difference of 1e-10 s (measured above) can show as 1e-6 A in
  // a sample there: that is the current's bound. Measured 3.7e-8 A and
  // 3.5e-9 rad for both methods (event times 9.3e-11 s, taylor, and
  // 9.5e-11 s apart); the angle's bound is ~15x that.
  EXPECT_LT(worst_c, 1e-6);
  EXPECT_LT(worst_a, 5e-8);
}

TEST_P(NativeMethod, StickTimeConvergesAsRtolShrinks) {
  // mu = 2 is converged (Integrators test in closed_form_test.cc); each
  // decade of rtol must not make the error larger by more than noise, and
  // rtol 1e-12 must be within 1e-8 s of Adams at 1e-12.
  const Scenario s = PaperAt(2.0);
  SimulatorOptions ref_o = AdamsReference();
  const double ref = Simulate(s, ref_o).stick_time;
  double previous = 1.0;
  for (double rtol : {1e-8, 1e-10, 1e-12}) {
    SimulatorOptions o = Native();
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    const SimulationResult r = Simulate(s, o);
    ASSERT_TRUE(r.ok);
    const double err = std::fabs(r.stick_time - ref);
    // Errors fall ~10x per decade (DOP853: 8th order, steps shrink 1.33x;
    // Taylor: the order grows with the tolerance); allow the error to stall
    // at the reference's own ~1e-10 s.
    EXPECT_LT(err, std::max(previous, 1e-9)) << "rtol " << rtol;
    previous = err;
  }
  EXPECT_LT(previous, 1e-8);
}

TEST(Dop853, CurrentToleranceScaleTradesCurrentAccuracyForSteps) {
  const Scenario s = PaperAt(1.0);
  SimulatorOptions a, b;
  a.method = b.method = Method::kDop853;
  a.current_tol_scale = 1.0;
  EXPECT_EQ(b.CurrentToleranceScale(), 10.0);  // dop853's default
  const SimulationResult ra = Simulate(s, a), rb = Simulate(s, b);
  ASSERT_TRUE(ra.ok && rb.ok);
  // 10x looser on the component that limits the step: an 8th-order method
  // takes 10^(1/8) = 1.33x fewer steps if the current alone set them
  // (measured 81.9 k -> 59.9 k).
  EXPECT_LT(static_cast<double>(rb.stats.steps), 0.8 * static_cast<double>(ra.stats.steps));
  // ...and the 30 s stick time stays within the stated 1e-6 s (docs/accuracy.md).
  EXPECT_NEAR(rb.stick_time, ra.stick_time, 1e-6);
  SimulatorOptions adams;
  adams.method = Method::kCvodeAdams;
  EXPECT_EQ(adams.CurrentToleranceScale(), 1.0);  // SUNDIALS methods: unscaled
  SimulatorOptions bad;
  bad.current_tol_scale = -1.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("current_tol_scale = -1"), std::string::npos) << error;
}


TEST_P(NativeMethod, StickArcsAgreeWithIntegratedStickForEveryVoltageKind) {
  // Constant, sine and Fourier voltages take the closed-form stick arc; a
  // piecewise-linear table is solved in closed form per step. Each against CVODE
  // Adams (which integrates every stick arc), both at rtol 1e-12 with the
  // current's tolerance not relaxed, so that the comparison is of the stick
  // arcs and not of tolerances; over 5 s at mu = 1.5.
  std::vector<VoltageProfile> voltages(4);
  voltages[0].kind = VoltageKind::kConstant;
  // Constant 3.5 V: k_e v0 / r = 0.61 N m, below the 0.74 N m capacity at
  // alpha = pi/2; started at alpha = 0.3 (capacity 0.22) it slips, then sticks.
  voltages[0].v0 = 3.5;
  voltages[2].kind = VoltageKind::kFourier;
  voltages[2].v0 = 5.0;
  voltages[2].omega_v = 20.0;
  voltages[2].a = {1.0, 0.0};
  voltages[2].b = {3.0, 1.5};
  voltages[3].kind = VoltageKind::kPiecewiseLinear;
  for (int i = 0; i <= 500; ++i) {  // the paper's sine sampled at 100 Hz
    voltages[3].times.push_back(0.01 * i);
    voltages[3].values.push_back(4.0 + 4.0 * std::sin(30.0 * 0.01 * i));
  }
  for (const VoltageProfile& v : voltages) {
    SCOPED_TRACE(static_cast<int>(v.kind));
    Scenario s = PaperAt(1.5);
    s.t_a = 5.0;
    s.voltage = v;
    if (v.kind == VoltageKind::kConstant) s.initial.alpha0 = 0.3;
    SimulatorOptions ref_o = AdamsReference();
    SimulatorOptions o = ref_o;
    o.method = GetParam();
    o.current_tol_scale = 1.0;
    const SimulationResult ref = Simulate(s, ref_o);
    const SimulationResult r = Simulate(s, o);
    ASSERT_TRUE(ref.ok && r.ok) << r.message;
    ASSERT_GT(ref.stick_episodes.size(), 0u);  // the case exercises stick arcs
    ASSERT_EQ(r.stick_episodes.size(), ref.stick_episodes.size());
    // Measured: the episodes agree to 3e-14 s (constant), 1.2e-10 s (sine)
    // and 7e-11 s (table); for the Fourier voltage to 1e-8 s up to t = 4.3 s
    // and to 5.3e-8 s after (CVODE Adams itself moves by 1.2e-7 s there between
    // rtol 1e-12 and 1e-13: the flow is sensitive). 2e-7 s covers that.
    EXPECT_NEAR(r.stick_time, ref.stick_time, 2e-7);
    for (size_t k = 0; k < r.stick_episodes.size(); ++k) {
      EXPECT_NEAR(r.stick_episodes[k].start, ref.stick_episodes[k].start, 2e-7) << k;
      EXPECT_NEAR(r.stick_episodes[k].end, ref.stick_episodes[k].end, 2e-7) << k;
    }
  }
}


// The 8-knot periodic table found by configs/design_paper_mu2_piecewise_linear.json:
// steep knots drive short excursions that a step-end sign test misses.
VoltageProfile DesignedTable() {
  VoltageProfile v;
  v.kind = VoltageKind::kPiecewiseLinear;
  v.periodic = true;
  const double knots[8] = {-6.276, -2.830, -4.576, -5.947, 2.157, 7.839, 4.228, 7.794};
  for (int j = 0; j <= 8; ++j) {
    v.times.push_back(0.0628 * j / 8);
    v.values.push_back(knots[j % 8]);
  }
  return v;
}

TEST_P(NativeMethod, ShortArcsAndShortExcursionsAreNotSteppedOver) {
  // Regression, found by sweeping mu for DesignedTable() against CVODE
  // Adams: at mu = 2.12 a slip- arc of 160 us left omega = 0 and came back
  // inside DOP853's first step (the guard, 0 at the arc's start, took its
  // sign only at the step's end: the event was lost and the run slipped to
  // the end); at mu = 2.26 and 2.68 k_e c passed -F or +F and returned
  // within one stick step (a stick exit lost: 0.41 s and 0.013 s of stick
  // time wrong). The guard's initial sign is taken just after the start, and
  // stick arcs under a table are solved in closed form per step with the
  // current's one extremum per step checked (docs/model.md, 5.4).
  for (double mu : {2.12, 2.26, 2.68}) {
    Scenario s = PaperAt(mu);
    s.t_a = 5.0;
    s.voltage = DesignedTable();
    SimulatorOptions ref_o = AdamsReference();
    const SimulationResult ref = Simulate(s, ref_o);
    const SimulationResult r = Simulate(s, Native());
    ASSERT_TRUE(ref.ok && r.ok) << r.message;
    EXPECT_EQ(r.events.size(), ref.events.size()) << "mu = " << mu;
    // Measured: 1.1e-10 s at worst over mu = 0 .. 3.5.
    EXPECT_NEAR(r.stick_time, ref.stick_time, 1e-8) << "mu = " << mu;
  }
}


TEST_P(NativeMethod, OmegaGrazingZeroInsideAStepIsNotSteppedOver) {
  // Regression, found by sweeping mu against CVODE Adams: at mu = 0.56 (the
  // onset of stick, 5 s) omega reaches 0 at t = 0.598 s for a 1.5 ms stick;
  // the slip field continued past it would take omega below 0 and back
  // within one Taylor step (3 ms), so the step's end showed no sign change
  // and the stick was lost (0.7 ms of stick time). The Taylor steps check
  // the witnesses inside the step where omega can reach 0.
  Scenario s = PaperAt(0.56);
  s.t_a = 5.0;
  const SimulationResult ref = Simulate(s, AdamsReference());
  const SimulationResult r = Simulate(s, Native());
  ASSERT_TRUE(ref.ok && r.ok) << r.message;
  ASSERT_GE(ref.events.size(), 3u);
  ASSERT_EQ(r.events.size(), ref.events.size());
  for (size_t k = 0; k < r.events.size(); ++k) {
    EXPECT_EQ(r.events[k].kind, ref.events[k].kind) << k;
    // As in AgreesWithCvodeAdamsOnTracesAndEvents.
    EXPECT_NEAR(r.events[k].t, ref.events[k].t, 1e-8) << k;
  }
}

TEST_P(NativeMethod, ARunStartingJustShortOfAGuardCrossingIsTheReferenceRun) {
  // Regression: a start in slip with |omega0| = 1e-14 rad/s against the
  // drive (as a multiple-shooting window may start, its state fitted) puts
  // the omega = 0 crossing ~5e-16 s after t0, inside DOP853's first step;
  // re-stepping to a root closer than any step could be taken failed
  // ("step size 4.8e-16 too small"). The reference: CVODE Adams from the same
  // start. mu = 1.5 with a static coefficient 1.2 mu (the case found), 3 s,
  // not chaotic, so a start 1e-14 rad/s off changes nothing measurable.
  for (double omega0 : {1e-14, -1e-14}) {
    SCOPED_TRACE(omega0);
    Scenario s = PaperAt(1.5);
    s.model.mu_static = 1.8;
    s.t_a = 3.0;
    s.initial.omega0 = omega0;
    const SimulationResult ref = Simulate(s, AdamsReference());
    const SimulationResult r = Simulate(s, Native());
    ASSERT_TRUE(ref.ok) << ref.message;
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_EQ(r.events.size(), ref.events.size());
    ASSERT_FALSE(r.events.empty());
    EXPECT_LT(r.events.front().t, 1e-12);  // the crossing right after the start
    for (size_t k = 0; k < r.events.size(); ++k) {
      EXPECT_EQ(r.events[k].kind, ref.events[k].kind) << k;
      // As in AgreesWithCvodeAdamsOnTracesAndEvents: 1e-8 s leaves a factor
      // ~100 over the methods' measured agreement.
      EXPECT_NEAR(r.events[k].t, ref.events[k].t, 1e-8) << k;
    }
    EXPECT_NEAR(r.stick_time, ref.stick_time, 1e-8);
  }
}

// A table of the paper's 10 V, 1 Hz sine sampled every 10 ms over 3 s (300
// kinks), and the same table with one more, collinear knot at `t_knot`:
// the same voltage to rounding, one more kink.
VoltageProfile SineTable(double t_knot = -1.0) {
  VoltageProfile v;
  v.kind = VoltageKind::kPiecewiseLinear;
  for (int j = 0; j <= 300; ++j) {
    v.times.push_back(0.01 * j);
    v.values.push_back(10.0 * std::sin(2.0 * M_PI * 0.01 * j));
  }
  if (t_knot > 0.0) {
    const size_t i = std::upper_bound(v.times.begin(), v.times.end(), t_knot) - v.times.begin();
    const double w = (t_knot - v.times[i - 1]) / (v.times[i] - v.times[i - 1]);
    v.times.insert(v.times.begin() + i, t_knot);
    v.values.insert(v.values.begin() + i, v.values[i - 1] + w * (v.values[i] - v.values[i - 1]));
  }
  return v;
}

TEST_P(NativeMethod, AnEventOnAKinkOrOnTheHorizonEndsItsStepThere) {
  // Regression: an event within a few ulps of a voltage kink (before, on or
  // after it) or of t_a left a step of 0 - 7e-16 s to the kink or horizon,
  // which DOP853 refused ("step size 1.4e-17 too small"). Each event of a
  // 3 s run at mu = 1.5 (not chaotic) gets a kink at its time shifted by
  // -3 .. 3 ulps, then the horizon there: every run ends ok, the kink run
  // with the events and stick time of the run without it (1e-8 s: the
  // bound of AgreesWithCvodeAdamsOnTracesAndEvents; the voltage is the same
  // to rounding, only the step sequence differs), the short run at its
  // horizon with the events up to it and every sample asked for.
  Scenario s = PaperAt(1.5);
  s.t_a = 3.0;
  s.voltage = SineTable();
  const SimulationResult base = Simulate(s, Native());
  ASSERT_TRUE(base.ok) << base.message;
  ASSERT_GE(base.events.size(), 8u);  // stick entries and exits to land on
  for (size_t k = 1; k < base.events.size(); ++k) {
    for (int shift = -3; shift <= 3; ++shift) {
      SCOPED_TRACE("event " + std::to_string(k) + ", " + std::to_string(shift) + " ulps");
      double t_e = base.events[k].t;
      for (int i = 0; i < std::abs(shift); ++i) t_e = std::nextafter(t_e, shift > 0 ? 1e9 : -1e9);
      Scenario on_kink = s;
      on_kink.voltage = SineTable(t_e);
      const SimulationResult r = Simulate(on_kink, Native());
      ASSERT_TRUE(r.ok) << r.message;
      EXPECT_EQ(r.events.size(), base.events.size());
      EXPECT_NEAR(r.stick_time, base.stick_time, 1e-8);
      Scenario short_run = s;
      short_run.t_a = t_e;
      // Samples at t_a and 1 - 3 ulps before it, in the sliver after the
      // event or just before it: each one recorded.
      RecordOptions rec;
      rec.sample_times = {0.0};
      for (int i = 3; i >= 0; --i) {
        double t = t_e;
        for (int j = 0; j < i; ++j) t = std::nextafter(t, -1e9);
        rec.sample_times.push_back(t);
      }
      const SimulationResult h = Simulate(short_run, Native(), rec);
      ASSERT_TRUE(h.ok) << h.message;
      EXPECT_EQ(h.t_end, t_e);
      ASSERT_EQ(h.trajectory.size(), rec.sample_times.size());
      for (size_t i = 0; i < h.trajectory.size(); ++i) {
        EXPECT_EQ(h.trajectory[i].t, rec.sample_times[i]);
      }
      // Events 0 .. k-1 for sure; event k itself when it falls on or before
      // the horizon.
      EXPECT_GE(h.events.size(), k);
      EXPECT_LE(h.events.size(), k + 1);
    }
  }
}

TEST_P(NativeMethod, MaxStepBoundsEveryStepInSlipAndInStick) {
  // 3 s at mu = 1.0: slip arcs (the method) and stick arcs (closed form,
  // whose scan steps are 1/256 of the voltage period = 8.2e-4 s by
  // themselves).
  Scenario s = PaperAt(1.0);
  s.t_a = 3.0;
  SimulatorOptions o = Native();
  o.max_step = 2e-4;
  RecordOptions rec;
  rec.every_step = true;
  const SimulationResult r = Simulate(s, o, rec);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_GT(r.stick_time, 0.1);  // both kinds of arc are exercised
  double widest = 0.0;
  for (size_t i = 1; i < r.trajectory.size(); ++i)
    widest = std::max(widest, r.trajectory[i].t - r.trajectory[i - 1].t);
  // Every sample is a step end (or an event); rounding of t only.
  EXPECT_LE(widest, 2e-4 * (1.0 + 1e-9));
  EXPECT_GE(r.stats.steps, static_cast<long>(3.0 / 2e-4));
}


TEST_P(NativeMethod, DeadCentreSplitKeepsTheSolutionAndAddsNoEvents) {
  // mu = 0.3 never sticks: 3 s of slip pass ~57 dead centres, where the
  // native method restarts on the guard sin(alpha) = 0 (the friction torque
  // is written s_sign sin alpha inside each half turn). The user-visible
  // events stay the mode switches only, and the state matches CVODE Adams
  // (which integrates |sin alpha| with its kink) at rtol 1e-12.
  Scenario s = PaperAt(0.3);
  s.t_a = 3.0;
  SimulatorOptions ref_o = AdamsReference();
  SimulatorOptions o = Native();
  RecordOptions rec;
  rec.energy = true;
  const SimulationResult ref = Simulate(s, ref_o, rec);
  const SimulationResult r = Simulate(s, o, rec);
  ASSERT_TRUE(ref.ok && r.ok) << r.message;
  ASSERT_GT(r.final_alpha, s.initial.alpha0 + 20 * 3.14159);  // many dead centres passed
  EXPECT_EQ(r.events.size(), ref.events.size());
  EXPECT_EQ(r.num_events, ref.num_events);
  // rtol 1e-10 on an angle of ~180 rad allows ~1e-8 rad of accumulated
  // error; measured 4.4e-11 rad and 4.9e-10 rad/s (dop853), 5.8e-11 rad and
  // 3.7e-10 rad/s (taylor). Bounds 1e-7 rad, 1e-6 rad/s.
  EXPECT_NEAR(r.final_alpha, ref.final_alpha, 1e-7);
  EXPECT_NEAR(r.final_omega, ref.final_omega, 1e-6);
  // The friction work is booked with |sin alpha|: the ledger closes.
  EXPECT_LT(r.energy.relative_residual, 1e-8);
}

}  // namespace
}  // namespace stickslip
