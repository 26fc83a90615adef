// The RunCollector turns the pipeline's stream into the record the outputs are written from.
#include "vergence/report/collector.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "vergence/topics/names.hpp"

namespace vergence::report {
namespace {

namespace t = topics::topic;

topics::ActiveStep step(double t_s, topics::GroundPose truth, topics::GroundPose estimate) {
  topics::ActiveStep s;
  s.header.stamp = topics::Time::from_seconds(t_s);
  s.truth = truth;
  s.estimate = estimate;
  s.pose_covariance = {0.01, 0, 0, 0, 0.02, 0, 0, 0, 0.003};
  return s;
}

struct Stream {
  topics::Bus bus;
  std::shared_ptr<RunCollector> collector = std::make_shared<RunCollector>();
  Stream() { bus.attach_inline(collector); }
};

TEST(RunCollector, BuildsTheRecordFromTheStream) {
  Stream s;
  topics::RunInfo info;
  info.scenario = "corridor";
  info.seed = 7;
  info.waypoints = {{0.0, 2.0}, {0.0, 4.0}};
  info.scene_outline = {{-1.0, 0.0, -1.0, 10.0}};
  info.obstacles = {{"bench", 0.5, 2.0}};
  s.bus.publish(t::kRunInfo, info);
  // Out along +z and back; the bench at x = 0.5, z = 2 is on the robot's left (+x) as it goes
  // out (φ = 0): the robot passes right of it.
  for (int i = 0; i <= 40; ++i) {
    const double z = i <= 20 ? 0.2 * i : 0.2 * (40 - i);
    topics::ActiveStep m = step(0.05 * i, {0.0, z, 0.0}, {0.01 * (i <= 20 ? i : 40 - i), z, 0.0});
    if (i % 2 == 0) {
      m.has_fixation = true;
      m.fixated_id = 3;
      m.measured = i % 4 == 0;
      m.visible_ids = {3, 5};
      m.visible_volumes = {1e-4, 2e-4};
    }
    s.bus.publish(t::kSlamStep, m);
  }
  topics::FeatureMap end;
  end.header.stamp = topics::Time::from_seconds(2.0);
  end.caption = "end";
  topics::Feature f;
  f.id = 3;
  f.label = "door";
  f.kind = "known";
  f.position = {1.0, 1.5, 3.0};
  f.covariance = {1e-4, 0, 0, 0, 2e-4, 0, 0, 0, 3e-4};
  f.has_truth = true;
  f.truth = {1.01, 1.5, 3.0};
  f.attempts = 10;
  f.successes = 9;
  end.features = {f};
  s.bus.publish(t::kSlamFeatures, end);
  topics::RunSummary sum;
  sum.measurements = 11;
  sum.failed_measurements = 2;
  sum.fixation_switches = 4;
  sum.acquisition_failures = 1;
  sum.saccades_refused = 0;
  sum.sim_time_s = 2.0;
  sum.head_faulted = true;
  sum.head_faulted_at_s = 1.9;
  sum.head_faulted_message = "pan: overcurrent";
  sum.metric_names = {"refixation_sigma_before_m"};
  sum.metric_values = {0.3};
  s.bus.publish(t::kRunSummary, sum);
  topics::Log unrelated;
  s.bus.publish(t::kLog, unrelated);

  const RunRecord& r = s.collector->record();
  EXPECT_EQ(r.scenario, "corridor");
  EXPECT_EQ(r.seed, 7U);
  ASSERT_EQ(r.waypoints.size(), 2U);
  EXPECT_EQ(r.waypoints[1].second, 4.0);
  ASSERT_EQ(r.scene_outline.size(), 1U);
  ASSERT_EQ(r.steps.size(), 41U);
  EXPECT_DOUBLE_EQ(r.steps[10].t_s, 0.5);
  EXPECT_EQ(r.steps[4].fixated, 3U);
  EXPECT_TRUE(r.steps[4].measured);
  EXPECT_FALSE(r.steps[1].fixated.has_value());
  ASSERT_EQ(r.steps[4].volumes.size(), 2U);
  EXPECT_EQ(r.steps[4].volumes[1].first, 5U);
  EXPECT_EQ(r.steps[4].pose_covariance(1, 1), 0.02);
  ASSERT_EQ(r.final_map.size(), 1U);
  EXPECT_EQ(r.final_map[0].label, "door");
  ASSERT_TRUE(r.final_map[0].truth.has_value());
  EXPECT_EQ(r.final_map[0].truth->x(), 1.01);
  EXPECT_EQ(r.final_map[0].covariance(2, 2), 3e-4);
  EXPECT_EQ(r.snapshots.size(), 1U);
  EXPECT_EQ(r.measurements, 11U);
  EXPECT_EQ(r.fixation_switches, 4U);
  ASSERT_TRUE(r.head_faulted_at_s.has_value());
  EXPECT_EQ(*r.head_faulted_at_s, 1.9);
  EXPECT_FALSE(r.head_link_lost_at_s.has_value());
  // The extra metrics: the run's own first, then those the collector derived, in this order.
  std::vector<std::string> names;
  for (const auto& [n, v] : r.extra_metrics)
    names.push_back(n);
  EXPECT_EQ(names,
            (std::vector<std::string>{"refixation_sigma_before_m", "acquisition_failures",
                                      "far_end_position_error_m", "far_end_rms_position_error_m",
                                      "saccades_refused", "obstacle_bench_min_distance_m",
                                      "obstacle_bench_passed_left"}));
  const auto value = [&](const std::string& n) {
    for (const auto& [k, v] : r.extra_metrics)
      if (k == n) return v;
    return std::nan("");
  };
  EXPECT_DOUBLE_EQ(value("far_end_position_error_m"), 0.2) << "the error at the farthest step";
  // Far end: the steps within 1 m of the farthest reach (4 m): z >= 3, i = 15..25, errors
  // 0.01·(15..20..15).
  double sum2 = 0.0;
  for (int i = 15; i <= 25; ++i) {
    const double e = 0.01 * (i <= 20 ? i : 40 - i);
    sum2 += e * e;
  }
  EXPECT_DOUBLE_EQ(value("far_end_rms_position_error_m"), std::sqrt(sum2 / 11.0));
  EXPECT_DOUBLE_EQ(value("obstacle_bench_min_distance_m"), 0.5);
  EXPECT_EQ(value("obstacle_bench_passed_left"), -1.0) << "the bench was on the robot's left";
}

TEST(RunCollector, ARealRobotHasNoTruthToJudgeBy) {
  Stream s;
  topics::RunInfo info;
  info.obstacles = {{"bench", 0.5, 2.0}};
  s.bus.publish(t::kRunInfo, info);
  s.bus.publish(t::kSlamStep, step(0.05, topics::kUnknownGroundPose, {0.0, 0.1, 0.0}));
  s.bus.publish(t::kRunSummary, topics::RunSummary{});
  const RunRecord& r = s.collector->record();
  ASSERT_EQ(r.steps.size(), 1U);
  EXPECT_TRUE(std::isnan(r.steps[0].truth.x_m));
  for (const auto& [n, v] : r.extra_metrics) {
    EXPECT_EQ(n.find("obstacle_"), std::string::npos) << "no obstacle metrics without truth";
    if (n.rfind("far_end", 0) == 0) {
      EXPECT_TRUE(std::isnan(v)) << n;
    }
  }
}

}  // namespace
}  // namespace vergence::report
