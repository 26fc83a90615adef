// What the active head looked for and where, on the stream of a simulated corridor run: every
// search of the fixated feature (/slam/search: the ellipses S projects into both images and the
// matches), and the head's links on /tf at the frame's joint angles.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "vergence/app/run/pipeline.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/sim/sim_robot.hpp"
#include "vergence/sim/world_files.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/vision/head.hpp"

namespace vergence::app {
namespace {

namespace topic = topics::topic;
namespace frame = topics::frame;

class Collect : public topics::Sink {
 public:
  std::string name() const override { return "collect"; }
  void receive(const topics::Message& m) override {
    if (m.topic == topic::kSlamSearch || m.topic == topic::kTf || m.topic == topic::kLeftImage)
      messages[m.topic].push_back(m);
  }
  std::map<std::string, std::vector<topics::Message>, std::less<>> messages;
};

TEST(SearchTopics, EverySearchIsPublishedWithItsEllipsesAndMatchesAndTheHeadIsOnTf) {
  const scenario::CheckedScenario checked = scenario::load_checked_scenario(
      scenario::resolve_scenario("corridor-round-trip", VERGENCE_CONFIG_DIR));
  PipelineInputs in;
  in.scenario = checked.scenario;
  in.scenario.max_sim_time_s = 6.0;
  in.plan = checked.plan;
  in.head = vision::load_head_model(checked.scenario.head_geometry.string());
  sim::SimRobotOptions so;
  so.robot_file = checked.scenario.robot;
  so.head_geometry_file = checked.scenario.head_geometry;
  so.world_file = checked.scenario.world;
  so.slip_scale = checked.scenario.slip_scale;
  sim::SimRobot robot{so};
  in.landmarks = sim::scene_landmarks(robot.scene());
  topics::Bus bus;
  auto sink = std::make_shared<Collect>();
  bus.attach_inline(sink);
  run_pipeline(robot, in, bus);
  bus.close();

  const auto& searches = sink->messages[std::string{topic::kSlamSearch}];
  ASSERT_GT(searches.size(), 5U) << "the fixated feature is searched for in every step";
  std::size_t found = 0;
  std::map<double, bool> image_times;
  for (const auto& m : sink->messages[std::string{topic::kLeftImage}])
    image_times[m.stamp.seconds()] = true;
  for (const auto& m : searches) {
    const auto* s = m.get<topics::FeatureSearch>();
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->header.frame_id, frame::kLeftCameraOptical);
    EXPECT_TRUE(image_times.contains(s->header.stamp.seconds())) << "stamped as its frame";
    EXPECT_EQ(s->n_sigma, 3.0);
    for (const auto* e : {&s->left, &s->right}) {
      EXPECT_GT(e->cov_uu_px2, 0.0);
      EXPECT_GT(e->cov_vv_px2, 0.0);
      EXPECT_GT(e->cov_uu_px2 * e->cov_vv_px2 - e->cov_uv_px2 * e->cov_uv_px2, 0.0);
    }
    EXPECT_EQ(s->found, s->failure.empty());
    if (!s->found) continue;
    ++found;
    ASSERT_TRUE(s->left_matched && s->right_matched);
    // The match lies inside the ellipse that was searched.
    const auto inside = [&](const topics::ImageEllipse& e, double u, double v) {
      Eigen::Matrix2d c;
      c << e.cov_uu_px2, e.cov_uv_px2, e.cov_uv_px2, e.cov_vv_px2;
      const Eigen::Vector2d d{u - e.u_px, v - e.v_px};
      return d.dot(c.inverse() * d) <= s->n_sigma * s->n_sigma * 1.01;
    };
    EXPECT_TRUE(inside(s->left, s->left_match_u_px, s->left_match_v_px));
    EXPECT_TRUE(inside(s->right, s->right_match_u_px, s->right_match_v_px));
  }
  EXPECT_GT(found, searches.size() / 2) << "most searches find the feature";

  // /tf: map → odom → base_link, then the head down to both optical frames.
  const auto& tfs = sink->messages[std::string{topic::kTf}];
  ASSERT_FALSE(tfs.empty());
  const auto* tf = tfs.back().get<topics::TFMessage>();
  ASSERT_NE(tf, nullptr);
  std::map<std::string, std::string> parent;
  for (const auto& t : tf->transforms)
    parent[t.child_frame_id] = t.header.frame_id;
  EXPECT_EQ(parent[std::string{frame::kHeadPan}], frame::kBaseLink);
  EXPECT_EQ(parent[std::string{frame::kHeadElevation}], frame::kHeadPan);
  EXPECT_EQ(parent[std::string{frame::kLeftVergence}], frame::kHeadElevation);
  EXPECT_EQ(parent[std::string{frame::kRightVergence}], frame::kHeadElevation);
  EXPECT_EQ(parent[std::string{frame::kLeftCameraOptical}], frame::kLeftVergence);
  EXPECT_EQ(parent[std::string{frame::kRightCameraOptical}], frame::kRightVergence);
  EXPECT_EQ(parent[std::string{frame::kBaseLink}], frame::kOdom);
}

}  // namespace
}  // namespace vergence::app
