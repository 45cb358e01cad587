#include "analysis/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace analysis {
namespace {

// Continued fraction of the regularized incomplete beta function I_x(a, b), evaluated by the
// modified Lentz method. It converges quickly for x < (a + 1) / (a + b + 2); the caller uses the
// symmetry I_x(a, b) = 1 - I_{1-x}(b, a) to stay in that region.
double incomplete_beta_continued_fraction(double x, double a, double b) {
  // Iterations grow like sqrt(max(a, b)); this bound covers degrees of freedom up to ~1e8.
  constexpr int max_terms = 100000;
  constexpr double tiny = 1e-300;
  constexpr double tolerance = 1e-16;
  // The fraction is 1 / (1 + d_1 / (1 + d_2 / (1 + ...))); term 0 is the leading numerator 1.
  double fraction = tiny;
  double lentz_c = fraction;
  double lentz_d = 0.0;
  for (int term = 0; term < max_terms; ++term) {
    double numerator = 1.0;
    if (term > 0) {
      const double m = static_cast<double>(term / 2);
      if (term % 2 == 1) {
        numerator = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1));
      } else {
        numerator = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
      }
    }
    lentz_d = 1.0 + numerator * lentz_d;
    if (std::abs(lentz_d) < tiny) lentz_d = tiny;
    lentz_d = 1.0 / lentz_d;
    lentz_c = 1.0 + numerator / lentz_c;
    if (std::abs(lentz_c) < tiny) lentz_c = tiny;
    const double factor = lentz_c * lentz_d;
    fraction *= factor;
    if (term > 0 && std::abs(factor - 1.0) < tolerance) return fraction;
  }
  return fraction;
}

// log B(a, b). For many degrees of freedom a is large and b = 1/2: lgamma(a + b) and lgamma(a)
// are then large and nearly equal, and their difference (all that matters) would keep only
// ~1e-16 * lgamma(a) absolute accuracy. Stirling's series for that difference has no
// cancellation.
double log_beta(double a, double b) {
  const double large = std::max(a, b);
  const double small = std::min(a, b);
  // With large >= 20 the first omitted term of the series is below 1e-15.
  if (large < 20.0) return std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b);
  const auto stirling_correction = [](double z) {
    const double inverse = 1.0 / z;
    const double inverse_squared = inverse * inverse;
    return inverse *
           (1.0 / 12.0 -
            inverse_squared *
                (1.0 / 360.0 - inverse_squared * (1.0 / 1260.0 - inverse_squared / 1680.0)));
  };
  // lgamma(large + small) - lgamma(large), rearranged so that no two large terms cancel.
  const double log_gamma_ratio = (large - 0.5) * std::log1p(small / large) +
                                 small * std::log(large + small) - small +
                                 stirling_correction(large + small) - stirling_correction(large);
  return std::lgamma(small) - log_gamma_ratio;
}

// I_x(a, b). Both x and 1 - x are passed so that a caller who knows 1 - x exactly (the t tail
// near t = 0, where x -> 1) does not lose it to cancellation; with a large, a * log(x) needs x to
// full relative precision in 1 - x.
double regularized_incomplete_beta(double x, double one_minus_x, double a, double b) {
  if (x <= 0.0) return 0.0;
  if (one_minus_x <= 0.0) return 1.0;
  const double log_x = x < 0.5 ? std::log(x) : std::log1p(-one_minus_x);
  const double log_one_minus_x = one_minus_x < 0.5 ? std::log(one_minus_x) : std::log1p(-x);
  const double log_prefactor = a * log_x + b * log_one_minus_x - log_beta(a, b);
  const double prefactor = std::exp(log_prefactor);
  if (x < (a + 1.0) / (a + b + 2.0)) {
    return prefactor * incomplete_beta_continued_fraction(x, a, b) / a;
  }
  return 1.0 - prefactor * incomplete_beta_continued_fraction(one_minus_x, b, a) / b;
}

void require_valid_degrees_of_freedom(double degrees_of_freedom) {
  if (!(degrees_of_freedom > 0.0) || !std::isfinite(degrees_of_freedom)) {
    throw std::invalid_argument("Student t: degrees of freedom must be finite and > 0");
  }
}

// P(T > t) for t >= 0, computed directly rather than as 1 - cdf so that far tails keep their
// relative precision (the quantile inversion works on this quantity).
double upper_tail(double t, double degrees_of_freedom) {
  const double t_squared = t * t;
  const double x = degrees_of_freedom / (degrees_of_freedom + t_squared);
  const double one_minus_x = t_squared / (degrees_of_freedom + t_squared);
  return 0.5 * regularized_incomplete_beta(x, one_minus_x, 0.5 * degrees_of_freedom, 0.5);
}

double density(double t, double degrees_of_freedom) {
  const double nu = degrees_of_freedom;
  const double log_density = std::lgamma(0.5 * (nu + 1.0)) - std::lgamma(0.5 * nu) -
                             0.5 * std::log(nu * std::numbers::pi) -
                             0.5 * (nu + 1.0) * std::log1p(t * t / nu);
  return std::exp(log_density);
}

}  // namespace

double student_t_cdf(double t, double degrees_of_freedom) {
  require_valid_degrees_of_freedom(degrees_of_freedom);
  if (std::isnan(t)) return t;
  const double tail = upper_tail(std::abs(t), degrees_of_freedom);
  return t >= 0.0 ? 1.0 - tail : tail;
}

double student_t_quantile(double probability, double degrees_of_freedom) {
  require_valid_degrees_of_freedom(degrees_of_freedom);
  if (!(probability > 0.0 && probability < 1.0)) {
    throw std::invalid_argument("Student t quantile: probability must lie in (0, 1)");
  }
  if (probability == 0.5) return 0.0;
  // Solve upper_tail(t) = target for t > 0; the lower half follows by symmetry.
  const double target = probability > 0.5 ? 1.0 - probability : probability;
  const double sign = probability > 0.5 ? 1.0 : -1.0;

  // Bracket the root within a factor of two: upper_tail decreases from 1/2 at t = 0.
  double lower = 0.0;
  double upper = 1.0;
  while (upper_tail(upper, degrees_of_freedom) > target) {
    lower = upper;
    upper *= 2.0;
    if (!std::isfinite(upper)) return sign * std::numeric_limits<double>::infinity();
  }

  // Newton's method on the tail, falling back to bisection whenever a step leaves the bracket,
  // so that it converges even in the heavy tails of few degrees of freedom.
  double t = 0.5 * (lower + upper);
  constexpr int max_iterations = 200;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const double excess = upper_tail(t, degrees_of_freedom) - target;
    if (excess == 0.0) break;
    if (excess > 0.0) {
      lower = t;
    } else {
      upper = t;
    }
    double next = t + excess / density(t, degrees_of_freedom);
    if (!(next > lower && next < upper)) next = 0.5 * (lower + upper);
    const bool converged = std::abs(next - t) <= 1e-15 * t;
    t = next;
    if (converged || upper - lower <= 1e-15 * upper) break;
  }
  return sign * t;
}

}  // namespace analysis
