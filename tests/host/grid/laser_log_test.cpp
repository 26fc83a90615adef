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

// GPS in the log (§II-B): fixes in a frame the map does not know (east-north, the world turned by
// 0.6 rad and moved), σ 2 m, once a second. The EKF starts once the fixes moved 15 m, its heading
// from that motion, and then tracks the truth in the GPS frame.
TEST(LogSlam, WithGpsTheEkfTracksTheTruthInTheGpsFrame) {
  LaserLog log = testing::block_world_log(3, 150);
  const GeoPoint datum{48.8, 2.1, 100.0};
  const LocalTangentPlane plane{datum};
  const Pose2 world_in_enu{100.0, -50.0, 0.6};
  std::mt19937_64 rng{9};
  std::normal_distribution<double> noise{0.0, 2.0};
  std::vector<Pose2> truth_enu;
  Pose2 truth{-30.0, 0.0, 0.0};
  for (int i = 0; i < 150; ++i) {
    truth = truth.compose({0.3, 0.0, i < 75 ? 0.0 : 0.004});
    truth_enu.push_back(world_in_enu.compose(truth));
    if (i % 5 != 0) continue;
    const Eigen::Vector3d enu{truth_enu.back().x + noise(rng), truth_enu.back().y + noise(rng),
                              0.0};
    log.fixes.push_back({log.scans[static_cast<std::size_t>(i)].t_s, plane.to_geodetic(enu), 2.0});
  }
  LogSlamOptions o;
  o.mapper.resolution_m = 0.1;
  o.datum = datum;
  const LogSlamResult r = run_log_slam(log, o);
  ASSERT_EQ(r.gps_fixes.size(), 30U);
  EXPECT_NEAR(r.gps_fixes[0].pose.x, truth_enu[0].x, 8.0);
  ASSERT_GT(r.gps_track.size(), 60U) << "started within the first half";
  EXPECT_LT(r.gps_track.size(), 150U) << "not before the fixes moved 15 m";
  double sum = 0.0;
  for (const TimedPose& p : r.gps_track) {
    const auto i = static_cast<std::size_t>(std::lround(p.t_s / 0.2));
    sum += std::hypot(p.pose.x - truth_enu[i].x, p.pose.y - truth_enu[i].y);
  }
  // Better than the fixes alone (their mean error: σ √(π/2) ≈ 2.5 m): the EKF fuses the path.
  double raw = 0.0;
  for (const TimedPose& f : r.gps_fixes) {
    const auto i = static_cast<std::size_t>(std::lround(f.t_s / 0.2));
    raw += std::hypot(f.pose.x - truth_enu[i].x, f.pose.y - truth_enu[i].y);
  }
  raw /= static_cast<double>(r.gps_fixes.size());
  EXPECT_LT(sum / static_cast<double>(r.gps_track.size()), 0.8 * raw)
      << "mean position error (m); the fixes' own: " << raw;
  EXPECT_NEAR(wrap_angle(r.gps_track.back().pose.theta - truth_enu.back().theta), 0.0, 0.05)
      << "the heading, found from the motion";
}

}  // namespace
}  // namespace vergence::grid
