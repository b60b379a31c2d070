// Internal: a stick arc solved in closed form, behind the Integrator seam
// (integrator.h).
//
// In stick only l c' + r c = v(t) is left (paper Eq. 12): linear with
// constant coefficients, so for a constant, sine or Fourier voltage
//     c(t) = c_p(t) + (c(t0) - c_p(t0)) exp(-(r/l) (t - t0)),
// with c_p the periodic particular solution (each harmonic
// A cos(W t) + B sin(W t) gives [A (r cos W t + l W sin W t) +
// B (r sin W t - l W cos W t)] / (r^2 + l^2 W^2)). There is nothing to
// integrate, and no step-size limit from the l/r = 0.6 ms time constant that
// makes an explicit method take ~1 step per 0.6 ms of stick.
//
// The "steps" only scan for the guards: at most 0.3 l/r while the
// exponential transient is still above 1e-13 of itself (so that a double
// crossing between two scan points is as unlikely as between two integrator
// steps), and otherwise 1/256 of the shortest voltage period; or longer
// where no witness can reach 0 within the step: the stick witnesses are
// k_e c -+ F (automaton.h), and with |c_p'| <= sum_k |(p_k, q_k)| k omega
// a witness changes by at most k_e (max |c_p'| s + |transient|) within s,
// so half the distance left over that is a safe step (a constant voltage:
// no bound). The energy ledger integrates the steps with 8 Gauss points
// (QuadratureNodes) on pieces of at most 0.3 l/r while the transient lives
// (QuadratureSpan), so that recording it changes no step. Witness crossings
// are then located on the closed form (guard_locator.h).
//
// A piecewise-linear voltage is solved in closed form per step instead (see
// BeginRun).
//
// Capabilities: re-step to a located root. The re-step is the closed form
// again, restarted at the step's start (the same function up to rounding);
// the event then lies at a step's end as with the slip integrators.
//
// System must provide Witnesses(t, y, g) as for Dop853Integrator.
#ifndef STICKSLIP_SRC_INTEGRATORS_STICK_ARC_H_
#define STICKSLIP_SRC_INTEGRATORS_STICK_ARC_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "fast_trig.h"
#include "integrators/integrator.h"
#include "integrators/guard_locator.h"
#include "stickslip/voltage.h"

namespace stickslip {
namespace internal {

// The periodic particular solution of l c' + r c = v(t).
struct StickCurrent {
  double lambda{0.0};   // r / l [1/s]
  double dc{0.0};       // v0 / r [A]
  double omega{0.0};    // base angular frequency [rad/s]
  // Per harmonic k = 1..K: c_p gets p_k cos(k omega t) + q_k sin(k omega t).
  std::vector<double> p, q;

  // True (and *out filled) for the voltage kinds with a closed form.
  static bool For(const VoltageProfile& v, double l, double r, StickCurrent* out) {
    std::vector<double> a, b;  // v = v0 + sum a_k cos(k w t) + b_k sin(k w t)
    switch (v.kind) {
      case VoltageKind::kConstant: break;
      case VoltageKind::kSine: b = {v.v1}; break;
      case VoltageKind::kFourier: a = v.a; b = v.b; break;
      case VoltageKind::kPiecewiseLinear: return false;
    }
    StickCurrent s;
    s.lambda = r / l;
    s.dc = v.v0 / r;
    s.omega = v.omega_v;
    const size_t K = std::max(a.size(), b.size());
    for (size_t k = 0; k < K; ++k) {
      const double A = k < a.size() ? a[k] : 0.0, B = k < b.size() ? b[k] : 0.0;
      const double w = static_cast<double>(k + 1) * v.omega_v * l;  // l W
      const double den = r * r + w * w;
      s.p.push_back((A * r - B * w) / den);
      s.q.push_back((A * w + B * r) / den);
    }
    *out = std::move(s);
    return true;
  }

  double Particular(double t) const {
    double c = dc;
    if (p.empty()) return c;
    double c1, s1;
    SinCos(omega * t, &s1, &c1);
    double ck = c1, sk = s1;
    for (size_t k = 0; k < p.size(); ++k) {
      c += p[k] * ck + q[k] * sk;
      const double cn = ck * c1 - sk * s1;  // angle addition: (k+2) omega t
      sk = sk * c1 + ck * s1;
      ck = cn;
    }
    return c;
  }

  // An upper bound of |c_p'(t)| [A/s]: sum_k |(p_k, q_k)| k omega.
  double RateBound() const {
    double b = 0.0;
    for (size_t k = 0; k < p.size(); ++k)
      b += std::hypot(p[k], q[k]) * static_cast<double>(k + 1) * omega;
    return b;
  }

  // Longest scan step: 1/256 of the shortest period (or unbounded).
  double ScanStep() const {
    if (p.empty() || !(omega > 0)) return std::numeric_limits<double>::infinity();
    return 2.0 * 3.14159265358979323846 / (omega * static_cast<double>(p.size())) / 256.0;
  }
};

template <class System>
class StickArcIntegrator : public Integrator {
 public:
  static constexpr int kN = kStateSize;

  explicit StickArcIntegrator(const System* system)
      : Integrator(Capabilities{/*closed_form_stick=*/false, /*splits_half_turns=*/false,
                                /*restep_to_root=*/true, /*restart_at_kinks=*/false}),
        system_(system) {}

  // Constant, sine or Fourier voltage: one closed form for the whole arc.
  // Piecewise-linear voltage: on each step, which never straddles a knot
  // (the knots are stop times), v = v(t_old) + s (t - t_old) and
  //   c = A + B (t - t_old) + C exp(-(r/l) (t - t_old)),  B = s / r,
  //   A = (v(t_old) - l B) / r,  C = c(t_old) - A.
  // c then has at most one extremum per step, at a time known in closed
  // form; the witnesses are checked there too, so a short excursion of k_e c
  // past +-F (a peak of the recorded voltage) is never stepped over.
  // options.max_step (0 = none) bounds the scan steps as it bounds
  // integrator steps.
  void BeginRun(const Scenario& scenario, const SimulatorOptions& options) override {
    ForgetRun();
    const ModelParameters& p = scenario.model;
    cur_ = StickCurrent{};
    if (StickCurrent::For(scenario.voltage, p.l, p.r, &cur_)) {
      table_ = nullptr;
      scan_ = Bounded(cur_.ScanStep(), options.max_step);
      k_e_ = p.k_e;
      witness_rate_ = p.k_e * cur_.RateBound();
      max_step_ = options.max_step;
    } else {
      table_ = &scenario.voltage;
      l_ = p.l;
      r_ = p.r;
      cur_.lambda = p.r / p.l;
      scan_ = Bounded(std::numeric_limits<double>::infinity(), options.max_step);
    }
    root_index_ = -1;
  }

  bool Start(double t0, const double* y) override {
    CountStart();
    nst_ = nfe_ = nge_ = 0;
    t0_ = t_ = t_old_ = t0;
    alpha_ = y[kAlpha];
    c0_ = y[kCurrent];
    c_old_ = c0_;
    if (table_ == nullptr) {
      transient_ = c0_ - cur_.Particular(t0);
      ++nfe_;
    }
    double g[kMaxWitnesses], ys[kN];
    State(t0, ys);
    system_->Witnesses(t0, ys, g);
    ++nge_;
    guards_.Reset(g);
    std::copy(g, g + kMaxWitnesses, g_last_);
    t_stop_ = std::numeric_limits<double>::infinity();
    return true;
  }
  void SetStopTime(double t_stop) override { t_stop_ = t_stop; }
  void SetWitnesses(int count, const int* crossings) override {
    guards_.SetWitnesses(count, crossings);
    witness_count_ = count;
  }

  StepStatus Step(double, double* y, double* t_ret) override {
    if (table_ != nullptr && t_ > t0_) c_old_ = Current(t_);  // last step's end
    double h = scan_;
    // While a transient matters (exp(-30) ~ 1e-13), keep steps <= 0.3 l/r
    // (root bracketing, and the energy ledger's Gauss rule per step)...
    const bool transient = table_ == nullptr
                               ? cur_.lambda * (t_ - t0_) < 30.0 && transient_ != 0.0
                               : std::fabs(c_old_ - PwlParticular(t_)) >
                                     1e-13 * (1.0 + std::fabs(c_old_));
    // ...unless (closed form) no witness can reach 0 within the step:
    // |g(t + s) - g(t)| <= k_e (max |c_p'| s + |transient at t|), and half
    // the distance left is taken.
    double safe = 0.0;
    if (table_ == nullptr && witness_count_ > 0) {
      double margin = std::numeric_limits<double>::infinity();
      for (int i = 0; i < witness_count_; ++i) margin = std::min(margin, std::fabs(g_last_[i]));
      const double reach =
          transient ? k_e_ * std::fabs(transient_) * std::exp(-cur_.lambda * (t_ - t0_)) : 0.0;
      if (margin > reach) safe = 0.5 * (margin - reach) / witness_rate_;  // inf: constant v
    }
    if (safe > h) {
      h = max_step_ > 0.0 ? std::min(safe, max_step_) : safe;
    } else if (transient) {
      h = std::min(h, 0.3 / cur_.lambda);
    }
    t_old_ = t_;
    if (t_ + 1.01 * h >= t_stop_) {
      t_ = t_stop_;
    } else {
      t_ = t_ + h;
    }
    if (table_ != nullptr) Rebase();
    step_in_transient_ = transient;
    ++nst_;
    auto guards_at = [this](double t, double* gg) {
      double ys[kN];
      State(t, ys);
      system_->Witnesses(t, ys, gg);
    };
    double t_root = 0.0;
    int found = -1;
    double g[kMaxWitnesses];
    // The one extremum of c inside the step (piecewise-linear voltage).
    const double t_ext = ExtremumTime();
    double t_mid = t_old_;
    if (t_ext > t_old_ && t_ext < t_) {
      guards_at(t_ext, g);
      ++nge_;
      found = guards_.Check(t_old_, t_ext, g, guards_at, &t_root, &nge_);
      t_mid = t_ext;
    }
    if (found < 0) {
      State(t_, y);  // the step's end state, returned below
      system_->Witnesses(t_, y, g);
      ++nge_;
      std::copy(g, g + kMaxWitnesses, g_last_);
      found = guards_.Check(t_mid, t_, g, guards_at, &t_root, &nge_);
    }
    if (found >= 0) {
      root_index_ = found;
      State(t_root, y);
      *t_ret = t_root;
      return StepStatus::kRoot;
    }
    *t_ret = t_;
    return t_ == t_stop_ ? StepStatus::kStopTime : StepStatus::kStep;
  }

  // The closed form holds anywhere on the arc (on the last step for a table).
  bool Interpolate(double t, double* y) override {
    if (t < (table_ != nullptr ? t_old_ : t0_) || t > t_) return false;
    State(t, y);
    return true;
  }
  double LastStepStart() override { return t_old_; }
  int RootIndex() override { return root_index_; }
  // Scan steps may be long (see the header): 8 Gauss points for the ledger,
  // on pieces of at most 0.3 l/r while a transient lives.
  int QuadratureNodes() const override { return 8; }
  double QuadratureSpan() const override {
    return step_in_transient_ ? 0.3 / cur_.lambda : std::numeric_limits<double>::infinity();
  }

 private:
  void Harvest(IntegratorStats* s) override {
    s->steps += nst_;
    s->rhs_evaluations += nfe_;  // evaluations of the closed form
    s->root_evaluations += nge_;
  }
  static double Bounded(double scan, double max_step) {
    return max_step > 0.0 ? std::min(scan, max_step) : scan;
  }

  double Current(double t) {
    ++nfe_;
    if (table_ != nullptr) {
      if (t == t_old_) return c_old_;
      const double tau = t - t_old_;
      return pwl_a_ + pwl_b_ * tau + pwl_c_ * std::exp(-cur_.lambda * tau);
    }
    if (t == t0_) return c0_;
    return cur_.Particular(t) + transient_ * std::exp(-cur_.lambda * (t - t0_));
  }
  void State(double t, double* y) {
    y[kAlpha] = alpha_;
    y[kOmega] = 0.0;
    y[kCurrent] = Current(t);
  }
  // Particular solution at t for the slope of the segment that starts at t
  // (used only to decide whether a transient is still alive).
  double PwlParticular(double t) const {
    const double dt = 1e-6;
    const double slope = ((*table_)(t + dt) - (*table_)(t)) / dt;
    return ((*table_)(t) - l_ * slope / r_) / r_;
  }
  // Coefficients of c on [t_old_, t_] (piecewise-linear voltage).
  void Rebase() {
    const double v0 = (*table_)(t_old_);
    const double slope = t_ > t_old_ ? ((*table_)(t_) - v0) / (t_ - t_old_) : 0.0;
    pwl_b_ = slope / r_;
    pwl_a_ = (v0 - l_ * pwl_b_) / r_;
    pwl_c_ = c_old_ - pwl_a_;
  }
  // Where c' = B - lambda C exp(-lambda tau) = 0 inside the step, or -inf.
  double ExtremumTime() const {
    if (table_ == nullptr || pwl_c_ == 0.0) return -std::numeric_limits<double>::infinity();
    const double q = pwl_b_ / (cur_.lambda * pwl_c_);
    if (!(q > 0.0 && q < 1.0)) return -std::numeric_limits<double>::infinity();
    return t_old_ - std::log(q) / cur_.lambda;
  }

  const System* system_;
  // Configuration (BeginRun): the closed form, or the table's l and r.
  StickCurrent cur_;
  double scan_{std::numeric_limits<double>::infinity()};
  double k_e_{0.0};
  double witness_rate_{0.0};  // k_e max |c_p'| [N m/s] (closed form)
  bool step_in_transient_{false};  // the last step started with a live transient
  double max_step_{0.0};      // options.max_step, 0 = none
  GuardLocator guards_;
  double g_last_[kMaxWitnesses]{};  // witnesses at t_ (the last step's end)
  int witness_count_{0};
  double t0_{0.0}, t_{0.0}, t_old_{0.0}, t_stop_{0.0};
  double alpha_{0.0}, c0_{0.0}, transient_{0.0};
  // Piecewise-linear voltage: the table, l, r, and c on the current step.
  const VoltageProfile* table_{nullptr};
  double l_{0.0}, r_{0.0};
  double c_old_{0.0}, pwl_a_{0.0}, pwl_b_{0.0}, pwl_c_{0.0};
  int root_index_{-1};
  long nst_{0}, nfe_{0}, nge_{0};
};

}  // namespace internal
}  // namespace stickslip

#endif  // STICKSLIP_SRC_INTEGRATORS_STICK_ARC_H_
