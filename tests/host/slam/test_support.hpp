// Shared helpers of the SLAM tests: chi^2 quantiles and small synthetic scenes (the Jacobian
// check is tests/support/jacobian.hpp, shared with the grid tests).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <random>
#include <string>

#include "vergence/slam/filter.hpp"
#include "vergence/slam/head_model.hpp"

namespace vergence::slam::testing {

/// Regularised lower incomplete gamma P(a, x).
double gamma_p(double a, double x);
/// Quantile of the chi^2 distribution with dof degrees of freedom: P(X <= q) = p.
double chi2_quantile(double dof, double p);

/// Two-sided 95 % bounds for the average of m independent chi^2(d) statistics:
/// [chi2(m d, 0.025) / m, chi2(m d, 0.975) / m].
struct Bounds {
  double lo, hi;
};
Bounds averaged_chi2_bounds(int d, int m, double confidence = 0.95);

/// Draws from N(0, diag(sigma^2)).
Eigen::Vector3d gaussian3(std::mt19937_64& rng, const Eigen::Vector3d& sigma);
/// Draws from N(0, C) for a symmetric PSD C.
Eigen::Vector3d gaussian3_cov(std::mt19937_64& rng, const Eigen::Matrix3d& C);

/// A measurement of a true feature from a true pose with the model's noise.
Eigen::Vector3d noisy_measurement(const IdealisedHeadModel& head, const PoseVector& pose,
                                  const Vec3& feature, std::mt19937_64& rng);

/// Smallest eigenvalue of a symmetric matrix.
double min_eigenvalue(const Eigen::MatrixXd& m);

}  // namespace vergence::slam::testing
