#include "stickslip/identify/random.h"

#include <cmath>

namespace stickslip::identify {

double NormalGenerator::Uniform() {
  const std::uint64_t k = engine_() >> 11;  // top 53 bits
  return (static_cast<double>(k) + 1.0) * 0x1.0p-53;
}

double NormalGenerator::Normal() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  const double u1 = Uniform();
  const double u2 = Uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 6.283185307179586 * u2;
  spare_ = radius * std::sin(angle);
  have_spare_ = true;
  return radius * std::cos(angle);
}

}  // namespace stickslip::identify
