#include "start_design.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace stickslip::identify::internal {

namespace {

int NthPrime(int k) {
  int count = 0;
  for (int p = 2;; ++p) {
    bool prime = true;
    for (int q = 2; q * q <= p; ++q) {
      if (p % q == 0) {
        prime = false;
        break;
      }
    }
    if (prime && count++ == k) return p;
  }
}

double RadicalInverse(long index, int base) {
  double result = 0.0, f = 1.0 / base;
  while (index > 0) {
    result += f * static_cast<double>(index % base);
    index /= base;
    f /= base;
  }
  return result;
}

// Uniform in [0, 1) from the top 53 bits.
double Uniform01(std::mt19937_64& engine) {
  return static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

}  // namespace

std::vector<std::vector<double>> StartDesignPoints(StartDesign design, int n, int d,
                                                   std::uint64_t seed) {
  std::vector<std::vector<double>> points(static_cast<size_t>(std::max(n, 0)),
                                          std::vector<double>(static_cast<size_t>(d)));
  std::mt19937_64 engine(seed);
  if (design == StartDesign::kHalton) {
    std::vector<double> shift(static_cast<size_t>(d));
    for (double& s : shift) s = Uniform01(engine);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < d; ++k) {
        double u = RadicalInverse(i + 1, NthPrime(k)) + shift[static_cast<size_t>(k)];
        points[static_cast<size_t>(i)][static_cast<size_t>(k)] = u - std::floor(u);
      }
    }
  } else {
    for (int k = 0; k < d; ++k) {
      std::vector<int> strata(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) strata[static_cast<size_t>(i)] = i;
      // Fisher–Yates with our own uniform draws (std::shuffle's use of the
      // engine is implementation-defined).
      for (int i = n - 1; i > 0; --i) {
        const int j = static_cast<int>(engine() % static_cast<std::uint64_t>(i + 1));
        std::swap(strata[static_cast<size_t>(i)], strata[static_cast<size_t>(j)]);
      }
      for (int i = 0; i < n; ++i) {
        points[static_cast<size_t>(i)][static_cast<size_t>(k)] =
            (strata[static_cast<size_t>(i)] + Uniform01(engine)) / n;
      }
    }
  }
  return points;
}

}  // namespace stickslip::identify::internal
