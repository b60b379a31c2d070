// stickslip/sweep.h — parameter sweeps over a scenario, in parallel threads.
//
// A sweep evaluates the stick time (and, optionally, its tolerance
// sensitivity, stroboscopic samples and largest Lyapunov exponent) at every
// point of a 1-D list or a 2-D grid of two named scalar
// parameters (any name Scenario::Set accepts). Points are independent, so a
// parallel run gives bit-identical numbers to a serial one; each worker thread
// owns one HybridSimulator (integrator memory reused across its points).
// Memory is flat in the number of points: results are handed to a callback as
// they finish and not kept here.
#ifndef STICKSLIP_SWEEP_H_
#define STICKSLIP_SWEEP_H_

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "stickslip/hybrid_simulator.h"
#include "stickslip/sensitivity.h"

namespace stickslip {

struct SweepAxis {
  std::string name;            // scalar parameter name, e.g. "mu"
  std::vector<double> values;  // values taken, in order
};

// values = start, start + step, ..., up to stop (inclusive within 1e-9 step).
std::vector<double> RangeValues(double start, double stop, double step);

// Stroboscopic samples of every point: the state at t = t_skip + k T,
// k = 0, 1, ... while t <= t_a, with T the period of the forcing. For a
// periodic forcing these are the iterates of the Poincare map of the flow;
// over a sweep they draw the bifurcation diagram (one period-n orbit gives n
// distinct values per point, a chaotic one a cloud).
struct PoincareOptions {
  bool enabled{false};
  double t_skip{10.0};  // transient left out [s], >= 0 (a point with t_skip > t_a has no samples)
  // Strobe period T [s], > 0; 0 = the voltage's own period (StrobePeriod).
  double period{0.0};
  bool IsValid(std::string* error) const;
};

// The strobe period of `scenario`: `poincare.period` if > 0, else 2 pi /
// omega_v for a sine or Fourier voltage and times.back() - times.front()
// for a periodic piecewise-linear one; 0 when there is none (a constant or
// non-periodic voltage).
double StrobePeriod(const Scenario& scenario, const PoincareOptions& poincare);

struct StrobeSample {
  double t{0.0};          // [s]
  double omega{0.0};      // [rad/s]
  double alpha_mod{0.0};  // alpha mod 2 pi, in [0, 2 pi) [rad]
  double c{0.0};          // [A]
};

struct SweepOptions {
  int threads{0};                 // 0 = all hardware threads
  bool check_convergence{false};  // also run at rtol / tight_factor per point
  // Sensitivity settings: tight_factor and converged_threshold for the
  // convergence check; `lyapunov` for the Lyapunov estimate
  // (estimate_lyapunov is ignored: see `lyapunov` below).
  SensitivityOptions sensitivity;
  PoincareOptions poincare;       // stroboscopic samples per point
  // Also estimate the largest Lyapunov exponent of every point
  // (EstimateLyapunov over [transient, t_a], sensitivity.lyapunov's settings).
  bool lyapunov{false};
  // If set, checked before each point: once true, no further point starts
  // (points already running finish and are reported) and RunSweep returns
  // false with "cancelled". For Ctrl-C handlers and failed writes.
  const std::atomic<bool>* cancel{nullptr};
  bool IsValid(std::string* error) const;
};

struct SweepPoint {
  long index{0};                  // row-major index into the grid
  std::vector<double> values;     // one per axis
  bool ok{false};
  std::string message;
  double stick_time{0.0};
  int stick_episodes{0};
  int reversals{0};
  long steps{0};                  // integrator steps of the run at the given tolerance
  bool convergence_checked{false};
  double stick_time_tight{0.0};
  bool converged{true};
  std::vector<StrobeSample> strobe;  // when poincare.enabled
  bool lyapunov_estimated{false};    // when lyapunov and the estimate succeeded
  double lyapunov_exponent{0.0};     // [1/s]
  double lyapunov_std_error{0.0};    // [1/s], its batch-means standard error
  double wall_seconds{0.0};
};

// Number of grid points of these axes.
long SweepSize(const std::vector<SweepAxis>& axes);
// The parameter values at a row-major grid index.
std::vector<double> SweepValues(const std::vector<SweepAxis>& axes, long index);

// True if RunSweep would accept these axes and options (one or two axes,
// each a parameter of `base` with a non-empty list of finite values; valid
// sweep and solver options); else false with *error (the message RunSweep
// returns).
bool CheckSweep(const Scenario& base, const SimulatorOptions& options,
                const std::vector<SweepAxis>& axes, const SweepOptions& sweep,
                std::string* error);

// Runs the point at row-major grid index `index` (0 <= index <
// SweepSize(axes)) on `simulator`: exactly the SweepPoint RunSweep reports
// for it, whichever simulator, thread or process computes it. For runners
// that hand out points themselves (the processes of a distributed run).
// Requires CheckSweep to hold; sweep.threads and sweep.cancel are not used.
SweepPoint RunSweepPoint(const Scenario& base, const SimulatorOptions& options,
                         const std::vector<SweepAxis>& axes, const SweepOptions& sweep,
                         long index, HybridSimulator& simulator);

// Runs the points whose index is not in `skip` (sorted). `on_point` is called
// once per finished point, serialised (never concurrently), in completion
// order. Returns false with *error if the axes or options are invalid, or
// if the sweep was cancelled.
bool RunSweep(const Scenario& base, const SimulatorOptions& options,
              const std::vector<SweepAxis>& axes, const SweepOptions& sweep,
              const std::vector<long>& skip,
              const std::function<void(const SweepPoint&)>& on_point,
              std::string* error);

}  // namespace stickslip

#endif  // STICKSLIP_SWEEP_H_
