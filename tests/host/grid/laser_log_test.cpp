// The CARMEN log reader on small logs written by hand, line type by line type, and the local SLAM
// on a log made in a block world (world2d.hpp) against its ground truth.
#include "vergence/grid/laser_log.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "block_world_log.hpp"
#include "vergence/grid/log_slam.hpp"

namespace vergence::grid {
namespace {

constexpr double kPi = std::numbers::pi;

std::string ranges(int n, double r) {
  std::string out;
  for (int i = 0; i < n; ++i)
    out += " " + std::to_string(r);
  return out;
}

TEST(CarmenLog, EveryLineTypeIsRead) {
  const std::string text =
      "# CARMEN Logfile\n"
      "PARAM robot_front_laser_max 50.0 1.0 host 1.0\n"
      "ODOM 1.0 2.0 0.5 0.3 0.1 0.0 100.0 host 100.01\n"
      "FLASER 181" +
      ranges(181, 2.5) +
      " 1.1 2.0 0.5 1.0 2.0 0.5 100.05 host 100.06\n"
      "NMEAGGA 1 120000.00 4850.22 N 00206.24 E 1 7 1.4 0.0 120.0 0.0 47.0 0.0 100.07 host 100.08\n"
      "ODOM 1.5 2.0 0.5 0.3 0.1 0.0 100.1 host 100.11\n"
      "SYNC mark 100.12 host 100.12\n";
  const LaserLog log = parse_carmen_log(text, "hand.log");
  EXPECT_EQ(log.laser, "FLASER");
  EXPECT_EQ(log.skipped, 0U) << log.skipped_examples.front();
  ASSERT_EQ(log.scans.size(), 1U);
  ASSERT_EQ(log.odometry.size(), 2U);
  EXPECT_EQ(log.messages.at("PARAM"), 1U);
  EXPECT_EQ(log.messages.at("SYNC"), 1U);
  const LogScan& s = log.scans[0];
  EXPECT_DOUBLE_EQ(s.t_s, 100.05);
  ASSERT_EQ(s.ranges_m.size(), 181U);
  EXPECT_DOUBLE_EQ(s.angle_min_rad, -kPi / 2);
  EXPECT_NEAR(s.angle_increment_rad, kPi / 180.0, 1e-15) << "181 beams: both ends, 1°";
  ASSERT_TRUE(s.odometry.has_value());
  EXPECT_DOUBLE_EQ(s.odometry->x, 1.0);
  // The laser 0.1 m ahead along the heading 0.5: its mount in the robot frame.
  EXPECT_NEAR(s.laser_in_robot.x, 0.1 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(s.laser_in_robot.y, -0.1 * std::sin(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(log.odometry[1].pose.x, 1.5);
  // NMEA ddmm.mmmm: 48° 50.22' N, 2° 6.24' E; σ = HDOP × 5 m.
  ASSERT_EQ(log.fixes.size(), 1U);
  EXPECT_NEAR(log.fixes[0].where.latitude_deg, 48.0 + 50.22 / 60.0, 1e-12);
  EXPECT_NEAR(log.fixes[0].where.longitude_deg, 2.0 + 6.24 / 60.0, 1e-12);
  EXPECT_DOUBLE_EQ(log.fixes[0].where.altitude_m, 120.0);
  EXPECT_DOUBLE_EQ(log.fixes[0].sigma_m, 7.0);
}

TEST(CarmenLog, TheNewLaserMessagesCarryTheirConfigurationAndMount) {
  // RAWLASER1 with 3 remissions; ROBOTLASER1 with and without remissions, with a turn axis.
  const std::string text = "RAWLASER1 0 -1.5 3.0 0.5 30.0 0.01 0 7" + ranges(7, 4.0) +
                           " 3 1 2 3 10.0 host 10.0\n"
                           "ROBOTLASER1 0 -1.5 3.0 0.5 30.0 0.01 0 7" +
                           ranges(7, 4.0) +
                           " 0.2 0.0 0.0 0.0 0.0 0.0 0.5 0.0 1.0 1.0 11.0 host 11.0\n"
                           "ROBOTLASER1 0 -1.5 3.0 0.5 30.0 0.01 1 7" +
                           ranges(7, 4.0) + " 7" + ranges(7, 9.0) +
                           " 1.2 0.0 0.0 1.0 0.0 0.0 0.5 0.0 1.0 1.0 0.3 12.0 host 12.0\n";
  CarmenOptions raw;
  raw.laser = "RAWLASER1";
  const LaserLog a = parse_carmen_log(text, "new.log", raw);
  ASSERT_EQ(a.scans.size(), 1U);
  EXPECT_DOUBLE_EQ(a.scans[0].angle_min_rad, -1.5);
  EXPECT_DOUBLE_EQ(a.scans[0].angle_increment_rad, 0.5);
  EXPECT_DOUBLE_EQ(a.scans[0].max_range_m, 30.0);
  EXPECT_FALSE(a.scans[0].odometry.has_value()) << "RAWLASER has no pose";
  const LaserLog b = parse_carmen_log(text, "new.log");
  EXPECT_EQ(b.laser, "ROBOTLASER1") << "preferred over RAWLASER1";
  EXPECT_EQ(b.skipped, 0U) << b.skipped_examples.front();
  ASSERT_EQ(b.scans.size(), 2U);
  EXPECT_NEAR(b.scans[0].laser_in_robot.x, 0.2, 1e-12) << "the laser 0.2 m ahead";
  EXPECT_NEAR(b.scans[1].laser_in_robot.x, 0.2, 1e-12) << "after the remissions";
  EXPECT_DOUBLE_EQ(b.scans[1].odometry->x, 1.0);
  EXPECT_DOUBLE_EQ(b.scans[1].t_s, 12.0);
}

TEST(CarmenLog, MalformedLinesAreSkippedNamedAndCounted) {
  const std::string good = "ODOM 0 0 0 0 0 0 1.0 h 1.0\nFLASER 3 1 1 1 0 0 0 0 0 0 1.0 h 1.0\n";
  const std::string text = good +
                           "FLASER 3 1 x 1 0 0 0 0 0 0 2.0 h 2.0\n"  // a range that is no number
                           "FLASER 5 1 1 1 0 0 0 0 0 0 3.0 h 3.0\n"  // too few ranges
                           "ODOM 1 2\n"
                           "FLASER 3 1 1 1 0 0 0 0 0 0 4.0 h 4.0\n"
                           "FLASER 3 1 1 1 0 0 0 0 0";  // the last line, cut short
  const LaserLog log = parse_carmen_log(text, "bad.log");
  EXPECT_EQ(log.scans.size(), 2U);
  EXPECT_EQ(log.skipped, 4U);
  ASSERT_EQ(log.skipped_examples.size(), 4U);
  EXPECT_EQ(log.skipped_examples[0], "bad.log:3: FLASER: a range 'x' is not a number");
  EXPECT_NE(log.skipped_examples[1].find("bad.log:4: FLASER: 14 fields where"), std::string::npos)
      << log.skipped_examples[1];
  EXPECT_NE(log.skipped_examples[2].find("bad.log:5: ODOM"), std::string::npos);
  EXPECT_NE(log.skipped_examples[3].find("bad.log:7: FLASER"), std::string::npos);
}

TEST(CarmenLog, MixedLasersReadOneAndCountTheOthers) {
  const std::string text =
      "FLASER 3 1 1 1 0 0 0 0 0 0 1.0 h 1.0\n"
      "RLASER 3 2 2 2 0 0 3.14 0 0 0 1.0 h 1.0\n"
      "FLASER 3 1 1 1 0 0 0 0 0 0 2.0 h 2.0\n";
  const LaserLog front = parse_carmen_log(text, "mixed.log");
  EXPECT_EQ(front.laser, "FLASER");
  EXPECT_EQ(front.scans.size(), 2U);
  EXPECT_EQ(front.messages.at("RLASER"), 1U);
  CarmenOptions rear;
  rear.laser = "RLASER";
  const LaserLog back = parse_carmen_log(text, "mixed.log", rear);
  ASSERT_EQ(back.scans.size(), 1U);
  EXPECT_FLOAT_EQ(back.scans[0].ranges_m[0], 2.0F);
  EXPECT_NEAR(std::abs(back.scans[0].laser_in_robot.theta), 3.14, 1e-12) << "facing back";
}

TEST(CarmenLog, ALogWithoutLaserOrGoingBackIsRefusedByName) {
  try {
    parse_carmen_log("ODOM 0 0 0 0 0 0 1.0 h 1.0\nPARAM a 1 1.0 h 1.0\n", "odom.log");
    ADD_FAILURE() << "accepted";
  } catch (const LaserLogError& e) {
    EXPECT_NE(std::string{e.what()}.find("odom.log: no laser messages"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string{e.what()}.find("ODOM 1, PARAM 1"), std::string::npos) << e.what();
  }
  CarmenOptions named;
  named.laser = "ROBOTLASER2";
  EXPECT_THROW(parse_carmen_log("FLASER 3 1 1 1 0 0 0 0 0 0 1.0 h 1.0\n", "f.log", named),
               LaserLogError);
  const LaserLog back = parse_carmen_log(
      "FLASER 3 1 1 1 0 0 0 0 0 0 5.0 h 5.0\nFLASER 3 1 1 1 0 0 0 0 0 0 4.5 h 4.5\n", "back.log");
  try {
    check_laser_log(back);
    ADD_FAILURE() << "accepted";
  } catch (const LaserLogError& e) {
    EXPECT_NE(std::string{e.what()}.find("back.log: FLASER scan 1 at 4.500000 s is before the "
                                         "one before it (5.000000 s)"),
              std::string::npos)
        << e.what();
  }
  const LaserLog none = parse_carmen_log("FLASER 3 1 x 1 0 0 0 0 0 0 5.0 h 5.0\n", "none.log");
  EXPECT_THROW(check_laser_log(none), LaserLogError);
  EXPECT_TRUE(looks_like_carmen("# CARMEN Logfile\n"));
  EXPECT_TRUE(looks_like_carmen("\nODOM 0 0 0 0 0 0 1 h 1\n"));
  EXPECT_FALSE(looks_like_carmen("\x89MCAP0\r\n"));
}

TEST(CarmenLog, OdometryIsInterpolatedForScansWithoutAPose) {
  const std::string text =
      "ODOM 0 0 0 0 0 0 1.0 h 1.0\n"
      "RAWLASER1 0 -1.5 3.0 0.5 30.0 0.01 0 7" +
      ranges(7, 4.0) +
      " 0 1.5 h 1.5\n"
      "ODOM 1 0 0.2 0 0 0 2.0 h 2.0\n";
  CarmenOptions raw;
  raw.laser = "RAWLASER1";
  const LaserLog log = parse_carmen_log(text, "raw.log", raw);
  ASSERT_EQ(log.scans.size(), 1U);
  const auto o = odometry_at(log, log.scans[0]);
  ASSERT_TRUE(o.has_value());
  EXPECT_NEAR(o->x, 0.5, 1e-12);
  EXPECT_NEAR(o->theta, 0.1, 1e-12);
}

TEST(LogSlam, TheScanMatchedPathStaysOnTheTruthWhereTheOdometryDrifts) {
  const LaserLog made = testing::block_world_log(3, 150);
  const LaserLog log = parse_carmen_log(carmen_text(made), "block.log");
  ASSERT_EQ(log.skipped, 0U) << log.skipped_examples.front();
  ASSERT_EQ(log.scans.size(), made.scans.size());
  EXPECT_EQ(log.scans[7].ranges_m, made.scans[7].ranges_m) << "written exactly";
  EXPECT_EQ(log.scans[7].odometry->theta, made.scans[7].odometry->theta);
  check_laser_log(log);
  LogSlamOptions o;
  o.mapper.resolution_m = 0.1;
  const LogSlamResult r = run_log_slam(log, o);
  ASSERT_EQ(r.trajectory.size(), 150U);
  EXPECT_EQ(r.trajectory[10].t_s, log.scans[10].t_s) << "stamped with the scan's own time";
  // The truth relative to the start: 0.3 m a step, then a gentle left turn.
  Pose2 truth{};
  double worst = 0.0, worst_odometry = 0.0;
  for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
    truth = truth.compose({0.3, 0.0, i < 75 ? 0.0 : 0.004});
    const Pose2& p = r.trajectory[i].pose;
    const Pose2& q = r.odometry[i].pose;
    worst = std::max(worst, std::hypot(p.x - truth.x, p.y - truth.y));
    worst_odometry = std::max(worst_odometry, std::hypot(q.x - truth.x, q.y - truth.y));
  }
  EXPECT_LT(worst, 0.5) << "within a few cells all along (odometry alone: " << worst_odometry
                        << " m)";
  EXPECT_GT(worst_odometry, 2.0 * worst)
      << "the odometry alone drifts: " << worst_odometry << " m against " << worst << " m";
  // A max-range reading cleared the space up to its range and marked nothing there.
  EXPECT_GT(r.map.width(), 100);
}

}  // namespace
}  // namespace vergence::grid
