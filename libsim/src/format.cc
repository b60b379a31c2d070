#include "stickslip/format.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace stickslip {

namespace {
const char* NonFinite(double x) {
  if (std::isnan(x)) return "nan";
  return x > 0 ? "inf" : "-inf";
}
}  // namespace

std::string FormatNumber(double x) {
  if (!std::isfinite(x)) return NonFinite(x);
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, ec == std::errc() ? ptr : buffer);
}

std::string FormatNumber(double x, int digits) {
  if (!std::isfinite(x)) return NonFinite(x);
  if (digits < 1) digits = 1;
  if (digits > 17) digits = 17;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
  return buffer;
}

}  // namespace stickslip
