// The pipeline on a stand-in robot (no emulator, no renderer): what it does at the edges of a
// run rather than how well it maps — a recording that ends mid-run.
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
  double saccade(const vision::JointAngles& q) override {
    q_ = q;
    ++saccades;
    return 0.05;
  }
  vision::JointAngles head_angles() const override { return q_; }
  void drive(double, double speed_mps) override { speed_ = speed_mps; }
  void stop() override { speed_ = 0.0; }
  OdometryPose odometry() const override { return odo_; }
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
  vision::JointAngles q_;
  OdometryPose odo_;
};

TEST(Pipeline, ARecordingThatEndsEndsTheRunWithItsRecord) {
  FiniteCameraRobot robot{12};
  PipelineInputs in;
  in.scenario.name = "finite";
  in.scenario.max_sim_time_s = 60;
  in.plan = nav::parse_plan("waypoints: [[0.0, 5.0]]\n", "plan.yaml");
  in.head = vision::HeadModel{};
  const RunRecord r = run_pipeline(robot, in);
  bool ended = false;
  for (const auto& [name, value] : r.extra_metrics)
    ended = ended || (name == "ended_with_the_cameras" && value == 1.0);
  EXPECT_TRUE(ended);
  EXPECT_LT(r.sim_time_s, 60.0);  // not run to the time limit
  EXPECT_GT(robot.saccades, 0);   // it did try to look for features
  EXPECT_FALSE(r.snapshots.empty());
  EXPECT_EQ(r.snapshots.back().caption, "end");
}

}  // namespace
}  // namespace vergence::app
