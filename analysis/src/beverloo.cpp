#include "analysis/beverloo.hpp"
#include "message_number.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string_view>
#include <utility>

#include "analysis/discharge_rate.hpp"
#include "analysis/statistics.hpp"

namespace analysis {
namespace {

constexpr std::size_t fitted_parameter_count = 2;  // C and k
// Outlet widths closer than this, relative, are one width: they constrain k no more than one.
constexpr double same_width_relative_tolerance = 1e-9;
// Converged when the Gauss-Newton step changes C (relative) and k (in diameters, absolute for
// |k| < 1) by less than this: the test that ends fits of near-exact data.
constexpr double step_tolerance = 1e-10;
// Or when that step would move the parameters by less than this many standard errors. Noisy data
// need this test: along the valley of strongly correlated C and k the cost is too flat for double
// precision to locate its minimum to 1e-10, but there the remaining step is statistically nil.
constexpr double step_in_standard_errors_tolerance = 1e-6;
constexpr int max_iterations = 200;
// Levenberg-Marquardt damping: past this the step is pure, vanishing gradient descent and no
// further progress is possible.
constexpr double max_damping = 1e15;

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

struct Evaluation {
  Eigen::VectorXd weighted_residuals;  // sqrt(w) (observed - model)
  Eigen::MatrixX2d weighted_jacobian;  // sqrt(w) d(model)/d(C, k)
  double cost = 0;                     // sum of weighted_residuals squared
};

// The law extended by zero flow for W_o <= k d. The extension is continuously differentiable, so
// the iteration may wander there and come back; a solution that stays there is refused later.
Evaluation evaluate(const Eigen::Vector2d& parameters, const WeightedData& data,
                    double rate_prefactor_kg_s_m1_5, double particle_diameter_m) {
  const double discharge_coefficient = parameters[0];
  const double empty_annulus_coefficient = parameters[1];
  const Eigen::Index n = data.rates_kg_s.size();
  Evaluation evaluation{Eigen::VectorXd(n), Eigen::MatrixX2d(n, 2), 0.0};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double open_width_m =
        data.outlet_widths_m[i] - empty_annulus_coefficient * particle_diameter_m;
    double model_kg_s = 0.0;
    double d_model_d_c = 0.0;
    double d_model_d_k = 0.0;
    if (open_width_m > 0.0) {
      const double root_width = std::sqrt(open_width_m);
      d_model_d_c = rate_prefactor_kg_s_m1_5 * open_width_m * root_width;
      model_kg_s = discharge_coefficient * d_model_d_c;
      d_model_d_k = -1.5 * discharge_coefficient * rate_prefactor_kg_s_m1_5 * particle_diameter_m *
                    root_width;
    }
    evaluation.weighted_residuals[i] = data.sqrt_weights[i] * (data.rates_kg_s[i] - model_kg_s);
    evaluation.weighted_jacobian(i, 0) = data.sqrt_weights[i] * d_model_d_c;
    evaluation.weighted_jacobian(i, 1) = data.sqrt_weights[i] * d_model_d_k;
  }
  evaluation.cost = evaluation.weighted_residuals.squaredNorm();
  return evaluation;
}

std::optional<std::string> setup_problem(const SlotBeverlooSetup& setup) {
  const auto check = [](double value, std::string_view name,
                        std::string_view unit) -> std::optional<std::string> {
    if (value > 0.0 && std::isfinite(value)) return std::nullopt;
    return std::string(name) + " must be finite and > 0, got " + format_number(value) + " " +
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

BeverlooFitOutcome fit_beverloo_slot(std::span<const BeverlooPoint> points,
                                     const SlotBeverlooSetup& setup) {
  const std::size_t n = points.size();
  if (n < fitted_parameter_count + 1) {
    return refuse("needs at least 3 points (2 fitted parameters + 1), got " + std::to_string(n));
  }
  if (auto problem = setup_problem(setup)) return refuse(*problem);

  WeightedData data{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd::Ones(n), true};
  for (std::size_t i = 0; i < n; ++i) {
    const BeverlooPoint& point = points[i];
    if (!(point.outlet_width_m > 0.0 && std::isfinite(point.outlet_width_m))) {
      return refuse("point " + std::to_string(i) + " has outlet width " +
                    format_number(point.outlet_width_m) + " m; widths must be finite and > 0");
    }
    if (!(point.rate_kg_s > 0.0 && std::isfinite(point.rate_kg_s))) {
      return refuse("point " + std::to_string(i) + " has rate " + format_number(point.rate_kg_s) +
                    " kg/s; every rate must be finite and > 0 (the 3/2 law has no flow to fit at "
                    "a jammed or empty outlet)");
    }
    const auto index = static_cast<Eigen::Index>(i);
    data.outlet_widths_m[index] = point.outlet_width_m;
    data.rates_kg_s[index] = point.rate_kg_s;
    const std::optional<double>& se_kg_s = point.rate_standard_error_kg_s;
    if (se_kg_s && *se_kg_s > 0.0 && std::isfinite(*se_kg_s)) {
      data.sqrt_weights[index] = 1.0 / *se_kg_s;
    } else {
      data.weighted = false;
    }
  }
  if (!data.weighted) data.sqrt_weights.setOnes();

  const std::size_t distinct_widths = count_distinct_widths(data.outlet_widths_m);
  if (distinct_widths < fitted_parameter_count + 1) {
    return refuse("needs at least 3 distinct outlet widths, got " +
                  std::to_string(distinct_widths) + " (widths within " +
                  format_number(same_width_relative_tolerance) + " relative count as one)");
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
                  format_number(line ? line->slope : 0.0) +
                  " (kg/s)^(2/3)/m), so the 3/2 law cannot fit");
  }
  Eigen::Vector2d parameters{std::pow(line->slope, 1.5) / rate_prefactor_kg_s_m1_5,
                             -line->intercept / (line->slope * d_m)};

  // Levenberg-Marquardt with Marquardt's diagonal scaling, which makes the damping indifferent to
  // the very different scales of dW/dC and dW/dk.
  Evaluation current = evaluate(parameters, data, rate_prefactor_kg_s_m1_5, d_m);
  double damping = 1e-3;
  bool converged = false;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const Eigen::Matrix2d normal =
        current.weighted_jacobian.transpose() * current.weighted_jacobian;
    const Eigen::Vector2d gradient =
        current.weighted_jacobian.transpose() * current.weighted_residuals;
    // The undamped step measures the distance to the minimum; a damped one is short by design.
    const Eigen::Vector2d gauss_newton_step = normal.ldlt().solve(gradient);
    if (!gauss_newton_step.allFinite()) break;
    const bool step_negligible =
        std::abs(gauss_newton_step[0]) <= step_tolerance * std::abs(parameters[0]) &&
        std::abs(gauss_newton_step[1]) <= step_tolerance * std::max(1.0, std::abs(parameters[1]));
    // step' H step is the cost the step would remove; divided by the residual variance
    // cost / (n - 2) it is the step's squared length in standard errors.
    const bool step_within_noise =
        gauss_newton_step.dot(gradient) * static_cast<double>(n - fitted_parameter_count) <=
        step_in_standard_errors_tolerance * step_in_standard_errors_tolerance * current.cost;
    if (step_negligible || step_within_noise) {
      converged = true;
      break;
    }
    while (damping <= max_damping) {
      Eigen::Matrix2d damped = normal;
      damped.diagonal() += damping * normal.diagonal();
      const Eigen::Vector2d trial_parameters = parameters + damped.ldlt().solve(gradient);
      if (trial_parameters.allFinite()) {
        Evaluation trial = evaluate(trial_parameters, data, rate_prefactor_kg_s_m1_5, d_m);
        if (trial.cost <= current.cost) {
          parameters = trial_parameters;
          current = std::move(trial);
          damping = std::max(damping * 0.1, 1e-12);
          break;
        }
      }
      damping *= 10.0;
    }
    if (damping > max_damping) break;
  }
  if (!converged) {
    return refuse("the least-squares iteration did not converge (last C = " +
                  format_number(parameters[0]) + ", k = " + format_number(parameters[1]) + ")");
  }

  const double discharge_coefficient = parameters[0];
  const double empty_annulus_coefficient = parameters[1];
  for (std::size_t i = 0; i < n; ++i) {
    const double width_m = data.outlet_widths_m[static_cast<Eigen::Index>(i)];
    if (width_m - empty_annulus_coefficient * d_m <= 0.0) {
      return refuse("the least-squares solution (C = " + format_number(discharge_coefficient) +
                    ", k = " + format_number(empty_annulus_coefficient) + ") puts point " +
                    std::to_string(i) + " (W_o = " + format_number(width_m) +
                    " m) at or below k d = " + format_number(empty_annulus_coefficient * d_m) +
                    " m, outside the law's domain");
    }
  }

  const Eigen::Matrix2d normal = current.weighted_jacobian.transpose() * current.weighted_jacobian;
  // C and k are strongly correlated, but only a (near-)singular normal matrix means the data
  // cannot separate them at all.
  if (!(normal.determinant() > 1e-12 * normal(0, 0) * normal(1, 1))) {
    return refuse("C and k cannot be separated by these outlet widths (singular normal matrix)");
  }
  const std::size_t degrees_of_freedom = n - fitted_parameter_count;
  const double residual_variance = current.cost / static_cast<double>(degrees_of_freedom);
  const Eigen::Matrix2d covariance = residual_variance * normal.inverse();
  const double t_quantile = student_t_quantile(0.975, static_cast<double>(degrees_of_freedom));

  BeverlooFit fit;
  fit.discharge_coefficient = with_interval(discharge_coefficient, covariance(0, 0), t_quantile);
  fit.empty_annulus_coefficient =
      with_interval(empty_annulus_coefficient, covariance(1, 1), t_quantile);
  fit.points = n;
  fit.degrees_of_freedom = degrees_of_freedom;
  fit.weighted = data.weighted;
  fit.residuals_kg_s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto index = static_cast<Eigen::Index>(i);
    fit.residuals_kg_s[i] = current.weighted_residuals[index] / data.sqrt_weights[index];
    fit.sum_squared_residuals_kg2_s2 += fit.residuals_kg_s[i] * fit.residuals_kg_s[i];
  }
  const Eigen::VectorXd weights = data.sqrt_weights.array().square();
  const double weighted_mean_rate_kg_s = weights.dot(data.rates_kg_s) / weights.sum();
  const double total_sum_of_squares =
      weights.dot((data.rates_kg_s.array() - weighted_mean_rate_kg_s).square().matrix());
  fit.r_squared = 1.0 - current.cost / total_sum_of_squares;
  return BeverlooFitOutcome{std::move(fit), ""};
}

}  // namespace analysis
