#include "analysis/modified_beverloo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "analysis/beverloo.hpp"
#include "standard_normal.hpp"

namespace {

using analysis::all_coefficient_bond_forms;
using analysis::beverloo_slot_rate_kg_s;
using analysis::BeverlooPoint;
using analysis::BondCoefficient;
using analysis::coefficient_at_bond;
using analysis::CoefficientBondForm;
using analysis::fit_coefficient_vs_bond;
using analysis::fit_discharge_coefficient;
using analysis::SlotBeverlooSetup;

constexpr double true_c = 0.58;
constexpr double cohesionless_k = 1.4;
const SlotBeverlooSetup setup{.bulk_density_kg_m3 = 1500.0,
                              .gravity_m_s2 = 9.81,
                              .slot_thickness_m = 5.6e-3,
                              .particle_diameter_m = 2.24e-3};

// Outlet widths 4, 6, ..., 14 particle diameters.
std::vector<BeverlooPoint> exact_sweep(double c) {
  std::vector<BeverlooPoint> points;
  for (int diameters = 4; diameters <= 14; diameters += 2) {
    const double width_m = diameters * setup.particle_diameter_m;
    points.push_back(
        {width_m, beverloo_slot_rate_kg_s(c, cohesionless_k, width_m, setup), std::nullopt});
  }
  return points;
}

using test_noise::standard_normal;

bool inside(const analysis::FittedParameter& parameter, double truth) {
  return parameter.ci95_lower <= truth && truth <= parameter.ci95_upper;
}

// Gaussian noise on every rate, either relative (sigma = noise_fraction * rate, given to each point
// as its standard error, so the fit is weighted) or constant (sigma = noise_fraction * the mean
// rate, no standard errors, so the fit is unweighted). An unweighted fit assumes equal scatter
// everywhere; its interval undercovers relative noise (about 81% here), hence the pairing.
std::vector<BeverlooPoint> noisy_sweep(std::mt19937_64& engine, double noise_fraction,
                                       bool relative_noise_with_errors) {
  std::vector<BeverlooPoint> points = exact_sweep(true_c);
  double mean_rate_kg_s = 0.0;
  for (const auto& point : points) {
    mean_rate_kg_s += point.rate_kg_s / static_cast<double>(points.size());
  }
  for (auto& point : points) {
    const double sigma_kg_s =
        noise_fraction * (relative_noise_with_errors ? point.rate_kg_s : mean_rate_kg_s);
    point.rate_kg_s += sigma_kg_s * standard_normal(engine);
    if (relative_noise_with_errors) point.rate_standard_error_kg_s = sigma_kg_s;
  }
  return points;
}

// ---- C of one Bo group, k held fixed ----

TEST(ModifiedBeverlooCoefficient, RecoversExactSyntheticData) {
  const auto outcome = fit_discharge_coefficient(exact_sweep(true_c), setup, cohesionless_k);
  ASSERT_TRUE(outcome.fit) << outcome.error;
  EXPECT_TRUE(outcome.error.empty());
  const auto& fit = *outcome.fit;
  // A closed-form ratio of sums: exact up to rounding.
  EXPECT_NEAR(fit.discharge_coefficient.value / true_c, 1.0, 1e-13);
  EXPECT_LT(fit.discharge_coefficient.standard_error, 1e-12);
  EXPECT_EQ(fit.empty_annulus_coefficient, cohesionless_k);
  EXPECT_EQ(fit.points, 6u);
  EXPECT_EQ(fit.degrees_of_freedom, 5u);
  EXPECT_FALSE(fit.weighted);
  ASSERT_TRUE(fit.r_squared);
  EXPECT_NEAR(*fit.r_squared, 1.0, 1e-12);
  ASSERT_EQ(fit.residuals_kg_s.size(), 6u);
  for (const double residual_kg_s : fit.residuals_kg_s) EXPECT_NEAR(residual_kg_s, 0.0, 1e-14);
}

// One seeded sweep with 1.5% (of the mean rate) noise: C lies in its 95% interval, and the interval
// is the standard error times t_{0.975, 5} = 2.5706.
TEST(ModifiedBeverlooCoefficient, RecoversANoisyCoefficientWithinItsInterval) {
  std::mt19937_64 engine(7);
  const auto outcome =
      fit_discharge_coefficient(noisy_sweep(engine, 0.015, false), setup, cohesionless_k);
  ASSERT_TRUE(outcome.fit) << outcome.error;
  const auto& c = outcome.fit->discharge_coefficient;
  EXPECT_TRUE(inside(c, true_c)) << c.ci95_lower << " .. " << c.ci95_upper;
  EXPECT_NEAR((c.ci95_upper - c.value) / c.standard_error, 2.5706, 1e-4);
  EXPECT_GT(c.standard_error, 0.0);
  EXPECT_LT(c.standard_error / true_c, 0.015);  // six points average the noise down
}

// The honest test of the interval: over 500 seeded sweeps it holds the true C about 95% of the
// time. The binomial standard deviation of the fraction is sqrt(0.95 * 0.05 / 500) = 0.0097, so
// [0.92, 0.98] is three of them either side.
TEST(ModifiedBeverlooCoefficient, IntervalCoversTheTruthAbout95PercentOfTheTime) {
  for (const bool weighted : {false, true}) {
    std::mt19937_64 engine(20240612);
    constexpr int sweeps = 500;
    int c_inside = 0;
    for (int sweep = 0; sweep < sweeps; ++sweep) {
      const auto outcome =
          fit_discharge_coefficient(noisy_sweep(engine, 0.02, weighted), setup, cohesionless_k);
      ASSERT_TRUE(outcome.fit) << outcome.error;
      EXPECT_EQ(outcome.fit->weighted, weighted);
      c_inside += inside(outcome.fit->discharge_coefficient, true_c);
    }
    const double coverage = static_cast<double>(c_inside) / sweeps;
    EXPECT_GE(coverage, 0.92) << "weighted " << weighted;
    EXPECT_LE(coverage, 0.98) << "weighted " << weighted;
  }
}

TEST(ModifiedBeverlooCoefficient, WeightsOnlyWhenEveryPointHasAPositiveStandardError) {
  std::vector<BeverlooPoint> points = exact_sweep(true_c);
  for (auto& point : points) point.rate_standard_error_kg_s = 0.02 * point.rate_kg_s;
  const auto weighted = fit_discharge_coefficient(points, setup, cohesionless_k);
  ASSERT_TRUE(weighted.fit) << weighted.error;
  EXPECT_TRUE(weighted.fit->weighted);
  EXPECT_NEAR(weighted.fit->discharge_coefficient.value / true_c, 1.0, 1e-13);

  points[3].rate_standard_error_kg_s.reset();
  const auto unweighted = fit_discharge_coefficient(points, setup, cohesionless_k);
  ASSERT_TRUE(unweighted.fit) << unweighted.error;
  EXPECT_FALSE(unweighted.fit->weighted);
}

// Each Bo group has its own bulk density: the same rates from a bed twice as dense mean half the
// coefficient.
TEST(ModifiedBeverlooCoefficient, UsesTheBulkDensityOfTheGroup) {
  SlotBeverlooSetup denser = setup;
  denser.bulk_density_kg_m3 *= 2.0;
  const auto outcome = fit_discharge_coefficient(exact_sweep(true_c), denser, cohesionless_k);
  ASSERT_TRUE(outcome.fit) << outcome.error;
  EXPECT_NEAR(outcome.fit->discharge_coefficient.value / (true_c / 2.0), 1.0, 1e-13);
}

// Two replicates at one width with the same rate: nothing to explain, so no R^2; C still fits.
TEST(ModifiedBeverlooCoefficient, ReportsNoRSquaredWhenTheRatesDoNotVary) {
  std::vector<BeverlooPoint> points = exact_sweep(true_c);
  points.resize(1);
  points.push_back(points[0]);
  const auto outcome = fit_discharge_coefficient(points, setup, cohesionless_k);
  ASSERT_TRUE(outcome.fit) << outcome.error;
  EXPECT_FALSE(outcome.fit->r_squared);
  EXPECT_NEAR(outcome.fit->discharge_coefficient.value / true_c, 1.0, 1e-13);
}

void expect_coefficient_refused(const std::vector<BeverlooPoint>& points,
                                const SlotBeverlooSetup& with_setup, double k,
                                const std::string& message_part) {
  const auto outcome = fit_discharge_coefficient(points, with_setup, k);
  EXPECT_FALSE(outcome.fit);
  EXPECT_NE(outcome.error.find(message_part), std::string::npos) << outcome.error;
}

TEST(ModifiedBeverlooCoefficient, RefusesFewerThanTwoPoints) {
  std::vector<BeverlooPoint> points = exact_sweep(true_c);
  points.resize(1);
  expect_coefficient_refused(points, setup, cohesionless_k,
                             "needs at least 2 points (1 fitted parameter + 1), got 1");
}

TEST(ModifiedBeverlooCoefficient, RefusesAnOutletAtOrBelowTheAnnulus) {
  // k = 5 puts the narrowest outlet (4 d) below k d.
  expect_coefficient_refused(exact_sweep(true_c), setup, 5.0,
                             "point 0 (W_o = 0.00896 m) is at or below k d = 0.0112 m (k = 5)");
}

TEST(ModifiedBeverlooCoefficient, RefusesNonPositiveRatesAndInvalidInputs) {
  std::vector<BeverlooPoint> points = exact_sweep(true_c);
  points[2].rate_kg_s = 0.0;
  expect_coefficient_refused(points, setup, cohesionless_k,
                             "point 2 has rate 0 kg/s; every rate must be finite and > 0");

  SlotBeverlooSetup no_density = setup;
  no_density.bulk_density_kg_m3 = -1500.0;
  expect_coefficient_refused(exact_sweep(true_c), no_density, cohesionless_k,
                             "bulk density must be finite and > 0, got -1500 kg/m^3");

  expect_coefficient_refused(exact_sweep(true_c), setup, std::nan(""),
                             "the empty-annulus coefficient k must be finite");
}

// ---- C(Bo) ----

struct Truth {
  CoefficientBondForm form;
  double dry_coefficient;
  double bond_parameter;  // a, Bo_c or n
};

// Three curves from the same dry C0 = 0.6 that fall to a fifth, a seventh and a sixth of it by
// Bo = 8: a straight line, a steady exponential decay and a power law that falls fast early and
// then flattens, so that six Bo values can tell them apart. (A gentler line, a = -0.04, is so
// close to an exponential with Bo_c ~ 11 that 1% noise leaves an AIC gap of only ~3.)
const Truth truths[] = {{CoefficientBondForm::linear, 0.6, -0.06},
                        {CoefficientBondForm::exponential, 0.6, 4.0},
                        {CoefficientBondForm::power_law, 0.6, 0.8}};
const double bond_numbers[] = {0.0, 0.5, 1.0, 2.0, 4.0, 8.0};

std::vector<BondCoefficient> exact_coefficients(const Truth& truth) {
  std::vector<BondCoefficient> points;
  for (const double bond_number : bond_numbers) {
    points.push_back(
        {bond_number,
         coefficient_at_bond(truth.form, truth.dry_coefficient, truth.bond_parameter, bond_number),
         std::nullopt});
  }
  return points;
}

// Relative Gaussian noise on C, with that sigma as each point's standard error (weighted fit).
std::vector<BondCoefficient> noisy_coefficients(const Truth& truth, std::mt19937_64& engine,
                                                double noise_fraction) {
  std::vector<BondCoefficient> points = exact_coefficients(truth);
  for (auto& point : points) {
    const double sigma = noise_fraction * point.discharge_coefficient;
    point.discharge_coefficient += sigma * standard_normal(engine);
    point.discharge_coefficient_standard_error = sigma;
  }
  return points;
}

TEST(ModifiedBeverlooBond, EveryFormStartsFromTheDryCoefficient) {
  for (const CoefficientBondForm form : all_coefficient_bond_forms) {
    EXPECT_EQ(coefficient_at_bond(form, 0.6, 0.5, 0.0), 0.6) << to_string(form);
  }
  EXPECT_NEAR(coefficient_at_bond(CoefficientBondForm::linear, 0.6, -0.04, 5.0), 0.4, 1e-15);
  EXPECT_NEAR(coefficient_at_bond(CoefficientBondForm::exponential, 0.6, 4.0, 4.0),
              0.6 / std::numbers::e, 1e-15);
  EXPECT_NEAR(coefficient_at_bond(CoefficientBondForm::power_law, 0.6, 2.0, 1.0), 0.15, 1e-15);
}

TEST(ModifiedBeverlooBond, FormNamesRoundTrip) {
  EXPECT_EQ(to_string(CoefficientBondForm::linear), "linear");
  EXPECT_EQ(to_string(CoefficientBondForm::exponential), "exponential");
  EXPECT_EQ(to_string(CoefficientBondForm::power_law), "power_law");
  for (const CoefficientBondForm form : all_coefficient_bond_forms) {
    EXPECT_EQ(analysis::parse_coefficient_bond_form(to_string(form)), form);
  }
  EXPECT_FALSE(analysis::parse_coefficient_bond_form("Linear"));
  EXPECT_FALSE(analysis::parse_coefficient_bond_form("power-law"));
  EXPECT_FALSE(analysis::parse_coefficient_bond_form(""));
  EXPECT_EQ(analysis::bond_parameter_symbol(CoefficientBondForm::linear), "a");
  EXPECT_EQ(analysis::bond_parameter_symbol(CoefficientBondForm::exponential), "Bo_c");
  EXPECT_EQ(analysis::bond_parameter_symbol(CoefficientBondForm::power_law), "n");
}

// Exact data: the generating form fits to rounding (its AIC is hundreds below the others') and is
// selected; the two others still fit, with residuals.
TEST(ModifiedBeverlooBond, RecoversEachFormFromExactData) {
  for (const Truth& truth : truths) {
    const auto outcome = fit_coefficient_vs_bond(exact_coefficients(truth));
    ASSERT_EQ(outcome.candidates.size(), 3u);
    ASSERT_TRUE(outcome.selected) << outcome.error;
    EXPECT_TRUE(outcome.selected_by_aic);
    const auto& chosen = outcome.candidates[*outcome.selected];
    EXPECT_EQ(chosen.form, truth.form) << to_string(truth.form);
    ASSERT_TRUE(chosen.fit) << chosen.error;
    EXPECT_NEAR(chosen.fit->dry_coefficient.value / truth.dry_coefficient, 1.0, 1e-9);
    EXPECT_NEAR(chosen.fit->bond_parameter.value / truth.bond_parameter, 1.0, 1e-9);
    EXPECT_LT(chosen.fit->sum_squared_residuals, 1e-24);
    EXPECT_EQ(chosen.fit->points, 6u);
    EXPECT_EQ(chosen.fit->degrees_of_freedom, 4u);
    EXPECT_FALSE(chosen.fit->weighted);
    for (const auto& candidate : outcome.candidates) {
      ASSERT_TRUE(candidate.fit) << candidate.error;
      EXPECT_EQ(candidate.fit->residuals.size(), 6u);
      if (candidate.form != truth.form) {
        EXPECT_GT(candidate.fit->sum_squared_residuals, 1e-6);
      }
    }
  }
}

// One seeded data set per form, 1% noise: both parameters of the generating form lie in their
// 95% intervals, and the AIC picks that form. With 1% noise the wrong forms misfit by many
// standard errors at six Bo values (their AIC is higher by more than 20 in each of the 500 data
// sets of the next test), so the pick is not luck.
TEST(ModifiedBeverlooBond, RecoversEachFormFromNoisyDataWithinItsIntervals) {
  std::mt19937_64 engine(11);
  for (const Truth& truth : truths) {
    const auto outcome = fit_coefficient_vs_bond(noisy_coefficients(truth, engine, 0.01));
    ASSERT_TRUE(outcome.selected) << outcome.error;
    EXPECT_EQ(outcome.candidates[*outcome.selected].form, truth.form) << to_string(truth.form);
    const auto& generating = outcome.candidates[static_cast<std::size_t>(truth.form)];
    ASSERT_TRUE(generating.fit) << generating.error;
    EXPECT_TRUE(generating.fit->weighted);
    EXPECT_TRUE(inside(generating.fit->dry_coefficient, truth.dry_coefficient))
        << to_string(truth.form) << ": C0 " << generating.fit->dry_coefficient.ci95_lower << " .. "
        << generating.fit->dry_coefficient.ci95_upper;
    EXPECT_TRUE(inside(generating.fit->bond_parameter, truth.bond_parameter))
        << to_string(truth.form) << ": " << generating.fit->bond_parameter.ci95_lower << " .. "
        << generating.fit->bond_parameter.ci95_upper;
  }
}

// Over 500 seeded data sets per form (1% noise): the AIC picks the generating form every time,
// and each parameter's 95% interval holds the truth about 95% of the time. The intervals of the
// nonlinear forms rest on linearisation (and Bo_c's on the delta method), which is close at 1%
// noise; [0.90, 0.99] allows for that beyond the binomial spread (sd 0.0097).
TEST(ModifiedBeverlooBond, AicPicksTheGeneratingFormAndIntervalsCoverTheTruth) {
  constexpr int data_sets = 500;
  for (const Truth& truth : truths) {
    std::mt19937_64 engine(20240613);
    int picked = 0;
    int dry_inside = 0;
    int bond_parameter_inside = 0;
    for (int data_set = 0; data_set < data_sets; ++data_set) {
      const auto outcome = fit_coefficient_vs_bond(noisy_coefficients(truth, engine, 0.01));
      ASSERT_TRUE(outcome.selected) << outcome.error;
      picked += outcome.candidates[*outcome.selected].form == truth.form;
      const auto& fit = outcome.candidates[static_cast<std::size_t>(truth.form)].fit;
      ASSERT_TRUE(fit);
      dry_inside += inside(fit->dry_coefficient, truth.dry_coefficient);
      bond_parameter_inside += inside(fit->bond_parameter, truth.bond_parameter);
    }
    EXPECT_EQ(picked, data_sets) << to_string(truth.form);
    EXPECT_GE(dry_inside, 0.90 * data_sets) << to_string(truth.form);
    EXPECT_LE(dry_inside, 0.99 * data_sets) << to_string(truth.form);
    EXPECT_GE(bond_parameter_inside, 0.90 * data_sets) << to_string(truth.form);
    EXPECT_LE(bond_parameter_inside, 0.99 * data_sets) << to_string(truth.form);
  }
}

TEST(ModifiedBeverlooBond, AForcedFormIsReportedWhateverTheAic) {
  const auto outcome =
      fit_coefficient_vs_bond(exact_coefficients(truths[1]), CoefficientBondForm::linear);
  ASSERT_TRUE(outcome.selected) << outcome.error;
  EXPECT_EQ(*outcome.selected, 0u);
  EXPECT_FALSE(outcome.selected_by_aic);
  // Every form is still fitted, so the scores can be compared.
  for (const auto& candidate : outcome.candidates) EXPECT_TRUE(candidate.fit) << candidate.error;
  EXPECT_GT(outcome.candidates[0].fit->aic, outcome.candidates[1].fit->aic);
}

// C rising with Bo: no exponential decay fits, and that form alone is refused.
TEST(ModifiedBeverlooBond, RefusesAnExponentialDecayOfARisingCoefficientOnly) {
  const auto points = exact_coefficients({CoefficientBondForm::linear, 0.6, 0.02});
  const auto outcome = fit_coefficient_vs_bond(points);
  const auto& exponential = outcome.candidates[1];
  EXPECT_FALSE(exponential.fit);
  EXPECT_NE(exponential.error.find("exponential form refused: C does not decay with Bo"),
            std::string::npos)
      << exponential.error;
  ASSERT_TRUE(outcome.selected) << outcome.error;
  EXPECT_EQ(outcome.candidates[*outcome.selected].form, CoefficientBondForm::linear);
  EXPECT_TRUE(outcome.candidates[2].fit) << outcome.candidates[2].error;

  const auto forced = fit_coefficient_vs_bond(points, CoefficientBondForm::exponential);
  EXPECT_FALSE(forced.selected);
  EXPECT_NE(forced.error.find("C(Bo) fit refused: exponential form refused"), std::string::npos)
      << forced.error;
}

void expect_every_form_refused(const std::vector<BondCoefficient>& points,
                               const std::string& message_part) {
  const auto outcome = fit_coefficient_vs_bond(points);
  EXPECT_FALSE(outcome.selected);
  EXPECT_NE(outcome.error.find("C(Bo) fit refused, every form"), std::string::npos)
      << outcome.error;
  ASSERT_EQ(outcome.candidates.size(), 3u);
  for (const auto& candidate : outcome.candidates) {
    EXPECT_FALSE(candidate.fit);
    EXPECT_NE(candidate.error.find(std::string(to_string(candidate.form)) +
                                   " form refused: " + message_part),
              std::string::npos)
        << candidate.error;
  }
}

TEST(ModifiedBeverlooBond, RefusesFewerPointsThanParametersPlusOne) {
  std::vector<BondCoefficient> points = exact_coefficients(truths[0]);
  points.resize(2);
  expect_every_form_refused(points, "needs at least 3 points (2 fitted parameters + 1), got 2");
}

// Replicates at two Bond numbers are four points but fix only two values of C(Bo).
TEST(ModifiedBeverlooBond, RefusesFewerThanThreeDistinctBondNumbers) {
  std::vector<BondCoefficient> points = exact_coefficients(truths[1]);
  points.resize(2);
  points.push_back(points[0]);
  points.push_back(points[1]);
  points[2].discharge_coefficient *= 1.01;
  expect_every_form_refused(points, "needs at least 3 distinct Bond numbers, got 2");
}

TEST(ModifiedBeverlooBond, RefusesNegativeBondNumbersAndNonPositiveCoefficients) {
  std::vector<BondCoefficient> points = exact_coefficients(truths[0]);
  points[1].bond_number = -0.5;
  expect_every_form_refused(points, "point 1 has Bond number -0.5; Bond numbers must be finite");
  points = exact_coefficients(truths[0]);
  points[4].discharge_coefficient = 0.0;
  expect_every_form_refused(points,
                            "point 4 has discharge coefficient 0; every C must be finite and > 0");
}

}  // namespace
