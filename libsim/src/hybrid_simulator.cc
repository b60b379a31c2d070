#include "stickslip/hybrid_simulator.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "fast_trig.h"
#include "integrators/dop853.h"
#include "integrators/integrator.h"
#include "integrators/stick_arc.h"

namespace stickslip {
namespace {

// State: (alpha, omega, c). The energy ledger is not part of the state: it is
// integrated beside the solver by Gauss-Legendre quadrature of the powers on
// the dense output of every step, so tracking it never changes the steps
// (or the numbers) of a run.
enum : int { kAlpha = 0, kOmega = 1, kCurrent = 2, kStateSize = 3 };

// Everything the SUNDIALS callbacks need, refreshed at each mode switch.
struct Flow {
  double l{}, r{}, k_e{}, j_m{}, b_m{}, md2{}, mgd{}, mu_k{};
  bool quadratic{true};
  const VoltageProfile* voltage{nullptr};
  Mode mode{Mode::kStick};
  double sigma{0.0};      // +1 / -1 in slip
  double friction_torque{0.0};  // sigma mu_k m g d (slip), 0 in stick
  // Dead-centre split (native method): |sin alpha| in the friction torque is
  // written s_sign sin alpha, smooth, and a guard s_sign sin alpha = 0 ends
  // the half turn (the kink otherwise sits inside a step at every dead
  // centre: measured ~12% of a slip-heavy run in rejected and small steps).
  bool dead_centre_guard{false};
  double s_sign{1.0};
  double capacity{0.0};   // holding capacity F at alpha* (stick)
  bool guards_off{false}; // while re-stepping to a located event
  double rtol{0.0}, atol{0.0};
  double current_scale{1.0};  // tolerance multiplier of the current (SUNDIALS)
  // The paper's sine voltage inline (the hot path); other kinds call voltage.
  bool sine{false};
  double v0{0.0}, v1{0.0}, omega_v{0.0};

  double Voltage(double t) const {
    return sine ? v0 + v1 * internal::Sin(omega_v * t) : (*voltage)(t);
  }
  void Rhs(double t, const double* y, double* dy) const;
  void Guards(double t, const double* y, double* g) const;
  // For the native stepper: sin/cos of the angle at a step's start, and the
  // right-hand side at a stage whose angle is that start + d_alpha.
  void SetBase(const double* y0) const {
    base_alpha = y0[kAlpha];
    internal::SinCos(base_alpha, &base_sin, &base_cos);
  }
  void RhsNear(double t, const double* y, double d_alpha, double* dy) const;
  void SlipRhs(double t, const double* y, double s, double co, double* dy) const;
  mutable double base_alpha{0.0}, base_sin{0.0}, base_cos{1.0};
};

// Vector field of the current mode (paper Eqs. 9, 10 corrected, 12).
inline void Flow::Rhs(double t, const double* y, double* dy) const {
  if (mode == Mode::kStick) {
    dy[kAlpha] = 0.0;
    dy[kOmega] = 0.0;
    dy[kCurrent] = (Voltage(t) - r * y[kCurrent]) / l;  // Eq. (12)
    return;
  }
  double s, co;
  internal::SinCos(y[kAlpha], &s, &co);
  SlipRhs(t, y, s, co, dy);
}

inline void Flow::RhsNear(double t, const double* y, double d_alpha, double* dy) const {
  if (mode == Mode::kStick || !(std::fabs(d_alpha) <= 0.125)) {
    Rhs(t, y, dy);
    return;
  }
  double s, co;
  internal::SinCosNear(base_sin, base_cos, d_alpha, &s, &co);
  SlipRhs(t, y, s, co, dy);
}

// Slip vector field given s = sin(alpha), co = cos(alpha). Grouped so that
// the terms not depending on alpha are ready before sin/cos, and 1 / J(alpha)
// overlaps the rest: alpha -> sin/cos -> omega' is the critical path of
// every Runge-Kutta stage.
inline void Flow::SlipRhs(double t, const double* y, double s, double co, double* dy) const {
  const Flow& f = *this;
  const double c = y[kCurrent];
  const double w = y[kOmega];
  const double drive = f.k_e * c - f.b_m * w;
  const double w_term = f.quadratic ? f.md2 * w * w : f.md2 * w;  // centripetal / (s co)
  const double inv_inertia = 1.0 / (f.j_m + f.md2 * s * s);
  const double abs_s = f.dead_centre_guard ? f.s_sign * s : std::fabs(s);
  const double friction = f.friction_torque * abs_s;  // sigma mu_k m g d |s|
  dy[kAlpha] = w;
  dy[kOmega] = (drive - ((s * co) * w_term + friction)) * inv_inertia;
  dy[kCurrent] = (f.Voltage(t) - f.r * c - f.k_e * w) / f.l;  // Eq. (9)
}

int FlowRhs(sunrealtype t, N_Vector yv, N_Vector ydotv, void* data) {
  static_cast<const Flow*>(data)->Rhs(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ydotv));
  return 0;
}

// Powers [W] booked by the energy ledger at (t, y) in the current mode.
void AddPowers(const Flow& f, double t, const double* y, double weight,
               EnergyLedger* e) {
  const double v = f.Voltage(t);
  const double c = y[kCurrent];
  e->input += weight * v * c;
  e->resistive += weight * f.r * c * c;
  if (f.mode == Mode::kStick) return;
  const double w = y[kOmega];
  e->damping += weight * f.b_m * w * w;
  e->friction += weight * f.sigma * f.mu_k * f.mgd * std::fabs(std::sin(y[kAlpha])) * w;
}

// Guards of the current mode; the second slot is unused (constant) in slip.
inline void Flow::Guards(double, const double* y, double* g) const {
  const Flow& f = *this;
  if (f.guards_off) {
    g[0] = g[1] = 1.0;
  } else if (f.mode == Mode::kStick) {
    const double torque = f.k_e * y[kCurrent];
    g[0] = torque - f.capacity;  // triggers when k_e c rises to +F
    g[1] = torque + f.capacity;  // triggers when k_e c falls to -F
  } else {
    g[0] = y[kOmega];  // triggers when omega crosses 0 against sigma
    // Second slot: the dead centre (falling through 0), or unused.
    g[1] = f.dead_centre_guard ? f.s_sign * internal::Sin(y[kAlpha]) : 1.0;
  }
}

int FlowGuards(sunrealtype t, N_Vector yv, sunrealtype* g, void* data) {
  static_cast<const Flow*>(data)->Guards(t, N_VGetArrayPointer(yv), g);
  return 0;
}

// Error weights w_i = 1 / (rtol |y_i| + atol).
int FlowErrorWeights(N_Vector yv, N_Vector ewtv, void* data) {
  const Flow& f = *static_cast<const Flow*>(data);
  const double* y = N_VGetArrayPointer(yv);
  double* w = N_VGetArrayPointer(ewtv);
  for (int i = 0; i < kStateSize; ++i) w[i] = 1.0 / (f.rtol * std::fabs(y[i]) + f.atol);
  w[kCurrent] /= f.current_scale;
  return 0;
}

struct NVectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;

Mode SlipMode(double sigma) {
  return sigma > 0 ? Mode::kSlipPositive : Mode::kSlipNegative;
}

}  // namespace

// ---------------------------------------------------------------------------
const char* MethodName(Method m) {
  switch (m) {
    case Method::kDop853: return "dop853";
    case Method::kArkodeFehlberg78: return "fehlberg78";
    case Method::kArkodeVerner65: return "verner65";
    case Method::kArkodeDormandPrince54: return "dopri54";
    case Method::kCvodeBdf: return "bdf";
    case Method::kCvodeAdams: return "adams";
  }
  return "?";
}

bool ParseMethod(const std::string& name, Method* m) {
  for (Method c : {Method::kDop853, Method::kArkodeFehlberg78, Method::kArkodeVerner65,
                   Method::kArkodeDormandPrince54, Method::kCvodeBdf,
                   Method::kCvodeAdams}) {
    if (name == MethodName(c)) {
      *m = c;
      return true;
    }
  }
  return false;
}

bool SimulatorOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  os.precision(17);
  if (!(rtol > 0.0) || !std::isfinite(rtol) || rtol >= 1.0)
    os << "rtol = " << rtol << ": must be in (0, 1)";
  else if (!(atol > 0.0) || !std::isfinite(atol))
    os << "atol = " << atol << ": must be > 0";
  else if (!(max_step >= 0.0) || !std::isfinite(max_step))
    os << "max_step = " << max_step << ": must be >= 0 (0 = no limit) [s]";
  else if (!(current_tol_scale >= 0.0) || !std::isfinite(current_tol_scale))
    os << "current_tol_scale = " << current_tol_scale << ": must be >= 0 (0 = method default)";
  else if (max_order < 0 || max_order > 12)
    os << "max_order = " << max_order << ": must be in 0..12 (0 = method maximum)";
  else if (max_steps < 1)
    os << "max_steps = " << max_steps << ": must be >= 1";
  else if (max_events < 1)
    os << "max_events = " << max_events << ": must be >= 1";
  else
    return true;
  if (error) *error = os.str();
  return false;
}

bool RecordOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  os.precision(17);
  for (size_t i = 0; i < sample_times.size(); ++i) {
    if (!std::isfinite(sample_times[i])) {
      os << "sample_times[" << i << "] = " << sample_times[i] << ": must be finite";
    } else if (i > 0 && sample_times[i] < sample_times[i - 1]) {
      os << "sample_times[" << i << "] = " << sample_times[i]
         << ": sample times must be sorted (previous " << sample_times[i - 1] << ")";
    } else {
      continue;
    }
    if (error) *error = os.str();
    return false;
  }
  return true;
}

SimulatorOptions PaperSimulatorOptions() {
  SimulatorOptions o;
  o.method = Method::kArkodeDormandPrince54;
  o.rtol = 1e-4;
  o.atol = 1e-4;
  o.max_step = 1e-4;
  return o;
}

// ---------------------------------------------------------------------------
bool Scenario::IsValid(std::string* error) const {
  if (!model.IsValid(error)) return false;
  std::string verr;
  if (!voltage.IsValid(&verr)) {
    if (error) *error = "voltage." + verr;
    return false;
  }
  std::ostringstream os;
  os.precision(17);
  if (!(t_a > 0.0) || !std::isfinite(t_a))
    os << "t_a = " << t_a << ": must be > 0 [s]";
  else if (!std::isfinite(initial.alpha0))
    os << "alpha0 = " << initial.alpha0 << ": must be finite [rad]";
  else if (!std::isfinite(initial.omega0))
    os << "omega0 = " << initial.omega0 << ": must be finite [rad/s]";
  else if (initial.c0 && !std::isfinite(*initial.c0))
    os << "c0 = " << *initial.c0 << ": must be finite [A]";
  else
    return true;
  if (error) *error = os.str();
  return false;
}

bool Scenario::Get(const std::string& name, double* value) const {
  if (GetModelParameter(model, name, value)) return true;
  if (voltage.Get(name, value)) return true;
  if (name == "alpha0") { *value = initial.alpha0; return true; }
  if (name == "omega0") { *value = initial.omega0; return true; }
  if (name == "c0") {
    *value = InitialCurrent(*this);
    return true;
  }
  if (name == "t_a") { *value = t_a; return true; }
  return false;
}

bool Scenario::Set(const std::string& name, double value) {
  if (SetModelParameter(&model, name, value)) return true;
  if (voltage.Set(name, value)) return true;
  if (name == "alpha0") { initial.alpha0 = value; return true; }
  if (name == "omega0") { initial.omega0 = value; return true; }
  if (name == "c0") { initial.c0 = value; return true; }
  if (name == "t_a") { t_a = value; return true; }
  return false;
}

double InitialCurrent(const Scenario& s) {
  return s.initial.c0 ? *s.initial.c0 : s.voltage(0.0) / s.model.r;
}

std::vector<std::string> Scenario::ScalarNames() const {
  std::vector<std::string> names;
  for (const ParameterInfo& p : ModelParameterTable()) names.push_back(p.name);
  double dummy = 0.0;
  for (const char* n : {"v0", "v1", "omega_v"})
    if (voltage.Get(n, &dummy)) names.push_back(n);
  for (size_t k = 1; k <= voltage.a.size(); ++k)
    if (voltage.Get("a" + std::to_string(k), &dummy)) names.push_back("a" + std::to_string(k));
  for (size_t k = 1; k <= voltage.b.size(); ++k)
    if (voltage.Get("b" + std::to_string(k), &dummy)) names.push_back("b" + std::to_string(k));
  for (const char* n : {"alpha0", "omega0", "c0", "t_a"}) names.push_back(n);
  return names;
}

// ---------------------------------------------------------------------------
struct HybridSimulator::Impl {
  SUNContext ctx{nullptr};
  Impl() { SUNContext_Create(nullptr, &ctx); }
  ~Impl() { SUNContext_Free(&ctx); }
};

HybridSimulator::HybridSimulator() : impl_(std::make_unique<Impl>()) {}
HybridSimulator::~HybridSimulator() = default;

SimulationResult Simulate(const Scenario& scenario,
                          const SimulatorOptions& options,
                          const RecordOptions& record) {
  HybridSimulator sim;
  return sim.Run(scenario, options, record);
}

namespace {

// The hybrid loop of one run. Kept in one object so that the transitions
// (small functions below) share the state without long parameter lists.
class Run {
 public:
  Run(SUNContext ctx, const Scenario& sc, const SimulatorOptions& opt,
      const RecordOptions& rec, SimulationResult* res)
      : ctx_(ctx), sc_(sc), opt_(opt), rec_(rec), res_(res) {}

  void Execute();

 private:
  // Mode decision at omega == 0 (spec "The hybrid automaton").
  Mode Decide(double t, const double* y) const;
  // Switches the flow to `mode` at (t, y) and restarts the integrator.
  bool Enter(Mode mode, double t);
  // Re-steps from the start of the last step exactly to the located root
  // time (the dense-output interpolant of an explicit RK method is of lower
  // order than the method), then removes the residual of the guard with one
  // Newton step along the flow.
  bool Refine(double* t_event, int guard);
  // Applies the transition for a located guard.
  bool Transition(double t, int guard);
  // Slip reached a dead centre (dead_centre_guard): the next half turn, same mode.
  bool PassDeadCentre(double t);
  void EmitSamples(double t_from, double t_to, bool inclusive);
  // Adds the ledger's integrals over [a, b] (inside the last step) by
  // 3-point Gauss-Legendre quadrature on the dense output.
  void Accumulate(double a, double b);
  void AddSample(double t, const double* y);
  // Records the stick episode [episode_start_, t] at the frozen angle alpha.
  void CloseEpisode(double t, double alpha);
  void Finish(double t);
  void Fail(const std::string& message) {
    res_->ok = false;
    res_->message = message;
  }

  SUNContext ctx_;
  const Scenario& sc_;
  const SimulatorOptions& opt_;
  const RecordOptions& rec_;
  SimulationResult* res_;
  Flow flow_;
  const int n_{kStateSize};
  NVectorPtr y_, tmp_, dy_;
  // The integrator of the current mode: integ_main_, or for a stick arc with
  // the native method and a closed-form voltage, integ_stick_.
  std::unique_ptr<internal::Integrator> integ_main_, integ_stick_;
  internal::Integrator* integ_{nullptr};
  double last_sigma_{0.0};
  double episode_start_{0.0};
  size_t next_sample_{0};
  long steps_{0};
};

Mode Run::Decide(double t, const double* y) const {
  const double torque = flow_.k_e * y[kCurrent];
  const double capacity = HoldingCapacity(sc_.model, y[kAlpha]);
  if (std::fabs(torque) < capacity) return Mode::kStick;
  if (std::fabs(torque) > capacity) return SlipMode(torque > 0 ? 1.0 : -1.0);
  // |T| == F exactly: a zero-length stick if |T| is rising, else stick.
  const double torque_rate =
      flow_.k_e * (flow_.Voltage(t) - flow_.r * y[kCurrent]) / flow_.l;
  const double direction = torque != 0.0 ? (torque > 0 ? 1.0 : -1.0)
                                         : (torque_rate > 0 ? 1.0 : -1.0);
  if (direction * torque_rate > 0.0) return SlipMode(direction);
  return Mode::kStick;
}

bool Run::Enter(Mode mode, double t) {
  double* y = N_VGetArrayPointer(y_.get());
  flow_.mode = mode;
  integ_ = mode == Mode::kStick && integ_stick_ ? integ_stick_.get() : integ_main_.get();
  if (mode == Mode::kStick) {
    y[kOmega] = 0.0;
    flow_.sigma = 0.0;
    flow_.friction_torque = 0.0;
    flow_.capacity = HoldingCapacity(sc_.model, y[kAlpha]);
  } else {
    flow_.sigma = mode == Mode::kSlipPositive ? 1.0 : -1.0;
    flow_.friction_torque = flow_.sigma * flow_.mu_k * flow_.mgd;
    // The half turn being entered: sign of sin alpha, or at a dead centre
    // the side the motion heads for (sin alpha ~ sigma cos alpha dt).
    const double s = std::sin(y[kAlpha]);
    flow_.s_sign = s > 0 ? 1.0 : (s < 0 ? -1.0 : (flow_.sigma * std::cos(y[kAlpha]) > 0 ? 1.0 : -1.0));
  }
  if (!integ_->Start(t, y_.get())) {
    Fail("integrator start failed at t = " + std::to_string(t) + ": " +
         integ_->error());
    return false;
  }
  if (mode == Mode::kStick)
    integ_->SetRootDirection(+1, -1);
  else
    integ_->SetRootDirection(flow_.sigma > 0 ? -1 : +1, flow_.dead_centre_guard ? -1 : 0);
  return true;
}

bool Run::PassDeadCentre(double t) {
  flow_.s_sign = -flow_.s_sign;
  if (!integ_->Start(t, y_.get())) {
    Fail("integrator restart at a dead centre failed at t = " + std::to_string(t) + ": " +
         integ_->error());
    return false;
  }
  integ_->SetRootDirection(flow_.sigma > 0 ? -1 : +1, -1);
  return true;
}

void Run::AddSample(double t, const double* y) {
  Sample s;
  s.t = t;
  s.alpha = y[kAlpha];
  s.omega = y[kOmega];
  s.c = y[kCurrent];
  s.v = flow_.Voltage(t);
  s.mode = flow_.mode;
  res_->trajectory.push_back(s);
}

void Run::Accumulate(double a, double b) {
  if (!rec_.energy || !(b > a)) return;
  static const double kNode = std::sqrt(0.6);  // nodes 0, +-sqrt(3/5) on [-1, 1]
  static const double kNodes[3] = {-kNode, 0.0, kNode};
  static const double kWeights[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  for (int k = 0; k < 3; ++k) {
    const double t = mid + half * kNodes[k];
    integ_->Interpolate(t, tmp_.get());
    AddPowers(flow_, t, N_VGetArrayPointer(tmp_.get()), half * kWeights[k], &res_->energy);
  }
}

void Run::EmitSamples(double t_from, double t_to, bool inclusive) {
  const std::vector<double>& ts = rec_.sample_times;
  while (next_sample_ < ts.size() &&
         (ts[next_sample_] < t_to || (inclusive && ts[next_sample_] == t_to))) {
    const double ts_i = ts[next_sample_++];
    if (ts_i < t_from) continue;  // before the start of the run
    if (ts_i == t_to) {
      AddSample(ts_i, N_VGetArrayPointer(y_.get()));
    } else {
      integ_->Sample(ts_i, tmp_.get());
      AddSample(ts_i, N_VGetArrayPointer(tmp_.get()));
    }
  }
}

bool Run::Refine(double* t_event, int guard) {
  double* y = N_VGetArrayPointer(y_.get());
  const bool explicit_rk = opt_.method != Method::kCvodeBdf &&
                           opt_.method != Method::kCvodeAdams;
  if (explicit_rk) {
    const double t_prev = integ_->LastStepStart();
    if (*t_event > t_prev) {
      // Hermite dense output reproduces the step's start point exactly.
      integ_->Interpolate(t_prev, tmp_.get());
      flow_.guards_off = true;
      N_VScale(1.0, tmp_.get(), y_.get());
      if (!integ_->Start(t_prev, y_.get())) {
        Fail("integrator restart failed: " + integ_->error());
        return false;
      }
      integ_->SetStopTime(*t_event);
      double t = t_prev;
      while (t < *t_event) {
        const internal::StepStatus st = integ_->Step(*t_event, y_.get(), &t);
        ++steps_;
        if (st == internal::StepStatus::kError) {
          Fail("integrator failed while locating an event at t = " +
               std::to_string(*t_event) + ": " + integ_->error());
          return false;
        }
        if (st == internal::StepStatus::kStopTime) break;
      }
      flow_.guards_off = false;
    }
  }
  // One Newton step on the guard along the flow: g(t + dt) ~ g + dt g'.
  FlowRhs(*t_event, y_.get(), dy_.get(), &flow_);
  const double* dy = N_VGetArrayPointer(dy_.get());
  double g = 0.0, g_rate = 0.0;
  if (flow_.mode == Mode::kStick) {
    g = flow_.k_e * y[kCurrent] + (guard == 0 ? -flow_.capacity : flow_.capacity);
    g_rate = flow_.k_e * dy[kCurrent];
  } else if (guard == 1) {  // dead centre: s_sign sin alpha = 0
    g = flow_.s_sign * std::sin(y[kAlpha]);
    g_rate = flow_.s_sign * std::cos(y[kAlpha]) * dy[kAlpha];
  } else {
    g = y[kOmega];
    g_rate = dy[kOmega];
  }
  if (g_rate != 0.0) {
    const double dt = -g / g_rate;
    // Only a correction of the size of the integration error is taken.
    if (std::fabs(dt) < 1e-6 * (1.0 + std::fabs(*t_event))) {
      if (rec_.energy) AddPowers(flow_, *t_event, y, dt, &res_->energy);
      for (int i = 0; i < n_; ++i) y[i] += dt * dy[i];
      *t_event += dt;
    }
  }
  return true;
}

bool Run::Transition(double t, int guard) {
  double* y = N_VGetArrayPointer(y_.get());
  Event ev;
  ev.t = t;
  ev.from = flow_.mode;
  Mode next;
  if (flow_.mode == Mode::kStick) {
    // Reset: alpha stays alpha*, omega stays 0; slip in the drive's direction.
    next = SlipMode(guard == 0 ? 1.0 : -1.0);
    ev.kind = EventKind::kStickExit;
    CloseEpisode(t, y[kAlpha]);
  } else {
    y[kOmega] = 0.0;  // reset: omega reached 0
    next = Decide(t, y);
    if (next == Mode::kStick) {
      ev.kind = EventKind::kStickOnset;
      episode_start_ = t;
    } else if (next == flow_.mode) {
      ev.kind = EventKind::kSameDirectionRestart;
    } else {
      ev.kind = EventKind::kReversal;
    }
  }
  if (next != Mode::kStick) {
    const double sigma = next == Mode::kSlipPositive ? 1.0 : -1.0;
    if (last_sigma_ != 0.0 && sigma != last_sigma_) res_->reversal_times.push_back(t);
    last_sigma_ = sigma;
  }
  ev.to = next;
  ev.alpha = y[kAlpha];
  ev.omega = y[kOmega];
  ev.c = y[kCurrent];
  if (rec_.events) res_->events.push_back(ev);
  if (++res_->num_events > opt_.max_events) {
    Fail("event limit reached: more than " + std::to_string(opt_.max_events) +
         " mode switches by t = " + std::to_string(t) +
         " s (raise max_events, or the motion chatters)");
    return false;
  }
  return Enter(next, t);
}

void Run::CloseEpisode(double t, double alpha) {
  res_->stick_episodes.push_back(StickEpisode{episode_start_, t, alpha});
  res_->stick_time += t - episode_start_;
}

void Run::Finish(double t) {
  const double* y = N_VGetArrayPointer(y_.get());
  res_->t_end = t;
  if (flow_.mode == Mode::kStick) CloseEpisode(t, y[kAlpha]);
  res_->final_mode = flow_.mode;
  res_->final_alpha = y[kAlpha];
  res_->final_omega = y[kOmega];
  res_->final_c = y[kCurrent];
  for (internal::Integrator* in : {integ_main_.get(), integ_stick_.get()}) {
    if (in == nullptr) continue;
    const IntegratorStats s = in->Stats();
    res_->stats.steps += s.steps;
    res_->stats.rhs_evaluations += s.rhs_evaluations;
    res_->stats.failed_steps += s.failed_steps;
    res_->stats.root_evaluations += s.root_evaluations;
    res_->stats.reinits += s.reinits;
  }
  if (rec_.energy) {
    EnergyLedger& e = res_->energy;
    const ModelParameters& p = sc_.model;
    const double c0 = InitialCurrent(sc_);
    e.delta_kinetic = 0.5 * Inertia(p, y[kAlpha]) * y[kOmega] * y[kOmega] -
                      0.5 * Inertia(p, sc_.initial.alpha0) * sc_.initial.omega0 *
                          sc_.initial.omega0;
    e.delta_magnetic = 0.5 * p.l * (y[kCurrent] * y[kCurrent] - c0 * c0);
    e.residual = e.input - (e.resistive + e.damping + e.friction +
                            e.delta_kinetic + e.delta_magnetic);
    e.relative_residual = std::fabs(e.residual) / std::max(std::fabs(e.input), 1e-300);
    res_->energy_tracked = true;
  }
}

void Run::Execute() {
  const ModelParameters& p = sc_.model;
  flow_.l = p.l;
  flow_.r = p.r;
  flow_.k_e = p.k_e;
  flow_.j_m = p.j_m;
  flow_.b_m = p.b_m;
  flow_.md2 = p.m * p.d * p.d;
  flow_.mgd = p.m * p.g * p.d;
  flow_.mu_k = p.mu;
  flow_.quadratic = p.centripetal == Centripetal::kQuadratic;
  flow_.voltage = &sc_.voltage;
  flow_.sine = sc_.voltage.kind == VoltageKind::kSine;
  flow_.dead_centre_guard = opt_.method == Method::kDop853;
  flow_.v0 = sc_.voltage.v0;
  flow_.v1 = sc_.voltage.v1;
  flow_.omega_v = sc_.voltage.omega_v;

  y_.reset(N_VNew_Serial(n_, ctx_));
  // Fused vector kernels: an ERK stage is one linear combination instead of
  // a chain of axpy calls (the vectors are tiny, so call overhead dominates).
  N_VEnableFusedOps_Serial(y_.get(), SUNTRUE);
  tmp_.reset(N_VNew_Serial(n_, ctx_));
  dy_.reset(N_VNew_Serial(n_, ctx_));
  flow_.rtol = opt_.rtol;
  flow_.atol = opt_.atol;
  flow_.current_scale = opt_.CurrentToleranceScale();
  double* y = N_VGetArrayPointer(y_.get());
  N_VConst(0.0, y_.get());
  y[kAlpha] = sc_.initial.alpha0;
  y[kOmega] = sc_.initial.omega0;
  y[kCurrent] = InitialCurrent(sc_);

  if (opt_.method == Method::kDop853) {
    integ_main_ = std::make_unique<internal::Dop853Integrator<Flow>>(opt_, &flow_);
    internal::StickCurrent current;
    if (internal::StickCurrent::For(sc_.voltage, p.l, p.r, &current))
      integ_stick_ = std::make_unique<internal::StickArcIntegrator<Flow>>(
          current, opt_.max_step, &flow_);
    else  // piecewise linear
      integ_stick_ = std::make_unique<internal::StickArcIntegrator<Flow>>(
          &sc_.voltage, p.l, p.r, opt_.max_step, &flow_);
  } else {
    integ_main_ = internal::MakeIntegrator(ctx_, opt_, n_, FlowErrorWeights, FlowRhs,
                                           FlowGuards, &flow_);
  }
  integ_ = integ_main_.get();
  Mode mode;
  if (y[kOmega] > 0) mode = Mode::kSlipPositive;
  else if (y[kOmega] < 0) mode = Mode::kSlipNegative;
  else mode = Decide(0.0, y);
  if (mode != Mode::kStick) last_sigma_ = mode == Mode::kSlipPositive ? 1.0 : -1.0;
  flow_.mode = mode;
  episode_start_ = 0.0;
  if (rec_.events) {
    Event ev;
    ev.kind = EventKind::kStart;
    ev.from = ev.to = mode;
    ev.alpha = y[kAlpha];
    ev.omega = y[kOmega];
    ev.c = y[kCurrent];
    res_->events.push_back(ev);
  }
  if (!Enter(mode, 0.0)) return;

  const double t_a = sc_.t_a;
  const std::vector<double> kinks = sc_.voltage.Kinks(0.0, t_a);
  size_t next_kink = 0;
  const bool multistep =
      opt_.method == Method::kCvodeBdf || opt_.method == Method::kCvodeAdams;
  double t = 0.0;
  EmitSamples(-1.0, 0.0, true);
  if (rec_.every_step) AddSample(0.0, y);
  res_->ok = true;
  res_->message = "ok";
  while (t < t_a) {
    const double t_stop = next_kink < kinks.size() ? std::min(kinks[next_kink], t_a) : t_a;
    integ_->SetStopTime(t_stop);
    double t_new = t;
    const internal::StepStatus st = integ_->Step(t_stop, y_.get(), &t_new);
    if (++steps_ > opt_.max_steps) {
      Fail("step limit reached: more than " + std::to_string(opt_.max_steps) +
           " steps by t = " + std::to_string(t_new) + " s (raise max_steps)");
      break;
    }
    if (st == internal::StepStatus::kError) {
      Fail("integrator failed at t = " + std::to_string(t) + " s: " + integ_->error());
      break;
    }
    if (st == internal::StepStatus::kRoot) {
      EmitSamples(t, t_new, false);
      Accumulate(t, t_new);
      double t_event = t_new;
      const int guard = std::max(0, integ_->RootIndex());
      if (!Refine(&t_event, guard)) break;
      if (t_event > t_a) t_event = t_a;  // a Newton step never leaves the horizon
      if (rec_.every_step) AddSample(t_event, y);
      if (flow_.mode != Mode::kStick && guard == 1) {
        if (!PassDeadCentre(t_event)) break;
      } else if (!Transition(t_event, guard)) {
        break;
      }
      t = t_event;
      if (t >= t_a) break;
      continue;
    }
    EmitSamples(t, t_new, true);
    Accumulate(t, t_new);
    if (rec_.every_step) AddSample(t_new, y);
    t = t_new;
    if (st == internal::StepStatus::kStopTime && next_kink < kinks.size() &&
        t >= kinks[next_kink]) {
      ++next_kink;
      if (multistep && t < t_a) {  // restart the history across the kink
        if (!Enter(flow_.mode, t)) break;
      }
    }
  }
  EmitSamples(t, t, true);
  Finish(t);
}

}  // namespace

SimulationResult HybridSimulator::Run(const Scenario& scenario,
                                      const SimulatorOptions& options,
                                      const RecordOptions& record) {
  SimulationResult result;
  std::string error;
  if (!scenario.IsValid(&error) || !options.IsValid(&error) || !record.IsValid(&error)) {
    result.message = "invalid input: " + error;
    return result;
  }
  class Run run(impl_->ctx, scenario, options, record, &result);
  run.Execute();
  return result;
}

}  // namespace stickslip
