// The pipeline on a stand-in robot (no emulator, no renderer): what it does at the edges of a
// run rather than how well it maps — a recording that ends mid-run, an e-stop — and the stream
// of typed messages it publishes.
#include <gtest/gtest.h>

#include <stdexcept>

#include <algorithm>

#include <cmath>
#include <condition_variable>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>

#include "vergence/app/console.hpp"
#include "vergence/app/run/pipeline.hpp"
#include "vergence/nav/plan.hpp"
#include "vergence/report/collector.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/vision/head.hpp"

namespace vergence::app {
namespace {

using robot::CamerasEnded;
using robot::EmergencyStop;
using robot::HeadLimits;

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
  double wheelbase_m() override { return 0.5; }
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
PipelineInputs straight_ahead() {
  PipelineInputs in;
  in.scenario.name = "edge";
  in.scenario.max_sim_time_s = 60;
  in.plan = nav::parse_plan("waypoints: [[0.0, 5.0]]\n", "plan.yaml");
  in.head = vision::HeadModel{};
  return in;
}

report::RunRecord run_straight(RobotPort& robot) {
  return run_pipeline(robot, straight_ahead());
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
  double wheelbase_m() override { return inner_.wheelbase_m(); }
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

// Keeps every message of every topic.
class Everything : public topics::Sink {
 public:
  std::string name() const override { return "everything"; }
  void receive(const topics::Message& m) override { messages.push_back(m); }
  std::vector<const topics::Message*> on(std::string_view topic) const {
    std::vector<const topics::Message*> out;
    for (const auto& m : messages)
      if (m.topic == topic) out.push_back(&m);
    return out;
  }
  std::vector<topics::Message> messages;
};

TEST(PipelineStream, EveryTopicCarriesItsTypeInItsFrameAndTimeOrder) {
  FiniteCameraRobot robot{40};
  const PipelineInputs in = straight_ahead();
  topics::Bus bus;
  auto all = std::make_shared<Everything>();
  bus.attach_inline(all);
  run_pipeline(robot, in, bus);
  bus.close();
  namespace topic = topics::topic;
  ASSERT_FALSE(all->messages.empty());
  // The run is described first — after the questions it asked its robot to set itself up (its
  // limits, its wheelbase), which are on /robot/port like every other.
  const auto first =
      std::find_if(all->messages.begin(), all->messages.end(),
                   [](const topics::Message& m) { return m.topic != topic::kRobotPort; });
  ASSERT_NE(first, all->messages.end());
  EXPECT_EQ(first->topic, topic::kRunInfo) << "the run is described first";
  EXPECT_EQ(all->messages.back().topic, topic::kRunSummary) << "and summed up last";
  const auto info = first->get<topics::RunInfo>();
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->scenario, "edge");
  ASSERT_EQ(info->waypoints.size(), 1U);
  EXPECT_EQ(info->waypoints[0].z_m, 5.0);

  const auto steps = all->on(topic::kSlamStep);
  ASSERT_GE(steps.size(), 3U);  // a grey world: most frames go into looking for features
  EXPECT_EQ(all->on(topic::kSlamPose).size(), steps.size()) << "one pose per step";
  EXPECT_EQ(all->on(topic::kTf).size(), steps.size());
  EXPECT_EQ(all->on(topic::kTf).back()->get<topics::TFMessage>()->transforms.size(), 8U)
      << "map → odom → base_link and the head's six links";
  EXPECT_EQ(all->on(topic::kOdom).size(), steps.size());
  for (const auto* m : all->on(topic::kSlamPose))
    EXPECT_EQ(m->get<topics::PoseWithCovarianceStamped>()->header.frame_id, topics::frame::kMap);
  for (const auto* m : all->on(topic::kOdom)) {
    const auto* o = m->get<topics::Odometry>();
    ASSERT_NE(o, nullptr);
    EXPECT_EQ(o->header.frame_id, topics::frame::kOdom);
    EXPECT_EQ(o->child_frame_id, topics::frame::kBaseLink);
  }
  // Each topic's stamps never go back, and the pose is the step's estimate in ROS's axes.
  std::map<std::string, double> last;
  for (const auto& m : all->messages) {
    const double t = m.stamp.seconds();
    EXPECT_GE(t, last[m.topic]) << m.topic;
    last[m.topic] = t;
  }
  const auto* step = steps.back()->get<topics::ActiveStep>();
  const auto* pose = all->on(topic::kSlamPose).back()->get<topics::PoseWithCovarianceStamped>();
  EXPECT_EQ(pose->pose.pose.position.x, step->estimate.z_m);
  EXPECT_EQ(pose->pose.pose.position.y, step->estimate.x_m);

  // Every captured frame: both images with their calibration, and the head's joints.
  const auto left = all->on(topic::kLeftImage);
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(all->on(topic::kRightImage).size(), left.size());
  EXPECT_EQ(all->on(topic::kLeftInfo).size(), left.size());
  EXPECT_EQ(all->on(topic::kJointStates).size(), left.size());
  const auto* image = left.front()->get<topics::Image>();
  EXPECT_EQ(image->header.frame_id, topics::frame::kLeftCameraOptical);
  EXPECT_EQ(image->encoding, "mono8");
  EXPECT_EQ(image->width, 640U);
  EXPECT_EQ(image->step, 640U);
  ASSERT_EQ(image->data.size, 640U * 480U);
  EXPECT_EQ(image->data.data[1000], 128) << "the frame's own pixels";
  const auto* info_left = all->on(topic::kLeftInfo).front()->get<topics::CameraInfo>();
  EXPECT_EQ(info_left->k[0], in.head.left.fx_px);
  EXPECT_EQ(info_left->k[2], in.head.left.cx_px);
  EXPECT_EQ(info_left->distortion_model, "plumb_bob");
  const auto* joints = all->on(topic::kJointStates).front()->get<topics::JointState>();
  EXPECT_EQ(joints->name.size(), 4U);
  EXPECT_EQ(joints->position.size(), 4U);

  // The map at the start and at the end, with its markers.
  const auto maps = all->on(topic::kSlamFeatures);
  ASSERT_GE(maps.size(), 2U);
  EXPECT_EQ(maps.front()->get<topics::FeatureMap>()->caption, "start");
  EXPECT_EQ(maps.back()->get<topics::FeatureMap>()->caption, "end");
  EXPECT_EQ(all->on(topic::kSlamLandmarks).size(), maps.size());
  // Why the run ended is a log line as well as a metric.
  const auto summary = all->messages.back().get<topics::RunSummary>();
  ASSERT_FALSE(summary->metric_names.empty());
  EXPECT_EQ(summary->metric_names.front(), "ended_with_the_cameras");
}

TEST(PipelineStream, AnEmergencyStopIsAnErrorOnRosout) {
  EstopRobot robot{3.0};
  topics::Bus bus;
  auto all = std::make_shared<Everything>();
  bus.attach_inline(all);
  run_pipeline(robot, straight_ahead(), bus);
  bus.close();
  const auto logs = all->on(topics::topic::kLog);
  // The error, and the line the run printed about it (every stderr line of the run is on
  // /rosout too, at INFO).
  int errors = 0;
  for (const auto& m : logs) {
    const auto* l = m->get<topics::Log>();
    if (l->level != topics::Log::kError) continue;
    ++errors;
    EXPECT_NE(l->msg.find("e-stop"), std::string::npos) << l->msg;
  }
  EXPECT_EQ(errors, 1);
}

// A robot that refuses one saccade (outside its soft limits): the run says so on stderr, goes
// on, and the recording keeps the line on /rosout, stamped on the robot's clock.
class RefusingRobot final : public RobotPort {
 public:
  RefusingRobot() : inner_(40) {}
  double now_s() const override { return inner_.now_s(); }
  void wait_until(double t_s) override { inner_.wait_until(t_s); }
  HeadLimits head_limits() override { return inner_.head_limits(); }
  double saccade(const common::HeadAngles& q) override {
    if (++calls_ == 2) throw std::runtime_error{"pan beyond its soft limit"};
    return inner_.saccade(q);
  }
  common::HeadAngles head_angles() const override { return inner_.head_angles(); }
  double wheelbase_m() override { return inner_.wheelbase_m(); }
  void drive(double s, double v) override { inner_.drive(s, v); }
  void stop() override { inner_.stop(); }
  common::GroundPose odometry() const override { return inner_.odometry(); }
  vision::StereoFrame capture() override { return inner_.capture(); }
  std::string describe() const override { return "robot that refuses a saccade"; }

 private:
  int calls_ = 0;
  FiniteCameraRobot inner_;
};

TEST(PipelineStream, TheRunsLogLinesAreOnRosout) {
  RefusingRobot robot;
  topics::Bus bus;
  auto all = std::make_shared<Everything>();
  bus.attach_inline(all);
  run_pipeline(robot, straight_ahead(), bus);
  bus.close();
  bool refused = false;
  for (const auto& m : all->on(topics::topic::kLog)) {
    const auto* l = m->get<topics::Log>();
    if (l->msg.find("saccade refused at t = ") == std::string::npos) continue;
    refused = true;
    EXPECT_EQ(l->level, topics::Log::kInfo);
    EXPECT_EQ(l->name, "vergence.run");
    EXPECT_NE(l->msg.find("pan beyond its soft limit"), std::string::npos) << l->msg;
    EXPECT_GT(l->stamp.seconds(), 0.0) << "the robot's clock";
  }
  EXPECT_TRUE(refused) << "the refused saccade's line is on /rosout";
  // After the run the console's lines go nowhere but stderr.
  Console::err().message("after the run");
  for (const auto& m : all->on(topics::topic::kLog))
    EXPECT_EQ(m->get<topics::Log>()->msg.find("after the run"), std::string::npos);
}

// A queued sink that stalls on its first message until the run is over.
class Stalled : public topics::Sink {
 public:
  std::string name() const override { return "stalled"; }
  void receive(const topics::Message&) override {
    std::unique_lock lock{mutex_};
    released_.wait(lock, [this] { return released; });
  }
  void release() {
    std::lock_guard lock{mutex_};
    released = true;
    released_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable released_;
  bool released = false;
};

TEST(PipelineStream, AStalledSinkNeitherBlocksTheRunNorChangesItsRecord) {
  FiniteCameraRobot alone_robot{40};
  const report::RunRecord alone = run_pipeline(alone_robot, straight_ahead());

  FiniteCameraRobot robot{40};
  topics::Bus bus;
  auto collector = std::make_shared<report::RunCollector>();
  auto stalled = std::make_shared<Stalled>();
  bus.attach_inline(collector);
  bus.attach_queued(stalled, 8);
  run_pipeline(robot, straight_ahead(), bus);  // returns although the sink never reads
  stalled->release();
  bus.close();
  const report::RunRecord with = collector->take();
  ASSERT_EQ(with.steps.size(), alone.steps.size());
  for (std::size_t i = 0; i < with.steps.size(); ++i) {
    EXPECT_EQ(with.steps[i].estimate.x_m, alone.steps[i].estimate.x_m);
    EXPECT_EQ(with.steps[i].estimate.z_m, alone.steps[i].estimate.z_m);
  }
  ASSERT_EQ(with.extra_metrics.size(), alone.extra_metrics.size());
  for (std::size_t i = 0; i < with.extra_metrics.size(); ++i) {
    const auto& [name, value] = with.extra_metrics[i];
    EXPECT_EQ(name, alone.extra_metrics[i].first);
    if (!std::isnan(alone.extra_metrics[i].second)) {
      EXPECT_EQ(value, alone.extra_metrics[i].second) << name;
    }
  }
  const auto stats = bus.stats();
  ASSERT_EQ(stats.size(), 2U);
  EXPECT_GT(stats[1].dropped, 0U) << "the stalled sink lost its oldest messages, and says so";
  EXPECT_EQ(stats[0].dropped, 0U);
}

}  // namespace
}  // namespace vergence::app
