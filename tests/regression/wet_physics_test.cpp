// Wet physics in small hoppers, with replicates (docs/physics.md, Correlations, "findings of the
// wet study"): the rate falls as the Bond number and as the liquid content rise, a wet heel stands
// steeper than a dry one, and strong cohesion over a narrow outlet jams (reported jammed, not
// diverged).
//
// The scene: 600 particles of the base case in a 20 d flat-bottomed bin, 2.5 d periodic,
// outlet 8 d. Measured replicate scatter of its rate: about 6% per run, as large as the steps
// between neighbouring Bond numbers or contents, so the trends are tested as fitted slopes over
// every replicate (see fitted_trend; bench/README.md, "Wet trends").
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "analysis/statistics.hpp"
#include "dem/simulation.hpp"
#include "regression_support.hpp"
#include "scene_file.hpp"

namespace {

constexpr double kDiameter = 2.24e-3;  // m

dem::Scene small_hopper(const std::string& liquid_yaml, double outlet_diameters,
                        double end_mass_fraction, std::int64_t seed) {
  std::string yaml =
      "particles: {count: 600, diameter_m: 2.24e-3, density_kg_m3: 2500}\n"
      "material: {youngs_modulus_pa: 5.0e7}\n"
      "hopper: {bin_width_m: 0.0448, bin_height_m: 0.12, outlet_width_m: " +
      std::to_string(outlet_diameters * kDiameter) +
      ", half_angle_deg: 90, thickness_m: 5.6e-3}\n"
      "discharge: {end_mass_fraction: " +
      std::to_string(end_mass_fraction) +
      ", jam_time_s: 0.2}\n"
      "seed: " +
      std::to_string(seed) + "\n";
  if (!liquid_yaml.empty()) yaml += "liquid: {" + liquid_yaml + "}\n";
  const auto file = hopper::read_scene_text(yaml, "wet-physics");
  EXPECT_TRUE(file.errors.empty()) << file.errors.front();
  return *file.scene;
}

// Steady rates of seeds 1..seeds, discharging 40% of the fill (before any cohesive arch forms).
std::vector<double> replicate_rates(const std::string& liquid_yaml, int seeds) {
  std::vector<double> rates;
  for (std::int64_t seed = 1; seed <= seeds; ++seed) {
    const dem::Scene scene = small_hopper(liquid_yaml, 8, 0.4, seed);
    const dem::RunResult result = dem::Simulation(scene).run();
    EXPECT_EQ(result.status, dem::RunStatus::completed) << liquid_yaml << " seed " << seed;
    rates.push_back(regression::steady_rate_kg_s(scene, result));
  }
  return rates;
}

double mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

// A trend in runs whose seed scatter (about 6% of the rate per run, measured: the same seeds
// moved by up to 13% when only the order of the force sums changed) is as large as the steps
// between neighbouring parameter values: adjacent means of a few seeds cannot be ordered
// reliably. What replicates can show is the least-squares slope of every run's rate against the
// parameter, with its standard error from the scatter about the line: the rate falls when the
// slope is negative by more than Student's t(0.99, n - 2) standard errors (one-sided, 1%).
struct Trend {
  double slope = 0, standard_error = 0;
  double t_threshold = 0;  // the slope must be below -t_threshold * standard_error
};

Trend fitted_trend(const std::vector<double>& parameter, const std::vector<double>& rate) {
  const double n = static_cast<double>(parameter.size());
  const double x_mean = mean(parameter), y_mean = mean(rate);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < parameter.size(); ++i) {
    sxx += (parameter[i] - x_mean) * (parameter[i] - x_mean);
    sxy += (parameter[i] - x_mean) * (rate[i] - y_mean);
  }
  Trend t;
  t.slope = sxy / sxx;
  double residuals2 = 0;
  for (std::size_t i = 0; i < parameter.size(); ++i) {
    const double r = rate[i] - y_mean - t.slope * (parameter[i] - x_mean);
    residuals2 += r * r;
  }
  t.standard_error = std::sqrt(residuals2 / (n - 2) / sxx);
  t.t_threshold = analysis::student_t_quantile(0.99, n - 2);
  return t;
}

std::string water_like(double bond_number, double content) {
  return "bond_number: " + std::to_string(bond_number) + ", content: " + std::to_string(content) +
         ", viscosity_pa_s: 1.0e-3";
}

TEST(WetPhysics, RateFallsAsTheBondNumberRises) {
  const std::vector<double> bond_numbers{0, 1.5, 3, 4.5};
  std::vector<double> parameter, rates, means;
  std::string report;
  for (double bo : bond_numbers) {
    const std::vector<double> runs = replicate_rates(bo == 0 ? "" : water_like(bo, 0.01), 2);
    for (double rate : runs) {
      parameter.push_back(bo);
      rates.push_back(rate);
    }
    means.push_back(mean(runs));
    report += "Bo " + std::to_string(bo) + ": " + std::to_string(means.back()) + " kg/s; ";
  }
  const Trend trend = fitted_trend(parameter, rates);
  report += "slope " + std::to_string(trend.slope) + " +/- " +
            std::to_string(trend.standard_error) + " kg/s per unit Bo";
  std::cout << "[ rates    ] " << report << '\n';
  EXPECT_LT(trend.slope, -trend.t_threshold * trend.standard_error) << report;
  // Recorded: 0.0406 (dry), 0.0385, 0.0338, 0.0302 kg/s, slope -0.00238 +/- 0.00032 kg/s (7.5
  // standard errors; the threshold is 3.1): Bo = 4.5 discharges a quarter slower, a step four
  // times the two-seed scatter.
  EXPECT_LT(means.back(), 0.85 * means.front()) << report;
}

TEST(WetPhysics, RateFallsAsTheLiquidContentRises) {
  // Against log10(V/V_p), the two ends of the range (1.7 decades apart), nine seeds each. Sized by
  // the measured scatter: one run's rate scatters by about 0.0028 kg/s at V/V_p = 0.05 (12 seeds,
  // 2026-12-18), and the trend is about -0.003 to -0.004 kg/s per decade, so nine seeds at each
  // end put it 3.6 to 5 standard errors below zero against a threshold of 2.6. The first design
  // (three contents, four seeds) expected under 3 standard errors: it passed one realisation of
  // the noise at 4.7 and failed the next, after the bridges' exponential changed by an ulp, at
  // 2.4. Recorded: means 0.0358 and 0.0308 kg/s (14% lower at the wetter end), slope -0.0029 +/-
  // 0.0007 kg/s per decade (4.3 standard errors).
  const std::vector<double> contents{0.001, 0.05};
  std::vector<double> parameter, rates;
  std::string report;
  for (double content : contents) {
    const std::vector<double> runs = replicate_rates(water_like(3, content), 9);
    for (double rate : runs) {
      parameter.push_back(std::log10(content));
      rates.push_back(rate);
    }
    report += "V/V_p " + std::to_string(content) + ": " + std::to_string(mean(runs)) + " kg/s; ";
  }
  const Trend trend = fitted_trend(parameter, rates);
  report += "slope " + std::to_string(trend.slope) + " +/- " +
            std::to_string(trend.standard_error) + " kg/s per decade";
  std::cout << "[ rates    ] " << report << '\n';
  EXPECT_LT(trend.slope, -trend.t_threshold * trend.standard_error) << report;
}

// What a flat-bottomed bin keeps when the flow stops is two heaps in its corners, each a right
// triangle of base L = (W - W_o)/2 at the heel's angle alpha: mass = rho_b T L^2 tan(alpha).
double heel_angle_deg(const dem::Scene& scene, const dem::RunResult& result) {
  const double base = 0.5 * (scene.hopper.bin_width_m - scene.hopper.outlet_width_m);
  const double heel_mass = result.filled_mass_kg - result.discharged_mass_kg;
  return std::atan(heel_mass /
                   (result.bulk_density_kg_m3 * scene.hopper.thickness_m * base * base)) *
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
