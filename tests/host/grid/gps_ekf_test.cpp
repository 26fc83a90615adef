#include "vergence/grid/gps_ekf.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

#include "jacobian.hpp"

namespace vergence::grid {
namespace {

// The bicycle model's analytic Jacobians against central differences (the heading's
// differences wrapped, tests/support/jacobian.hpp).
TEST(BicycleModel, JacobiansMatchFiniteDifferences) {
  const BicycleModel m{2.7};
  const double dt = 0.1;
  for (const auto& [state, u] :
       {std::pair{Eigen::Vector3d{1.0, -2.0, 0.3}, BicycleInput{5.0, 0.2}},
        std::pair{Eigen::Vector3d{0.0, 0.0, -2.9}, BicycleInput{-1.5, -0.4}},
        std::pair{Eigen::Vector3d{10.0, 3.0, 1.2}, BicycleInput{12.0, 0.0}}}) {
    const BicycleInput input = u;
    const auto of_state = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      return m.predict(Eigen::Vector3d{x}, input, dt);
    };
    EXPECT_TRUE(vergence::test::jacobian_matches(m.jacobian_state(state, u, dt), of_state, state,
                                                 1e-6, {2}));
    const auto of_input = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
      return m.predict(Eigen::Vector3d{state}, BicycleInput{v(0), v(1)}, dt);
    };
    EXPECT_TRUE(vergence::test::jacobian_matches(m.jacobian_input(state, u, dt), of_input,
                                                 Eigen::Vector2d{u.speed_mps, u.steering_rad}, 1e-6,
                                                 {2}));
  }
}

TEST(BicycleModel, IncrementRoundTripsThroughTheInput) {
  const BicycleModel m{2.5};
  const BicycleInput u{3.0, 0.15};
  const Eigen::Vector3d s1 = m.predict({0, 0, 0}, u, 0.5);
  const BicycleInput back = m.input_from_increment({s1(0), s1(1), s1(2)}, 0.5);
  EXPECT_NEAR(back.speed_mps, u.speed_mps, 1e-3);
  EXPECT_NEAR(back.steering_rad, u.steering_rad, 1e-3);
}

// Monte Carlo NEES: with the noise the filter assumes, the average normalised estimation error
// squared stays inside the two-sided 99 % χ² bounds of a 3-dof state over N runs.
TEST(GpsEkf, NeesIsConsistentOverMonteCarloRuns) {
  GpsEkfOptions opt;
  opt.gps_sigma_m = 3.0;
  opt.gate_chi2 = 0.0;
  const int runs = 50;
  const int steps = 200;
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> n(0.0, 1.0);
  double nees_sum_end = 0.0;
  double nis_sum = 0.0;
  int nis_count = 0;
  for (int r = 0; r < runs; ++r) {
    Eigen::Vector3d truth{0.0, 0.0, 0.2};
    const Eigen::Matrix3d P0 = Eigen::Vector3d{1.0, 1.0, 0.01}.asDiagonal();
    Eigen::Vector3d x0 = truth;
    x0(0) += n(rng);
    x0(1) += n(rng);
    x0(2) += 0.1 * n(rng);
    GpsEkf ekf(x0, P0, opt);
    const double dt = 0.1;
    for (int k = 0; k < steps; ++k) {
      const BicycleInput u_true{5.0, 0.05 * std::sin(0.05 * k)};
      truth = opt.model.predict(truth, u_true, dt);
      truth(0) += opt.process_sigma_xy_m * n(rng);
      truth(1) += opt.process_sigma_xy_m * n(rng);
      truth(2) += opt.process_sigma_theta_rad * n(rng);
      // The filter sees the truth's input plus the noise it models.
      const BicycleInput u_meas{u_true.speed_mps + opt.speed_sigma_mps * n(rng),
                                u_true.steering_rad + opt.steering_sigma_rad * n(rng)};
      ekf.predict(u_meas, dt);
      if (k % 10 == 9) {
        double nis = 0.0;
        ekf.update_gps(truth.head<2>() + opt.gps_sigma_m * Eigen::Vector2d{n(rng), n(rng)}, &nis);
        nis_sum += nis;
        ++nis_count;
      }
    }
    Eigen::Vector3d e = ekf.state() - truth;
    e(2) = wrap_angle(e(2));
    nees_sum_end += e.dot(ekf.covariance().ldlt().solve(e));
  }
  // χ²(3·50) 99 % two-sided bounds / 50: [2.36, 3.72]; NIS (2 dof, 1000 samples): mean in
  // [1.80, 2.22] (normal approximation, ±3σ).
  const double anees = nees_sum_end / runs;
  const double anis = nis_sum / nis_count;
  EXPECT_GT(anees, 2.2);
  EXPECT_LT(anees, 3.9);
  EXPECT_GT(anis, 1.8);
  EXPECT_LT(anis, 2.25);
}

TEST(GpsEkf, GatesAWildFix) {
  GpsEkfOptions opt;
  opt.gps_sigma_m = 1.0;
  GpsEkf ekf({0, 0, 0}, Eigen::Matrix3d::Identity() * 0.1, opt);
  EXPECT_FALSE(ekf.update_gps({100.0, 0.0}));
  EXPECT_DOUBLE_EQ(ekf.state()(0), 0.0);
  EXPECT_TRUE(ekf.update_gps({0.5, 0.0}));
  EXPECT_GT(ekf.state()(0), 0.0);
}

}  // namespace
}  // namespace vergence::grid
