// Regression: small scenes run end to end, with recorded figures and tolerances from the
// measured replicate scatter (bench/README.md, "Replicate scatter of small-flat").
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/beverloo.hpp"
#include "dem/simulation.hpp"
#include "regression_support.hpp"

namespace {

using regression::expect_same_run_to_the_bit;
using regression::shipped_scene;
using regression::steady_rate_kg_s;

// The replicate distribution of small-flat's rate and bulk density over seeds 1-6, recorded in
// tests/regression/reference/small-flat.json by the script beside it (with its commit and
// machine). A build whose floating-point operations differ in order follows another chaotic
// trajectory, so seed 1 is held to the recorded distribution (three standard deviations), not to
// its digits: a change of the physics that moves the rate by more than about 7% fails.
struct RecordedDistribution {
  double mean = 0, standard_deviation = 0;
};

RecordedDistribution recorded(const nlohmann::json& reference, const char* key) {
  const std::vector<double> values = reference.at(key).get<std::vector<double>>();
  RecordedDistribution d;
  for (const double v : values) d.mean += v;
  d.mean /= static_cast<double>(values.size());
  for (const double v : values) d.standard_deviation += (v - d.mean) * (v - d.mean);
  d.standard_deviation = std::sqrt(d.standard_deviation / static_cast<double>(values.size() - 1));
  return d;
}

TEST(DischargeRegression, SmallFlatRateMatchesRecordedValue) {
  std::ifstream file(std::string(HOPPER_SOURCE_DIR) +
                     "/tests/regression/reference/small-flat.json");
  ASSERT_TRUE(file) << "tests/regression/reference/small-flat.json: record it with the script "
                       "beside it";
  const nlohmann::json reference = nlohmann::json::parse(file);
  ASSERT_GE(reference.at("seeds").size(), 5u);
  const RecordedDistribution rate = recorded(reference, "discharge_rate_kg_s");
  const RecordedDistribution density = recorded(reference, "bulk_density_kg_m3");

  const dem::Scene scene = shipped_scene("small-flat.yaml");
  ASSERT_EQ(scene.seed, 1);
  const dem::RunResult result = dem::Simulation(scene).run();
  ASSERT_EQ(result.status, dem::RunStatus::completed) << result.message;
  EXPECT_EQ(result.end_reason, dem::EndReason::mass_fraction);
  EXPECT_TRUE(result.settled);
  EXPECT_NEAR(steady_rate_kg_s(scene, result), rate.mean, 3 * rate.standard_deviation);
  EXPECT_NEAR(result.bulk_density_kg_m3, density.mean, 3 * density.standard_deviation);
  // Overlaps stay small with the chosen softening (docs/stiffness.md): under 1% of d on average
  // in the settled bed.
  EXPECT_LT(result.settled_mean_overlap_fraction, 0.01);
  EXPECT_LT(result.max_overlap_fraction, 0.05);
}

TEST(DischargeRegression, SameSeedReproducesBitForBit) {
  dem::Scene scene = shipped_scene("small-flat.yaml");
  scene.particles.count = 300;
  scene.discharge.end_mass_fraction = 0.3;
  const dem::RunResult first = dem::Simulation(scene).run();
  const dem::RunResult second = dem::Simulation(scene).run();
  ASSERT_EQ(first.status, dem::RunStatus::completed) << first.message;
  ASSERT_GT(first.exit_times_s.size(), 50u);
  expect_same_run_to_the_bit(first, second);

  scene.seed = 2;
  const dem::RunResult other_seed = dem::Simulation(scene).run();
  EXPECT_NE(first.exit_times_s, other_seed.exit_times_s);
}

// docs/physics.md, Correlations: the rate follows the 3/2 power of (W_o - k d). Five outlet widths
// from 5 d to 9 d (4 d jams this small bin now and then). With a replicate scatter near 3% per
// point the fit must explain at least 98% of the variance, leave no point more than 10% (about 3
// standard deviations) off the curve, and give a k in the range that published slot data span
// (0.5-3).
TEST(DischargeRegression, RateFollowsThreeHalvesPowerOfOutletWidth) {
  dem::Scene scene = shipped_scene("small-flat.yaml");
  const double d = scene.particles.diameter_m;
  std::vector<analysis::BeverlooPoint> points;
  double bulk_density_sum = 0;
  for (const double widths_in_d : {5.0, 6.0, 7.0, 8.0, 9.0}) {
    scene.hopper.outlet_width_m = widths_in_d * d;
    const dem::RunResult result = dem::Simulation(scene).run();
    ASSERT_EQ(result.status, dem::RunStatus::completed) << "W_o = " << widths_in_d << " d";
    points.push_back({scene.hopper.outlet_width_m, steady_rate_kg_s(scene, result), std::nullopt});
    bulk_density_sum += result.bulk_density_kg_m3;
  }
  const analysis::SlotBeverlooSetup setup{bulk_density_sum / points.size(), scene.gravity_m_s2,
                                          scene.hopper.thickness_m, d};
  const auto outcome = analysis::fit_beverloo_slot(points, setup);
  ASSERT_TRUE(outcome.fit) << outcome.error;
  const analysis::BeverlooFit& fit = *outcome.fit;
  std::string report = "C = " + std::to_string(fit.discharge_coefficient.value) +
                       ", k = " + std::to_string(fit.empty_annulus_coefficient.value) +
                       ", R^2 = " + std::to_string(fit.r_squared);
  RecordProperty("beverloo_fit", report);
  std::cout << "[ fit      ] " << report << '\n';
  EXPECT_GT(fit.r_squared, 0.98) << report;
  EXPECT_GT(fit.empty_annulus_coefficient.value, 0.5) << report;
  EXPECT_LT(fit.empty_annulus_coefficient.value, 3.0) << report;
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_LT(std::abs(fit.residuals_kg_s[i]) / points[i].rate_kg_s, 0.10) << "point " << i;
  }
}

}  // namespace
