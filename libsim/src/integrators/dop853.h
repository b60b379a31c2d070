// Internal: a native, allocation-free DOP853 stepper behind the Integrator
// seam (integrator.h).
//
// Why it exists: on this 3-state system SUNDIALS' per-step bookkeeping
// outweighs the right-hand side many times over, so no SUNDIALS method
// reaches the per-run target (docs/performance.md, "Why a native
// integrator"). This stepper works on raw arrays with the right-hand side inlined
// (it is a template on the system), evaluates the continuous extension only
// for steps that need it (a bracketed guard, a sample time, the energy
// ledger), and locates witness crossings on the 7th-order continuous
// extension (guard_locator.h: SUNDIALS' semantics, Illinois iteration to a
// few ulp).
//
// Like the SUNDIALS adapters: one step per Step() call, a stop time that is
// hit exactly, statistics accumulated across Start() calls. After a kRoot
// return the caller restarts (Start) at the event, as the hybrid loop does.
// Capabilities: closed-form stick arcs (stick_arc.h), the half-turn split at
// dead centres, re-step to a located root.
//
// System must provide, on the state y[kStateSize] with the angle first,
//   void Rhs(double t, const double* y, double* ydot) const;
//   SinCosBase Base(const double* y0) const;  // a step's start (flow.h)
//   void RhsNear(double t, const double* y, const SinCosBase& base,
//                double d_angle, double* ydot) const;
//                                // = Rhs at y, where y[0] = y0[0] + d_angle
//   void Witnesses(double t, const double* y, double* g) const;  // g[kMaxWitnesses]
#ifndef STICKSLIP_SRC_INTEGRATORS_DOP853_H_
#define STICKSLIP_SRC_INTEGRATORS_DOP853_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "flow.h"
#include "integrators/dop853_table.h"
#include "integrators/integrator.h"
#include "integrators/guard_locator.h"
#include "stickslip/format.h"

namespace stickslip {
namespace internal {

template <class System>
class Dop853Integrator : public Integrator {
 public:
  static constexpr int kN = kStateSize;

  explicit Dop853Integrator(const System* system)
      : Integrator(Capabilities{/*closed_form_stick=*/true, /*splits_half_turns=*/true,
                                /*restep_to_root=*/true, /*restart_at_kinks=*/false}),
        system_(system) {}

  void BeginRun(const Scenario&, const SimulatorOptions& o) override {
    ForgetRun();
    rtol_ = o.rtol;
    atol_ = o.atol;
    max_step_ = o.max_step > 0 ? o.max_step : kInf;
    scale_[kAlpha] = scale_[kOmega] = 1.0;
    scale_[kCurrent] = o.CurrentToleranceScale();
    h_ = 0.0;  // a run's first step size is Hairer's starting step
    root_index_ = -1;
  }

  bool Start(double t0, const double* y) override {
    CountStart();
    nst_ = nfe_ = nfail_ = nge_ = 0;
    t_ = t0;
    std::copy(y, y + kN, y_);
    Rhs(t_, y_, k_[1]);
    double g[kMaxWitnesses];
    system_->Witnesses(t_, y_, g);
    ++nge_;
    guards_.Reset(g);
    // The step proposal survives a restart: alpha and c are continuous across
    // a switch, and a first step that is too long is simply rejected.
    if (!(h_ > 0.0)) h_ = InitialStep();
    t_stop_ = kInf;
    fsal_pending_ = false;
    have_step_ = false;
    dense_ready_ = false;
    rejected_last_ = false;
    return true;
  }

  void SetStopTime(double t_stop) override { t_stop_ = t_stop; }
  void SetWitnesses(int count, const int* crossings) override {
    guards_.SetWitnesses(count, crossings);
  }

  StepStatus Step(double, double* y, double* t_ret) override {
    if (fsal_pending_) {  // k1 of this step = f(t_n, y_n) of the last one
      std::copy(k_[13], k_[13] + kN, k_[1]);
      fsal_pending_ = false;
    }
    int rejections = 0;
    for (;;) {
      double h = std::min(h_, max_step_);
      bool last = false;
      if (t_ + 1.01 * h >= t_stop_) {  // hit the stop time exactly, no sliver step
        h = t_stop_ - t_;
        last = true;
      }
      if (!(h > 16.0 * kEps * std::max(1.0, std::fabs(t_)))) {
        error_ = "dop853: step size " + FormatNumber(h) + " too small at t = " +
                 FormatNumber(t_);
        return StepStatus::kError;
      }
      const double err = Attempt(h);
      if (err <= 1.0) {
        // Hairer's controller: h_new = h / clamp(err^(1/8) / 0.9, 1/6, 3).
        const double fac = std::clamp(Root8(err) / kSafety, 1.0 / kFacMax,
                                      1.0 / kFacMin);
        double h_new = h / fac;
        if (rejected_last_) h_new = std::min(h_new, h);
        // A step cut short by the stop time says little about the next one.
        if (last) h_new = std::max(h_new, std::min(h_, max_step_));
        h_ = h_new;
        rejected_last_ = false;
        t_old_ = t_;
        h_last_ = h;
        std::copy(y_, y_ + kN, y_old_);
        t_ = last ? t_stop_ : t_ + h;
        std::copy(y_new_, y_new_ + kN, y_);
        Rhs(t_, y_, k_[13]);  // first-same-as-last: k1 of the next step
        fsal_pending_ = true;
        have_step_ = true;
        dense_ready_ = false;
        ++nst_;
        break;
      }
      ++nfail_;
      rejected_last_ = true;
      if (!std::isfinite(err)) {
        h_ = 0.1 * h;  // the right-hand side left its domain: back off hard
      } else {
        h_ = h / std::min(1.0 / kFacMin, Root8(err) / kSafety);
      }
      if (++rejections > kMaxRejections) {
        error_ = "dop853: " + std::to_string(kMaxRejections) +
                 " rejected steps in a row at t = " + FormatNumber(t_);
        return StepStatus::kError;
      }
    }
    if (LocateRoot(t_ret, y)) return StepStatus::kRoot;
    std::copy(y_, y_ + kN, y);
    *t_ret = t_;
    return t_ == t_stop_ ? StepStatus::kStopTime : StepStatus::kStep;
  }

  bool Interpolate(double t, double* y) override {
    return InterpolateInStep(have_step_, t_old_, t_, h_last_, y_, t, y,
                             [this](double s, double* out) { Dense(s, out); });
  }

  // The continuous extension is not error-controlled. With the current's
  // tolerance relaxed (scale > 1) its error on the stiff current between
  // steps is far above the integration error (docs/accuracy.md, "Traces");
  // a step of the method itself from the start
  // of the last step to t (11 evaluations, not changing the step sequence)
  // brings that back to the integration error.
  bool Sample(double t, double* y) override {
    if (!(scale_[kCurrent] > 1.0) || !have_step_ || t == t_ || t == t_old_ ||
        t < t_old_ || t > t_)
      return Interpolate(t, y);
    Stages ks;
    std::copy(k_[1], k_[1] + kN, ks[1]);
    double incr[kN];
    Stages2To12(t_old_, y_old_, t - t_old_, ks, y, incr);
    return true;
  }

  double LastStepStart() override { return have_step_ ? t_old_ : t_; }
  int RootIndex() override { return root_index_; }

 private:
  void Harvest(IntegratorStats* s) override {
    s->steps += nst_;
    s->rhs_evaluations += nfe_;
    s->failed_steps += nfail_;
    s->root_evaluations += nge_;
  }

  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr double kEps = std::numeric_limits<double>::epsilon();
  // Step-size controller of Hairer's dop853: safety 0.9, ratio h_new / h in
  // [0.333, 6], pure I-controller (beta = 0; a PI controller costs more
  // evaluations here: docs/performance.md, "Tried and not adopted").
  static constexpr double kSafety = 0.9;
  static constexpr double kFacMin = 0.333;
  static constexpr double kFacMax = 6.0;
  static constexpr int kMaxRejections = 200;  // in a row

  // err^(1/8) by three square roots, cheaper than std::pow on every step
  // (docs/performance.md, "The critical path of a stage").
  static double Root8(double x) { return std::sqrt(std::sqrt(std::sqrt(x))); }

  void Rhs(double t, const double* y, double* dy) {
    system_->Rhs(t, y, dy);
    ++nfe_;
  }

  using Stages = double[dop853::kStages + 1][kN];

  // sum_{j<I} (scale a[I][j]) k_j[m], with the zero coefficients of the
  // table dropped at compile time (x + -0.0 folds to x). A left fold, and
  // scale * a computed apart from k: the newest stage, on the critical path,
  // enters last through one multiply and one add.
  template <int I, std::size_t... J>
  static double RowSum(const Stages& k, int m, double scale, std::index_sequence<J...>) {
    return (-0.0 + ... + Term<I, static_cast<int>(J) + 1>(k, m, scale));
  }
  template <int I, int J>
  static double Term(const Stages& k, int m, double scale) {
    if constexpr (dop853::a[I][J] == 0.0) {
      return -0.0;
    } else {
      return (scale * dop853::a[I][J]) * k[J][m];
    }
  }
  // Stage I of a step of size h from (t0, y0): fills k[I].
  // The system gets the angle's offset from y0 too: with sin/cos of y0's
  // angle in base_, it needs only short polynomials of the offset.
  template <int I>
  void Stage(double t0, const double* y0, double h, Stages& k) {
    double d[kN], yt[kN];
    for (int m = 0; m < kN; ++m) {
      d[m] = RowSum<I>(k, m, h, std::make_index_sequence<I - 1>{});
      yt[m] = y0[m] + d[m];
    }
    system_->RhsNear(t0 + dop853::c[I] * h, yt, base_, d[0], k[I]);
    ++nfe_;
  }
  // Stages 2..12 and the 8th-order solution y1 = y0 + h incr of a step from
  // (t0, y0), with k[1] = f(t0, y0) given.
  void Stages2To12(double t0, const double* y0, double h, Stages& k, double* y1,
                   double* incr) {
    base_ = system_->Base(y0);
    Stage<2>(t0, y0, h, k); Stage<3>(t0, y0, h, k); Stage<4>(t0, y0, h, k);
    Stage<5>(t0, y0, h, k); Stage<6>(t0, y0, h, k); Stage<7>(t0, y0, h, k);
    Stage<8>(t0, y0, h, k); Stage<9>(t0, y0, h, k); Stage<10>(t0, y0, h, k);
    Stage<11>(t0, y0, h, k); Stage<12>(t0, y0, h, k);
    for (int m = 0; m < kN; ++m) {  // row 13 of a = the weights b
      incr[m] = RowSum<13>(k, m, 1.0, std::make_index_sequence<12>{});
      y1[m] = y0[m] + h * incr[m];
    }
  }

  // Stages 2..12 from k_[1]; fills y_new_ and returns the scaled error norm
  // of Hairer's dop853 (5th-order estimate, corrected by the 3rd-order one).
  double Attempt(double h) {
    double incr[kN];
    Stages2To12(t_, y_, h, k_, y_new_, incr);
    double err5 = 0.0, err3 = 0.0;
    for (int m = 0; m < kN; ++m) {
      double e5 = 0.0;
      for (int j = 1; j <= 12; ++j) e5 += dop853::e5[j] * k_[j][m];
      const double e3 = incr[m] - dop853::bhh1 * k_[1][m] - dop853::bhh2 * k_[9][m] -
                        dop853::bhh3 * k_[12][m];
      const double sk =
          scale_[m] * (atol_ + rtol_ * std::max(std::fabs(y_[m]), std::fabs(y_new_[m])));
      err5 += (e5 / sk) * (e5 / sk);
      err3 += (e3 / sk) * (e3 / sk);
    }
    double deno = err5 + 0.01 * err3;
    if (deno <= 0.0) deno = 1.0;
    return std::fabs(h) * err5 / std::sqrt(kN * deno);
  }

  // Hairer's starting step (HINIT) for an 8th-order method.
  double InitialStep() {
    double dnf = 0.0, dny = 0.0;
    for (int m = 0; m < kN; ++m) {
      const double sk = atol_ + rtol_ * std::fabs(y_[m]);
      dnf += (k_[1][m] / sk) * (k_[1][m] / sk);
      dny += (y_[m] / sk) * (y_[m] / sk);
    }
    double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : 0.01 * std::sqrt(dny / dnf);
    h = std::min(h, max_step_);
    double y1[kN], f1[kN];
    for (int m = 0; m < kN; ++m) y1[m] = y_[m] + h * k_[1][m];
    Rhs(t_ + h, y1, f1);
    double der2 = 0.0;
    for (int m = 0; m < kN; ++m) {
      const double sk = atol_ + rtol_ * std::fabs(y_[m]);
      der2 += ((f1[m] - k_[1][m]) / sk) * ((f1[m] - k_[1][m]) / sk);
    }
    der2 = std::sqrt(der2) / h;
    const double der12 = std::max(std::fabs(der2), std::sqrt(dnf));
    const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3)
                                     : std::pow(0.01 / der12, 1.0 / 8.0);
    return std::min({100.0 * h, h1, max_step_});
  }

  // Continuous extension of the last accepted step (stages 14..16 on demand).
  void BuildDense() {
    if (dense_ready_) return;
    const double h = h_last_;
    base_ = system_->Base(y_old_);
    Stage<14>(t_old_, y_old_, h, k_);
    Stage<15>(t_old_, y_old_, h, k_);
    Stage<16>(t_old_, y_old_, h, k_);
    for (int m = 0; m < kN; ++m) {
      const double ydiff = y_[m] - y_old_[m];
      const double bspl = h * k_[1][m] - ydiff;
      rc_[0][m] = y_old_[m];
      rc_[1][m] = ydiff;
      rc_[2][m] = bspl;
      rc_[3][m] = ydiff - h * k_[13][m] - bspl;
      for (int r = 4; r < 8; ++r) {
        double s = 0.0;
        for (int j = 1; j <= 16; ++j) s += dop853::d[r][j] * k_[j][m];
        rc_[r][m] = h * s;
      }
    }
    dense_ready_ = true;
  }

  void Dense(double t, double* y) {
    if (t == t_) {
      std::copy(y_, y_ + kN, y);
      return;
    }
    if (t == t_old_) {
      std::copy(y_old_, y_old_ + kN, y);
      return;
    }
    BuildDense();
    const double s = (t - t_old_) / h_last_, s1 = 1.0 - s;
    for (int m = 0; m < kN; ++m) {
      y[m] = rc_[0][m] +
             s * (rc_[1][m] +
                  s1 * (rc_[2][m] +
                        s * (rc_[3][m] +
                             s1 * (rc_[4][m] +
                                   s * (rc_[5][m] + s1 * (rc_[6][m] + s * rc_[7][m]))))));
    }
  }

  // Witnesses at the end of the accepted step; a crossing is located on the
  // continuous extension. On a root, *t_root and y get its time and state.
  bool LocateRoot(double* t_root, double* y) {
    double g_new[kMaxWitnesses];
    system_->Witnesses(t_, y_, g_new);
    ++nge_;
    const int found = guards_.Check(
        t_old_, t_, g_new,
        [this](double t, double* g) {
          double ym[kN];
          Dense(t, ym);
          system_->Witnesses(t, ym, g);
        },
        t_root, &nge_);
    if (found < 0) return false;
    root_index_ = found;
    Dense(*t_root, y);
    return true;
  }

  // Configuration (BeginRun).
  double rtol_{0.0}, atol_{0.0}, max_step_{kInf};
  double scale_[kN]{1.0, 1.0, 1.0};  // per-component tolerance multipliers (alpha, omega, c)
  const System* system_;
  SinCosBase base_;  // sin/cos of the angle at the start of the stages being evaluated
  // State of the integration.
  double t_{0.0}, h_{0.0}, t_stop_{kInf};
  double y_[kN]{}, y_new_[kN]{}, y_old_[kN]{};
  double t_old_{0.0}, h_last_{0.0};
  Stages k_{};  // stage derivatives of the last step, 1-based
  double rc_[8][kN]{};                   // continuous-extension coefficients
  GuardLocator guards_;
  int root_index_{-1};
  bool fsal_pending_{false}, have_step_{false};
  bool dense_ready_{false}, rejected_last_{false};
  // Counters since the last Start().
  long nst_{0}, nfe_{0}, nfail_{0}, nge_{0};
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_DOP853_H_
