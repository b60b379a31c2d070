// stickslip/optimize/design.h — designing the input voltage.
//
// Problem: choose parameters p of a profile family (profile_family.h) inside
// their bounds so that the voltage v_p(t) meets a supply budget (budget.h)
// and minimises an objective over the horizon [0, t_a]:
//   stick_time:  T_stick(p) = total stick time inside [t_skip, t_a]  [s]
//   d_optimal:   -ln det F(p), F the Fisher information about
//                (ln mu, ln b_m, ln k_e) (fisher.h)
//
// Constraints.
//   * peak and RMS by exact rescaling: peak and RMS of v are homogeneous of
//     degree 1 in the voltage parameters, so a search point x is mapped to
//     p = s x (voltage parameters only) with
//       s = min(1, V_peak / peak(x), V_rms / rms(x)),
//     which lands exactly on the active limit, or stays where it is if inside.
//     Every evaluated profile meets them by construction. If scaling moves a
//     voltage parameter out of its bounds (a lower bound > 0), the point is
//     infeasible (penalised as below).
//   * mean power (needs the simulation): when it exceeds P_mean, up to two
//     further scalings s *= (P_mean / P)^(1/k) (k = 2 first, then the secant
//     exponent of the two measurements), each one simulation; a point still
//     over budget is infeasible. Infeasible points get the objective
//     penalty_scale (1 + 10 violation) above the unpenalised value, so the
//     search leaves them, and they are never reported.
//
// Search.
//   1. global: global_samples points of a Halton sequence over the bounds box
//      of the free parameters, shifted by a Cranley-Patterson rotation drawn
//      from std::mt19937_64(seed) (bits, not a distribution: the same on every
//      platform); point 0 is the baseline profile when the family can
//      represent it inside the bounds. Evaluated in parallel, or by
//      SearchOptions::run_global (e.g. over processes).
//   2. local: from the local_starts best distinct feasible global points,
//      Ceres line-search L-BFGS (Wolfe) in unconstrained coordinates y with
//      x = lower + (upper - lower) (1 + sin y) / 2; gradients by central
//      finite differences through the simulator, step
//      fd_relative_step (upper - lower) in x (one-sided at a bound), the 2n+1
//      evaluations of a gradient in parallel. The default 1e-3 is far above
//      the integration noise of a stick time at rtol 1e-10 (~1e-9 s where the
//      flow is not chaotic) and small against the width of the smooth pieces.
//   3. robustness: feasible evaluations in order of objective (at most
//      robust_candidates, distinct) are re-simulated at rtol / robust_tight_factor
//      (atol likewise); the first whose objective changes by less than
//      robust_tolerance (relative; stick time: |dT| <= tol T + 1e-9 s;
//      d_optimal: |d ln det| / P) is reported. Where the flow is chaotic
//      an 'optimum' can be integration noise; this rejects it. A d_optimal
//      candidate must also keep |d ln det| / P < robust_step_tolerance when
//      the Fisher information is recomputed with a 10x smaller
//      finite-difference step: a design can otherwise exploit difference
//      quotients that straddle stick events (see fisher.h).
// Determinism: each evaluation is a pure function of its point, evaluated on
// a per-thread HybridSimulator and stored by index; Ceres sees the same
// numbers in the same order, so the answer does not depend on the thread
// count.
#ifndef STICKSLIP_OPTIMIZE_DESIGN_H_
#define STICKSLIP_OPTIMIZE_DESIGN_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "stickslip/hybrid_simulator.h"
#include "stickslip/optimize/budget.h"
#include "stickslip/optimize/fisher.h"
#include "stickslip/optimize/profile_family.h"

namespace stickslip::optimize {

enum class ObjectiveKind { kStickTime, kDOptimal };
const char* ObjectiveKindName(ObjectiveKind kind);  // "stick_time", "d_optimal"
bool ParseObjectiveKind(const std::string& name, ObjectiveKind* kind);

struct DesignProblem {
  // Model, initial state and horizon t_a. Its voltage is the baseline the
  // design is compared with (default: the paper's 4 + 4 sin(30 t) V).
  Scenario scenario;
  SimulatorOptions simulator;  // sampling/recording fields are managed here
  ProfileFamily family;
  SupplyBudget budget;
  ObjectiveKind objective{ObjectiveKind::kStickTime};
  double t_skip{0.0};  // stick_time: count stick only in [t_skip, t_a] [s]
  FisherOptions fisher;  // d_optimal

  // Everything valid and at least one budget limit, and each budget
  // measurement (MeasureVoltage, once per evaluated point) within
  // kMaxVoltageEvaluations evaluations of a term of v(t) at the family's
  // fastest profile: 64 samples per period of the highest harmonic, each a
  // sum over the K harmonics (sine: K = 1; fourier: 64 t_a K^2
  // max(omega_v) / 2 pi), or one per knot (piecewise_linear: t_a N /
  // min(period)). Messages name the field.
  bool IsValid(std::string* error) const;
};

// Bound on the term evaluations of one budget measurement
// (DesignProblem::IsValid): about 0.2 s of CPU per evaluated point in a
// Release build, 20 times what the paper's design (t_a = 30 s, 4 harmonics
// up to 100 rad/s: 4.9e5) needs.
constexpr double kMaxVoltageEvaluations = 1e7;

// Whether some profile of the family inside its bounds can meet the budget.
// Witness: the point of the box nearest to zero in every voltage parameter
// (free parameters at their box centre otherwise); peak, RMS and the mean
// power of a voltage all shrink as the voltage parameters shrink towards
// zero, so if that point fails, the budget is out of the family's reach.
// One simulation when P_mean is set. False with an explanation otherwise.
bool CheckBudgetReachable(const DesignProblem& problem, std::string* error);

// One profile scored on the problem's objective and constraints.
struct Score {
  bool ok{false};
  std::string message{"not run"};
  double objective{0.0};         // stick time [s] or -ln det F
  double stick_time{0.0};        // in [t_skip, t_a] [s]
  double stick_time_total{0.0};  // in [0, t_a] [s]
  int stick_episodes{0};
  double log_det{0.0};           // d_optimal only
  std::vector<double> relative_std_errors;  // d_optimal only, per parameter
  ConstraintValues constraints;
};

// One evaluated point of the global stage, as SearchOptions::run_global
// hands it back. Plain data: a runner may carry it between processes if
// every double arrives bit for bit (NaN and infinities included).
struct PointEvaluation {
  std::vector<double> x;       // free coordinates, as searched
  std::vector<double> params;  // all family parameters, after the budget projection
  Score score;
  bool feasible{false};        // budget met and parameters inside the bounds
  double value{0.0};           // penalised objective: what the search sees
  long simulations{0};         // simulator runs of this evaluation
};

// Evaluates global point `index` (0 <= index < n) on `simulator`: a pure
// function of the index within one Optimize() call (same problem and
// options), on whichever thread, simulator or process runs it. Safe to call
// from several threads at once, each with its own simulator.
using PointEvaluator = std::function<PointEvaluation(long index, HybridSimulator& simulator)>;
// Evaluates the n points of the global stage: calls evaluate(i, simulator)
// for every i in [0, n), in any order and on any threads, and stores
// evaluation i at (*out)[i] (*out holds n default evaluations on entry).
// Returns true when all n are stored. False: the evaluations are not here
// (a process that only evaluates points for another one); Optimize() then
// stops and returns ok == false, message "stopped: the global stage's
// evaluations were not returned".
using PointRunner = std::function<bool(long n, const PointEvaluator& evaluate,
                                       std::vector<PointEvaluation>* out)>;

struct SearchOptions {
  std::uint64_t seed{1};
  int global_samples{48};      // 1..100000
  int local_starts{2};         // 0..1000 (0 = global stage only)
  int max_iterations{10};      // Ceres iterations per local start, 1..100000
  long max_evaluations{400};   // stop refining beyond this many evaluations
  double fd_relative_step{1e-3};  // of (upper - lower), in (0, 0.1]
  int threads{0};              // OpenMP threads, 0..1024; 0 = all
  double robust_tight_factor{100.0};  // > 1
  double robust_tolerance{0.01};      // relative, > 0
  int robust_candidates{6};           // 1..1000
  // d_optimal: allowed |d ln det F| / P between FD steps h and h / 10:
  // 10 % in the geometric-mean standard error, above the baseline's own
  // spread and below step artefacts (docs/design.md, "Search").
  double robust_step_tolerance{0.1};  // > 0
  // Objective added to infeasible points: penalty_scale (1 + 10 violation);
  // 0 = automatic (t_a for stick_time, 10 for d_optimal).
  double penalty_scale{0.0};
  // How the global stage's points are evaluated (the distinct points not
  // seen before, in the stage's order). Empty (default): in parallel on
  // `threads` threads. Else Optimize() calls it once and keeps evaluation i
  // as the threaded run keeps point i, so the result does not depend on
  // where or in which order the points were evaluated. An evaluation
  // returned for another point than asked fails the design (ok == false).
  PointRunner run_global;

  bool IsValid(std::string* error) const;
};

struct Robustness {
  bool checked{false};
  bool passed{false};
  double rtol{0.0}, tight_rtol{0.0};
  double objective{0.0}, objective_tight{0.0};
  double relative_change{0.0};  // as defined in the header comment
  double step_change{0.0};      // d_optimal: |d ln det| / P for FD step / 10
  int candidates_tried{0};
};

struct HistoryEntry {
  long evaluation{0};      // 1-based evaluation count
  std::string stage;       // "global", "local 1", ..., "robustness"
  double objective{0.0};   // this evaluation (penalised)
  double best{0.0};        // best feasible objective so far
};

struct LocalRun {
  std::vector<double> start;   // free-parameter point (search coordinates)
  double start_objective{0.0};
  double end_objective{0.0};
  int iterations{0};
  std::string termination;
};

struct DesignResult {
  bool ok{false};
  std::string message{"not run"};
  std::vector<std::string> names;        // all family parameters
  std::vector<double> best_parameters;   // after budget projection
  VoltageProfile profile;                // ToProfile(best_parameters)
  Score best;
  Score baseline;                        // problem.scenario.voltage, unscaled
  Robustness robustness;
  long evaluations{0};                   // objective evaluations
  long simulations{0};                   // simulator runs (all stages)
  double wall_seconds{0.0};
  std::vector<HistoryEntry> history;
  std::vector<LocalRun> local_runs;
  int threads{1};

  std::string BriefReport() const;
};

// Scores one profile (no projection) with a fresh simulator.
Score ScoreProfile(const DesignProblem& problem, const VoltageProfile& v,
                   const SimulatorOptions& options);

// Runs the design. Invalid problems or options give ok == false and a
// message (never an exception).
DesignResult Optimize(const DesignProblem& problem, const SearchOptions& options);

}  // namespace stickslip::optimize

#endif  // STICKSLIP_OPTIMIZE_DESIGN_H_
