// The start search (stickslip/identify/start_search.h).
#include "start_scan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "multiple_shooting.h"
#include "shooting_problem.h"
#include "stickslip/format.h"

namespace stickslip::identify::internal {

namespace {

// Motion of the data against the simulation at z: counts over the
// experiments that fit their angle. False if a simulation failed.
struct Motion {
  long samples{0}, data_moving{0}, guess_moving{0}, differing{0};
};

bool CompareMotion(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                   const std::vector<double>& z, const FitOptions& options, Motion* m,
                   long* simulations) {
  for (size_t e = 0; e < data.size(); ++e) {
    const ExperimentData& x = data[e];
    if (!x.fit_channel[1]) continue;
    const StuckOptions stuck_options = StuckOptionsFor(x, options.shooting);
    const std::vector<char> stuck = StuckSamples(*x.trace, stuck_options);
    Scenario s = SlotScenario(x.scenario, static_cast<int>(e), slots, z.data());
    s.t_a = std::max(x.trace->t.back(), 1e-9);
    RecordOptions record = RecordOptions::None();
    record.sample_times = x.trace->t;
    ++*simulations;
    const SimulationResult r = Simulate(s, options.simulator, record);
    if (!r.ok || r.trajectory.size() != stuck.size()) return false;
    // The simulated angle through the same test as the data's (not its
    // mode): a slow slip that the data's noise hides counts as stuck in both.
    Trace simulated;
    simulated.t = x.trace->t;
    for (const Sample& q : r.trajectory) simulated.angle.push_back(q.alpha);
    const std::vector<char> sim_stuck = StuckSamples(simulated, stuck_options);
    for (size_t i = 0; i < stuck.size(); ++i) {
      const bool data_moves = !stuck[i];
      const bool sim_moves = !sim_stuck[i];
      ++m->samples;
      m->data_moving += data_moves;
      m->guess_moving += sim_moves;
      m->differing += data_moves != sim_moves;
    }
  }
  return true;
}

// Values of slot s to scan around the guess x (physical).
std::vector<double> ScanValues(const Slot& s, double x, const StartSearchOptions& o) {
  std::vector<double> v;
  const int n = o.scan_points;
  if (x > 0.0) {
    const double lo = std::max(x / o.scan_factor, s.lower > 0.0 ? s.lower : 0.0);
    const double hi = std::min(x * o.scan_factor, s.upper);
    if (!(lo > 0.0) || !(hi > lo)) return v;
    for (int i = 0; i < n; ++i) v.push_back(lo * std::pow(hi / lo, i / (n - 1.0)));
  } else if (std::isfinite(s.lower) && std::isfinite(s.upper)) {
    for (int i = 0; i < n; ++i) v.push_back(s.lower + (s.upper - s.lower) * i / (n - 1.0));
  }
  return v;
}

// The short-window cost at z (no continuity), or +inf if a run fails.
double Score(ShootingProblem* problem, const std::vector<double>& z) {
  std::vector<double> x(static_cast<size_t>(problem->num_coordinates()), 0.0);
  std::copy(z.begin(), z.end(), x.begin());
  std::string error;
  if (!problem->Evaluate(x.data(), false, &error)) return std::numeric_limits<double>::infinity();
  double ss = 0.0;
  for (const Window& w : problem->windows()) {
    for (int i = 0; i < w.data_rows; ++i) {
      const double r = problem->g()[static_cast<size_t>(w.block_offset + i)];
      ss += r * r;
    }
  }
  return 0.5 * ss;
}

std::string Percent(double f) { return FormatNumber(100.0 * f, 3) + "%"; }

// "name = value, ..." of the entries of v where v and `other` differ.
std::string Assignments(const std::vector<std::string>& names, const std::vector<double>& v,
                        const std::vector<double>& other) {
  std::string s;
  for (size_t k = 0; k < names.size(); ++k) {
    if (v[k] == other[k]) continue;
    s += (s.empty() ? "" : ", ") + names[k] + " = " + FormatNumber(v[k], 6);
  }
  return s;
}

// The first `seconds` of each experiment's trace (all of it if shorter).
std::vector<Trace> Prefixes(const std::vector<ExperimentData>& data, double seconds) {
  std::vector<Trace> out;
  for (const ExperimentData& x : data) {
    const Trace& t = *x.trace;
    const double end = t.t.front() + seconds;
    size_t n = static_cast<size_t>(std::upper_bound(t.t.begin(), t.t.end(), end) - t.t.begin());
    n = std::max<size_t>(n, std::min<size_t>(t.size(), 2));
    Trace p;
    p.t.assign(t.t.begin(), t.t.begin() + static_cast<long>(n));
    if (t.has_current()) p.current.assign(t.current.begin(), t.current.begin() + static_cast<long>(n));
    if (t.has_angle()) p.angle.assign(t.angle.begin(), t.angle.begin() + static_cast<long>(n));
    if (t.has_voltage()) p.voltage.assign(t.voltage.begin(), t.voltage.begin() + static_cast<long>(n));
    out.push_back(std::move(p));
  }
  return out;
}

// One pass over slot k: the values, each with the other coordinates at
// *best; keeps the lowest score.
void ScanCoordinate(ShootingProblem* problem, const Slot& s, size_t k,
                    const std::vector<double>& values, std::vector<double>* best,
                    double* best_score, StartSearchReport* report) {
  for (double v : values) {
    std::vector<double> z = *best;
    z[k] = s.ToInternal(v);
    if (!(z[k] >= s.z_lower && z[k] <= s.z_upper)) continue;
    ++report->candidates;
    const double score = Score(problem, z);
    if (score < *best_score) *best_score = score, *best = z;
  }
}

// The scan (the search was triggered): a coarse pass over each slot, then
// three refining passes over a bracket of one coarse step either side of
// the best (the short-window cost is steep: a 2% error in mu moves the
// stick exits by milliseconds, and the current by many noise sd there).
// Over the first kScanSeconds of each record. Updates *z0 and the report.
constexpr double kScanSeconds = 4.0;
constexpr int kRefinePasses = 3;
constexpr int kRefinePoints = 8;

void Scan(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
          const FitOptions& options, std::vector<double>* z0, StartSearchReport* report) {
  const std::vector<Trace> prefixes = Prefixes(data, kScanSeconds);
  std::vector<ExperimentData> short_data = data;
  for (size_t e = 0; e < data.size(); ++e) {
    short_data[e].trace = std::make_shared<const Trace>(prefixes[e]);
  }
  std::vector<std::vector<WindowPlan>> plans;
  std::string error;
  if (!PlanAllWindows(short_data, slots, *z0, options.start_search.window, options, &plans,
                      &error)) {
    report->reason += "; the scan could not start: " + error;
    return;
  }
  std::vector<std::array<double, 3>> scales;
  for (const ExperimentData& x : short_data) scales.push_back(StateScales(x));
  ShootingProblem problem(short_data, slots, plans, scales, options);
  std::vector<double> best = *z0;
  double best_score = Score(&problem, best);
  report->cost_at_guess = best_score;
  const StartSearchOptions& o = options.start_search;
  std::vector<double> ratio(slots.size(), 0.0);  // coarse step, log or linear
  for (size_t k = 0; k < slots.size(); ++k) {
    const std::vector<double> values = ScanValues(slots[k], slots[k].ToPhysical(best[k]), o);
    if (values.size() >= 2) ratio[k] = values[1] / values[0];
    ScanCoordinate(&problem, slots[k], k, values, &best, &best_score, report);
  }
  for (int pass = 0; pass < kRefinePasses; ++pass) {
    for (size_t k = 0; k < slots.size(); ++k) {
      const double x = slots[k].ToPhysical(best[k]);
      if (!(ratio[k] > 1.0) || !(x > 0.0)) continue;
      std::vector<double> values;
      for (int i = 0; i < kRefinePoints; ++i) {
        values.push_back(x / ratio[k] * std::pow(ratio[k] * ratio[k], i / (kRefinePoints - 1.0)));
      }
      ScanCoordinate(&problem, slots[k], k, values, &best, &best_score, report);
      ratio[k] = std::pow(ratio[k] * ratio[k], 1.0 / (kRefinePoints - 1.0));
    }
  }
  // The short-window pre-fit from the scan's best: the parameters and the
  // windows' states by Levenberg-Marquardt at continuity weight 1 (loose
  // tolerances), which brings the start within the basin of the fit's own
  // windows and its window length (the Lyapunov exponent at the start).
  std::vector<double> x(static_cast<size_t>(problem.num_coordinates()), 0.0);
  std::copy(best.begin(), best.end(), x.begin());
  FitProgress where;
  where.stage = -3;
  const ShootingSolve fit = SolveShooting(&problem, &x, 1.0, options, false, true, -1, where);
  report->prefit_iterations = fit.iterations;
  if (fit.ok) {
    std::copy(x.begin(), x.begin() + static_cast<long>(best.size()), best.begin());
    best_score = Score(&problem, best);
  }
  report->simulations += problem.simulations();
  report->cost_at_chosen = best_score;
  *z0 = best;
}

}  // namespace

void SearchStart(const std::vector<ExperimentData>& data, const std::vector<Slot>& slots,
                 const FitOptions& options, std::vector<double>* z0, StartSearchReport* report,
                 std::vector<std::string>* notes) {
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t k = 0; k < slots.size(); ++k) {
    report->names.push_back(slots[k].name);
    report->guess.push_back(slots[k].ToPhysical((*z0)[k]));
  }
  report->chosen = report->guess;
  const bool any_angle = std::any_of(data.begin(), data.end(),
                                     [](const ExperimentData& x) { return x.fit_channel[1]; });
  if (!any_angle) {
    report->reason = "not checked: no fitted angle channel";
    return;
  }
  Motion m;
  const bool ran = CompareMotion(data, slots, *z0, options, &m, &report->simulations);
  report->checked = true;
  const double n = static_cast<double>(std::max(m.samples, 1L));
  report->data_moving = m.data_moving / n;
  report->guess_moving = m.guess_moving / n;
  report->mismatch = m.differing / n;
  if (!ran) {
    report->triggered = true;
    report->reason = "the simulation at the initial guess failed";
  } else if (m.guess_moving == 0 && report->data_moving > 0.05) {
    report->triggered = true;
    report->reason = "at the initial guess the rig never moves (the data move " +
                     Percent(report->data_moving) + " of the time)";
  } else if (report->mismatch > options.start_search.mismatch) {
    report->triggered = true;
    report->reason = "at the initial guess the rig moves " + Percent(report->guess_moving) +
                     " of the time, the data " + Percent(report->data_moving) +
                     "; they disagree on " + Percent(report->mismatch) + " of the samples";
  } else {
    report->reason = "the initial guess moves like the data (they disagree on " +
                     Percent(report->mismatch) + " of the samples)";
  }
  const std::vector<double> guess = *z0;
  if (report->triggered) {
    Scan(data, slots, options, z0, report);
    for (size_t k = 0; k < slots.size(); ++k) report->chosen[k] = slots[k].ToPhysical((*z0)[k]);
  }
  if (report->triggered && !(report->cost_at_chosen < report->cost_at_guess)) {
    // Nothing better on the short windows (every candidate failed, or none
    // is lower): the guess stays, and there is nothing to note.
    report->reason += "; the scan of " + std::to_string(report->candidates) +
                      " candidates found no start with a lower short-window cost";
    *z0 = guess;
    report->chosen = report->guess;
  } else if (report->triggered) {
    notes->push_back("start search: " + report->reason + "; a scan of " +
                     std::to_string(report->candidates) + " candidates over " +
                     FormatNumber(options.start_search.window, 3) +
                     " s windows started from the data and a pre-fit on them (" +
                     std::to_string(report->prefit_iterations) + " iterations) chose " +
                     Assignments(report->names, report->chosen, report->guess) +
                     " instead of " +
                     Assignments(report->names, report->guess, report->chosen) +
                     " (short-window cost " +
                     FormatNumber(report->cost_at_chosen, 4) + " instead of " +
                     FormatNumber(report->cost_at_guess, 4) + ")");
  }
  report->wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace stickslip::identify::internal
