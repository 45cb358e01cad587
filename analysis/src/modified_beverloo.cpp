#include "analysis/modified_beverloo.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "analysis/statistics.hpp"
#include "levenberg_marquardt.hpp"
#include "text/number_text.hpp"

namespace analysis {
namespace {

constexpr std::size_t bond_form_parameter_count = 2;  // C0 and a, Bo_c or n
// Bond numbers closer than this times max(1, |Bo|) are one Bo: they constrain the form's shape no
// more than one. (Bo = 0 is a common value, so a purely relative tolerance would not do.)
constexpr double same_bond_tolerance = 1e-9;
// Converged when the Gauss-Newton step would change the fitted curve by less than this fraction
// of its length: the test that ends fits of near-exact data.
constexpr double step_tolerance = 1e-10;

bool finite_positive(double value) {
  return value > 0.0 && std::isfinite(value);
}

FittedParameter with_interval(double value, double standard_error, double t_quantile) {
  return FittedParameter{value, standard_error, value - t_quantile * standard_error,
                         value + t_quantile * standard_error};
}

// ---- Stage 1 ----

DischargeCoefficientFitOutcome refuse_coefficient(std::string_view reason) {
  return DischargeCoefficientFitOutcome{
      std::nullopt, "discharge coefficient fit refused: " + std::string(reason)};
}

std::optional<std::string> setup_problem(const SlotBeverlooSetup& setup) {
  const auto check = [](double value, std::string_view name,
                        std::string_view unit) -> std::optional<std::string> {
    if (finite_positive(value)) return std::nullopt;
    return std::string(name) + " must be finite and > 0, got " + text::significant(value, 6) + " " +
           std::string(unit);
  };
  if (auto problem = check(setup.bulk_density_kg_m3, "bulk density", "kg/m^3")) return problem;
  if (auto problem = check(setup.gravity_m_s2, "gravity", "m/s^2")) return problem;
  if (auto problem = check(setup.slot_thickness_m, "slot thickness", "m")) return problem;
  return check(setup.particle_diameter_m, "particle diameter", "m");
}

// ---- Stage 2 ----

// The form as fitted: C(Bo) and its derivatives with respect to the two fitted parameters. The
// exponential is fitted in the decay rate 1/Bo_c rather than Bo_c.
ModelPoint<2> evaluate_form(CoefficientBondForm form, const Eigen::Vector2d& parameters,
                            double bond_number) {
  const double dry_coefficient = parameters[0];
  switch (form) {
    case CoefficientBondForm::linear: {
      return {dry_coefficient + parameters[1] * bond_number, {1.0, bond_number}};
    }
    case CoefficientBondForm::exponential: {
      const double decay = std::exp(-parameters[1] * bond_number);
      return {dry_coefficient * decay, {decay, -dry_coefficient * bond_number * decay}};
    }
    case CoefficientBondForm::power_law: {
      const double log_one_plus_bond = std::log1p(bond_number);
      const double decay = std::exp(-parameters[1] * log_one_plus_bond);
      return {dry_coefficient * decay, {decay, -dry_coefficient * log_one_plus_bond * decay}};
    }
  }
  return {};
}

struct BondData {
  Eigen::VectorXd bond_numbers;
  Eigen::VectorXd coefficients;
  Eigen::VectorXd sqrt_weights;  // 1/se, or 1 for an unweighted fit
  bool weighted = false;
};

// Weighted least-squares line y = intercept + slope x, as (intercept, slope).
Eigen::Vector2d weighted_line(const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                              const Eigen::VectorXd& weights) {
  Eigen::MatrixX2d design(x.size(), 2);
  design.col(0).setOnes();
  design.col(1) = x;
  const Eigen::Matrix2d normal = design.transpose() * weights.asDiagonal() * design;
  return normal.ldlt().solve(design.transpose() * weights.asDiagonal() * y);
}

// The starting point from the data. The exponential and power law are straight lines in ln C,
// whose standard error is se(C) / C, hence the weights w C^2 there.
Eigen::Vector2d starting_parameters(CoefficientBondForm form, const BondData& data) {
  const Eigen::VectorXd weights = data.sqrt_weights.array().square();
  if (form == CoefficientBondForm::linear) {
    return weighted_line(data.bond_numbers, data.coefficients, weights);
  }
  const Eigen::VectorXd log_coefficients = data.coefficients.array().log();
  const Eigen::VectorXd log_weights = weights.array() * data.coefficients.array().square();
  const Eigen::VectorXd abscissa = form == CoefficientBondForm::exponential
                                       ? Eigen::VectorXd(data.bond_numbers)
                                       : Eigen::VectorXd(data.bond_numbers.array().log1p());
  const Eigen::Vector2d line = weighted_line(abscissa, log_coefficients, log_weights);
  // ln C = ln C0 - (1/Bo_c) Bo, or ln C = ln C0 - n ln(1 + Bo).
  return {std::exp(line[0]), -line[1]};
}

std::size_t count_distinct_bond_numbers(Eigen::VectorXd bond_numbers) {
  std::sort(bond_numbers.begin(), bond_numbers.end());
  std::size_t distinct = 1;
  double last_distinct = bond_numbers[0];
  for (const double bond_number : bond_numbers) {
    if (bond_number - last_distinct > same_bond_tolerance * std::max(1.0, bond_number)) {
      ++distinct;
      last_distinct = bond_number;
    }
  }
  return distinct;
}

// Why no form can be fitted to these points, if so.
std::optional<std::string> common_problem(std::span<const BondCoefficient> points,
                                          const BondData& data) {
  const std::size_t n = points.size();
  if (n < bond_form_parameter_count + 1) {
    return "needs at least 3 points (2 fitted parameters + 1), got " + std::to_string(n);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const BondCoefficient& point = points[i];
    if (!(point.bond_number >= 0.0 && std::isfinite(point.bond_number))) {
      return "point " + std::to_string(i) + " has Bond number " +
             text::significant(point.bond_number, 6) + "; Bond numbers must be finite and >= 0";
    }
    if (!finite_positive(point.discharge_coefficient)) {
      return "point " + std::to_string(i) + " has discharge coefficient " +
             text::significant(point.discharge_coefficient, 6) + "; every C must be finite and > 0";
    }
  }
  const std::size_t distinct = count_distinct_bond_numbers(data.bond_numbers);
  if (distinct < bond_form_parameter_count + 1) {
    return "needs at least 3 distinct Bond numbers, got " + std::to_string(distinct) +
           " (Bond numbers within " + text::significant(same_bond_tolerance, 6) +
           " x max(1, Bo) count as one)";
  }
  return std::nullopt;
}

// Levenberg-Marquardt on C itself, from the form's starting point.
LeastSquaresMinimum<2> minimise(CoefficientBondForm form, const Eigen::Vector2d& start,
                                const BondData& data) {
  const auto form_at_point = [form, &data](const Eigen::Vector2d& parameters, Eigen::Index point) {
    return evaluate_form(form, parameters, data.bond_numbers[point]);
  };
  const auto step_is_negligible = [](const Eigen::Vector2d& gauss_newton_step,
                                     const WeightedLeastSquaresState<2>& state) {
    return (state.weighted_jacobian * gauss_newton_step).norm() <=
           step_tolerance * state.weighted_model.norm();
  };
  return minimise_weighted_least_squares<2>(form_at_point, data.coefficients, data.sqrt_weights,
                                            start, step_is_negligible);
}

CoefficientBondCandidate fit_form(CoefficientBondForm form, const BondData& data) {
  CoefficientBondCandidate candidate{form, std::nullopt, ""};
  const auto refuse = [&candidate](std::string_view reason) {
    candidate.error =
        std::string(to_string(candidate.form)) + " form refused: " + std::string(reason);
    return candidate;
  };
  const Eigen::Vector2d start = starting_parameters(form, data);
  if (!start.allFinite()) return refuse("no starting point could be derived from the data");
  const LeastSquaresMinimum<2> minimum = minimise(form, start, data);
  if (!minimum.converged) {
    return refuse("the least-squares iteration did not converge (started from C0 = " +
                  text::significant(start[0], 6) + ", " + std::string(bond_parameter_symbol(form)) +
                  (form == CoefficientBondForm::exponential ? " = 1/" : " = ") +
                  text::significant(start[1], 6) + ")");
  }
  const WeightedLeastSquaresState<2>& solution = minimum.state;
  const Eigen::Vector2d& parameters = solution.parameters;
  if (form == CoefficientBondForm::exponential && !(parameters[1] > 0.0)) {
    return refuse("C does not decay with Bo: the best decay rate 1/Bo_c is " +
                  text::significant(parameters[1], 6) + " <= 0");
  }
  if (!minimum.covariance) {
    return refuse("C0 and " + std::string(bond_parameter_symbol(form)) +
                  " cannot be separated by these Bond numbers (singular normal matrix)");
  }

  const std::size_t n = static_cast<std::size_t>(data.coefficients.size());
  const std::size_t degrees_of_freedom = n - bond_form_parameter_count;
  const Eigen::Matrix2d& covariance = *minimum.covariance;
  const double t_quantile = student_t_quantile(0.975, static_cast<double>(degrees_of_freedom));

  CoefficientBondFit fit;
  fit.dry_coefficient = with_interval(parameters[0], std::sqrt(covariance(0, 0)), t_quantile);
  if (form == CoefficientBondForm::exponential) {
    // Bo_c = 1/r: d(Bo_c)/dr = -Bo_c^2, the delta method for both moments.
    const double decay_bond_number = 1.0 / parameters[1];
    const double d_bond_parameter = -decay_bond_number * decay_bond_number;
    fit.bond_parameter = with_interval(decay_bond_number,
                                       std::sqrt(covariance(1, 1)) * -d_bond_parameter, t_quantile);
    fit.parameter_covariance = covariance(0, 1) * d_bond_parameter;
  } else {
    fit.bond_parameter = with_interval(parameters[1], std::sqrt(covariance(1, 1)), t_quantile);
    fit.parameter_covariance = covariance(0, 1);
  }
  fit.residuals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto index = static_cast<Eigen::Index>(i);
    fit.residuals[i] = solution.weighted_residuals[index] / data.sqrt_weights[index];
    fit.sum_squared_residuals += fit.residuals[i] * fit.residuals[i];
  }
  fit.weighted_sum_squared_residuals = solution.cost;
  const double mean_point_variance =
      data.weighted ? (1.0 / data.sqrt_weights.array().square()).mean() : 1.0;
  fit.new_point_variance =
      solution.cost / static_cast<double>(degrees_of_freedom) * mean_point_variance;
  const double points = static_cast<double>(n);
  fit.aic = solution.cost > 0.0
                ? points * std::log(solution.cost / points) + 2.0 * bond_form_parameter_count
                : -std::numeric_limits<double>::infinity();
  fit.points = n;
  fit.degrees_of_freedom = degrees_of_freedom;
  fit.weighted = data.weighted;
  fit.iterations = minimum.iterations;
  candidate.fit = std::move(fit);
  return candidate;
}

}  // namespace

DischargeCoefficientFitOutcome fit_discharge_coefficient(std::span<const BeverlooPoint> points,
                                                         const SlotBeverlooSetup& setup,
                                                         double empty_annulus_coefficient) {
  const std::size_t n = points.size();
  if (n < 2) {
    return refuse_coefficient("needs at least 2 points (1 fitted parameter + 1), got " +
                              std::to_string(n));
  }
  if (auto problem = setup_problem(setup)) return refuse_coefficient(*problem);
  if (!std::isfinite(empty_annulus_coefficient)) {
    return refuse_coefficient("the empty-annulus coefficient k must be finite, got " +
                              text::significant(empty_annulus_coefficient, 6));
  }

  const double annulus_m = empty_annulus_coefficient * setup.particle_diameter_m;
  // rho_b sqrt(g) T, in kg/(s m^1.5).
  const double rate_prefactor_kg_s_m1_5 =
      setup.bulk_density_kg_m3 * std::sqrt(setup.gravity_m_s2) * setup.slot_thickness_m;
  // The law is W = C x; x in kg/s is the rate at C = 1.
  Eigen::VectorXd unit_coefficient_rates_kg_s(n);
  Eigen::VectorXd rates_kg_s(n);
  Eigen::VectorXd sqrt_weights = Eigen::VectorXd::Ones(n);
  bool weighted = true;
  for (std::size_t i = 0; i < n; ++i) {
    const BeverlooPoint& point = points[i];
    const auto index = static_cast<Eigen::Index>(i);
    if (!finite_positive(point.outlet_width_m)) {
      return refuse_coefficient("point " + std::to_string(i) + " has outlet width " +
                                text::significant(point.outlet_width_m, 6) +
                                " m; widths must be finite and > 0");
    }
    if (!finite_positive(point.rate_kg_s)) {
      return refuse_coefficient(
          "point " + std::to_string(i) + " has rate " + text::significant(point.rate_kg_s, 6) +
          " kg/s; every rate must be finite and > 0 (the 3/2 law has no flow to fit at a jammed "
          "or empty outlet)");
    }
    const double open_width_m = point.outlet_width_m - annulus_m;
    if (!(open_width_m > 0.0)) {
      return refuse_coefficient("point " + std::to_string(i) +
                                " (W_o = " + text::significant(point.outlet_width_m, 6) +
                                " m) is at or below k d = " + text::significant(annulus_m, 6) +
                                " m (k = " + text::significant(empty_annulus_coefficient, 6) +
                                "), where the law has no flow");
    }
    unit_coefficient_rates_kg_s[index] =
        rate_prefactor_kg_s_m1_5 * open_width_m * std::sqrt(open_width_m);
    rates_kg_s[index] = point.rate_kg_s;
    const std::optional<double>& se_kg_s = point.rate_standard_error_kg_s;
    if (se_kg_s && finite_positive(*se_kg_s)) {
      sqrt_weights[index] = 1.0 / *se_kg_s;
    } else {
      weighted = false;
    }
  }
  if (!weighted) sqrt_weights.setOnes();

  const Eigen::VectorXd weights = sqrt_weights.array().square();
  const double weighted_x_squared =
      weights.dot(unit_coefficient_rates_kg_s.cwiseProduct(unit_coefficient_rates_kg_s));
  const double discharge_coefficient =
      weights.dot(unit_coefficient_rates_kg_s.cwiseProduct(rates_kg_s)) / weighted_x_squared;

  DischargeCoefficientFit fit;
  fit.empty_annulus_coefficient = empty_annulus_coefficient;
  fit.points = n;
  fit.degrees_of_freedom = n - 1;
  fit.weighted = weighted;
  fit.residuals_kg_s.resize(n);
  double weighted_sum_squared_residuals = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto index = static_cast<Eigen::Index>(i);
    const double residual_kg_s =
        rates_kg_s[index] - discharge_coefficient * unit_coefficient_rates_kg_s[index];
    fit.residuals_kg_s[i] = residual_kg_s;
    fit.sum_squared_residuals_kg2_s2 += residual_kg_s * residual_kg_s;
    weighted_sum_squared_residuals += weights[index] * residual_kg_s * residual_kg_s;
  }
  const double residual_variance =
      weighted_sum_squared_residuals / static_cast<double>(fit.degrees_of_freedom);
  const double t_quantile = student_t_quantile(0.975, static_cast<double>(fit.degrees_of_freedom));
  fit.discharge_coefficient = with_interval(
      discharge_coefficient, std::sqrt(residual_variance / weighted_x_squared), t_quantile);

  const double weighted_mean_rate_kg_s = weights.dot(rates_kg_s) / weights.sum();
  const double total_sum_of_squares =
      weights.dot((rates_kg_s.array() - weighted_mean_rate_kg_s).square().matrix());
  if (total_sum_of_squares > 0.0) {
    fit.r_squared = 1.0 - weighted_sum_squared_residuals / total_sum_of_squares;
  }
  return DischargeCoefficientFitOutcome{std::move(fit), ""};
}

std::string_view to_string(CoefficientBondForm form) {
  switch (form) {
    case CoefficientBondForm::linear:
      return "linear";
    case CoefficientBondForm::exponential:
      return "exponential";
    case CoefficientBondForm::power_law:
      return "power_law";
  }
  return "unknown";
}

std::optional<CoefficientBondForm> parse_coefficient_bond_form(std::string_view text) {
  for (const CoefficientBondForm form : all_coefficient_bond_forms) {
    if (text == to_string(form)) return form;
  }
  return std::nullopt;
}

std::string_view bond_parameter_symbol(CoefficientBondForm form) {
  switch (form) {
    case CoefficientBondForm::linear:
      return "a";
    case CoefficientBondForm::exponential:
      return "Bo_c";
    case CoefficientBondForm::power_law:
      return "n";
  }
  return "unknown";
}

double coefficient_at_bond(CoefficientBondForm form, double dry_coefficient, double bond_parameter,
                           double bond_number) {
  switch (form) {
    case CoefficientBondForm::linear:
      return dry_coefficient + bond_parameter * bond_number;
    case CoefficientBondForm::exponential:
      return dry_coefficient * std::exp(-bond_number / bond_parameter);
    case CoefficientBondForm::power_law:
      return dry_coefficient * std::pow(1.0 + bond_number, -bond_parameter);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

CoefficientEstimate coefficient_on_curve(CoefficientBondForm form, const CoefficientBondFit& fit,
                                         double bond_number) {
  const double dry_coefficient = fit.dry_coefficient.value;
  const double bond_parameter = fit.bond_parameter.value;
  const double value = coefficient_at_bond(form, dry_coefficient, bond_parameter, bond_number);
  // dC/dC0 is C/C0 in the two multiplicative forms; dC/d(second parameter) is in the parameter as
  // reported.
  double d_dry = value / dry_coefficient;
  double d_bond_parameter = 0;
  switch (form) {
    case CoefficientBondForm::linear:
      d_dry = 1.0;
      d_bond_parameter = bond_number;
      break;
    case CoefficientBondForm::exponential:
      d_bond_parameter = value * bond_number / (bond_parameter * bond_parameter);
      break;
    case CoefficientBondForm::power_law:
      d_bond_parameter = -value * std::log1p(bond_number);
      break;
  }
  const double se_dry = fit.dry_coefficient.standard_error;
  const double se_bond = fit.bond_parameter.standard_error;
  const double variance = d_dry * d_dry * se_dry * se_dry +
                          2.0 * d_dry * d_bond_parameter * fit.parameter_covariance +
                          d_bond_parameter * d_bond_parameter * se_bond * se_bond;
  return {value, std::sqrt(std::max(0.0, variance))};
}

CoefficientBondFitOutcome fit_coefficient_vs_bond(std::span<const BondCoefficient> points,
                                                  std::optional<CoefficientBondForm> forced_form) {
  const std::size_t n = points.size();
  BondData data{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd::Ones(n), true};
  for (std::size_t i = 0; i < n; ++i) {
    const auto index = static_cast<Eigen::Index>(i);
    data.bond_numbers[index] = points[i].bond_number;
    data.coefficients[index] = points[i].discharge_coefficient;
    const std::optional<double>& se = points[i].discharge_coefficient_standard_error;
    if (se && finite_positive(*se)) {
      data.sqrt_weights[index] = 1.0 / *se;
    } else {
      data.weighted = false;
    }
  }
  if (!data.weighted) data.sqrt_weights.setOnes();

  CoefficientBondFitOutcome outcome;
  const std::optional<std::string> problem = common_problem(points, data);
  for (const CoefficientBondForm form : all_coefficient_bond_forms) {
    if (problem) {
      outcome.candidates.push_back(
          {form, std::nullopt, std::string(to_string(form)) + " form refused: " + *problem});
    } else {
      outcome.candidates.push_back(fit_form(form, data));
    }
  }

  if (forced_form) {
    const auto index = static_cast<std::size_t>(*forced_form);
    const CoefficientBondCandidate& candidate = outcome.candidates[index];
    if (candidate.fit) {
      outcome.selected = index;
    } else {
      outcome.error = "C(Bo) fit refused: " + candidate.error;
    }
    return outcome;
  }
  std::string errors;
  for (std::size_t index = 0; index < outcome.candidates.size(); ++index) {
    const CoefficientBondCandidate& candidate = outcome.candidates[index];
    if (!candidate.fit) {
      errors += (errors.empty() ? "" : "; ") + candidate.error;
    } else if (!outcome.selected ||
               candidate.fit->aic < outcome.candidates[*outcome.selected].fit->aic) {
      outcome.selected = index;
    }
  }
  if (outcome.selected) {
    outcome.selected_by_aic = true;
  } else {
    outcome.error = "C(Bo) fit refused, every form: " + errors;
  }
  return outcome;
}

}  // namespace analysis
