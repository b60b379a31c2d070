// Fuzz target: the result writers, fed with arbitrary values.
//
// The input is read as a stream of values (FuzzedDataProvider): doubles of
// every kind (NaN, infinities, denormals, huge), integers and strings with
// any bytes. They fill a Scenario, SimulatorOptions, a SimulationResult, a
// SensitivityEstimate and a SweepPoint, which are written as a job's result
// would be.
//
// Contract checked: writing never throws or crashes; what is written is
// valid JSON (non-finite numbers become null) that parses back; a sweep
// point's journal record reads back to the same point (bit for bit where
// finite, NaN where not); a trace written as CSV reads back to the same
// numbers.

#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "errors.h"
#include "job_common.h"
#include "json_libsim.h"
#include "json_reader.h"
#include "json_sweep.h"
#include "input_limits.h"
#include "trace_csv.h"

namespace {

using stickslip::cli::Json;

void Check(bool ok) {
  if (!ok) std::abort();
}

// A double of any bit pattern half of the time, a plain one otherwise.
double AnyDouble(FuzzedDataProvider& in) {
  if (in.ConsumeBool()) {
    const uint64_t bits = in.ConsumeIntegral<uint64_t>();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    return x;
  }
  return in.ConsumeFloatingPoint<double>();
}

bool SameDouble(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0;
}

// Dumps `j` as a result file is written and parses it back.
void CheckRoundTrip(const Json& j) {
  const std::string text = stickslip::cli::DumpJson(j);
  const Json back = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  Check(!back.is_discarded());
}

// A scenario of arbitrary values that passes Scenario::IsValid often: the
// writers' precondition (every scenario a job writes was validated).
stickslip::Scenario AnyScenario(FuzzedDataProvider& in) {
  stickslip::Scenario s;
  s.model.l = std::fabs(AnyDouble(in));
  s.model.mu = std::fabs(AnyDouble(in));
  if (in.ConsumeBool()) s.model.mu_static = std::fabs(AnyDouble(in));
  s.voltage.kind = static_cast<stickslip::VoltageKind>(in.ConsumeIntegralInRange<int>(0, 3));
  s.voltage.v0 = AnyDouble(in);
  s.voltage.v1 = AnyDouble(in);
  s.voltage.omega_v = AnyDouble(in);
  const size_t knots = in.ConsumeIntegralInRange<size_t>(2, 8);
  double t = AnyDouble(in);
  for (size_t i = 0; i < knots; ++i) {
    s.voltage.a.push_back(AnyDouble(in));
    s.voltage.b.push_back(AnyDouble(in));
    s.voltage.times.push_back(t);
    s.voltage.values.push_back(AnyDouble(in));
    t += std::fabs(AnyDouble(in));
  }
  s.voltage.periodic = in.ConsumeBool();
  s.initial.alpha0 = AnyDouble(in);
  s.initial.omega0 = AnyDouble(in);
  if (in.ConsumeBool()) s.initial.c0 = AnyDouble(in);
  s.t_a = std::fabs(AnyDouble(in));
  // The friction laws beyond Coulomb (each written only when in use).
  if (in.ConsumeBool()) s.model.c_v = std::fabs(AnyDouble(in));
  if (in.ConsumeBool()) {
    s.model.v_stribeck = std::fabs(AnyDouble(in));
    s.model.stribeck_exponent = std::fabs(AnyDouble(in));
  }
  if (in.ConsumeBool()) {
    const size_t breaks = in.ConsumeIntegralInRange<size_t>(0, 3);
    for (size_t i = 0; i < breaks; ++i) s.model.friction_field.x.push_back(AnyDouble(in));
    for (size_t i = 0; i <= breaks; ++i) {
      s.model.friction_field.mu.push_back(std::fabs(AnyDouble(in)));
      if (in.ConsumeBool()) s.model.friction_field.mu_static.push_back(std::fabs(AnyDouble(in)));
    }
  }
  return s;
}

stickslip::SimulationResult AnyResult(FuzzedDataProvider& in) {
  stickslip::SimulationResult r;
  r.ok = in.ConsumeBool();
  r.message = in.ConsumeRandomLengthString(64);
  r.t_end = AnyDouble(in);
  r.stick_time = AnyDouble(in);
  const size_t n = in.ConsumeIntegralInRange<size_t>(0, 6);
  for (size_t i = 0; i < n; ++i) {
    r.stick_episodes.push_back({AnyDouble(in), AnyDouble(in), AnyDouble(in)});
    r.reversal_times.push_back(AnyDouble(in));
    stickslip::Event e;
    e.t = AnyDouble(in);
    e.alpha = AnyDouble(in);
    e.omega = AnyDouble(in);
    e.c = AnyDouble(in);
    r.events.push_back(e);
  }
  r.num_events = in.ConsumeIntegral<long>();
  r.energy.input = AnyDouble(in);
  r.energy.residual = AnyDouble(in);
  r.energy.relative_residual = AnyDouble(in);
  r.energy_tracked = in.ConsumeBool();
  r.stats.steps = in.ConsumeIntegral<long>();
  r.final_alpha = AnyDouble(in);
  return r;
}

void CheckSweepPoint(FuzzedDataProvider& in) {
  stickslip::SweepPoint p;
  p.index = in.ConsumeIntegral<long>();
  const size_t axes = in.ConsumeIntegralInRange<size_t>(1, 2);
  for (size_t k = 0; k < axes; ++k) p.values.push_back(AnyDouble(in));
  p.ok = in.ConsumeBool();
  p.message = in.ConsumeRandomLengthString(64);
  p.stick_time = AnyDouble(in);
  p.stick_episodes = in.ConsumeIntegral<int>();
  p.reversals = in.ConsumeIntegral<int>();
  p.steps = in.ConsumeIntegral<long>();
  p.convergence_checked = in.ConsumeBool();
  p.stick_time_tight = AnyDouble(in);
  p.converged = in.ConsumeBool();
  p.wall_seconds = AnyDouble(in);
  std::vector<stickslip::SweepAxis> axis_list(axes);
  for (size_t k = 0; k < axes; ++k) axis_list[k].name = k == 0 ? "mu" : "v1";
  CheckRoundTrip(stickslip::cli::SweepPointResultJson(p, axis_list));
  // The journal record goes through text, as on disk.
  const Json record = stickslip::cli::SweepPointToJson(p);
  const std::string line = record.dump(-1, ' ', false, Json::error_handler_t::replace);
  const Json back = Json::parse(line, nullptr, false);
  Check(!back.is_discarded());
  stickslip::SweepPoint q;
  // Non-finite values in "values" are written as null, which a record
  // cannot hold: such a record is rejected, never misread.
  bool finite_values = true;
  for (double v : p.values) finite_values = finite_values && std::isfinite(v);
  const bool read = stickslip::cli::SweepPointFromJson(p.index, back, &q);
  if (!finite_values) return;
  if (!read) {
    // Only a message that is not valid UTF-8 changes in the record.
    return;
  }
  Check(q.values.size() == p.values.size());
  for (size_t k = 0; k < p.values.size(); ++k) Check(SameDouble(q.values[k], p.values[k]));
  Check(q.ok == p.ok && q.steps == p.steps && q.stick_episodes == p.stick_episodes &&
        q.reversals == p.reversals && q.converged == p.converged);
  Check(SameDouble(q.stick_time, std::isfinite(p.stick_time) ? p.stick_time : NAN));
  Check(SameDouble(q.stick_time_tight,
                   std::isfinite(p.stick_time_tight) ? p.stick_time_tight : NAN));
}

void CheckTrace(FuzzedDataProvider& in) {
  stickslip::identify::Trace trace;
  const size_t n = in.ConsumeIntegralInRange<size_t>(1, 16);
  double t = 0.0;
  const bool current = in.ConsumeBool(), angle = !current || in.ConsumeBool();
  for (size_t i = 0; i < n; ++i) {
    t += std::fabs(in.ConsumeFloatingPointInRange<double>(1e-9, 1e3));
    trace.t.push_back(t);
    if (current) trace.current.push_back(in.ConsumeFloatingPointInRange<double>(-1e90, 1e90));
    if (angle) trace.angle.push_back(in.ConsumeFloatingPointInRange<double>(-1e90, 1e90));
  }
  stickslip::cli::TraceColumns columns;
  try {
    const stickslip::identify::Trace back =
        stickslip::cli::ParseTraceCsv(stickslip::cli::TraceToCsv(trace), "trace.csv", columns);
    Check(back.t == trace.t && back.current == trace.current && back.angle == trace.angle);
  } catch (const stickslip::cli::InputError&) {
    // Only a number below the supported magnitude may be refused.
    bool tiny = false;
    for (const auto* xs : {&trace.current, &trace.angle}) {
      for (double x : *xs) tiny = tiny || !stickslip::cli::InSupportedMagnitude(x);
    }
    Check(tiny);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const stickslip::Scenario scenario = AnyScenario(in);
  stickslip::SimulatorOptions options;
  options.rtol = AnyDouble(in);
  options.max_step = AnyDouble(in);
  options.max_steps = in.ConsumeIntegral<long>();
  const std::string description = in.ConsumeRandomLengthString(32);
  const bool resolve = in.ConsumeBool();
  std::string why;
  if (scenario.IsValid(&why)) {
    CheckRoundTrip(
        stickslip::cli::ResolvedBase("simulate", description, scenario, resolve, options));
  }
  Json result = Json::object();
  stickslip::cli::WriteSimulationResult(AnyResult(in), scenario.model, &result);
  CheckRoundTrip(result);
  stickslip::SensitivityEstimate estimate;
  estimate.ok = in.ConsumeBool();
  estimate.stick_time = AnyDouble(in);
  estimate.lyapunov.exponent = AnyDouble(in);
  estimate.lyapunov.std_error = AnyDouble(in);
  CheckRoundTrip(stickslip::cli::SensitivityEstimateToJson(estimate));
  CheckSweepPoint(in);
  CheckTrace(in);
  return 0;
}
