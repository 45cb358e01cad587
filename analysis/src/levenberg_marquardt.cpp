#include "levenberg_marquardt.hpp"

#include <algorithm>
#include <utility>

namespace analysis {
namespace {

// Noisy data need this test: along the valley of strongly correlated parameters the cost is too
// flat for double precision to locate its minimum much further, but there the remaining step is
// statistically nil.
constexpr double step_in_standard_errors_tolerance = 1e-6;
constexpr int max_iterations = 200;
constexpr double initial_damping = 1e-3;
// Accepted steps shrink the damping no further than this, already Gauss-Newton to 12 digits, so
// that a later rejected step needs few retries to find a damping that works.
constexpr double min_damping = 1e-12;
// Past this the step is pure, vanishing gradient descent and no further progress is possible.
constexpr double max_damping = 1e15;
constexpr double damping_decrease = 0.1;
constexpr double damping_increase = 10.0;

template <int Parameters>
WeightedLeastSquaresState<Parameters> evaluate(const Model<Parameters>& model,
                                               const Eigen::VectorXd& observations,
                                               const Eigen::VectorXd& sqrt_weights,
                                               const ParameterVector<Parameters>& parameters) {
  const Eigen::Index n = observations.size();
  WeightedLeastSquaresState<Parameters> state{
      parameters, Eigen::VectorXd(n),
      Eigen::Matrix<double, Eigen::Dynamic, Parameters>(n, Parameters), Eigen::VectorXd(n), 0.0};
  for (Eigen::Index i = 0; i < n; ++i) {
    const ModelPoint<Parameters> at_point = model(parameters, i);
    state.weighted_residuals[i] = sqrt_weights[i] * (observations[i] - at_point.value);
    state.weighted_jacobian.row(i) = sqrt_weights[i] * at_point.gradient;
    state.weighted_model[i] = sqrt_weights[i] * at_point.value;
  }
  state.cost = state.weighted_residuals.squaredNorm();
  return state;
}

template <int Parameters>
std::optional<Eigen::Matrix<double, Parameters, Parameters>> covariance(
    const Eigen::Matrix<double, Parameters, Parameters>& normal, double cost,
    double degrees_of_freedom) {
  // Fitted parameters are often strongly correlated, but only a (near-)singular normal matrix
  // means the data cannot separate them at all: its determinant against the product of its
  // diagonal, which is 1 for uncorrelated parameters and 0 for inseparable ones.
  if (!(normal.determinant() > 1e-12 * normal.diagonal().prod())) return std::nullopt;
  const double residual_variance = cost / degrees_of_freedom;
  return residual_variance * normal.inverse();
}

}  // namespace

template <int Parameters>
LeastSquaresMinimum<Parameters> minimise_weighted_least_squares(
    const Model<Parameters>& model, const Eigen::VectorXd& observations,
    const Eigen::VectorXd& sqrt_weights, const ParameterVector<Parameters>& start,
    const NegligibleStepTest<Parameters>& step_is_negligible) {
  using Matrix = Eigen::Matrix<double, Parameters, Parameters>;
  using Vector = ParameterVector<Parameters>;
  const double degrees_of_freedom = static_cast<double>(observations.size() - Parameters);
  LeastSquaresMinimum<Parameters> minimum{
      evaluate<Parameters>(model, observations, sqrt_weights, start), 0, false, std::nullopt};
  WeightedLeastSquaresState<Parameters>& current = minimum.state;
  double damping = initial_damping;
  for (; minimum.iterations < max_iterations; ++minimum.iterations) {
    const Matrix normal = current.weighted_jacobian.transpose() * current.weighted_jacobian;
    const Vector gradient = current.weighted_jacobian.transpose() * current.weighted_residuals;
    // The undamped step measures the distance to the minimum; a damped one is short by design.
    const Vector gauss_newton_step = normal.ldlt().solve(gradient);
    if (!gauss_newton_step.allFinite()) return minimum;
    // step' H step is the cost the step would remove; divided by the residual variance
    // cost / (n - parameters) it is the step's squared length in standard errors.
    const bool step_within_noise =
        gauss_newton_step.dot(gradient) * degrees_of_freedom <=
        step_in_standard_errors_tolerance * step_in_standard_errors_tolerance * current.cost;
    if (step_is_negligible(gauss_newton_step, current) || step_within_noise) {
      minimum.converged = true;
      minimum.covariance = covariance<Parameters>(normal, current.cost, degrees_of_freedom);
      return minimum;
    }
    while (damping <= max_damping) {
      Matrix damped = normal;
      damped.diagonal() += damping * normal.diagonal();
      const Vector trial_parameters = current.parameters + damped.ldlt().solve(gradient);
      if (trial_parameters.allFinite()) {
        WeightedLeastSquaresState<Parameters> trial =
            evaluate<Parameters>(model, observations, sqrt_weights, trial_parameters);
        if (trial.cost <= current.cost) {
          current = std::move(trial);
          damping = std::max(damping * damping_decrease, min_damping);
          break;
        }
      }
      damping *= damping_increase;
    }
    if (damping > max_damping) return minimum;
  }
  return minimum;
}

template LeastSquaresMinimum<2> minimise_weighted_least_squares<2>(const Model<2>&,
                                                                   const Eigen::VectorXd&,
                                                                   const Eigen::VectorXd&,
                                                                   const ParameterVector<2>&,
                                                                   const NegligibleStepTest<2>&);
template LeastSquaresMinimum<3> minimise_weighted_least_squares<3>(const Model<3>&,
                                                                   const Eigen::VectorXd&,
                                                                   const Eigen::VectorXd&,
                                                                   const ParameterVector<3>&,
                                                                   const NegligibleStepTest<3>&);

}  // namespace analysis
