// Central-difference Jacobians, the reference every analytic Jacobian of the host libraries is
// tested against (slam's motion and measurement models, grid's bicycle model and GPS EKF).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "vergence/common/angles.hpp"

namespace vergence::common {

/// ∂f/∂x at x by central differences, f: ℝⁿ → ℝᵐ (any callable taking an Eigen::VectorXd and
/// returning an Eigen vector). The step for x(i) is step · max(1, |x(i)|). Outputs listed in
/// `angle_rows` are angles: their differences are wrapped to (−π, π] before dividing, so a
/// heading near ±π does not turn into a jump of 2π.
template <class F>
Eigen::MatrixXd numeric_jacobian(F&& f, const Eigen::VectorXd& x, double step = 1e-6,
                                 std::initializer_list<Eigen::Index> angle_rows = {}) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = step * std::max(1.0, std::abs(x(i)));
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    Eigen::VectorXd d = Eigen::VectorXd(f(xp)) - Eigen::VectorXd(f(xm));
    for (const Eigen::Index r : angle_rows)
      d(r) = wrap_angle(d(r));
    J.col(i) = d / (2.0 * h);
  }
  return J;
}

}  // namespace vergence::common
