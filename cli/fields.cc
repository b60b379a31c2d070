#include "fields.h"

#include "stickslip/format.h"

namespace stickslip::cli {

std::string Range::Text() const {
  std::string s;
  if (!std::isnan(lo)) s += (lo_open ? "> " : ">= ") + FormatNumber(lo);
  if (!std::isnan(hi)) s += (s.empty() ? "" : ", ") + std::string(hi_open ? "< " : "<= ") + FormatNumber(hi);
  return s;
}

void Range::AddTo(Json* schema) const {
  if (!std::isnan(lo)) (*schema)[lo_open ? "exclusiveMinimum" : "minimum"] = lo;
  if (!std::isnan(hi)) (*schema)[hi_open ? "exclusiveMaximum" : "maximum"] = hi;
}

std::string Describe(const std::string& doc, const std::string& unit) {
  return unit.empty() ? doc : doc + " [" + unit + "]";
}

}  // namespace stickslip::cli
