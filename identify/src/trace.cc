#include "stickslip/identify/trace.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "stickslip/format.h"

namespace stickslip::identify {

const char* ChannelName(Channel c) {
  return c == Channel::kCurrent ? "current" : c == Channel::kAngle ? "angle" : "voltage";
}

bool Trace::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (t.empty()) return fail("trace has no samples");
  if (!has_current() && !has_angle()) {
    return fail("trace has neither a current nor an angle channel");
  }
  const struct {
    const char* name;
    const std::vector<double>* v;
  } channels[] = {{"current", &current}, {"angle", &angle}, {"voltage", &voltage}};
  for (const auto& ch : channels) {
    if (!ch.v->empty() && ch.v->size() != t.size()) {
      return fail(std::string(ch.name) + " has " + std::to_string(ch.v->size()) +
                  " samples but t has " + std::to_string(t.size()));
    }
  }
  auto at = [](const char* name, size_t i, double v) {
    return std::string(name) + "[" + std::to_string(i) + "] = " + FormatNumber(v);
  };
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) return fail(at("t", i, t[i]) + ": must be finite");
    if (i > 0 && !(t[i] > t[i - 1])) {
      return fail(at("t", i, t[i]) + ": not greater than " + at("t", i - 1, t[i - 1]) +
                  " (times must be strictly increasing)");
    }
    for (const auto& ch : channels) {
      if (!ch.v->empty() && !std::isfinite((*ch.v)[i])) {
        return fail(at(ch.name, i, (*ch.v)[i]) + ": must be finite");
      }
    }
  }
  return true;
}

double EstimateNoiseSigma(const std::vector<double>& y) {
  if (y.size() < 3) return 0.0;
  std::vector<double> d2;
  d2.reserve(y.size() - 2);
  for (size_t i = 1; i + 1 < y.size(); ++i) {
    d2.push_back(std::fabs(y[i + 1] - 2.0 * y[i] + y[i - 1]));
  }
  const size_t mid = d2.size() / 2;
  std::nth_element(d2.begin(), d2.begin() + static_cast<long>(mid), d2.end());
  // median |N(0, 6 s^2)| = 0.67449 sqrt(6) s
  return d2[mid] / (0.6744897501960817 * std::sqrt(6.0));
}

}  // namespace stickslip::identify
