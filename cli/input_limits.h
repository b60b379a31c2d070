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
