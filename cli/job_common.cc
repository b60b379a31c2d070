#include "job_common.h"

#include <sstream>

#include "csv.h"
#include "json_libsim.h"

namespace stickslip::cli {

std::string UnitOf(const std::string& name) {
  if (const ParameterInfo* info = FindParameterInfo(name)) return info->unit;
  if (name == "v0" || name == "v1") return "V";
  if (name == "omega_v" || name == "omega0") return "rad/s";
  if (name == "alpha0") return "rad";
  if (name == "c0") return "A";
  if (name == "t_a") return "s";
  if (!name.empty() && (name[0] == 'a' || name[0] == 'b')) return "V";  // a1, b2
  return "";
}

std::string AxisLabel(const std::string& name) {
  const std::string unit = UnitOf(name);
  return unit.empty() || unit == "1" ? name : name + " [" + unit + "]";
}

std::string DescribeFriction(const ModelParameters& m) {
  std::ostringstream os;
  if (m.friction_field.active()) {
    os << "friction field of " << m.friction_field.segments() << " segments";
  } else {
    os << "mu = " << FormatNumber(m.mu);
  }
  if (m.stribeck()) os << ", Stribeck v_s = " << FormatNumber(m.v_stribeck) << " m/s";
  if (m.c_v > 0.0) os << ", c_v = " << FormatNumber(m.c_v) << " N s/m";
  return os.str();
}

std::string DescribeVoltage(const VoltageProfile& v) {
  std::ostringstream os;
  switch (v.kind) {
    case VoltageKind::kConstant:
      os << "v = " << FormatNumber(v.v0) << " V";
      break;
    case VoltageKind::kSine:
      os << "v = " << FormatNumber(v.v0) << " + " << FormatNumber(v.v1) << " sin("
         << FormatNumber(v.omega_v) << " t) V";
      break;
    case VoltageKind::kFourier:
      os << "v = Fourier series, " << std::max(v.a.size(), v.b.size())
         << " harmonics of " << FormatNumber(v.omega_v) << " rad/s";
      break;
    case VoltageKind::kPiecewiseLinear:
      os << "v = piecewise linear, " << v.times.size() << " knots"
         << (v.periodic ? ", periodic" : "");
      break;
  }
  return os.str();
}

Json ResolvedBase(const std::string& kind, const std::string& description,
                  const Scenario& scenario, bool resolve_defaults,
                  const SimulatorOptions& options) {
  Json j = Json::object();
  j["job"] = kind;
  if (!description.empty()) j["description"] = description;
  WriteScenario(scenario, resolve_defaults, &j);
  j["solver"] = SolverOptionsToJson(options);
  return j;
}

std::string DumpJson(const Json& j) {
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace stickslip::cli
