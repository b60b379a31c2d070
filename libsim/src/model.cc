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
      {"c_v", "N s/m", "viscous cart friction: force -c_v xdot on the cart", 0.0, false},
      {"v_stribeck", "m/s",
       "Stribeck velocity: mu_k = mu + (mu_s - mu) exp(-(|xdot|/v_stribeck)^delta); 0 = off",
       0.0, false},
      {"stribeck_exponent", "", "Stribeck exponent delta", 0.0, true},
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
  if (name == "c_v") return &p->c_v;
  if (name == "v_stribeck") return &p->v_stribeck;
  if (name == "stribeck_exponent") return &p->stribeck_exponent;
  return nullptr;
}

// The segment number K of a field scalar named prefix + "K" (K >= 1, no
// leading zero), or 0 if `name` is not of that form.
size_t SegmentNumber(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0) return 0;
  const std::string digits = name.substr(prefix.size());
  if (digits.empty() || digits.size() > 6 || digits[0] == '0' ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return 0;
  return std::stoul(digits);
}

// A friction field's scalar: "mu_K" or "mu_static_K", K = 1..segments.
struct FieldScalar {
  bool is_static{false};
  size_t segment{0};  // 0-based
};
bool ParseFieldScalar(const ModelParameters& p, const std::string& name, FieldScalar* out) {
  if (!p.friction_field.active()) return false;
  const size_t k_static = SegmentNumber(name, "mu_static_");
  const size_t k = k_static > 0 ? k_static : SegmentNumber(name, "mu_");
  if (k == 0 || k > p.friction_field.mu.size()) return false;
  out->is_static = k_static > 0;
  out->segment = k - 1;
  return true;
}
}  // namespace

const ParameterInfo* FindParameterInfo(const std::string& name) {
  const std::string row = SegmentNumber(name, "mu_static_") > 0 ? "mu_static"
                          : SegmentNumber(name, "mu_") > 0      ? "mu"
                                                                : name;
  for (const ParameterInfo& info : ModelParameterTable()) {
    if (row == info.name) return &info;
  }
  return nullptr;
}

bool GetModelParameter(const ModelParameters& p, const std::string& name,
                       double* value) {
  FieldScalar fs;
  if (ParseFieldScalar(p, name, &fs)) {
    const int k = static_cast<int>(fs.segment);
    *value = fs.is_static ? p.friction_field.Static(k) : p.friction_field.Kinetic(k);
    return true;
  }
  if (p.friction_field.active() && (name == "mu" || name == "mu_static")) return false;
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
  FieldScalar fs;
  if (ParseFieldScalar(*p, name, &fs)) {
    FrictionField& field = p->friction_field;
    if (fs.is_static && field.mu_static.empty()) field.mu_static = field.mu;
    (fs.is_static ? field.mu_static : field.mu)[fs.segment] = value;
    return true;
  }
  if (p->friction_field.active() && (name == "mu" || name == "mu_static")) return false;
  if (name == "mu_static") {
    p->mu_static = value;
    return true;
  }
  double* f = Field(p, name);
  if (f == nullptr) return false;
  *f = value;
  return true;
}

std::vector<std::string> ModelParameterNames(const ModelParameters& p) {
  std::vector<std::string> names;
  const bool field = p.friction_field.active();
  for (const ParameterInfo& info : ModelParameterTable()) {
    const std::string name = info.name;
    if (field && (name == "mu" || name == "mu_static")) {
      for (int k = 1; k <= p.friction_field.segments(); ++k)
        names.push_back(name + "_" + std::to_string(k));
    } else {
      names.push_back(name);
    }
  }
  return names;
}

double FieldHoldingCapacity(const ModelParameters& p, double alpha) {
  const FrictionField& f = p.friction_field;
  const double x = p.d * std::cos(alpha);
  // Off a breakpoint both lookups give the same segment.
  const int below = f.Segment(x, -1.0), above = f.Segment(x, 1.0);
  const double mu_hold = std::fmax(HoldingCoefficient(p, f.Static(below), f.Kinetic(below)),
                                   HoldingCoefficient(p, f.Static(above), f.Kinetic(above)));
  return FrictionCapacity(p, mu_hold, alpha);
}

namespace {
std::string Unit(const ParameterInfo& info) {
  return info.unit[0] == '\0' ? std::string() : std::string(" [") + info.unit + "]";
}
}  // namespace

bool ModelParameters::IsValid(std::string* error) const {
  for (const ParameterInfo& info : ModelParameterTable()) {
    double v = 0.0;
    // mu and mu_static are not parameters while a field replaces them.
    if (!GetModelParameter(*this, info.name, &v)) continue;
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
  return friction_field.IsValid(d, error);
}

}  // namespace stickslip
