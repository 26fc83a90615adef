// The host pipeline of the active-vision robot (Davison & Murray 2002), one camera frame per
// cycle, on any RobotPort (the simulation or a real robot):
//   1. predict the EKF with the odometry since the last frame (OdometryMotionModel);
//   2. if the head has arrived on its fixated feature: capture, search the S ellipses by NSSD
//      in both images (host/vision), update, count the attempt;
//   3. map upkeep (§V-C): delete features failing > 50 % of >= N attempts where they were
//      expected visible; when fewer than `min_visible_features` are visible, stop and acquire
//      new ones in widely spaced directions;
//   4. fixation (§V-A, §V-B): standing still, measure the visible feature of largest V_S;
//      moving, weigh staying against a saccade to each visible feature by simulating the
//      covariance over the horizon of the longest saccade (its duration from the firmware's
//      own planner, fw::saccade_duration_s, with the node's limits) and take the option with the
//      lowest maximum V_S;
//   5. navigation (host/nav): steering and speed towards the next waypoint on the estimate.
#pragma once

#include <functional>
#include <memory>
#include <random>
#include <string>

#include "vergence/nav/navigator.hpp"
#include "vergence/report/record.hpp"
#include "vergence/robot/robot_port.hpp"
#include "vergence/scenario/scenario.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/vision/head.hpp"
#include "vergence/vision/measurement.hpp"

namespace vergence::app {

struct Progress {
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  std::size_t features = 0;
  std::string fixation;  // label or "#id", or "-"
  std::size_t waypoint = 0;
  int lap = 0;
};

using robot::RobotPort;
using scenario::Scenario;

struct PipelineInputs {
  Scenario scenario;
  nav::Plan plan;
  vision::HeadModel head;  // what the host believes about its head
  // Landmarks with their world positions (the prior-knowledge file: the world file's list).
  std::vector<active::Landmark> landmarks;
  std::uint64_t seed = 1;
  std::function<void(const Progress&)> progress;  // called about once per simulated second
  // Asked once per step (and between the looks of an acquisition): true ends the run there,
  // as at the end of its plan, with what was known (SIGINT/SIGTERM of `vergence run`).
  std::function<bool()> stop_requested;
};

// A scenario obstacle the landmarks do not have is a scenario::ScenarioError (load_checked_scenario
// refuses it before a run; a caller that skips that check meets it here).
// Runs the scenario to the end of its plan (or max_sim_time_s, or until stop_requested, or the
// robot's LinkLost, said in /run/summary's head_link_lost) and publishes onto `bus` what it sees
// and estimates (docs/topics.md): /run/info first, /slam/step every step with /slam/pose,
// /odom and /tf for the sinks that want them, /slam/features (and /slam/landmarks) at the start,
// the snapshot times and the end, /rosout for what ended a run early, /run/summary last.
void run_pipeline(RobotPort& robot, const PipelineInputs& inputs, topics::Bus& bus);

// The same, with a report::RunCollector attached inline: returns the record of the run.
report::RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs);

// The same, `attach` adding the run's other sinks (the recorder) before it starts. After the
// run the bus is closed (what queued sinks still hold is delivered); a sink that dropped
// messages or failed is said on the console ("run: recorder (...) dropped 12 messages ...").
report::RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs,
                               const std::function<void(topics::Bus&)>& attach);
// The same, `detach` called when the run has ended (or thrown), before the bus is closed: for
// publishers from other threads (a link's frame tap) to stop while the bus still takes messages.
report::RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs,
                               const std::function<void(topics::Bus&)>& attach,
                               const std::function<void()>& detach);

// The same with the run's own collector behind `gate` (a replay's --from hands the outputs only
// what comes from then on: record::FromTimeGate); `attach` gates its own sinks as it likes.
using SinkGate = std::function<std::shared_ptr<topics::Sink>(std::shared_ptr<topics::Sink>)>;
report::RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs,
                               const std::function<void(topics::Bus&)>& attach,
                               const SinkGate& gate);

}  // namespace vergence::app
