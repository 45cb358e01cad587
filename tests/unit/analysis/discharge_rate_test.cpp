#include "analysis/discharge_rate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace {

using analysis::discharge_rate;
using analysis::fit_line;

TEST(FitLine, RecoversAnExactLine) {
  const std::vector<double> x{0, 1, 2, 3, 4};
  std::vector<double> y;
  for (const double xi : x) y.push_back(2.0 + 3.0 * xi);
  const auto line = fit_line(x, y);
  ASSERT_TRUE(line);
  EXPECT_NEAR(line->slope, 3.0, 1e-12);
  EXPECT_NEAR(line->intercept, 2.0, 1e-12);
  EXPECT_NEAR(line->slope_standard_error, 0.0, 1e-12);
  EXPECT_EQ(line->points, 5u);
}

// By hand: mean x 1.5, mean y 2.75, Sxx 5, Sxy 5.5, so slope 1.1 and intercept 1.1; residuals
// -0.1, 0.8, -1.3, 0.6 sum to squares 2.7, and SE = sqrt((2.7 / 2) / 5) = sqrt(0.27).
TEST(FitLine, SlopeStandardErrorMatchesHandComputation) {
  const std::vector<double> x{0, 1, 2, 3};
  const std::vector<double> y{1, 3, 2, 5};
  const auto line = fit_line(x, y);
  ASSERT_TRUE(line);
  EXPECT_NEAR(line->slope, 1.1, 1e-12);
  EXPECT_NEAR(line->intercept, 1.1, 1e-12);
  EXPECT_NEAR(line->slope_standard_error, std::sqrt(0.27), 1e-12);
}

// Late in a long run the times are large compared with their spread.
TEST(FitLine, StaysAccurateFarFromTheOrigin) {
  std::vector<double> x;
  std::vector<double> y;
  for (int i = 0; i < 1000; ++i) {
    x.push_back(1e4 + 1e-3 * i);
    y.push_back(0.5 + 0.01 * x.back());
  }
  const auto line = fit_line(x, y);
  ASSERT_TRUE(line);
  EXPECT_NEAR(line->slope / 0.01, 1.0, 1e-7);
}

TEST(FitLine, NeedsThreePointsAtThreeDistinctAbscissae) {
  EXPECT_FALSE(fit_line(std::vector<double>{0, 1}, std::vector<double>{0, 1}));
  EXPECT_FALSE(fit_line(std::vector<double>{0, 1, 1, 0}, std::vector<double>{0, 1, 2, 3}));
  EXPECT_TRUE(fit_line(std::vector<double>{0, 1, 1, 2}, std::vector<double>{0, 1, 2, 3}));
  EXPECT_THROW(fit_line(std::vector<double>{0, 1, 2}, std::vector<double>{0, 1}),
               std::invalid_argument);
}

// 110 particles trickling out at 10 ms intervals, 1000 at the steady 1 ms, 124 trickling at the
// end; 1e-5 kg each, so the steady rate is 1e-2 kg/s. 1234 particles in all: the 20%-80% window
// spans cumulative counts 246.8 to 987.2, i.e. particles 247..987, all in the steady phase.
struct SyntheticDischarge {
  std::vector<double> times_s;
  std::vector<double> masses_kg;
};

SyntheticDischarge slow_steady_slow() {
  constexpr double particle_mass_kg = 1e-5;
  SyntheticDischarge events;
  double t_s = 0.0;
  const auto leave = [&](int count, double interval_s) {
    for (int i = 0; i < count; ++i) {
      t_s += interval_s;
      events.times_s.push_back(t_s);
      events.masses_kg.push_back(particle_mass_kg);
    }
  };
  leave(110, 1e-2);
  leave(1000, 1e-3);
  leave(124, 1e-2);
  return events;
}

TEST(DischargeRate, RecoversTheSteadyRateAndSelectsTheWindow) {
  const SyntheticDischarge events = slow_steady_slow();
  const auto rate = discharge_rate(events.times_s, events.masses_kg, 0.2, 0.8);
  ASSERT_TRUE(rate);
  EXPECT_NEAR(rate->rate_kg_s / 1e-2, 1.0, 1e-9);
  EXPECT_NEAR(rate->standard_error_kg_s, 0.0, 1e-9 * 1e-2);
  EXPECT_EQ(rate->points, 987u - 247u + 1u);
  EXPECT_EQ(rate->window_start_s, events.times_s[246]);
  EXPECT_EQ(rate->window_end_s, events.times_s[986]);
}

TEST(DischargeRate, WholeRunIncludingTheSlowPhasesGivesALowerRate) {
  const SyntheticDischarge events = slow_steady_slow();
  const auto rate = discharge_rate(events.times_s, events.masses_kg, 0.0, 1.0);
  ASSERT_TRUE(rate);
  EXPECT_EQ(rate->points, events.times_s.size());
  EXPECT_LT(rate->rate_kg_s, 0.9e-2);
}

// Several particles can leave in the same time step: two every 2 ms is still 1e-2 kg/s.
TEST(DischargeRate, HandlesParticlesSharingATime) {
  std::vector<double> times_s;
  std::vector<double> masses_kg;
  for (int step = 1; step <= 500; ++step) {
    for (int particle = 0; particle < 2; ++particle) {
      times_s.push_back(2e-3 * step);
      masses_kg.push_back(1e-5);
    }
  }
  const auto rate = discharge_rate(times_s, masses_kg, 0.2, 0.8);
  ASSERT_TRUE(rate);
  EXPECT_NEAR(rate->rate_kg_s / 1e-2, 1.0, 1e-3);
}

TEST(DischargeRate, TooFewEventsInTheWindowGiveNothing) {
  const SyntheticDischarge events = slow_steady_slow();
  // The window 0.5 to 0.501 of 1234 particles spans counts 617 to 618.2: two events.
  EXPECT_FALSE(discharge_rate(events.times_s, events.masses_kg, 0.5, 0.501));
  EXPECT_FALSE(
      discharge_rate(std::vector<double>{0.1, 0.2}, std::vector<double>{1e-5, 1e-5}, 0.0, 1.0));
  EXPECT_FALSE(discharge_rate(std::vector<double>{}, std::vector<double>{}, 0.2, 0.8));
}

TEST(DischargeRate, RejectsInvalidArguments) {
  const SyntheticDischarge events = slow_steady_slow();
  EXPECT_THROW(discharge_rate(events.times_s, events.masses_kg, 0.8, 0.2), std::invalid_argument);
  EXPECT_THROW(discharge_rate(events.times_s, events.masses_kg, -0.1, 0.8), std::invalid_argument);
  EXPECT_THROW(discharge_rate(events.times_s, events.masses_kg, 0.2, 1.1), std::invalid_argument);
  EXPECT_THROW(discharge_rate(events.times_s, std::vector<double>{1e-5}, 0.2, 0.8),
               std::invalid_argument);
}

}  // namespace
