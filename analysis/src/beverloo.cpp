#include "analysis/beverloo.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string_view>
#include <utility>

#include "analysis/discharge_rate.hpp"
#include "analysis/statistics.hpp"
#include "levenberg_marquardt.hpp"
#include "text/number_text.hpp"

namespace analysis {
namespace {

constexpr std::size_t fitted_parameter_count = 2;  // C and k
// Outlet widths closer than this, relative, are one width: they constrain k no more than one.
constexpr double same_width_relative_tolerance = 1e-9;
// Converged when the Gauss-Newton step changes C (relative) and k (in diameters, absolute for
// |k| < 1) by less than this: the test that ends fits of near-exact data.
constexpr double step_tolerance = 1e-10;

BeverlooFitOutcome refuse(std::string_view reason) {
  return BeverlooFitOutcome{std::nullopt, "Beverloo fit refused: " + std::string(reason)};
}

// Points as vectors, each row weighted by the square root of its least-squares weight.
struct WeightedData {
  Eigen::VectorXd outlet_widths_m;
  Eigen::VectorXd rates_kg_s;
  Eigen::VectorXd sqrt_weights;  // 1/se (s/kg), or 1 for an unweighted fit
  bool weighted = false;
};

// The law extended by zero flow for W_o <= k d. The extension is continuously differentiable, so
// the iteration may wander there and come back; a solution that stays there is refused later.
Model<2> slot_rate_model(const Eigen::VectorXd& outlet_widths_m, double rate_prefactor_kg_s_m1_5,
                         double particle_diameter_m) {
  return [&outlet_widths_m, rate_prefactor_kg_s_m1_5, particle_diameter_m](
             const Eigen::Vector2d& parameters, Eigen::Index point) {
    const double discharge_coefficient = parameters[0];
    const double empty_annulus_coefficient = parameters[1];
    const double open_width_m =
        outlet_widths_m[point] - empty_annulus_coefficient * particle_diameter_m;
    ModelPoint<2> rate_kg_s;
    if (open_width_m > 0.0) {
      const double root_width = std::sqrt(open_width_m);
      const double d_rate_d_c = rate_prefactor_kg_s_m1_5 * open_width_m * root_width;
      rate_kg_s.value = discharge_coefficient * d_rate_d_c;
      rate_kg_s.gradient = {d_rate_d_c, -1.5 * discharge_coefficient * rate_prefactor_kg_s_m1_5 *
                                            particle_diameter_m * root_width};
    }
    return rate_kg_s;
  };
}

WeightedData weighted_data(std::span<const BeverlooPoint> points) {
  const auto n = static_cast<Eigen::Index>(points.size());
  WeightedData data{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd::Ones(n), true};
  for (Eigen::Index i = 0; i < n; ++i) {
    const BeverlooPoint& point = points[static_cast<std::size_t>(i)];
    data.outlet_widths_m[i] = point.outlet_width_m;
    data.rates_kg_s[i] = point.rate_kg_s;
    const std::optional<double>& se_kg_s = point.rate_standard_error_kg_s;
    if (se_kg_s && *se_kg_s > 0.0 && std::isfinite(*se_kg_s)) {
      data.sqrt_weights[i] = 1.0 / *se_kg_s;
    } else {
      data.weighted = false;
    }
  }
  if (!data.weighted) data.sqrt_weights.setOnes();
  return data;
}

// 1 - (residual sum of squares) / (total sum of squares about the mean), both weighted as the
// fit was.
double weighted_r_squared(const WeightedData& data, double weighted_cost) {
  const Eigen::VectorXd weights = data.sqrt_weights.array().square();
  const double weighted_mean_rate_kg_s = weights.dot(data.rates_kg_s) / weights.sum();
  const double total_sum_of_squares =
      weights.dot((data.rates_kg_s.array() - weighted_mean_rate_kg_s).square().matrix());
  return 1.0 - weighted_cost / total_sum_of_squares;
}

std::optional<std::string> setup_problem(const SlotBeverlooSetup& setup) {
  const auto check = [](double value, std::string_view name,
                        std::string_view unit) -> std::optional<std::string> {
    if (value > 0.0 && std::isfinite(value)) return std::nullopt;
    return std::string(name) + " must be finite and > 0, got " + text::significant(value, 6) + " " +
           std::string(unit);
  };
  if (auto problem = check(setup.bulk_density_kg_m3, "bulk density", "kg/m^3")) return problem;
  if (auto problem = check(setup.gravity_m_s2, "gravity", "m/s^2")) return problem;
  if (auto problem = check(setup.slot_thickness_m, "slot thickness", "m")) return problem;
  return check(setup.particle_diameter_m, "particle diameter", "m");
}

std::size_t count_distinct_widths(const Eigen::VectorXd& outlet_widths_m) {
  Eigen::VectorXd sorted = outlet_widths_m;
  std::sort(sorted.begin(), sorted.end());
  std::size_t distinct = 1;
  double last_distinct_m = sorted[0];
  for (const double width_m : sorted) {
    if (width_m - last_distinct_m > same_width_relative_tolerance * width_m) {
      ++distinct;
      last_distinct_m = width_m;
    }
  }
  return distinct;
}

FittedParameter with_interval(double value, double variance, double t_quantile) {
  const double standard_error = std::sqrt(variance);
  return FittedParameter{value, standard_error, value - t_quantile * standard_error,
                         value + t_quantile * standard_error};
}

}  // namespace

double beverloo_slot_rate_kg_s(double discharge_coefficient, double empty_annulus_coefficient,
                               double outlet_width_m, const SlotBeverlooSetup& setup) {
  const double open_width_m =
      outlet_width_m - empty_annulus_coefficient * setup.particle_diameter_m;
  if (open_width_m <= 0.0) return 0.0;
  return discharge_coefficient * setup.bulk_density_kg_m3 * std::sqrt(setup.gravity_m_s2) *
         setup.slot_thickness_m * std::pow(open_width_m, 1.5);
}

double beverloo_slot_outlet_width_m(double discharge_coefficient, double empty_annulus_coefficient,
                                    double rate_kg_s, const SlotBeverlooSetup& setup) {
  const double rate_per_open_width_kg_s_m1_5 = discharge_coefficient * setup.bulk_density_kg_m3 *
                                               std::sqrt(setup.gravity_m_s2) *
                                               setup.slot_thickness_m;
  return empty_annulus_coefficient * setup.particle_diameter_m +
         std::pow(rate_kg_s / rate_per_open_width_kg_s_m1_5, 2.0 / 3.0);
}

BeverlooFitOutcome fit_beverloo_slot(std::span<const BeverlooPoint> points,
                                     const SlotBeverlooSetup& setup) {
  const std::size_t n = points.size();
  if (n < fitted_parameter_count + 1) {
    return refuse("needs at least 3 points (2 fitted parameters + 1), got " + std::to_string(n));
  }
  if (auto problem = setup_problem(setup)) return refuse(*problem);

  for (std::size_t i = 0; i < n; ++i) {
    const BeverlooPoint& point = points[i];
    if (!(point.outlet_width_m > 0.0 && std::isfinite(point.outlet_width_m))) {
      return refuse("point " + std::to_string(i) + " has outlet width " +
                    text::significant(point.outlet_width_m, 6) +
                    " m; widths must be finite and > 0");
    }
    if (!(point.rate_kg_s > 0.0 && std::isfinite(point.rate_kg_s))) {
      return refuse("point " + std::to_string(i) + " has rate " +
                    text::significant(point.rate_kg_s, 6) +
                    " kg/s; every rate must be finite and > 0 (the 3/2 law has no flow to fit at "
                    "a jammed or empty outlet)");
    }
  }
  const WeightedData data = weighted_data(points);

  const std::size_t distinct_widths = count_distinct_widths(data.outlet_widths_m);
  if (distinct_widths < fitted_parameter_count + 1) {
    return refuse("needs at least 3 distinct outlet widths, got " +
                  std::to_string(distinct_widths) + " (widths within " +
                  text::significant(same_width_relative_tolerance, 6) + " relative count as one)");
  }

  const double d_m = setup.particle_diameter_m;
  // rho_b sqrt(g) T, in kg/(s m^1.5): the rate is C times this times (W_o - k d)^(3/2).
  const double rate_prefactor_kg_s_m1_5 =
      setup.bulk_density_kg_m3 * std::sqrt(setup.gravity_m_s2) * setup.slot_thickness_m;

  // Starting point from the linearised law W^(2/3) = (C rho_b sqrt(g) T)^(2/3) (W_o - k d): a
  // straight line in W_o whose slope gives C and whose root gives k d.
  const Eigen::VectorXd linearised_rates = data.rates_kg_s.array().pow(2.0 / 3.0);
  const std::optional<LineFit> line =
      fit_line(std::span<const double>(data.outlet_widths_m.data(), n),
               std::span<const double>(linearised_rates.data(), n));
  if (!line || !(line->slope > 0.0)) {
    return refuse("the rate does not grow with the outlet width (slope of W^(2/3) against W_o is " +
                  text::significant(line ? line->slope : 0.0, 6) +
                  " (kg/s)^(2/3)/m), so the 3/2 law cannot fit");
  }
  const Eigen::Vector2d starting_parameters{std::pow(line->slope, 1.5) / rate_prefactor_kg_s_m1_5,
                                            -line->intercept / (line->slope * d_m)};

  const auto step_is_negligible = [](const Eigen::Vector2d& gauss_newton_step,
                                     const WeightedLeastSquaresState<2>& state) {
    return std::abs(gauss_newton_step[0]) <= step_tolerance * std::abs(state.parameters[0]) &&
           std::abs(gauss_newton_step[1]) <=
               step_tolerance * std::max(1.0, std::abs(state.parameters[1]));
  };
  const LeastSquaresMinimum<2> minimum = minimise_weighted_least_squares<2>(
      slot_rate_model(data.outlet_widths_m, rate_prefactor_kg_s_m1_5, d_m), data.rates_kg_s,
      data.sqrt_weights, starting_parameters, step_is_negligible);
  const WeightedLeastSquaresState<2>& solution = minimum.state;
  if (!minimum.converged) {
    return refuse("the least-squares iteration did not converge (last C = " +
                  text::significant(solution.parameters[0], 6) +
                  ", k = " + text::significant(solution.parameters[1], 6) + ")");
  }

  const double discharge_coefficient = solution.parameters[0];
  const double empty_annulus_coefficient = solution.parameters[1];
  for (std::size_t i = 0; i < n; ++i) {
    const double width_m = data.outlet_widths_m[static_cast<Eigen::Index>(i)];
    if (width_m - empty_annulus_coefficient * d_m <= 0.0) {
      return refuse(
          "the least-squares solution (C = " + text::significant(discharge_coefficient, 6) +
          ", k = " + text::significant(empty_annulus_coefficient, 6) + ") puts point " +
          std::to_string(i) + " (W_o = " + text::significant(width_m, 6) +
          " m) at or below k d = " + text::significant(empty_annulus_coefficient * d_m, 6) +
          " m, outside the law's domain");
    }
  }

  if (!minimum.covariance) {
    return refuse("C and k cannot be separated by these outlet widths (singular normal matrix)");
  }
  const Eigen::Matrix2d& covariance = *minimum.covariance;
  const std::size_t degrees_of_freedom = n - fitted_parameter_count;
  const double t_quantile = student_t_quantile(0.975, static_cast<double>(degrees_of_freedom));

  BeverlooFit fit;
  fit.discharge_coefficient = with_interval(discharge_coefficient, covariance(0, 0), t_quantile);
  fit.empty_annulus_coefficient =
      with_interval(empty_annulus_coefficient, covariance(1, 1), t_quantile);
  fit.coefficient_covariance = covariance(0, 1);
  fit.points = n;
  fit.degrees_of_freedom = degrees_of_freedom;
  fit.weighted = data.weighted;
  fit.residuals_kg_s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto index = static_cast<Eigen::Index>(i);
    fit.residuals_kg_s[i] = solution.weighted_residuals[index] / data.sqrt_weights[index];
    fit.sum_squared_residuals_kg2_s2 += fit.residuals_kg_s[i] * fit.residuals_kg_s[i];
  }
  fit.r_squared = weighted_r_squared(data, solution.cost);
  return BeverlooFitOutcome{std::move(fit), ""};
}

BeverlooFreeExponentFitOutcome fit_beverloo_slot_free_exponent(
    std::span<const BeverlooPoint> points, const SlotBeverlooSetup& setup,
    const BeverlooFitOutcome& three_halves) {
  const auto refuse_free = [](const std::string& reason) {
    return BeverlooFreeExponentFitOutcome{std::nullopt,
                                          "free-exponent Beverloo fit refused: " + reason};
  };
  if (!three_halves.fit)
    return refuse_free("it starts from the 3/2 fit, and " + three_halves.error);
  const WeightedData data = weighted_data(points);
  constexpr std::size_t free_parameter_count = 3;  // C, k and n
  const std::size_t distinct_widths = count_distinct_widths(data.outlet_widths_m);
  if (distinct_widths < free_parameter_count + 1) {
    return refuse_free("needs at least 4 distinct outlet widths (3 fitted parameters + 1), got " +
                       std::to_string(distinct_widths));
  }
  const double d_m = setup.particle_diameter_m;
  const double rate_prefactor_kg_s_m1_5 =
      setup.bulk_density_kg_m3 * std::sqrt(setup.gravity_m_s2) * setup.slot_thickness_m;
  // W = C P d^(3/2 - n) u^n = C P d^(3/2) (u/d)^n with u = W_o - k d: dW/dn = W ln(u/d).
  const Model<3> model = [&data, rate_prefactor_kg_s_m1_5, d_m](const ParameterVector<3>& p,
                                                                Eigen::Index point) {
    const double discharge_coefficient = p[0], empty_annulus_coefficient = p[1], exponent = p[2];
    const double open_width_m = data.outlet_widths_m[point] - empty_annulus_coefficient * d_m;
    ModelPoint<3> rate_kg_s;
    if (open_width_m > 0.0) {
      const double open_widths_in_d = open_width_m / d_m;
      const double d_rate_d_c =
          rate_prefactor_kg_s_m1_5 * d_m * std::sqrt(d_m) * std::pow(open_widths_in_d, exponent);
      rate_kg_s.value = discharge_coefficient * d_rate_d_c;
      rate_kg_s.gradient = {d_rate_d_c, -exponent * rate_kg_s.value / open_widths_in_d,
                            rate_kg_s.value * std::log(open_widths_in_d)};
    }
    return rate_kg_s;
  };
  const auto step_is_negligible = [](const ParameterVector<3>& step,
                                     const WeightedLeastSquaresState<3>& state) {
    return std::abs(step[0]) <= step_tolerance * std::abs(state.parameters[0]) &&
           std::abs(step[1]) <= step_tolerance * std::max(1.0, std::abs(state.parameters[1])) &&
           std::abs(step[2]) <= step_tolerance * std::max(1.0, std::abs(state.parameters[2]));
  };
  const ParameterVector<3> start{three_halves.fit->discharge_coefficient.value,
                                 three_halves.fit->empty_annulus_coefficient.value, 1.5};
  const LeastSquaresMinimum<3> minimum = minimise_weighted_least_squares<3>(
      model, data.rates_kg_s, data.sqrt_weights, start, step_is_negligible);
  const ParameterVector<3>& solution = minimum.state.parameters;
  if (!minimum.converged) {
    return refuse_free("the least-squares iteration did not converge (last C = " +
                       text::significant(solution[0], 6) +
                       ", k = " + text::significant(solution[1], 6) +
                       ", n = " + text::significant(solution[2], 6) + "): these " +
                       std::to_string(distinct_widths) +
                       " widths let C, k and n trade off; more widths, or a wider range of "
                       "them, pin n down");
  }
  for (Eigen::Index i = 0; i < data.outlet_widths_m.size(); ++i) {
    if (data.outlet_widths_m[i] - solution[1] * d_m <= 0.0) {
      return refuse_free("the least-squares solution (k = " + text::significant(solution[1], 6) +
                         ") puts point " + std::to_string(i) +
                         " at or below k d, outside the law's domain");
    }
  }
  if (!minimum.covariance) {
    return refuse_free(
        "C, k and n cannot be separated by these outlet widths (singular normal matrix)");
  }
  const Eigen::Matrix3d& covariance = *minimum.covariance;
  const std::size_t degrees_of_freedom = points.size() - free_parameter_count;
  const double t_quantile = student_t_quantile(0.975, static_cast<double>(degrees_of_freedom));
  BeverlooFreeExponentFit fit;
  fit.discharge_coefficient = with_interval(solution[0], covariance(0, 0), t_quantile);
  fit.empty_annulus_coefficient = with_interval(solution[1], covariance(1, 1), t_quantile);
  fit.exponent = with_interval(solution[2], covariance(2, 2), t_quantile);
  fit.r_squared = weighted_r_squared(data, minimum.state.cost);
  fit.points = points.size();
  fit.degrees_of_freedom = degrees_of_freedom;
  fit.weighted = data.weighted;
  return BeverlooFreeExponentFitOutcome{std::move(fit), ""};
}

}  // namespace analysis
