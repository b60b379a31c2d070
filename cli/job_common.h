// cli/job_common.h — small pieces shared by the job kinds.
#ifndef STICKSLIP_CLI_JOB_COMMON_H_
#define STICKSLIP_CLI_JOB_COMMON_H_

#include <chrono>
#include <string>

#include "json_reader.h"
#include "stickslip/hybrid_simulator.h"

namespace stickslip::cli {

// Unit of a scalar name Scenario::Get accepts ("H" for l, "V" for v0, ...).
std::string UnitOf(const std::string& name);
// "v = 4 + 4 sin(30 t) V" and the like, for plot titles and summaries.
std::string DescribeVoltage(const VoltageProfile& v);
// "mu = 1" for the paper's friction; with a friction field, Stribeck or
// viscous cart friction "friction field of 3 segments, Stribeck v_s = 0.01
// m/s, c_v = 20 N s/m" and the like: for plot titles and summaries.
std::string DescribeFriction(const ModelParameters& m);
// "name [unit]" for an axis label.
std::string AxisLabel(const std::string& name);

// The start of every resolved job: "job", "description" (if any), the
// scenario keys and "solver".
Json ResolvedBase(const std::string& kind, const std::string& description,
                  const Scenario& scenario, bool resolve_defaults,
                  const SimulatorOptions& options);

// Pretty JSON text for result files (invalid UTF-8 replaced, never thrown).
std::string DumpJson(const Json& j);

inline double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_JOB_COMMON_H_
