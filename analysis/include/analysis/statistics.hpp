// Distribution functions shared by the fits of this library (confidence intervals of fitted
// parameters).
#pragma once

namespace analysis {

// P(T <= t) for Student's t distribution with `degrees_of_freedom` > 0 (need not be an integer).
// Throws std::invalid_argument for a non-positive or non-finite number of degrees of freedom.
double student_t_cdf(double t, double degrees_of_freedom);

// The t with P(T <= t) = probability, for probability in (0, 1) and degrees_of_freedom > 0: the
// inverse of student_t_cdf, accurate to about 1e-13 relative. A two-sided 95% confidence interval
// of an estimate with n - p residual degrees of freedom is
// estimate +- student_t_quantile(0.975, n - p) * standard_error.
// Throws std::invalid_argument for arguments outside those ranges.
double student_t_quantile(double probability, double degrees_of_freedom);

}  // namespace analysis
