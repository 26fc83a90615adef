// A run stands in for its robot: the pipeline on the simulated robot publishes every call it
// makes of the robot with the answer (/robot/port) and the frames; a ReplayRobot made of those
// messages, with no emulator and no renderer, gives the same pipeline the same answers, and the
// replayed run is the recorded one, step for step and bit for bit. A replay that asks otherwise
// (an option changed) says where it left the recording and still runs to its end.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "vergence/app/run/pipeline.hpp"
#include "vergence/report/collector.hpp"
#include "vergence/robot/port_log.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/sim/sim_robot.hpp"
#include "vergence/sim/world_files.hpp"
#include "vergence/topics/names.hpp"
#include "vergence/vision/head.hpp"

namespace vergence::app {
namespace {

struct Recorded {
  report::RunRecord record;
  robot::PortLog log;
};

PipelineInputs corridor_inputs(double max_sim_time_s) {
  const scenario::CheckedScenario checked = scenario::load_checked_scenario(
      scenario::resolve_scenario("corridor-round-trip", VERGENCE_CONFIG_DIR));
  PipelineInputs in;
  in.scenario = checked.scenario;
  in.scenario.max_sim_time_s = max_sim_time_s;
  in.plan = checked.plan;
  in.head = vision::load_head_model(checked.scenario.head_geometry.string());
  in.seed = 3;
  return in;
}

Recorded run_on(robot::RobotPort& robot, const PipelineInputs& in) {
  topics::Bus bus;
  auto record = std::make_shared<report::RunCollector>();
  auto log = std::make_shared<robot::PortLogCollector>();
  bus.attach_inline(record);
  bus.attach_inline(log);
  run_pipeline(robot, in, bus);
  bus.close();
  return {record->take(), log->take()};
}

Recorded run_simulated(PipelineInputs& in) {
  const scenario::CheckedScenario checked = scenario::load_checked_scenario(
      scenario::resolve_scenario("corridor-round-trip", VERGENCE_CONFIG_DIR));
  sim::SimRobotOptions so;
  so.robot_file = checked.scenario.robot;
  so.head_geometry_file = checked.scenario.head_geometry;
  so.world_file = checked.scenario.world;
  so.seed = in.seed;
  so.slip_scale = checked.scenario.slip_scale;
  sim::SimRobot robot{so};
  in.landmarks = sim::scene_landmarks(robot.scene());
  return run_on(robot, in);
}

void expect_same_run(const report::RunRecord& a, const report::RunRecord& b) {
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    const auto& x = a.steps[k];
    const auto& y = b.steps[k];
    ASSERT_EQ(x.t_s, y.t_s);
    ASSERT_EQ(x.estimate.x_m, y.estimate.x_m);
    ASSERT_EQ(x.estimate.z_m, y.estimate.z_m);
    ASSERT_EQ(x.estimate.phi_rad, y.estimate.phi_rad);
    ASSERT_EQ(x.pose_covariance, y.pose_covariance);
    ASSERT_EQ(x.truth.x_m, y.truth.x_m);
    ASSERT_EQ(x.fixated, y.fixated);
    ASSERT_EQ(x.measured, y.measured);
    ASSERT_EQ(x.volumes, y.volumes);
  }
  EXPECT_EQ(a.features_initialised, b.features_initialised);
  EXPECT_EQ(a.measurements, b.measurements);
  EXPECT_EQ(a.failed_measurements, b.failed_measurements);
  EXPECT_EQ(a.fixation_switches, b.fixation_switches);
  EXPECT_EQ(a.sim_time_s, b.sim_time_s);
  ASSERT_EQ(a.final_map.size(), b.final_map.size());
  for (std::size_t i = 0; i < a.final_map.size(); ++i) {
    EXPECT_EQ(a.final_map[i].position, b.final_map[i].position);
    EXPECT_EQ(a.final_map[i].covariance, b.final_map[i].covariance);
    EXPECT_EQ(a.final_map[i].truth, b.final_map[i].truth);
  }
}

TEST(Replay, TheRecordedRobotCallsReplayTheRunBitForBit) {
  PipelineInputs in = corridor_inputs(12.0);
  const Recorded original = run_simulated(in);
  ASSERT_GT(original.record.steps.size(), 50U);
  ASSERT_GT(original.record.measurements, 10U) << "a run that saw something";
  ASSERT_FALSE(original.log.calls.empty());
  EXPECT_EQ(original.log.left.size(), original.log.right.size());
  EXPECT_GT(original.log.left.size(), 50U) << "every frame's pixels";

  std::vector<std::string> notes;
  robot::ReplayRobot replay{original.log, [&](const std::string& n) { notes.push_back(n); }};
  const Recorded again = run_on(replay, in);
  EXPECT_TRUE(notes.empty()) << notes.front();
  EXPECT_TRUE(replay.exact());
  EXPECT_EQ(replay.calls_answered(), original.log.calls.size()) << "every call, and no more";
  expect_same_run(original.record, again.record);
  // And the replay's own log is the recording's: a replay can be replayed.
  ASSERT_EQ(again.log.calls.size(), original.log.calls.size());
  for (std::size_t i = 0; i < again.log.calls.size(); ++i) {
    ASSERT_EQ(again.log.calls[i].call, original.log.calls[i].call) << i;
    ASSERT_EQ(again.log.calls[i].result, original.log.calls[i].result) << i;
  }
}

TEST(Replay, AChangedOptionLeavesTheRecordingOnceSaysWhereAndRunsToTheEnd) {
  PipelineInputs in = corridor_inputs(8.0);
  const Recorded original = run_simulated(in);
  std::vector<std::string> notes;
  robot::ReplayRobot replay{original.log, [&](const std::string& n) { notes.push_back(n); }};
  PipelineInputs changed = in;
  changed.plan.speed_mps = 0.8 * in.plan.speed_mps;  // drives slower: the first drive differs
  const Recorded again = run_on(replay, changed);
  EXPECT_FALSE(replay.exact());
  ASSERT_EQ(notes.size(), 1U) << "said once";
  EXPECT_NE(notes[0].find("the replay left the recording at robot call"), std::string::npos)
      << notes[0];
  EXPECT_GT(again.record.steps.size(), 10U) << "and went on from the recorded frames";
  EXPECT_LE(again.record.sim_time_s, original.record.sim_time_s + 1.0);
}

TEST(Replay, ARecordingWithoutRobotCallsIsRefusedByName) {
  try {
    robot::ReplayRobot replay{robot::PortLog{}};
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string{e.what()}.find("no robot calls (/robot/port)"), std::string::npos)
        << e.what();
  }
}

TEST(Replay, ARecordedCallWithTheWrongNumberOfValuesIsAClearError) {
  robot::PortLog log;
  topics::PortCall c;
  c.call = topics::PortCall::kWheelbase;
  c.result = {0.5, 0.6};  // two numbers where one belongs
  log.calls.push_back(c);
  robot::ReplayRobot replay{log};
  try {
    (void)replay.wheelbase_m();
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string{e.what()}.find("(wheelbase_m) has 2 numbers where 1 belong"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace vergence::app
