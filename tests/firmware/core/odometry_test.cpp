// Fixed-point odometry against a double-precision integration of the same counts.
#include "vergence/fw/odometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vergence::fw {
namespace {

struct Reference {
  double x = 0.0, z = 0.0, phi = 0.0;
  // The same bicycle model and midpoint rule as the firmware, in double.
  void step(double ds_m, double steer_rad, double wheelbase_m) {
    const double dphi = ds_m * std::tan(steer_rad) / wheelbase_m;
    const double mid = phi + 0.5 * dphi;
    x += ds_m * std::sin(mid);
    z += ds_m * std::cos(mid);
    phi += dphi;
  }
};

double wrap(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

TEST(Odometry, StraightAndCircle) {
  AxisConfig drive, steer;
  drive.gear_ratio = 20.0;
  steer.gear_ratio = 50.0;
  OdometryConfig cfg;
  Odometry odo;
  odo.configure(cfg, drive, steer);
  // Straight: 10 000 ticks of 13 counts.
  for (int k = 0; k < 10000; ++k)
    odo.step(13, 0);
  const double d = 130000.0 * odo.meters_per_count();
  EXPECT_NEAR(odo.pose().z_m, d, 1e-9);
  EXPECT_NEAR(odo.pose().x_m, 0.0, 1e-12);
  EXPECT_NEAR(odo.pose().distance_m, d, 1e-12);
  // Full circle with a steering angle s: radius L/tan(s), left turn (positive heading).
  odo.reset();
  const double s = 0.3;
  const auto steer_counts = static_cast<std::int64_t>(std::llround(s * steer.counts_per_rad()));
  const double s_exact = static_cast<double>(steer_counts) / steer.counts_per_rad();
  const double radius = cfg.wheelbase_m / std::tan(s_exact);
  const double circumference = 2.0 * M_PI * radius;
  const auto total = static_cast<std::int64_t>(circumference / odo.meters_per_count());
  std::int64_t done = 0;
  while (done + 20 <= total) {
    odo.step(20, steer_counts);
    done += 20;
  }
  odo.step(static_cast<std::int32_t>(total - done), steer_counts);
  const OdometryPose p = odo.pose();
  EXPECT_NEAR(p.x_m, 0.0, 1e-5);
  EXPECT_NEAR(p.z_m, 0.0, 1e-5);
  EXPECT_NEAR(std::fabs(wrap(p.heading_rad)), 0.0, 1e-4);
  // A quarter of the way round it was heading +90° (left) at (x, z) = (r, r).
  odo.reset();
  for (std::int64_t k = 0; k < total / 4; ++k)
    odo.step(1, steer_counts);
  EXPECT_NEAR(odo.pose().heading_rad, M_PI / 2.0, 1e-3);
  EXPECT_NEAR(odo.pose().x_m, radius, 1e-3);
  EXPECT_NEAR(odo.pose().z_m, radius, 1e-3);
}

// A long run (half an hour at 10 kHz, about 1.7 km of driving with the steering always moving)
// against double precision. The accumulation is exact, so what remains is the fixed scale
// error of the 32-bit curvature constants (about 1e-9 relative, like a wheelbase wrong by a
// nanometre): heading within 2e-9 rad per radian turned plus 1e-9 rad, position within 2e-8 of
// the distance travelled plus a micrometre.
TEST(Odometry, LongRunMatchesDoubleIntegration) {
  AxisConfig drive, steer;
  drive.gear_ratio = 20.0;
  steer.gear_ratio = 50.0;
  OdometryConfig cfg;
  Odometry odo;
  odo.configure(cfg, drive, steer);
  const double mpc = odo.meters_per_count();
  const double steer_k = steer.counts_per_rad();
  Reference ref;
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> jitter(-1, 1);
  double distance = 0.0, turned = 0.0;
  const int ticks = 18'000'000;
  for (int k = 0; k < ticks; ++k) {
    // About 1 m/s (26 counts per tick at 10 kHz), sometimes reversing; steering sweeping.
    const int base = (k / 2'000'000) % 5 == 4 ? -20 : 26;
    const std::int32_t counts = base + jitter(rng);
    const double t = k * 1e-4;
    const auto steer_counts =
        static_cast<std::int64_t>(std::llround(0.5 * std::sin(0.05 * t) * steer_k));
    const double s = static_cast<double>(steer_counts) / steer_k;
    odo.step(counts, steer_counts);
    const double ds = counts * mpc;
    ref.step(ds, s, cfg.wheelbase_m);
    distance += std::fabs(ds);
    turned += std::fabs(ds * std::tan(s) / cfg.wheelbase_m);
  }
  const OdometryPose p = odo.pose();
  const double pos_error = std::hypot(p.x_m - ref.x, p.z_m - ref.z);
  const double heading_error = std::fabs(wrap(p.heading_rad - ref.phi));
  RecordProperty("distance_m", std::to_string(distance));
  RecordProperty("position_error_m", std::to_string(pos_error));
  RecordProperty("heading_error_rad", std::to_string(heading_error));
  EXPECT_GT(distance, 1500.0);
  EXPECT_LE(pos_error, 2e-8 * distance + 1e-6) << "distance " << distance;
  EXPECT_LE(heading_error, 2e-9 * turned + 1e-9) << "turned " << turned;
}

TEST(Odometry, SteeringIsClampedTo60Degrees) {
  AxisConfig drive, steer;
  OdometryConfig cfg;
  cfg.max_steering_rad = 2.0;  // asks for more than the model allows
  Odometry odo;
  odo.configure(cfg, drive, steer);
  const auto big = static_cast<std::int64_t>(1.5 * steer.counts_per_rad());
  odo.step(1000, big);
  const double expected = 1000 * odo.meters_per_count() * std::tan(M_PI / 3.0) / cfg.wheelbase_m;
  EXPECT_NEAR(odo.pose().heading_rad, expected, 1e-6 * expected);
}

// The controller's path: the tick queues, the main loop integrates. Drained at random
// intervals within the capacity, the queued integration is the direct one, bit for bit.
TEST(OdometryQueue, DrainedIntegrationEqualsTheDirectOne) {
  AxisConfig drive, steer;
  drive.gear_ratio = 20.0;
  steer.gear_ratio = 50.0;
  Odometry direct, queued;
  direct.configure(OdometryConfig{}, drive, steer);
  queued.configure(OdometryConfig{}, drive, steer);
  OdometryQueue q;
  q.reset();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> wheel(-40, 60), steer_step(-3, 3), gap(1, 64), still(0, 3);
  std::int64_t steering = 0;
  int until_drain = gap(rng);
  for (int t = 0; t < 200000; ++t) {
    // Stretches of standstill and of steering without driving, as well as driving.
    const std::int32_t delta = still(rng) == 0 ? 0 : wheel(rng);
    if (still(rng) != 0) steering += steer_step(rng);
    direct.step(delta, steering);
    q.push(delta, steering);
    if (--until_drain == 0) {
      q.drain_into(queued);
      until_drain = gap(rng);
      ASSERT_EQ(queued.state().heading, direct.state().heading) << t;
      ASSERT_EQ(queued.state().x_q31, direct.state().x_q31) << t;
      ASSERT_EQ(queued.state().z_q31, direct.state().z_q31) << t;
      ASSERT_EQ(queued.state().wheel_counts, direct.state().wheel_counts) << t;
      ASSERT_EQ(queued.curvature(), direct.curvature()) << t;
    }
  }
  EXPECT_EQ(q.overflows(), 0u);
  EXPECT_NE(direct.state().heading, 0u);
}

// Samples that change nothing take no slot: a base at rest never fills the queue.
TEST(OdometryQueue, StandstillQueuesNothing) {
  OdometryQueue q;
  q.reset();
  for (int t = 0; t < 1000; ++t)
    q.push(0, 0);
  EXPECT_EQ(q.published(), 0u);
  q.push(0, 5);  // the steering moved
  q.push(0, 5);
  q.push(3, 5);  // the wheel turned
  EXPECT_EQ(q.published(), 2u);
}

// A stalled main loop: the samples that do not fit are merged and queued once a slot is free;
// no wheel count is lost, and the overflow is counted.
TEST(OdometryQueue, OverflowMergesIntoOneSampleWithoutLosingCounts) {
  AxisConfig drive, steer;
  Odometry odo;
  odo.configure(OdometryConfig{}, drive, steer);
  OdometryQueue q;
  q.reset();
  const int n = static_cast<int>(OdometryQueue::kCapacity) + 10;
  for (int t = 0; t < n; ++t)
    q.push(7, 100 + t);
  EXPECT_EQ(q.published(), OdometryQueue::kCapacity);
  EXPECT_EQ(q.overflows(), 10u);
  q.drain_into(odo);
  EXPECT_EQ(odo.state().wheel_counts, 7 * std::int64_t{OdometryQueue::kCapacity});
  q.push(0, 100 + n);  // the next tick queues the carry (and itself)
  EXPECT_EQ(q.published(), OdometryQueue::kCapacity + 1);
  q.drain_into(odo);
  EXPECT_EQ(odo.state().wheel_counts, 7 * std::int64_t{n});
  EXPECT_EQ(odo.last_steering_counts(), 100 + n);
}

}  // namespace
}  // namespace vergence::fw
