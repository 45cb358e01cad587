// Levenberg-Marquardt for the library's two-parameter weighted least-squares fits (the Beverloo
// slot fit and the C(Bo) forms), so that every fit damps, stops and reports its uncertainty alike.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <optional>

namespace analysis {

// A model's value at one data point and its derivatives with respect to the two parameters, in
// the units of the observations (and of the observations per unit parameter).
struct TwoParameterModelPoint {
  double value = 0;
  Eigen::RowVector2d gradient = Eigen::RowVector2d::Zero();
};

// The model at the given parameters for data point `point` (an index into the observations).
using TwoParameterModel =
    std::function<TwoParameterModelPoint(const Eigen::Vector2d& parameters, Eigen::Index point)>;

// The weighted problem at one parameter point, w being each point's least-squares weight.
struct WeightedLeastSquaresState {
  Eigen::Vector2d parameters;
  Eigen::VectorXd weighted_residuals;  // sqrt(w) (observed - model)
  Eigen::MatrixX2d weighted_jacobian;  // sqrt(w) d(model)/d(parameters)
  Eigen::VectorXd weighted_model;      // sqrt(w) model
  double cost = 0;                     // sum of weighted_residuals squared
};

// Whether the undamped (Gauss-Newton) step from the state is too small to matter. Left to the
// caller because only the model knows which scale makes a step small: this is the test that ends
// fits of near-exact data, whose cost keeps falling to round-off.
using NegligibleStepTest = std::function<bool(const Eigen::Vector2d& gauss_newton_step,
                                              const WeightedLeastSquaresState& state)>;

struct TwoParameterMinimum {
  // At convergence, or the last accepted point when the iteration did not converge.
  WeightedLeastSquaresState state;
  int iterations = 0;  // accepted steps
  bool converged = false;
  // The parameters' covariance, the residual variance cost / (n - 2) times (J' W J)^-1, so that it
  // scales with the observed scatter and not only with the weights. std::nullopt when the
  // iteration did not converge or J' W J is (near-)singular: the data cannot separate the two.
  std::optional<Eigen::Matrix2d> covariance;
};

// Minimises sum w (observed - model)^2 from `start` by Levenberg-Marquardt with Marquardt's
// diagonal scaling, which makes the damping indifferent to the very different scales of the two
// derivatives. Converged when step_is_negligible says so, or when the Gauss-Newton step would move
// the parameters by less than 1e-6 standard errors. Needs more points than the two parameters.
TwoParameterMinimum minimise_weighted_least_squares(const TwoParameterModel& model,
                                                    const Eigen::VectorXd& observations,
                                                    const Eigen::VectorXd& sqrt_weights,
                                                    const Eigen::Vector2d& start,
                                                    const NegligibleStepTest& step_is_negligible);

}  // namespace analysis
