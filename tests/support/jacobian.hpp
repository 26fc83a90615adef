// The assertion every Jacobian test uses: an analytic Jacobian against the central differences
// of common::numeric_jacobian.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <initializer_list>
#include <sstream>

#include "vergence/common/numeric_jacobian.hpp"

namespace vergence::test {

/// Passes if |analytic − numeric| ≤ tol · (1 + |numeric|) element-wise; the message shows both
/// matrices and x. `angle_rows`: outputs that are angles (see numeric_jacobian).
template <class F>
::testing::AssertionResult jacobian_matches(const Eigen::MatrixXd& analytic, F&& f,
                                            const Eigen::VectorXd& x, double tol = 1e-6,
                                            std::initializer_list<Eigen::Index> angle_rows = {}) {
  const Eigen::MatrixXd numeric = common::numeric_jacobian(f, x, 1e-6, angle_rows);
  if (numeric.rows() != analytic.rows() || numeric.cols() != analytic.cols()) {
    return ::testing::AssertionFailure()
           << "shape " << analytic.rows() << "x" << analytic.cols() << " vs numeric "
           << numeric.rows() << "x" << numeric.cols();
  }
  const Eigen::ArrayXXd err = (analytic - numeric).array().abs();
  const Eigen::ArrayXXd lim = tol * (1.0 + numeric.array().abs());
  if ((err <= lim).all()) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os << "analytic:\n" << analytic << "\nnumeric:\n" << numeric << "\nat x = " << x.transpose();
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace vergence::test
