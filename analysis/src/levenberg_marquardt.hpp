// Levenberg-Marquardt for the library's weighted least-squares fits of a few parameters (the
// Beverloo slot fit with its exponent fixed or free, and the C(Bo) forms), so that every fit
// damps, stops and reports its uncertainty alike. Instantiated for 2 and 3 parameters.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <optional>

namespace analysis {

template <int Parameters>
using ParameterVector = Eigen::Matrix<double, Parameters, 1>;

// A model's value at one data point and its derivatives with respect to the parameters, in the
// units of the observations (and of the observations per unit parameter).
template <int Parameters>
struct ModelPoint {
  double value = 0;
  Eigen::Matrix<double, 1, Parameters> gradient = Eigen::Matrix<double, 1, Parameters>::Zero();
};

// The model at the given parameters for data point `point` (an index into the observations).
template <int Parameters>
using Model = std::function<ModelPoint<Parameters>(const ParameterVector<Parameters>& parameters,
                                                   Eigen::Index point)>;

// The weighted problem at one parameter point, w being each point's least-squares weight.
template <int Parameters>
struct WeightedLeastSquaresState {
  ParameterVector<Parameters> parameters;
  Eigen::VectorXd weighted_residuals;  // sqrt(w) (observed - model)
  Eigen::Matrix<double, Eigen::Dynamic, Parameters> weighted_jacobian;  // sqrt(w) d(model)/dp
  Eigen::VectorXd weighted_model;                                       // sqrt(w) model
  double cost = 0;  // sum of weighted_residuals squared
};

// Whether the undamped (Gauss-Newton) step from the state is too small to matter. Left to the
// caller because only the model knows which scale makes a step small: this is the test that ends
// fits of near-exact data, whose cost keeps falling to round-off.
template <int Parameters>
using NegligibleStepTest = std::function<bool(const ParameterVector<Parameters>& gauss_newton_step,
                                              const WeightedLeastSquaresState<Parameters>& state)>;

template <int Parameters>
struct LeastSquaresMinimum {
  // At convergence, or the last accepted point when the iteration did not converge.
  WeightedLeastSquaresState<Parameters> state;
  int iterations = 0;  // accepted steps
  bool converged = false;
  // The parameters' covariance, the residual variance cost / (n - parameters) times
  // (J' W J)^-1, so that it scales with the observed scatter and not only with the weights.
  // std::nullopt when the iteration did not converge or J' W J is (near-)singular: the data
  // cannot separate the parameters.
  std::optional<Eigen::Matrix<double, Parameters, Parameters>> covariance;
};

// Minimises sum w (observed - model)^2 from `start` by Levenberg-Marquardt with Marquardt's
// diagonal scaling, which makes the damping indifferent to the very different scales of the
// derivatives. Converged when step_is_negligible says so, or when the Gauss-Newton step would move
// the parameters by less than 1e-6 standard errors. Needs more points than parameters.
template <int Parameters>
LeastSquaresMinimum<Parameters> minimise_weighted_least_squares(
    const Model<Parameters>& model, const Eigen::VectorXd& observations,
    const Eigen::VectorXd& sqrt_weights, const ParameterVector<Parameters>& start,
    const NegligibleStepTest<Parameters>& step_is_negligible);

extern template LeastSquaresMinimum<2> minimise_weighted_least_squares<2>(
    const Model<2>&, const Eigen::VectorXd&, const Eigen::VectorXd&, const ParameterVector<2>&,
    const NegligibleStepTest<2>&);
extern template LeastSquaresMinimum<3> minimise_weighted_least_squares<3>(
    const Model<3>&, const Eigen::VectorXd&, const Eigen::VectorXd&, const ParameterVector<3>&,
    const NegligibleStepTest<3>&);

}  // namespace analysis
