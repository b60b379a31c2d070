// Scenario (stickslip/scenario.h): validation, named scalar access, the
// initial current.
#include "stickslip/scenario.h"

#include <cmath>

#include "stickslip/format.h"

namespace stickslip {

bool Scenario::IsValid(std::string* error) const {
  if (!model.IsValid(error)) return false;
  std::string verr;
  if (!voltage.IsValid(&verr)) {
    if (error) *error = "voltage." + verr;
    return false;
  }
  std::string e;
  if (!(t_a > 0.0) || !std::isfinite(t_a))
    e = "t_a = " + FormatNumber(t_a) + ": must be > 0 [s]";
  else if (!std::isfinite(initial.alpha0))
    e = "alpha0 = " + FormatNumber(initial.alpha0) + ": must be finite [rad]";
  else if (!std::isfinite(initial.omega0))
    e = "omega0 = " + FormatNumber(initial.omega0) + ": must be finite [rad/s]";
  else if (initial.c0 && !std::isfinite(*initial.c0))
    e = "c0 = " + FormatNumber(*initial.c0) + ": must be finite [A]";
  else
    return true;
  if (error) *error = e;
  return false;
}

bool Scenario::Get(const std::string& name, double* value) const {
  if (GetModelParameter(model, name, value)) return true;
  if (voltage.Get(name, value)) return true;
  if (name == "alpha0") { *value = initial.alpha0; return true; }
  if (name == "omega0") { *value = initial.omega0; return true; }
  if (name == "c0") {
    *value = InitialCurrent(*this);
    return true;
  }
  if (name == "t_a") { *value = t_a; return true; }
  return false;
}

bool Scenario::Set(const std::string& name, double value) {
  if (SetModelParameter(&model, name, value)) return true;
  if (voltage.Set(name, value)) return true;
  if (name == "alpha0") { initial.alpha0 = value; return true; }
  if (name == "omega0") { initial.omega0 = value; return true; }
  if (name == "c0") { initial.c0 = value; return true; }
  if (name == "t_a") { t_a = value; return true; }
  return false;
}

double InitialCurrent(const Scenario& s) {
  return s.initial.c0 ? *s.initial.c0 : s.voltage(0.0) / s.model.r;
}

std::vector<std::string> Scenario::ScalarNames() const {
  std::vector<std::string> names = ModelParameterNames(model);
  double dummy = 0.0;
  for (const char* n : {"v0", "v1", "omega_v"})
    if (voltage.Get(n, &dummy)) names.push_back(n);
  for (size_t k = 1; k <= voltage.a.size(); ++k)
    if (voltage.Get("a" + std::to_string(k), &dummy)) names.push_back("a" + std::to_string(k));
  for (size_t k = 1; k <= voltage.b.size(); ++k)
    if (voltage.Get("b" + std::to_string(k), &dummy)) names.push_back("b" + std::to_string(k));
  for (const char* n : {"alpha0", "omega0", "c0", "t_a"}) names.push_back(n);
  return names;
}

}  // namespace stickslip
