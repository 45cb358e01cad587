// The wet pair kernel's block exponential (dem/src/block_exp.hpp): as accurate as SLEEF promises
// (1.0 ulp), and the same bits on the baseline and the AVX2 path, which workers on different
// processors rely on to share results.
#include "block_exp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace dem {
namespace {

// Distance in units in the last place between two finite doubles of one sign.
std::int64_t ulps_apart(double a, double b) {
  std::int64_t ia = 0, ib = 0;
  static_assert(sizeof(double) == sizeof(std::int64_t));
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  return ia > ib ? ia - ib : ib - ia;
}

// Exponents as the bridges see them (A h/R lies in about [-10, 0]) and well beyond, with the ends
// where exp is exact (0) or leaves the normal range.
std::vector<double> exponents() {
  std::vector<double> x = {0.0, -0.0, 1.0, -1.0, -1e-300, 1e-300, 700.0, -700.0};
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> bridge_range(-10.0, 0.0), wide_range(-700.0, 700.0);
  for (int k = 0; k < 20000; ++k) x.push_back(bridge_range(random));
  for (int k = 0; k < 5000; ++k) x.push_back(wide_range(random));
  while (x.size() % 4 != 0) x.push_back(0.5);
  return x;
}

TEST(BlockExp, WithinOneUlpOfTheCorrectlyRoundedExponential) {
  const std::vector<double> x = exponents();
  std::vector<double> e = x;
  exp_in_place_baseline(e.data(), static_cast<int>(e.size()));
  for (std::size_t k = 0; k < x.size(); ++k) {
    // glibc's exp is itself within a fraction of an ulp of the exact value: 2 ulps between the
    // two bounds SLEEF's 1.0 ulp plus glibc's error.
    EXPECT_LE(ulps_apart(e[k], std::exp(x[k])), 2) << "exp(" << x[k] << ")";
  }
  EXPECT_EQ(e[0], 1.0);
  EXPECT_EQ(e[1], 1.0);
}

TEST(BlockExp, BaselineAndAvx2GiveTheSameBits) {
#if defined(__x86_64__)
  if (!__builtin_cpu_supports("avx2")) {
    GTEST_SKIP() << "this processor has no AVX2: only the baseline path exists here";
  }
  const std::vector<double> x = exponents();
  std::vector<double> baseline = x, wide = x;
  exp_in_place_baseline(baseline.data(), static_cast<int>(x.size()));
  exp_in_place_avx2(wide.data(), static_cast<int>(x.size()));
  for (std::size_t k = 0; k < x.size(); ++k) {
    EXPECT_EQ(ulps_apart(baseline[k], wide[k]), 0) << "exp(" << x[k] << ")";
  }
#else
  GTEST_SKIP() << "not x86-64: only the baseline path exists here";
#endif
}

}  // namespace
}  // namespace dem
