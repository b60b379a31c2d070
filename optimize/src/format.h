// Internal helpers shared by the optimize sources.
#ifndef STICKSLIP_OPTIMIZE_SRC_FORMAT_H_
#define STICKSLIP_OPTIMIZE_SRC_FORMAT_H_

#include <sstream>
#include <string>

namespace stickslip::optimize::internal {

constexpr double kTwoPi = 6.283185307179586;

// A number for a message: 15 significant digits, no trailing zeros.
inline std::string Shortest(double x) {
  std::ostringstream os;
  os.precision(15);
  os << x;
  return os.str();
}

}  // namespace stickslip::optimize::internal

#endif  // STICKSLIP_OPTIMIZE_SRC_FORMAT_H_
