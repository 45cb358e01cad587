// Wet physics in small hoppers, with replicates (SPEC.md section 4, "findings of the wet study"):
// the rate falls as the Bond number and as the liquid content rise, a wet heel stands steeper
// than a dry one, and strong cohesion over a narrow outlet jams (reported jammed, not diverged).
//
// The scene: 600 particles of the base case in a 20 d flat-bottomed bin, 2.5 d periodic,
// outlet 8 d. Measured replicate scatter of its rate: about 3-5% per run, so the mean of two
// seeds carries about 2-3%; the steps tested below are 8% or more (bench/README.md, "Wet trends").
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "dem/simulation.hpp"
#include "regression_support.hpp"
#include "scene_file.hpp"

namespace {

constexpr double kDiameter = 2.24e-3;  // m

dem::Scene small_hopper(const std::string& liquid_yaml, double outlet_diameters,
                        double end_mass_fraction, std::int64_t seed) {
  std::string yaml = "particles: {count: 600, diameter_m: 2.24e-3, density_kg_m3: 2500}\n"
                     "material: {youngs_modulus_pa: 5.0e7}\n"
                     "hopper: {bin_width_m: 0.0448, bin_height_m: 0.12, outlet_width_m: " +
                     std::to_string(outlet_diameters * kDiameter) +
                     ", half_angle_deg: 90, thickness_m: 5.6e-3}\n"
                     "discharge: {end_mass_fraction: " + std::to_string(end_mass_fraction) +
                     ", jam_time_s: 0.2}\n"
                     "seed: " + std::to_string(seed) + "\n";
  if (!liquid_yaml.empty()) yaml += "liquid: {" + liquid_yaml + "}\n";
  const auto file = hopper::read_scene_text(yaml, "wet-physics");
  EXPECT_TRUE(file.errors.empty()) << file.errors.front();
  return *file.scene;
}

// Mean rate over seeds 1 and 2, discharging 40% of the fill (before any cohesive arch forms).
double mean_rate(const std::string& liquid_yaml) {
  double sum = 0;
  for (std::int64_t seed : {1, 2}) {
    const dem::Scene scene = small_hopper(liquid_yaml, 8, 0.4, seed);
    const dem::RunResult result = dem::Simulation(scene).run();
    EXPECT_EQ(result.status, dem::RunStatus::completed) << liquid_yaml << " seed " << seed;
    sum += regression::steady_rate_kg_s(scene, result);
  }
  return sum / 2;
}

std::string water_like(double bond_number, double content) {
  return "bond_number: " + std::to_string(bond_number) + ", content: " + std::to_string(content) +
         ", viscosity_pa_s: 1.0e-3";
}

TEST(WetPhysics, RateFallsAsTheBondNumberRises) {
  const std::vector<double> bond_numbers{0, 1.5, 3, 4.5};
  std::vector<double> rates;
  for (double bo : bond_numbers) rates.push_back(mean_rate(bo == 0 ? "" : water_like(bo, 0.01)));
  std::string report;
  for (std::size_t i = 0; i < rates.size(); ++i) {
    report += "Bo " + std::to_string(bond_numbers[i]) + ": " + std::to_string(rates[i]) + " kg/s; ";
  }
  std::cout << "[ rates    ] " << report << '\n';
  for (std::size_t i = 1; i < rates.size(); ++i) EXPECT_LT(rates[i], rates[i - 1]) << report;
  // Recorded: 0.0398 (dry), 0.0370, 0.0324, 0.0296 kg/s: Bo = 4.5 discharges a quarter slower.
  EXPECT_LT(rates.back(), 0.85 * rates.front()) << report;
}

TEST(WetPhysics, RateFallsAsTheLiquidContentRises) {
  const std::vector<double> contents{0.001, 0.01, 0.03};
  std::vector<double> rates;
  for (double content : contents) rates.push_back(mean_rate(water_like(3, content)));
  std::string report;
  for (std::size_t i = 0; i < rates.size(); ++i) {
    report += "V/V_p " + std::to_string(contents[i]) + ": " + std::to_string(rates[i]) + " kg/s; ";
  }
  std::cout << "[ rates    ] " << report << '\n';
  // Recorded: 0.0356, 0.0324, 0.0299 kg/s.
  for (std::size_t i = 1; i < rates.size(); ++i) EXPECT_LT(rates[i], rates[i - 1]) << report;
}

// What a flat-bottomed bin keeps when the flow stops is two heaps in its corners, each a right
// triangle of base L = (W - W_o)/2 at the heel's angle alpha: mass = rho_b T L^2 tan(alpha).
double heel_angle_deg(const dem::Scene& scene, const dem::RunResult& result) {
  const double base = 0.5 * (scene.hopper.bin_width_m - scene.hopper.outlet_width_m);
  const double heel_mass = result.filled_mass_kg - result.discharged_mass_kg;
  return std::atan(heel_mass / (result.bulk_density_kg_m3 * scene.hopper.thickness_m * base * base)) *
         180 / std::numbers::pi;
}

TEST(WetPhysics, WetHeelStandsSteeperThanDry) {
  // A 12 d outlet: at 10 d a Bo = 3 bed sometimes arches instead (seed- and build-dependent).
  const dem::Scene dry = small_hopper("", 12, 1.0, 1);
  const dem::Scene wet = small_hopper(water_like(3, 0.01), 12, 1.0, 1);
  const dem::RunResult dry_result = dem::Simulation(dry).run();
  const dem::RunResult wet_result = dem::Simulation(wet).run();
  ASSERT_EQ(dry_result.end_reason, dem::EndReason::flow_stopped);
  ASSERT_EQ(wet_result.end_reason, dem::EndReason::flow_stopped);
  const double dry_angle = heel_angle_deg(dry, dry_result);
  const double wet_angle = heel_angle_deg(wet, wet_result);
  std::cout << "[ heel     ] dry " << dry_angle << " deg, wet (Bo 3) " << wet_angle << " deg\n";
  // Recorded: a few degrees dry (smooth spheres, mu = 0.2, no rolling resistance) and 66 deg wet
  // (seeds 1-3: 66, 65, 67 deg).
  EXPECT_GT(wet_angle, dry_angle + 20);
}

TEST(WetPhysics, StrongCohesionOverANarrowOutletJams) {
  const dem::Scene scene = small_hopper(water_like(50, 0.01), 4, 1.0, 1);
  const dem::RunResult result = dem::Simulation(scene).run();
  EXPECT_EQ(result.status, dem::RunStatus::jammed) << result.message;
  EXPECT_EQ(result.end_reason, dem::EndReason::jammed);
  EXPECT_TRUE(result.message.empty());
  EXPECT_LT(result.discharged_mass_kg, 0.1 * result.filled_mass_kg);
  EXPECT_GT(result.bridges_at_gate_opening, 0);
}

}  // namespace
