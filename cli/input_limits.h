// cli/input_limits.h — the bounds on what a job may ask for, in one place.
//
// A job file is untrusted input: each bound below turns a request that would
// exhaust memory, time or the stack into an input error (exit code 2) before
// anything runs. cli/SCHEMA.md ("Limits") states them for users; a change
// here is a change of the schema.
#ifndef STICKSLIP_CLI_INPUT_LIMITS_H_
#define STICKSLIP_CLI_INPUT_LIMITS_H_

#include <cmath>
#include <cstddef>

namespace stickslip::cli {

// A job file is read whole; a longer one (or an endless one, /dev/zero) is
// an error after this many bytes. 16 MiB holds a piecewise-linear table of
// about 10^6 knots inline.
inline constexpr size_t kMaxJobFileBytes = 16u << 20;
// A job file that is a pipe or a device must deliver its next bytes within
// this time [ms] (a named pipe with no writer would otherwise block for ever).
inline constexpr int kMaxInputWaitMs = 5000;
// Data files (voltage tables, traces) are read whole, up to this many bytes.
inline constexpr size_t kMaxDataFileBytes = 128u << 20;
// Nesting of arrays and objects in a job file. The schema needs 5 levels
// (sweep.grid[1].values[0]); the bound keeps every recursive walk of the
// parsed document (copy, print, destroy) far from the stack's end.
inline constexpr int kMaxJsonDepth = 32;
// Keys in one object of a job file. The schema's largest object has about
// 40; the bound keeps the insertion-ordered map's lookups (linear) cheap.
inline constexpr size_t kMaxObjectKeys = 1000;
// Data rows of one CSV file (2e6 rows is 33 minutes of a 1 kHz trace).
inline constexpr long kMaxCsvRows = 2000000;
// Rows of one output table (a trajectory, a trace, a history): bounds the
// memory of a result (2e6 trajectory rows are about 200 MB of CSV text).
inline constexpr double kMaxOutputRows = 2e6;
// Points of a sweep (the product of its axes' lengths). 10^6 points of the
// paper's 30 s runs take about a day on two cores; a result.json of 10^6
// points is about 300 MB.
inline constexpr double kMaxSweepPoints = 1e6;
// Samples of an ensemble. The run holds 9 bytes per sample (the journal's
// index and the done flags: 90 MB here); 10^7 samples of the paper's 30 s
// run take about 44 hours on two cores.
inline constexpr long kMaxEnsembleSamples = 10000000;

// Harmonics of a Fourier voltage (each costs a sine and a cosine per
// evaluation of v(t), at every integrator stage).
inline constexpr size_t kMaxFourierHarmonics = 1000;
// Kinks of a periodic piecewise-linear voltage over a run's horizon (each is
// a stop time of the integrator: a 1 ns period over 1 s would be 10^9).
inline constexpr double kMaxVoltageKinks = 1e7;
// Columns of a CSV file's header (a trace has at most 4 that are read).
inline constexpr size_t kMaxCsvColumns = 1000;
// Experiments of one identify job (each adds its own sensor and start
// parameters and a simulation per residual evaluation).
inline constexpr size_t kMaxExperiments = 100;
// Stages of an identify job's growing horizon (horizon_start, horizon_growth).
inline constexpr int kMaxHorizonStages = 60;

// Numbers read from a job or a data file must be 0 or of magnitude in
// [kMinMagnitude, kMaxMagnitude]: products and quotients of a few such
// numbers stay finite and normal, so no model equation overflows (l = 1e308
// would make the magnetic energy and 1/l meaningless).
inline constexpr double kMinMagnitude = 1e-100;
inline constexpr double kMaxMagnitude = 1e100;
inline constexpr const char* kMagnitudeRule = "0 or 1e-100 <= |x| <= 1e100";
inline bool InSupportedMagnitude(double x) {
  const double a = std::fabs(x);
  return a == 0.0 || (a >= kMinMagnitude && a <= kMaxMagnitude);
}

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_INPUT_LIMITS_H_
