// ActiveMapper without a robot: a front end of pure geometry (a robot standing or driving where
// the test puts it, point features the "cameras" measure exactly, a head that fixates what it
// is told) drives the policy's decisions — selection by V_S (§V-A), upkeep (§V-C), known
// landmarks (§VII), refused saccades, acquisition directions and the stop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "vergence/active/active_mapper.hpp"
#include "vergence/slam/selection.hpp"

namespace {

using namespace vergence;
using slam::FeatureId;
using slam::Vec3;

class GeometryFrontEnd : public active::FrontEnd {
 public:
  explicit GeometryFrontEnd(slam::HeadOptions head) : model_(head) {}

  // The scene: points the cameras can acquire (in the order they are asked for) and measure.
  std::vector<Vec3> acquirable;
  common::GroundPose pose;  // the true pose; odometry reports it exactly
  bool measurements_fail = false;
  bool refuse_saccades = false;
  double saccade_s = 0.05;

  // What the policy did.
  std::vector<common::HeadAngles> saccades;
  std::vector<double> acquisition_pans;  // the pan of the look that started each acquisition
  std::map<FeatureId, Vec3> truth;       // each adopted or learnt feature's true point
  std::set<FeatureId> forgotten;
  int stops = 0;
  int learnt = 0;

  double now_s() const override { return t_; }
  void wait_until(double t_s) override { t_ = std::max(t_, t_s); }
  void stop() override { ++stops; }
  common::GroundPose odometry() const override { return pose; }
  common::HeadAngles head_angles() const override { return head_; }
  common::HeadAngles fixation_of(const Vec3& p) const override {
    const Vec3 h = model_.predict(slam::PoseVector::Zero(), p).h;  // zero pose: R = W
    return {h[0], h[1], h[2], h[2]};
  }
  double saccade_duration(const common::HeadAngles& a, const common::HeadAngles& b) const override {
    return 0.1 * std::abs(a.pan_rad - b.pan_rad);
  }
  std::optional<double> saccade(const common::HeadAngles& q) override {
    saccades.push_back(q);
    if (refuse_saccades) return std::nullopt;
    head_ = q;
    return saccade_s;
  }
  void capture() override { ++captures_; }
  std::optional<Vec3> measure(FeatureId id, const Vec3&, const slam::Mat3&) override {
    if (measurements_fail) return std::nullopt;
    return model_.predict(true_pose(), truth.at(id)).h;
  }
  std::optional<active::Acquisition> acquire(
      double, const std::function<void(const common::HeadAngles&)>& look) override {
    acquisition_pans.push_back(head_.pan_rad);
    if (next_ >= acquirable.size()) return std::nullopt;
    const Vec3 p = acquirable[next_++];
    look(fixation_of(in_robot(p)));  // one fixation iteration
    active::Acquisition a;
    a.angles = model_.predict(true_pose(), p).h;
    a.truth = p;
    pending_ = p;
    return a;
  }
  void adopt(FeatureId id) override { truth[id] = pending_; }
  bool learn_appearance(FeatureId id, const slam::PoseVector&, const Vec3&, bool) override {
    ++learnt;
    truth[id] = learn_truth;
    return true;
  }
  void forget(FeatureId id) override { forgotten.insert(id); }

  Vec3 learn_truth = Vec3::Zero();  // the point a learnt landmark is (set by the test)
  int captures() const { return captures_; }

 private:
  slam::PoseVector true_pose() const { return {pose.x_m, pose.z_m, pose.phi_rad}; }
  Vec3 in_robot(const Vec3& p) const {
    const double dx = p.x() - pose.x_m, dz = p.z() - pose.z_m;
    const double c = std::cos(pose.phi_rad), s = std::sin(pose.phi_rad);
    return {dx * c - dz * s, p.y(), dx * s + dz * c};
  }

  slam::IdealisedHeadModel model_;
  double t_ = 0.0;
  common::HeadAngles head_;
  std::size_t next_ = 0;
  Vec3 pending_ = Vec3::Zero();
  int captures_ = 0;
};

active::ActiveMapperOptions options() {
  active::ActiveMapperOptions o;
  o.name = "test";
  o.frame_period_s = 0.1;
  o.min_visible_features = 3;
  o.delete_min_attempts = 4;
  o.stationary_measurements = 6;
  return o;
}

// Four points ahead at head height, spread in pan, 2-4 m away.
std::vector<Vec3> four_points(const slam::HeadOptions& head) {
  const double y = head.head_height_m;
  return {{1.0, y, 2.5}, {-1.2, y + 0.3, 3.0}, {0.3, y - 0.2, 4.0}, {-0.4, y, 2.0}};
}

TEST(ActiveMapper, AcquiresInWidelySpacedDirectionsUntilEnoughAreVisible) {
  const auto o = options();
  GeometryFrontEnd front{o.head};
  front.acquirable = four_points(o.head);
  active::ActiveMapper mapper{front, o};
  mapper.acquire_features();
  EXPECT_EQ(mapper.filter().feature_count(), 3U);
  EXPECT_EQ(mapper.visible_count(), 3U);
  EXPECT_EQ(mapper.counters().features_initialised, 3U);
  ASSERT_EQ(front.acquisition_pans.size(), 3U);
  // The first look goes to pan 1.0 and the second to the other side: never twice one way.
  EXPECT_DOUBLE_EQ(front.acquisition_pans[0], 1.0);
  EXPECT_LT(front.acquisition_pans[1], 0.0);
  // Each feature is where its point is (exact measurements, a robot that has not moved).
  for (const auto& r : mapper.filter().features())
    EXPECT_LT((mapper.filter().feature_position(r.id) - front.truth.at(r.id)).norm(), 1e-6);
  // It ends fixating one of them.
  ASSERT_TRUE(mapper.fixated());
}

TEST(ActiveMapper, StandingStillItMeasuresTheFeatureOfLargestVs) {
  const auto o = options();
  GeometryFrontEnd front{o.head};
  front.acquirable = four_points(o.head);
  active::ActiveMapper mapper{front, o};
  mapper.acquire_features();
  std::vector<active::StepOutcome> steps;
  // What §V-A prescribes for the first measurement, from slam's own scores: the largest V_S.
  const slam::IdealisedHeadModel model{o.head};
  const auto expected = slam::select_feature(mapper.filter(), model, {3.0});
  ASSERT_TRUE(expected);
  mapper.on_standing_step = [&](const active::StepOutcome& s) { steps.push_back(s); };
  mapper.stationary_measurements();
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(o.stationary_measurements));
  EXPECT_EQ(steps.front().fixated, *expected);
  for (const auto& s : steps) {
    EXPECT_TRUE(s.measured);
    EXPECT_TRUE(s.fixated);
  }
  EXPECT_EQ(mapper.counters().measurements, static_cast<std::uint64_t>(o.stationary_measurements));
  // Measuring by largest V_S spreads the measurements: more than one feature is chosen.
  std::set<FeatureId> chosen;
  for (const auto& s : steps)
    chosen.insert(*s.fixated);
  EXPECT_GT(chosen.size(), 1U);
}

TEST(ActiveMapper, FeaturesThatFailMoreThanHalfTheirAttemptsAreDeleted) {
  auto o = options();
  o.min_visible_features = 1;
  GeometryFrontEnd front{o.head};
  front.acquirable = four_points(o.head);
  active::ActiveMapper mapper{front, o};
  mapper.acquire_features();
  ASSERT_EQ(mapper.filter().feature_count(), 1U);
  const FeatureId id = *mapper.fixated();
  front.measurements_fail = true;
  active::StepOutcome step;
  for (int k = 0; k < o.delete_min_attempts - 1; ++k) {
    front.wait_until(front.now_s() + 1.0);  // the head has arrived
    mapper.measure_if_arrived(step);
    mapper.delete_failing_features();
    ASSERT_EQ(mapper.filter().feature_count(), 1U) << "deleted after " << k + 1 << " attempts";
  }
  front.wait_until(front.now_s() + 1.0);
  mapper.measure_if_arrived(step);
  EXPECT_FALSE(step.measured);
  mapper.delete_failing_features();
  EXPECT_EQ(mapper.filter().feature_count(), 0U);
  EXPECT_EQ(mapper.counters().features_deleted, 1U);
  EXPECT_EQ(mapper.counters().failed_measurements,
            static_cast<std::uint64_t>(o.delete_min_attempts));
  EXPECT_TRUE(front.forgotten.contains(id));  // the front end dropped its appearance
  EXPECT_FALSE(mapper.fixated());
}

TEST(ActiveMapper, AKnownLandmarkEntersWithZeroCovarianceWhenTheRobotIsNear) {
  auto o = options();
  const Vec3 where{0.5, o.head.head_height_m, 6.0};
  o.landmarks = {{"target", where}, {"other", {3.0, 1.0, 1.0}}};
  o.known_landmarks = {"target"};
  GeometryFrontEnd front{o.head};
  front.learn_truth = where;
  active::ActiveMapper mapper{front, o};
  mapper.add_landmarks();
  mapper.enter_landmarks_in_reach();
  EXPECT_EQ(mapper.filter().feature_count(), 0U) << "6 m away is beyond reach";
  front.pose.z_m = 4.0;  // drive 4 m towards it (odometry exact)
  mapper.predict();
  mapper.enter_landmarks_in_reach();
  ASSERT_EQ(mapper.filter().feature_count(), 1U);
  EXPECT_EQ(front.learnt, 1);
  const FeatureId id = mapper.filter().features().front().id;
  EXPECT_EQ(mapper.filter().features().front().kind, slam::FeatureKind::known);
  EXPECT_EQ(mapper.filter().feature_covariance(id).norm(), 0.0);
  EXPECT_LT((mapper.filter().feature_position(id) - where).norm(), 1e-12);
  ASSERT_NE(mapper.info(id), nullptr);
  EXPECT_EQ(mapper.info(id)->label, "target");
  EXPECT_EQ(mapper.info(id)->kind, "known");
  EXPECT_EQ(mapper.fixated(), id);  // it looks at what it has just learnt
  mapper.enter_landmarks_in_reach();
  EXPECT_EQ(mapper.filter().feature_count(), 1U) << "it enters once";
}

TEST(ActiveMapper, ALandmarkTheOptionsDoNotHoldIsAClearError) {
  auto o = options();
  o.known_landmarks = {"nowhere"};
  GeometryFrontEnd front{o.head};
  active::ActiveMapper mapper{front, o};
  try {
    mapper.add_landmarks();
    FAIL() << "no error";
  } catch (const active::ActiveError& e) {
    EXPECT_NE(std::string{e.what()}.find("no landmark labelled 'nowhere'"), std::string::npos)
        << e.what();
  }
}

TEST(ActiveMapper, RefusedSaccadesAreCountedAndLeaveTheHeadFree) {
  auto o = options();
  o.min_visible_features = 1;
  GeometryFrontEnd front{o.head};
  front.acquirable = four_points(o.head);
  active::ActiveMapper mapper{front, o};
  mapper.acquire_features();
  ASSERT_TRUE(mapper.fixated());
  front.wait_until(front.now_s() + 1.0);  // the look at the last feature has arrived
  ASSERT_FALSE(mapper.head_busy());
  front.refuse_saccades = true;
  const auto before = mapper.counters().saccades_refused;
  mapper.choose_fixation(/*moving=*/false);
  EXPECT_EQ(mapper.counters().saccades_refused, before + 1);
  EXPECT_FALSE(mapper.head_busy());
}

TEST(ActiveMapper, AStopRequestEndsAnAcquisitionBeforeItsNextLook) {
  auto o = options();
  int asked = 0;
  o.stop_requested = [&asked] { return ++asked > 1; };  // after the first direction
  GeometryFrontEnd front{o.head};
  front.acquirable = four_points(o.head);
  active::ActiveMapper mapper{front, o};
  mapper.acquire_features();
  EXPECT_EQ(front.acquisition_pans.size(), 1U);
  EXPECT_EQ(mapper.filter().feature_count(), 1U);
}

TEST(ActiveMapper, MovingItWeighsSaccadesAndCanStayOrSwitch) {
  auto o = options();
  GeometryFrontEnd front{o.head};
  front.acquirable = four_points(o.head);
  active::ActiveMapper mapper{front, o};
  mapper.acquire_features();
  const auto first = mapper.fixated();
  ASSERT_TRUE(first);
  mapper.set_control(0.3, 0.0);
  front.wait_until(front.now_s() + 1.0);
  const std::size_t saccades_before = front.saccades.size();
  mapper.choose_fixation(/*moving=*/true);
  // §V-B always ends in a look: at the same feature (staying) or at another one.
  EXPECT_EQ(front.saccades.size(), saccades_before + 1);
  ASSERT_TRUE(mapper.fixated());
  const auto expected = front.fixation_of(
      mapper.filter().feature_position(*mapper.fixated()));  // the robot is at the origin
  EXPECT_NEAR(front.saccades.back().pan_rad, expected.pan_rad, 1e-9);
}

}  // namespace
