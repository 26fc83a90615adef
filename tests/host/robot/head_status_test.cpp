// /head/status from the link's frames (robot::HeadStatusTracker): against the emulated head
// controller (firmware core and plant) driven by a ClientRobot, the status says what the node
// says and what the host asked — its mode, each axis's mode and position, the saccade's
// targets — about 10 Hz; and from those frames replayed, a node that falls silent is reported
// lost at once, and back at once.
#include "vergence/robot/head_status.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include "emulated_node.hpp"
#include "no_cameras.hpp"
#include "vergence/plant/config.hpp"
#include "vergence/robot/client_robot.hpp"
#include "vergence/robot/headlink_frames.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/transport/channel.hpp"

namespace vergence::robot {
namespace {

using test::NoCameras;

// Every /head/status published, and the frames they were made of.
class Statuses final : public topics::Sink {
 public:
  std::string name() const override { return "statuses"; }
  bool wants(std::string_view topic) const override { return topic == topics::topic::kHeadStatus; }
  void receive(const topics::Message& m) override {
    std::lock_guard lock{mutex_};
    if (const auto* s = m.get<topics::HeadStatus>()) all_.push_back(*s);
  }
  std::vector<topics::HeadStatus> all() const {
    std::lock_guard lock{mutex_};
    return all_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<topics::HeadStatus> all_;
};

struct Frame {
  transport::WireFrame::Direction direction;
  std::vector<std::uint8_t> bytes;
  double t_s;
};

transport::WireFrame wire(const Frame& f) {
  transport::WireFrame w;
  w.direction = f.direction;
  w.kind = transport::WireFrame::Kind::serial;
  w.bytes = f.bytes;
  return w;
}

// A ClientRobot's session with the emulated head controller, its frames on a bus.
class HeadStatusOnEmulator : public ::testing::Test {
 protected:
  HeadStatusOnEmulator() {
    bus.attach_inline(statuses);
    const auto epoch = transport::SteadyClock::now();
    const auto publish = headlink_frame_publisher(bus, epoch);
    channel->set_frame_tap([this, publish, epoch](const transport::WireFrame& f) {
      publish(f);
      std::lock_guard lock{mutex};
      frames.push_back({f.direction, std::vector<std::uint8_t>(f.bytes.begin(), f.bytes.end()),
                        std::chrono::duration<double>(f.host_time - epoch).count()});
    });
    client.connect();
  }
  ~HeadStatusOnEmulator() override { channel->set_frame_tap({}); }
  std::vector<Frame> tapped() {
    std::lock_guard lock{mutex};
    return frames;
  }

  std::shared_ptr<Statuses> statuses = std::make_shared<Statuses>();
  topics::Bus bus;
  test::EmulatedNode node{plant::default_robot_config_path(VERGENCE_SOURCE_DIR)};
  std::unique_ptr<transport::MessageChannel> channel =
      transport::make_stream_channel(node.host_end());
  link::Client client{*channel};
  NoCameras cameras;
  std::mutex mutex;
  std::vector<Frame> frames;
};

TEST_F(HeadStatusOnEmulator, SaysTheNodesModeTheAxesAndTheSaccadesTargets) {
  const common::HeadAngles target{0.2, -0.05, 0.04, 0.06};
  {
    ClientRobot robot(client, cameras);
    EXPECT_GT(robot.saccade(target), 0.0);
    robot.wait_until(robot.now_s() + 0.8);
    const auto all = statuses->all();
    ASSERT_FALSE(all.empty());
    const topics::HeadStatus& s = all.back();
    EXPECT_TRUE(s.link_up);
    EXPECT_LT(s.silent_s, 0.1);
    EXPECT_EQ(s.node_mode, "operational");
    EXPECT_EQ(s.health, "nominal");
    EXPECT_TRUE(s.active_faults.empty());
    ASSERT_EQ(s.axis_names.size(), 4U);
    EXPECT_EQ(s.axis_names[0], "head_pan");
    const double want[] = {target.pan_rad, target.elevation_rad, target.vergence_left_rad,
                           target.vergence_right_rad};
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(s.axis_modes[i], "holding") << i;
      EXPECT_EQ(s.axis_faults[i], "") << i;
      EXPECT_NEAR(s.commanded_position[i], want[i], 1e-6) << i;
      EXPECT_NEAR(s.measured_position[i], want[i], 0.005) << i;
    }
    EXPECT_GT(s.frames_sent, 0U);
    EXPECT_GT(s.frames_received, 100U);  // 0.8 s of telemetry at 200 Hz, at least
    EXPECT_EQ(s.decode_errors, 0U);
    // About 10 Hz: far fewer statuses than frames, and those close together carry a change.
    EXPECT_LT(all.size(), s.frames_received / 5);
    for (std::size_t i = 1; i < all.size(); ++i) {
      const double dt = all[i].header.stamp.seconds() - all[i - 1].header.stamp.seconds();
      EXPECT_GE(dt, 0.0) << i;
      if (dt < 0.099) {
        const bool changed = all[i].node_mode != all[i - 1].node_mode ||
                             all[i].axis_modes != all[i - 1].axis_modes ||
                             all[i].axis_faults != all[i - 1].axis_faults ||
                             all[i].link_up != all[i - 1].link_up ||
                             all[i].active_faults != all[i - 1].active_faults;
        EXPECT_TRUE(changed) << "status " << i << " came " << dt << " s after the last";
      }
    }
    // The axes' modes as they changed, each at once: disabled until the robot enabled them,
    // holding, moving in the saccade, holding at its end.
    std::vector<std::string> modes;
    for (const auto& st : all) {
      if (!st.axis_modes[0].empty() && (modes.empty() || modes.back() != st.axis_modes[0]))
        modes.push_back(st.axis_modes[0]);
    }
    EXPECT_EQ(modes, (std::vector<std::string>{"disabled", "holding", "moving", "holding"}));
  }
  client.disconnect();

  // The same frames again, then only the host's: the node is lost at once when its silence
  // passes the offline time, and back at once with its next frame.
  const std::vector<Frame> recorded = tapped();
  ASSERT_GT(recorded.size(), 10U);
  HeadStatusTracker tracker;
  for (const Frame& f : recorded)
    (void)tracker.push(wire(f), topics::Time::from_seconds(f.t_s));
  ASSERT_TRUE(tracker.status().link_up);
  const double end = recorded.back().t_s;
  const auto sent = std::find_if(recorded.begin(), recorded.end(), [](const Frame& f) {
    return f.direction == transport::WireFrame::Direction::sent;
  });
  const auto received = std::find_if(recorded.begin(), recorded.end(), [](const Frame& f) {
    return f.direction == transport::WireFrame::Direction::received;
  });
  ASSERT_NE(sent, recorded.end());
  ASSERT_NE(received, recorded.end());
  const double offline = HeadStatusOptions{}.offline_after_s;
  const auto still = tracker.push(wire(*sent), topics::Time::from_seconds(end + offline / 2));
  EXPECT_TRUE(tracker.status().link_up);
  (void)still;
  const auto lost = tracker.push(wire(*sent), topics::Time::from_seconds(end + offline * 1.5));
  ASSERT_TRUE(lost.has_value()) << "the loss is published at once";
  EXPECT_FALSE(lost->link_up);
  EXPECT_GE(lost->silent_s, offline * 1.5 - 1e-9);  // since the node's last frame
  EXPECT_LT(lost->silent_s, offline * 1.5 + 0.1);
  const auto back =
      tracker.push(wire(*received), topics::Time::from_seconds(end + offline * 1.5 + 0.001));
  ASSERT_TRUE(back.has_value()) << "the return is published at once";
  EXPECT_TRUE(back->link_up);
  EXPECT_EQ(back->silent_s, 0.0);
}

TEST(HeadStatus, FramesThatDoNotDecodeAreCounted) {
  HeadStatusTracker tracker;
  transport::WireFrame w;
  w.direction = transport::WireFrame::Direction::received;
  w.kind = transport::WireFrame::Kind::serial;
  static constexpr std::uint8_t kGarbage[] = {0x05, 0x11, 0x22, 0x33, 0x44, 0x00};
  w.bytes = kGarbage;  // COBS, but no headlink frame
  const auto s = tracker.push(w, topics::Time::from_seconds(1.0));
  ASSERT_TRUE(s.has_value()) << "the first frame makes a status";
  EXPECT_GT(s->decode_errors, 0U);
  EXPECT_EQ(s->frames_received, 1U);
  EXPECT_EQ(s->node_mode, "") << "nothing decoded: no mode";
  EXPECT_TRUE(std::isnan(s->measured_position[0]));
  EXPECT_TRUE(std::isnan(s->commanded_position[0]));
}

}  // namespace
}  // namespace vergence::robot
