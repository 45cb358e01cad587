// analysis::predict_rate and predict_outlet_width, tested where it matters: against runs the fit
// did not see. Synthetic sweeps follow a known law with 3% run-to-run scatter (the scatter of a
// wet bed's rate over seeds is about 6%, SPEC's replicate study; a dry one's less), and over many
// of them the 95% prediction interval must hold a fresh run's rate about 95% of the time.
#include "analysis/prediction.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "analysis/sweep_fit.hpp"
#include "standard_normal.hpp"

namespace {

using test_noise::standard_normal;

analysis::PredictionPoint at(double bond, std::optional<double> half_angle_deg = std::nullopt) {
  analysis::PredictionPoint point;
  point.bond_number = bond;
  point.half_angle_deg = half_angle_deg;
  return point;
}
using ::testing::HasSubstr;

constexpr double kD = 0.002, kT = 0.005, kG = 9.81;
constexpr double kTrueK = 1.4;
constexpr double kRunScatter = 0.03;  // relative standard deviation of one run's rate
constexpr double kHalfAngleDeg = 60;

double dry_coefficient() {
  return 0.6;
}
// The truth of the wet sweeps: C falls exponentially with Bo and the bed loosens with it.
double true_coefficient(double bond) {
  return dry_coefficient() * std::exp(-bond / 5.0);
}
double true_bulk_density(double bond) {
  return 1500.0 - 12.0 * bond;
}
double true_rate(double bond, double width_m) {
  return true_coefficient(bond) * true_bulk_density(bond) * std::sqrt(kG) * kT *
         std::pow(width_m - kTrueK * kD, 1.5);
}

double noisy_run(double bond, double width_m, std::mt19937_64& engine) {
  return true_rate(bond, width_m) * (1.0 + kRunScatter * standard_normal(engine));
}

std::vector<analysis::SweepRun> noisy_sweep(const std::vector<double>& bonds,
                                            const std::vector<double>& widths_m, int replicates,
                                            std::mt19937_64& engine) {
  std::vector<analysis::SweepRun> runs;
  for (const double bond : bonds) {
    for (const double width_m : widths_m) {
      for (int seed = 1; seed <= replicates; ++seed) {
        analysis::SweepRun r;
        r.bond_number = bond;
        r.outlet_width_m = width_m;
        r.half_angle_deg = kHalfAngleDeg;
        r.rate_kg_s = noisy_run(bond, width_m, engine);
        r.bulk_density_kg_m3 = true_bulk_density(bond);
        r.particle_diameter_m = kD;
        r.slot_thickness_m = kT;
        r.gravity_m_s2 = kG;
        r.liquid_content = bond > 0 ? 0.01 : 0.0;
        r.seed = seed;
        runs.push_back(r);
      }
    }
  }
  return runs;
}

const std::vector<double> kWidthsM = {0.010, 0.012, 0.016, 0.018, 0.022};

// Over 400 sweeps of five widths: how often the interval at a width between them holds a fresh
// run, and whether the inverse interval agrees.
struct SeriesCoverage {
  double rate = 0;
  double width = 0;
  int inverse_agrees = 0;
  double min_dof = 1e9, max_dof = 0;
};

SeriesCoverage series_coverage(int replicates, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  constexpr int sweeps = 400;
  constexpr double held_out_m = 0.014;
  SeriesCoverage coverage;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    const analysis::SweepFit fit =
        analysis::fit_sweep(noisy_sweep({0.0}, kWidthsM, replicates, engine));
    const auto predicted = analysis::predict_rate(fit, at(0.0), held_out_m);
    if (!predicted.prediction) {
      ADD_FAILURE() << predicted.error;
      return coverage;
    }
    const analysis::Prediction& p = *predicted.prediction;
    EXPECT_EQ(p.correlation, analysis::PredictionCorrelation::series_beverloo);
    EXPECT_TRUE(p.warnings.empty());
    coverage.min_dof = std::min(coverage.min_dof, p.degrees_of_freedom);
    coverage.max_dof = std::max(coverage.max_dof, p.degrees_of_freedom);
    const double fresh_kg_s = noisy_run(0.0, held_out_m, engine);
    const bool rate_inside = p.lower <= fresh_kg_s && fresh_kg_s <= p.upper;
    // The inverse band is the forward band read sideways: it holds the width exactly when the
    // forward interval at that width holds the rate.
    const auto inverted = analysis::predict_outlet_width(fit, at(0.0), fresh_kg_s);
    if (!inverted.prediction) {
      ADD_FAILURE() << inverted.error;
      return coverage;
    }
    const bool width_inside =
        inverted.prediction->lower <= held_out_m && held_out_m <= inverted.prediction->upper;
    coverage.rate += rate_inside / static_cast<double>(sweeps);
    coverage.width += width_inside / static_cast<double>(sweeps);
    coverage.inverse_agrees += width_inside == rate_inside;
  }
  return coverage;
}

TEST(Prediction, SeriesIntervalHoldsAFreshRunAtAWidthTheFitDidNotSee) {
  // Three replicates a width: the run scatter is their pure error, 10 degrees of freedom, and
  // the fit's 3 are combined with them.
  const SeriesCoverage replicated = series_coverage(3, 20261218);
  EXPECT_GE(replicated.rate, 0.92);
  EXPECT_LE(replicated.rate, 0.98);
  EXPECT_GE(replicated.inverse_agrees, 398);
  EXPECT_NEAR(replicated.width, replicated.rate, 0.01);
  EXPECT_GE(replicated.min_dof, 3.0);
  EXPECT_LE(replicated.max_dof, 13.0);
  // One run a width: the scatter comes from the fit's residuals, with its 3 degrees of freedom.
  const SeriesCoverage single = series_coverage(1, 42);
  EXPECT_GE(single.rate, 0.92);
  EXPECT_LE(single.rate, 0.98);
  EXPECT_GE(single.inverse_agrees, 398);
  EXPECT_EQ(single.min_dof, 3.0);
  EXPECT_EQ(single.max_dof, 3.0);
}

TEST(Prediction, ModifiedBeverlooIntervalHoldsAFreshRunAtABondNumberTheSweepDidNotRun) {
  std::mt19937_64 engine(7);
  constexpr int sweeps = 300;
  int inside = 0;
  double relative_half_width = 0;
  for (int sweep = 0; sweep < 300; ++sweep) {
    const analysis::SweepFit fit =
        analysis::fit_sweep(noisy_sweep({0, 1, 2, 4, 6, 8}, kWidthsM, 3, engine));
    const auto predicted = analysis::predict_rate(fit, at(3.0), 0.014);
    ASSERT_TRUE(predicted.prediction) << predicted.error;
    const analysis::Prediction& p = *predicted.prediction;
    EXPECT_EQ(p.correlation, analysis::PredictionCorrelation::modified_beverloo);
    EXPECT_TRUE(p.warnings.empty());
    EXPECT_EQ(p.half_angle_deg, kHalfAngleDeg);
    const double fresh_kg_s = noisy_run(3.0, 0.014, engine);
    inside += p.lower <= fresh_kg_s && fresh_kg_s <= p.upper;
    relative_half_width += (p.upper - p.lower) / (2 * p.rate_kg_s) / sweeps;
  }
  const double coverage = static_cast<double>(inside) / sweeps;
  EXPECT_GE(coverage, 0.92);
  EXPECT_LE(coverage, 0.99);
  // Not a blanket: about 1.96 sqrt(3%^2 + the curve's error^2), the run scatter dominating.
  EXPECT_GT(relative_half_width, 0.059);
  EXPECT_LT(relative_half_width, 0.08);
}

TEST(Prediction, OutsideTheFittedRangeIsPredictedWithAWarning) {
  std::mt19937_64 engine(3);
  const analysis::SweepFit fit =
      analysis::fit_sweep(noisy_sweep({0, 1, 2, 4}, kWidthsM, 2, engine));
  const auto wide = analysis::predict_rate(fit, at(1.0), 0.04);
  ASSERT_TRUE(wide.prediction) << wide.error;
  EXPECT_THAT(wide.prediction->warnings,
              ::testing::ElementsAre(HasSubstr("outside the outlet widths fitted")));
  const auto cohesive = analysis::predict_rate(fit, at(9.0), 0.014);
  ASSERT_TRUE(cohesive.prediction) << cohesive.error;
  EXPECT_THAT(cohesive.prediction->warnings,
              ::testing::ElementsAre(HasSubstr("outside the Bond numbers C(Bo) was fitted to")));
}

TEST(Prediction, RefusalsSayWhatTheSweepHas) {
  std::mt19937_64 engine(5);
  const analysis::SweepFit empty = analysis::fit_sweep({});
  EXPECT_THAT(analysis::predict_rate(empty, at(0.0), 0.01).error, HasSubstr("no Beverloo fit"));

  const analysis::SweepFit dry = analysis::fit_sweep(noisy_sweep({0.0}, kWidthsM, 2, engine));
  const auto no_flow = analysis::predict_rate(dry, at(0.0), 0.002);
  EXPECT_FALSE(no_flow.prediction);
  EXPECT_THAT(no_flow.error, HasSubstr("at or below k d"));
  const auto other_bond = analysis::predict_rate(dry, at(2.0), 0.014);
  EXPECT_FALSE(other_bond.prediction);
  EXPECT_THAT(other_bond.error, HasSubstr("the series have Bo = 0"));

  std::vector<analysis::SweepRun> two_angles = noisy_sweep({0.0}, kWidthsM, 2, engine);
  for (analysis::SweepRun r : noisy_sweep({0.0}, kWidthsM, 2, engine)) {
    r.half_angle_deg = 75;
    two_angles.push_back(r);
  }
  const analysis::SweepFit angles = analysis::fit_sweep(two_angles);
  const auto ambiguous = analysis::predict_rate(angles, at(0.0), 0.014);
  EXPECT_FALSE(ambiguous.prediction);
  EXPECT_THAT(ambiguous.error, HasSubstr("several half-angles (60, 75 deg): give one"));
  const auto chosen = analysis::predict_rate(angles, at(0.0, 75.0), 0.014);
  ASSERT_TRUE(chosen.prediction) << chosen.error;
  EXPECT_EQ(chosen.prediction->half_angle_deg, 75.0);
}

}  // namespace
