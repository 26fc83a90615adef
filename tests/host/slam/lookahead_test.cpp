#include "vergence/slam/lookahead.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "test_support.hpp"
#include "vergence/slam/motion_model.hpp"
#include "vergence/slam/selection.hpp"

namespace vergence::slam {
namespace {

struct Map {
  IdealisedHeadModel head;
  BicycleMotionModel bike;
  Filter filter{PoseVector(0, 0, 0), Mat3(Vec3(1e-4, 1e-4, 1e-5).asDiagonal())};
  std::vector<FeatureId> ids;
  Map() {
    const Vec3 zs[] = {{0.3, 0.05, 0.03}, {-0.5, -0.1, 0.02}, {0.9, 0.1, 0.04},
                       {-1.1, 0.0, 0.05}, {0.0, 0.2, 0.025},  {0.6, -0.2, 0.015}};
    for (const Vec3& z : zs) {
      ids.push_back(filter.add_feature(head, z));
      filter.predict(bike.step(filter.pose(), {0.2, 0.1, 0.5}));
    }
    // A known landmark as well: its blocks are zero and must stay so.
    ids.push_back(filter.add_known_feature({0.5, 1.2, 4.0}));
  }
};

// Runs the same simulation on a copy of the whole filter: predictions, and zero-innovation
// measurements (so the means follow the predicted poses exactly as in the lookahead).
Filter simulate_on_copy(const Map& m, const std::vector<MotionStep>& steps,
                        const std::vector<FeatureId>& measured) {
  Filter copy = m.filter;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    copy.predict(steps[k]);
    const FeatureId id = measured[k];
    EXPECT_TRUE(
        copy.update(id, m.head, copy.predict_measurement(id, m.head).prediction.h).accepted);
  }
  return copy;
}

std::vector<MotionStep> plan(const Map& m, int k) {
  std::vector<MotionStep> steps;
  PoseVector p = m.filter.pose();
  for (int i = 0; i < k; ++i) {
    steps.push_back(m.bike.step(p, {0.3, -0.05, 0.2}));
    p = steps.back().pose;
  }
  return steps;
}

TEST(Lookahead, EqualsTheFullFilterForEveryFeatureAfterKSteps) {
  const Map m;
  const std::vector<MotionStep> steps = plan(m, 5);
  Lookahead la;  // reused across candidates
  for (FeatureId candidate : {m.ids[0], m.ids[4], m.ids[6]}) {
    const FeatureId active[] = {candidate};
    la.reset(m.filter, active);
    for (const MotionStep& s : steps) {
      la.predict(s);
      la.update(candidate, m.head);
    }
    const Filter full = simulate_on_copy(m, steps, std::vector<FeatureId>(steps.size(), candidate));
    EXPECT_LT((la.pose_covariance() - full.pose_covariance()).cwiseAbs().maxCoeff(), 1e-15);
    for (FeatureId j : m.ids) {
      const Mat3 expected = full.predict_measurement(j, m.head).S;
      EXPECT_LT((la.innovation_covariance(j, m.head) - expected).cwiseAbs().maxCoeff(),
                1e-15 + 1e-10 * expected.cwiseAbs().maxCoeff())
          << "candidate " << candidate << " feature " << j;
    }
    // max_volume agrees with scoring the copy.
    const auto best = la.max_volume(m.head, 3.0);
    ASSERT_TRUE(best.id.has_value());
    EXPECT_EQ(*best.id, select_feature(full, m.head));
  }
}

TEST(Lookahead, SwitchingFixationBetweenTwoActiveFeatures) {
  // Track feature 0 for two steps, saccade (two steps without measurement), then feature 3.
  const Map m;
  const std::vector<MotionStep> steps = plan(m, 5);
  Lookahead la;
  const FeatureId active[] = {m.ids[0], m.ids[3]};
  la.reset(m.filter, active);
  Filter full = m.filter;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    la.predict(steps[k]);
    full.predict(steps[k]);
    if (k == 2 || k == 3) continue;
    const FeatureId id = k < 2 ? m.ids[0] : m.ids[3];
    la.update(id, m.head);
    full.update(id, m.head, full.predict_measurement(id, m.head).prediction.h);
  }
  for (FeatureId j : m.ids) {
    const Mat3 expected = full.predict_measurement(j, m.head).S;
    EXPECT_LT((la.innovation_covariance(j, m.head) - expected).cwiseAbs().maxCoeff(),
              1e-15 + 1e-10 * expected.cwiseAbs().maxCoeff());
  }
}

// §V-B through choose_fixation: the choice is the option whose simulated future has the lowest
// maximum V_S, computed exactly as the full filter would; a saccade that costs more
// measurements than the horizon leaves is never worth it.
TEST(ChooseFixation, PicksTheOptionWithTheLowestMaximumVolume) {
  Map m;
  std::vector<MotionStep> steps;
  PoseVector pose = m.filter.pose();
  for (int k = 0; k < 4; ++k) {
    steps.push_back(m.bike.step(pose, {0.3, 0.0, 0.1}));
    pose = steps.back().pose;
  }
  Lookahead work;
  std::vector<FixationOption> options{{m.ids[0], 0}};
  for (std::size_t i = 1; i + 1 < m.ids.size(); ++i)
    options.push_back({m.ids[i], 1});
  const FixationChoice c = choose_fixation(m.filter, m.head, options, steps, work);
  // Reference: the same simulation on copies of the whole filter.
  double best = 1e300;
  std::size_t best_i = 0;
  for (std::size_t i = 0; i < options.size(); ++i) {
    Filter copy = m.filter;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      copy.predict(steps[k]);
      if (static_cast<int>(k) >= options[i].lost_measurements) {
        const FeatureId id = options[i].feature;
        copy.update(id, m.head, copy.predict_measurement(id, m.head).prediction.h);
      }
    }
    double worst = 0.0;
    for (const auto& s : score_features(copy, m.head))
      if (s.visibility == kVisible) worst = std::max(worst, s.volume);
    if (worst < best) best = worst, best_i = i;
  }
  EXPECT_EQ(c.option, best_i);
  EXPECT_NEAR(c.max_volume, best, 1e-9 * best);
  // With every saccade losing the whole horizon, staying (listed first) wins.
  for (std::size_t i = 1; i < options.size(); ++i)
    options[i].lost_measurements = 10;
  EXPECT_EQ(choose_fixation(m.filter, m.head, options, steps, work).option, 0U);
  EXPECT_THROW(choose_fixation(m.filter, m.head, {}, steps, work), std::invalid_argument);
}

TEST(Lookahead, RefusesMisuse) {
  const Map m;
  Lookahead la;
  EXPECT_THROW(la.predict(MotionStep{}), std::logic_error);
  const FeatureId too_many[] = {m.ids[0], m.ids[1], m.ids[2], m.ids[3]};
  EXPECT_THROW(la.reset(m.filter, too_many), std::invalid_argument);
  const FeatureId absent[] = {999};
  EXPECT_THROW(la.reset(m.filter, absent), std::invalid_argument);
  const FeatureId one[] = {m.ids[0]};
  la.reset(m.filter, one);
  EXPECT_THROW(la.update(m.ids[1], m.head), std::invalid_argument);
}

}  // namespace
}  // namespace vergence::slam
