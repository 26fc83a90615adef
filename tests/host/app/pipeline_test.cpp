// The pipeline on a stand-in robot (no emulator, no renderer): what it does at the edges of a
// run rather than how well it maps — a recording that ends mid-run, an e-stop.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "vergence/app/run/pipeline.hpp"
#include "vergence/nav/plan.hpp"
#include "vergence/vision/head.hpp"

namespace vergence::app {
namespace {

// A robot whose base obeys at once and whose camera yields `frames` grey frames, then ends.
class FiniteCameraRobot final : public RobotPort {
 public:
  explicit FiniteCameraRobot(int frames) : frames_left_(frames) {}
  double now_s() const override { return t_; }
  void wait_until(double t_s) override {
    if (t_s > t_) {
      odo_.z_m += speed_ * (t_s - t_);
      t_ = t_s;
    }
  }
  HeadLimits head_limits() override { return {{8, 150}, {8, 150}, {8, 150}, 10000}; }
  double saccade(const common::HeadAngles& q) override {
    q_ = q;
    ++saccades;
    return 0.05;
  }
  common::HeadAngles head_angles() const override { return q_; }
  void drive(double, double speed_mps) override { speed_ = speed_mps; }
  void stop() override { speed_ = 0.0; }
  common::GroundPose odometry() const override { return odo_; }
  vision::StereoFrame capture() override {
    if (frames_left_-- <= 0) throw CamerasEnded{"test recording"};
    vision::StereoFrame f;
    f.left = cv::Mat(480, 640, CV_8UC1, cv::Scalar(128));
    f.right = f.left.clone();
    f.time_s = t_;
    f.joints = q_;
    return f;
  }
  std::string describe() const override { return "finite camera robot"; }
  int saccades = 0;

 private:
  int frames_left_;
  double t_ = 0.0;
  double speed_ = 0.0;
  common::HeadAngles q_;
  common::GroundPose odo_;
};

// The pipeline on a plan straight ahead for 5 m, at most 60 s.
report::RunRecord run_straight(RobotPort& robot) {
  PipelineInputs in;
  in.scenario.name = "edge";
  in.scenario.max_sim_time_s = 60;
  in.plan = nav::parse_plan("waypoints: [[0.0, 5.0]]\n", "plan.yaml");
  in.head = vision::HeadModel{};
  return run_pipeline(robot, in);
}

bool has_metric(const report::RunRecord& r, const std::string& name) {
  for (const auto& [n, value] : r.extra_metrics)
    if (n == name && value == 1.0) return true;
  return false;
}

// The same robot with an e-stop that engages after a while: its motion commands then throw.
class EstopRobot final : public RobotPort {
 public:
  explicit EstopRobot(double engage_at_s) : engage_at_s_(engage_at_s), inner_(1000) {}
  double now_s() const override { return inner_.now_s(); }
  void wait_until(double t_s) override { inner_.wait_until(t_s); }
  HeadLimits head_limits() override { return inner_.head_limits(); }
  double saccade(const common::HeadAngles& q) override {
    check();
    return inner_.saccade(q);
  }
  common::HeadAngles head_angles() const override { return inner_.head_angles(); }
  void drive(double s, double v) override {
    check();
    inner_.drive(s, v);
  }
  void stop() override {
    ++stops;
    inner_.stop();
  }
  common::GroundPose odometry() const override { return inner_.odometry(); }
  vision::StereoFrame capture() override { return inner_.capture(); }
  std::string describe() const override { return "robot with an e-stop"; }
  int stops = 0;

 private:
  void check() const {
    if (inner_.now_s() >= engage_at_s_) throw EmergencyStop{"the e-stop is engaged"};
  }
  double engage_at_s_;
  FiniteCameraRobot inner_;
};

TEST(Pipeline, AnEmergencyStopEndsTheRunWithItsRecord) {
  EstopRobot robot{3.0};
  const report::RunRecord r = run_straight(robot);
  EXPECT_TRUE(has_metric(r, "ended_by_emergency_stop"));
  EXPECT_LT(r.sim_time_s, 10.0);
  EXPECT_GE(robot.stops, 1);  // the base was told to stop at the end as well
  ASSERT_FALSE(r.snapshots.empty());
  EXPECT_EQ(r.snapshots.back().caption, "end");
}

TEST(Pipeline, ARecordingThatEndsEndsTheRunWithItsRecord) {
  FiniteCameraRobot robot{12};
  const report::RunRecord r = run_straight(robot);
  EXPECT_TRUE(has_metric(r, "ended_with_the_cameras"));
  EXPECT_LT(r.sim_time_s, 60.0);  // not run to the time limit
  EXPECT_GT(robot.saccades, 0);   // it did try to look for features
  EXPECT_FALSE(r.snapshots.empty());
  EXPECT_EQ(r.snapshots.back().caption, "end");
}

}  // namespace
}  // namespace vergence::app
