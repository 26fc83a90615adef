// A grid vehicle's recorded inputs and exchanges as a replay's sources (coop/vehicle_log.hpp):
// given back in the order they were read, refused by name where they do not make sense or do not
// fit what the replay asks.
#include "vergence/coop/vehicle_log.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "vergence/coop/messages.hpp"

namespace vergence::coop {
namespace {

topics::Message message(const std::string& topic, topics::Payload payload) {
  topics::Message m;
  m.topic = topic;
  m.payload = std::make_shared<const topics::Payload>(std::move(payload));
  return m;
}

topics::Message input(std::uint8_t kind, double t, std::vector<double> values,
                      std::vector<float> ranges = {}) {
  topics::VehicleInput in;
  in.kind = kind;
  in.t_s = t;
  in.values = std::move(values);
  in.ranges = std::move(ranges);
  return message("/a/input", in);
}

topics::PeerExchange exchange(double t) {
  topics::PeerExchange x;
  x.t_s = t;
  OdometryMessage pose;
  to_message(grid::Pose2{1.0, 2.0, 0.3}, Eigen::Matrix3d::Identity(), t, "map", "run_b/map", pose);
  x.poses.push_back(std::get<topics::Odometry>(to_stream(pose.msg)));
  x.dropped_poses = 2;
  return x;
}

std::shared_ptr<VehicleLog> sample_log() {
  auto log = std::make_shared<VehicleLog>("a");
  EXPECT_TRUE(log->add(input(topics::VehicleInput::kGpsFix, 0.0, {1.5, 2.5, 7.0})));
  EXPECT_TRUE(log->add(input(topics::VehicleInput::kHeading, 0.0, {0.25})));
  EXPECT_TRUE(log->add(input(topics::VehicleInput::kScan, 0.1, {-1.0, 0.01, 30.0}, {4.5F, 5.5F})));
  EXPECT_TRUE(log->add(input(topics::VehicleInput::kIncrement, 0.1, {0.1, 0.0, 0.01})));
  EXPECT_TRUE(log->add(message("/a/peer_exchange", exchange(0.5))));
  EXPECT_FALSE(log->add(message("/b/input", topics::VehicleInput{}))) << "another vehicle's";
  return log;
}

TEST(VehicleLog, TheInputsComeBackInTheOrderTheyWereReadAndEndWithTheRecording) {
  const auto log = sample_log();
  EXPECT_EQ(log->scans(), 1U);
  EXPECT_EQ(log->fixes(), 1U);
  EXPECT_EQ(log->increments(), 1U);
  EXPECT_EQ(log->exchanges(), 1U);
  LoggedInputs in{log};
  EXPECT_EQ(in.odometry().initial_heading_rad(), 0.25);
  const auto fix = in.gps().next();
  ASSERT_TRUE(fix);
  EXPECT_EQ(fix->x_m, 1.5);
  EXPECT_EQ(fix->sigma_m, 7.0);
  EXPECT_FALSE(in.gps().next());
  const auto scan = in.scans().next();
  ASSERT_TRUE(scan);
  EXPECT_EQ(scan->time_s, 0.1);
  EXPECT_EQ(scan->angle_increment_rad, 0.01);
  EXPECT_EQ(scan->ranges_m, (std::vector<float>{4.5F, 5.5F}));
  EXPECT_FALSE(in.scans().next());
  EXPECT_EQ(in.odometry().increment_to(0.1).theta, 0.01);
  EXPECT_THROW(in.odometry().increment_to(0.2), VehicleLogError) << "the recording has no more";
}

TEST(VehicleLog, OdometryForAnotherTimeThanRecordedIsAClearError) {
  LoggedInputs in{sample_log()};
  try {
    in.odometry().increment_to(0.2);
    ADD_FAILURE() << "no error";
  } catch (const VehicleLogError& e) {
    EXPECT_NE(std::string{e.what()}.find("asked for the odometry to 0.200 s, the recording's next "
                                         "is to 0.100 s"),
              std::string::npos)
        << e.what();
  }
}

TEST(VehicleLog, InputsThatDoNotMakeSenseAreRefusedByName) {
  VehicleLog log{"a"};
  try {
    log.add(input(topics::VehicleInput::kIncrement, 0.3, {0.1, 0.2}));
    ADD_FAILURE() << "no error";
  } catch (const VehicleLogError& e) {
    EXPECT_NE(
        std::string{e.what()}.find("/a/input at 0.300 s: a increment has 3 values, this one 2"),
        std::string::npos)
        << e.what();
  }
  EXPECT_THROW(log.add(input(9, 0.0, {})), VehicleLogError);
  EXPECT_THROW(log.add(message("/a/input", topics::Log{})), VehicleLogError);
  EXPECT_THROW(log.add(message("/a/peer_exchange", topics::VehicleInput{})), VehicleLogError);
  log.add(input(topics::VehicleInput::kHeading, 0.0, {0.1}));
  EXPECT_THROW(log.add(input(topics::VehicleInput::kHeading, 0.0, {0.1})), VehicleLogError);
  LoggedInputs none{std::make_shared<VehicleLog>("c")};
  EXPECT_THROW(none.odometry().initial_heading_rad(), VehicleLogError);
}

TEST(VehicleLog, TheOtherVehicleAnswersAsRecordedAndTheRecordingsEndEndsTheRun) {
  ReplayPeerLink link{sample_log(), "run_a", "run_b"};
  EXPECT_EQ(link.other_robot(), "run_b");
  const auto first = link.receive(0.5, true, {});
  ASSERT_TRUE(first);
  ASSERT_EQ(first->poses.size(), 1U);
  EXPECT_EQ(first->poses[0].child_frame_id, "run_b/map");
  EXPECT_EQ(link.drops().poses, 2U) << "the recorded counts";
  EXPECT_TRUE(link.consumed());
  EXPECT_FALSE(link.receive(1.0, true, {})) << "the recording ends: as a stop";
}

TEST(VehicleLog, AnExchangeAtAnotherTimeIsAClearErrorAndABadSampleIsLeftOutAndSaid) {
  ReplayPeerLink wrong{sample_log(), "run_a", "run_b"};
  try {
    (void)wrong.receive(1.0, true, {});
    ADD_FAILURE() << "no error";
  } catch (const VehicleLogError& e) {
    EXPECT_NE(std::string{e.what()}.find("the replay exchanges at 1.000 s, the recording's next "
                                         "exchange is at 0.500 s"),
              std::string::npos)
        << e.what();
  }
  auto log = std::make_shared<VehicleLog>("a");
  topics::PeerExchange x = exchange(0.5);
  x.poses.push_back(x.poses[0]);
  x.poses[1].pose.pose.orientation = {0.5, 0.5, 0.0, 0.7};  // not a rotation about Z
  log->add(message("/a/peer_exchange", x));
  std::vector<std::string> notes;
  ReplayPeerLink link{log, "run_a", "run_b",
                      [&notes](const std::string& n) { notes.push_back(n); }};
  const auto got = link.receive(0.5, true, {});
  ASSERT_TRUE(got);
  EXPECT_EQ(got->poses.size(), 1U);
  ASSERT_EQ(notes.size(), 1U);
  EXPECT_NE(notes[0].find("/a/peer_exchange at 0.500 s: a recorded pose left out"),
            std::string::npos)
      << notes[0];
}

}  // namespace
}  // namespace vergence::coop
