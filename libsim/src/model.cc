#include "stickslip/model.h"

#include <cmath>
#include <sstream>

#include "stickslip/format.h"

namespace stickslip {

const std::vector<ParameterInfo>& ModelParameterTable() {
  static const std::vector<ParameterInfo> table = {
      {"l", "H", "armature inductance", 0.0, true},
      {"r", "Ohm", "armature resistance", 0.0, true},
      {"k_e", "V/(rad/s)", "EMF / torque constant (= N m/A)", 0.0, true},
      {"j_m", "kg m^2", "motor + disk inertia", 0.0, true},
      {"b_m", "N m/(rad/s)", "viscous damping of the transmission", 0.0, false},
      {"m", "kg", "cart mass", 0.0, false},
      {"d", "m", "pin eccentricity", 0.0, false},
      {"g", "m/s^2", "gravitational acceleration", 0.0, false},
      {"mu", "", "kinetic friction coefficient (acts in slip)", 0.0, false},
      {"mu_static", "",
       "static friction coefficient (holds stick; default = mu)", 0.0, false},
  };
  return table;
}

namespace {
double* Field(ModelParameters* p, const std::string& name) {
  if (name == "l") return &p->l;
  if (name == "r") return &p->r;
  if (name == "k_e") return &p->k_e;
  if (name == "j_m") return &p->j_m;
  if (name == "b_m") return &p->b_m;
  if (name == "m") return &p->m;
  if (name == "d") return &p->d;
  if (name == "g") return &p->g;
  if (name == "mu") return &p->mu;
  return nullptr;
}
}  // namespace

bool GetModelParameter(const ModelParameters& p, const std::string& name,
                       double* value) {
  if (name == "mu_static") {
    *value = p.EffectiveMuStatic();
    return true;
  }
  double* f = Field(const_cast<ModelParameters*>(&p), name);
  if (f == nullptr) return false;
  *value = *f;
  return true;
}

bool SetModelParameter(ModelParameters* p, const std::string& name,
                       double value) {
  if (name == "mu_static") {
    p->mu_static = value;
    return true;
  }
  double* f = Field(p, name);
  if (f == nullptr) return false;
  *f = value;
  return true;
}

namespace {
std::string Unit(const ParameterInfo& info) {
  return info.unit[0] == '\0' ? std::string() : std::string(" [") + info.unit + "]";
}
}  // namespace

bool ModelParameters::IsValid(std::string* error) const {
  for (const ParameterInfo& info : ModelParameterTable()) {
    double v = 0.0;
    GetModelParameter(*this, info.name, &v);
    std::ostringstream os;
    if (!std::isfinite(v)) {
      os << info.name << " = " << FormatNumber(v) << ": must be a finite number";
    } else if (info.strictly_positive && !(v > info.lower)) {
      os << info.name << " = " << FormatNumber(v) << ": must be > 0" << Unit(info);
    } else if (!info.strictly_positive && v < info.lower) {
      os << info.name << " = " << FormatNumber(v) << ": must be >= 0" << Unit(info);
    } else {
      continue;
    }
    if (error) *error = os.str();
    return false;
  }
  return true;
}

}  // namespace stickslip
