// Gaussian noise for the statistical tests of the fits, the same on every standard library.
#pragma once

#include <cmath>
#include <numbers>
#include <random>

namespace test_noise {

// Box-Muller from the raw 64-bit engine output, so the noise is the same on every standard
// library (std::normal_distribution is not specified bit-for-bit).
inline double standard_normal(std::mt19937_64& engine) {
  const auto open_unit = [&engine] {
    return (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;  // in (0, 1)
  };
  const double radius = std::sqrt(-2.0 * std::log(open_unit()));
  return radius * std::cos(2.0 * std::numbers::pi * open_unit());
}

}  // namespace test_noise
