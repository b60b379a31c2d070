// stickslip/identify/random.h — Gaussian numbers that are identical on every
// platform and thread count.
//
// std::normal_distribution is implementation-defined (libstdc++ and libc++
// give different numbers from the same engine), so recorded data made with it
// could not be reproduced elsewhere. NormalGenerator uses only
// std::mt19937_64, whose output sequence the standard fixes, and the
// Box–Muller transform written out here:
//   u1, u2 uniform in (0, 1] from the top 53 bits of one engine draw each,
//   z1 = sqrt(-2 ln u1) cos(2 pi u2),  z2 = sqrt(-2 ln u1) sin(2 pi u2),
// returned in the order z1, z2, z1', z2', ...
#ifndef STICKSLIP_IDENTIFY_RANDOM_H_
#define STICKSLIP_IDENTIFY_RANDOM_H_

#include <cstdint>
#include <random>

namespace stickslip::identify {

class NormalGenerator {
 public:
  explicit NormalGenerator(std::uint64_t seed) : engine_(seed) {}
  // Uniform in (0, 1]: (k + 1) / 2^53 for the top 53 bits k of a draw.
  double Uniform();
  // Standard normal N(0, 1).
  double Normal();

 private:
  std::mt19937_64 engine_;
  bool have_spare_{false};
  double spare_{0.0};
};

}  // namespace stickslip::identify

#endif  // STICKSLIP_IDENTIFY_RANDOM_H_
