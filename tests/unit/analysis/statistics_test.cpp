#include "analysis/statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <stdexcept>

namespace {

using analysis::student_t_cdf;
using analysis::student_t_quantile;

TEST(StudentT, TwoSided95QuantilesMatchTables) {
  struct Tabulated {
    double degrees_of_freedom;
    double quantile;
  };
  const Tabulated table[] = {{1, 12.7062}, {2, 4.3027},  {5, 2.5706},
                             {10, 2.2281}, {30, 2.0423}, {1e6, 1.95996}};
  for (const auto& [degrees_of_freedom, quantile] : table) {
    EXPECT_NEAR(student_t_quantile(0.975, degrees_of_freedom) / quantile, 1.0, 1e-4)
        << "dof " << degrees_of_freedom;
  }
}

// Ten-digit values on both sides of the switch to Stirling's series at 40 degrees of freedom.
TEST(StudentT, QuantilesMatchTenDigitValues) {
  struct Reference {
    double probability;
    double degrees_of_freedom;
    double quantile;
  };
  const Reference references[] = {{0.975, 4, 2.776445105},  {0.995, 10, 3.169272673},
                                  {0.975, 19, 2.093024054}, {0.95, 20, 1.724718243},
                                  {0.975, 39, 2.022690920}, {0.975, 40, 2.021075390},
                                  {0.975, 41, 2.019540970}};
  for (const auto& [probability, degrees_of_freedom, quantile] : references) {
    EXPECT_NEAR(student_t_quantile(probability, degrees_of_freedom) / quantile, 1.0, 1e-9)
        << "p " << probability << " dof " << degrees_of_freedom;
  }
}

// One and two degrees of freedom have closed-form quantiles, including far into the tails.
TEST(StudentT, QuantilesMatchClosedFormsForOneAndTwoDegreesOfFreedom) {
  for (const double p : {1e-9, 1e-4, 0.01, 0.2, 0.49, 0.6, 0.975, 0.999, 1.0 - 1e-9}) {
    // cot(pi p) rather than tan(pi (p - 1/2)): p - 1/2 would lose the digits of a tail p.
    const double cauchy = p < 0.5 ? -1.0 / std::tan(std::numbers::pi * p)
                                  : 1.0 / std::tan(std::numbers::pi * (1.0 - p));
    EXPECT_NEAR(student_t_quantile(p, 1.0) / cauchy, 1.0, 1e-9) << "p " << p;
    const double two_dof = (2.0 * p - 1.0) / std::sqrt(2.0 * p * (1.0 - p));
    EXPECT_NEAR(student_t_quantile(p, 2.0) / two_dof, 1.0, 1e-9) << "p " << p;
  }
}

TEST(StudentT, QuantileInvertsCdfAndIsAntisymmetric) {
  for (const double degrees_of_freedom : {0.5, 1.0, 3.7, 4.0, 25.0, 1e4}) {
    for (const double p : {1e-6, 0.025, 0.3, 0.7, 0.975, 0.999999}) {
      const double t = student_t_quantile(p, degrees_of_freedom);
      EXPECT_NEAR(student_t_cdf(t, degrees_of_freedom), p, 1e-12 * std::max(p, 1.0 - p));
      EXPECT_NEAR(student_t_quantile(1.0 - p, degrees_of_freedom), -t, 1e-9 * std::abs(t));
    }
  }
  EXPECT_EQ(student_t_quantile(0.5, 7.0), 0.0);
  EXPECT_DOUBLE_EQ(student_t_cdf(0.0, 7.0), 0.5);
}

TEST(StudentT, ManyDegreesOfFreedomApproachTheNormal) {
  const double normal_975 = 1.959963984540054;
  EXPECT_NEAR(student_t_quantile(0.975, 1e7), normal_975, 1e-6);
}

TEST(StudentT, RejectsInvalidArguments) {
  EXPECT_THROW(student_t_quantile(0.0, 3.0), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(1.0, 3.0), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(0.9, 0.0), std::invalid_argument);
  EXPECT_THROW(student_t_cdf(1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(student_t_cdf(1.0, INFINITY), std::invalid_argument);
}

}  // namespace
