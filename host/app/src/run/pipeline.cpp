#include "vergence/app/run/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <thread>

#include "vergence/active/active_mapper.hpp"
#include "vergence/app/console.hpp"
#include "vergence/report/collector.hpp"
#include "vergence/robot/port_log.hpp"
#include "vergence/robot/robot_front_end.hpp"
#include "vergence/topics/convert.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::app {
namespace {

using robot::CamerasEnded;
using robot::EmergencyStop;
using robot::HeadFaulted;
using robot::LinkLost;
using robot::RobotFrontEnd;
using slam::FeatureId;
using slam::PoseVector;

namespace topic = topics::topic;

topics::GroundPose ground_pose(const PoseVector& p) {
  return {p[0], p[1], p[2]};
}

topics::Covariance3 covariance3(const Eigen::Matrix3d& m) {
  topics::Covariance3 c{};
  for (Eigen::Index i = 0; i < 3; ++i)
    for (Eigen::Index j = 0; j < 3; ++j)
      c[static_cast<std::size_t>(i * 3 + j)] = m(i, j);
  return c;
}

topics::Point point(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// The active-vision policy's options from the scenario, the head model and the landmarks.
active::ActiveMapperOptions mapper_options(const PipelineInputs& in, double wheelbase_m) {
  const Scenario& sc = in.scenario;
  active::ActiveMapperOptions o;
  o.name = sc.name;
  o.frame_period_s = 1.0 / sc.frame_rate_hz;
  o.fixation = sc.fixation;
  o.min_visible_features = sc.min_visible_features;
  o.delete_min_attempts = sc.delete_min_attempts;
  o.stationary_measurements = sc.stationary_measurements;
  o.script = sc.script;
  o.refixate = sc.refixate;
  o.known_landmarks = sc.known_landmarks;
  for (const auto& p : sc.prior_landmarks)
    o.prior_landmarks.push_back({p.label, p.sigma_m});
  o.landmarks = in.landmarks;
  o.max_time_s = sc.max_sim_time_s;
  o.stop_requested = in.stop_requested;
  if (sc.odometry_translation_fraction)
    o.odometry.translation_noise_fraction = *sc.odometry_translation_fraction;
  if (sc.odometry_rotation_fraction)
    o.odometry.rotation_noise_fraction = *sc.odometry_rotation_fraction;
  if (sc.odometry_rotation_per_m_rad)
    o.odometry.rotation_noise_per_m_rad = *sc.odometry_rotation_per_m_rad;
  o.head.interocular_m = in.head.geometry.interocular_m;
  o.head.head_height_m = in.head.geometry.head_height_m;
  o.bicycle.wheelbase_m = wheelbase_m;
  o.seed = in.seed;
  return o;
}

// The wiring of one run: the loop over camera frames and the navigator, publishing what happens
// onto the bus. The policy is active::ActiveMapper's.
class Pipeline {
 public:
  Pipeline(RobotPort& robot, const PipelineInputs& in, topics::Bus& bus)
      : port_(robot, bus),
        robot_(port_),
        in_(in),
        bus_(bus),
        sc_(in.scenario),
        period_s_(1.0 / sc_.frame_rate_hz),
        wheelbase_m_(robot_.wheelbase_m()),
        front_(robot_, in.head),
        mapper_(front_, mapper_options(in, wheelbase_m_)),
        navigator_(in.plan, vehicle_limits(wheelbase_m_)) {
    front_.publish_to(&bus_);
    front_.notes_to(
        [](const std::string& note) { Console::err().message("run: %s", note.c_str()); });
    mapper_.on_standing_step = [this](const active::StepOutcome& o) { publish_step(o); };
    wall_start_ = std::chrono::steady_clock::now();
    // The run's log lines (what it says on stderr while it runs) on /rosout; only this thread's.
    // The stamp is the step's time: asking the robot would be a call of the recorded port, which a
    // replay (whose lines differ) would not make.
    Console::err().set_tap([this, self = std::this_thread::get_id()](const std::string& line) {
      if (std::this_thread::get_id() != self || !bus_.wanted(topic::kLog)) return;
      topics::Log m;
      m.stamp = topics::Time::from_seconds(step_time_s_);
      m.level = topics::Log::kInfo;
      m.name = "vergence.run";
      m.msg = line;
      bus_.publish(topic::kLog, std::move(m));
    });
  }
  ~Pipeline() { Console::err().set_tap({}); }
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void run() {
    mapper_.add_landmarks();
    add_obstacles();
    publish_info();
    if (sc_.initial_features > 0) mapper_.acquire_features(sc_.initial_features);
    snapshot("start");
    std::size_t next_snapshot = 0;
    std::vector<double> snaps = sc_.snapshot_times_s;
    std::sort(snaps.begin(), snaps.end());
    double next_progress = 0.0;
    double next_live_map = 1.0;
    double t = robot_.now_s();
    step_time_s_ = t;
    try {
      while (t < sc_.max_sim_time_s && !stop_requested()) {
        t += period_s_;
        robot_.wait_until(t);
        mapper_.predict();
        active::StepOutcome step;
        step.t_s = robot_.now_s();
        step_time_s_ = step.t_s;
        mapper_.measure_if_arrived(step);
        mapper_.delete_failing_features();
        mapper_.enter_landmarks_in_reach();
        const nav::DriveCommand cmd = navigate();
        const bool moving = !cmd.finished && !cmd.step_pause && cmd.speed_mps > 0.0;
        if (cmd.finished) {
          publish_step(step);
          if (scripted()) refixate_at_end();
          if (sc_.final_selection) final_selection();
          break;
        }
        if (scripted()) {
          drive(cmd);
          mapper_.scripted_fixation(cmd.waypoint_index, cmd.target.x_m, cmd.target.z_m);
        } else if (mapper_.visible_count() < static_cast<std::size_t>(sc_.min_visible_features)) {
          stop_base();
          mapper_.acquire_features();
          t = robot_.now_s();
        } else if (cmd.step_pause) {
          stop_base();
          mapper_.stationary_measurements();
          navigator_.resume();
          t = robot_.now_s();
        } else {
          drive(cmd);
          mapper_.choose_fixation(moving);
        }
        publish_step(step);
        while (next_snapshot < snaps.size() && robot_.now_s() >= snaps[next_snapshot])
          snapshot("t = " + std::to_string(static_cast<int>(snaps[next_snapshot++])) + " s");
        // The map as it grows, once a simulated second, for the live views (caption "live":
        // the run's report takes only the snapshots above).
        if (robot_.now_s() >= next_live_map) {
          snapshot(std::string{topics::FeatureMap::kLiveCaption});
          next_live_map = robot_.now_s() + 1.0;
        }
        if (in_.progress && robot_.now_s() >= next_progress) {
          report_progress(cmd);
          next_progress = robot_.now_s() + 1.0;
        }
      }
    } catch (const CamerasEnded&) {
      // A finite camera source (a recording) is over: the run ends here, outputs and all.
      extra("ended_with_the_cameras", 1.0);
    } catch (const EmergencyStop& e) {
      // The e-stop stopped the robot: the run ends with what it has.
      app::Console::err().message("run: %s: the run ends here", e.what());
      log(topics::Log::kError, std::string{e.what()} + ": the run ends here");
      extra("ended_by_emergency_stop", 1.0);
    } catch (const LinkLost& e) {
      // The head controller is gone: nothing can be commanded or waited for; its watchdog has
      // stopped the axes. The run ends with what was known until then.
      link_lost(e);
    } catch (const HeadFaulted& e) {
      // A head axis faulted: it will not move again until the fault is cleared by hand.
      summary_.head_faulted = true;
      summary_.head_faulted_at_s = e.at_s();
      summary_.head_faulted_message = e.what();
      log(topics::Log::kError, e.what());
    }
    if (!summary_.head_link_lost) {
      try {
        stop_base();
        robot_.wait_until(robot_.now_s() + 0.5);
      } catch (const LinkLost& e) {
        link_lost(e);
      }
    }
    mapper_.predict();
    snapshot("end");
    const active::ActiveCounters& c = mapper_.counters();
    summary_.header.stamp = topics::Time::from_seconds(robot_.now_s());
    summary_.features_initialised = c.features_initialised;
    summary_.features_deleted = c.features_deleted;
    summary_.measurements = c.measurements;
    summary_.failed_measurements = c.failed_measurements;
    summary_.fixation_switches = c.fixation_switches;
    summary_.acquisition_failures = c.acquisition_failures;
    summary_.saccades_refused = c.saccades_refused;
    summary_.sim_time_s = robot_.now_s();
    summary_.wall_time_s = wall_s();
    bus_.publish(topic::kRunSummary, std::move(summary_));
  }

 private:
  // What the navigator may ask of the base: the robot's own wheelbase; steering inside the
  // switches of config/robot/default.yaml at +-0.62 rad (the soft limits sit inside them), a
  // drive that reverses for three-point turns.
  static nav::VehicleLimits vehicle_limits(double wheelbase_m) {
    nav::VehicleLimits v;
    v.wheelbase_m = wheelbase_m;
    v.max_steer_rad = 0.55;
    v.max_speed_mps = 0.5;
    v.can_reverse = true;
    return v;
  }

  void link_lost(const LinkLost& e) {
    summary_.head_link_lost = true;
    summary_.head_link_lost_at_s = e.at_s();
    summary_.head_link_lost_message = e.what();
    log(topics::Log::kError, e.what());
  }

  // A number of the run's own for metrics.json (RunSummary's metrics, in the order they arise).
  void extra(std::string name, double value) {
    summary_.metric_names.push_back(std::move(name));
    summary_.metric_values.push_back(value);
  }

  void log(std::uint8_t level, std::string text) {
    if (!bus_.wanted(topic::kLog)) return;
    topics::Log m;
    m.stamp = topics::Time::from_seconds(robot_.now_s());
    m.level = level;
    m.name = "vergence.run";
    m.msg = std::move(text);
    bus_.publish(topic::kLog, std::move(m));
  }

  // /run/info: what the run is, before its first step.
  void publish_info() {
    topics::RunInfo info;
    info.header.stamp = topics::Time::from_seconds(robot_.now_s());
    info.header.frame_id = topics::frame::kWorld;
    info.scenario = sc_.name;
    info.seed = in_.seed;
    for (const auto& w : in_.plan.waypoints)
      info.waypoints.push_back({w.x_m, w.z_m});
    for (const auto& o : obstacles_)
      info.obstacles.push_back({o.label, o.x_m, o.z_m});
    bus_.publish(topic::kRunInfo, std::move(info));
  }

  bool stop_requested() const { return in_.stop_requested && in_.stop_requested(); }
  bool scripted() const { return mapper_.policy() == active::FixationPolicy::scripted; }

  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  }

  void add_obstacles() {
    for (const auto& label : sc_.obstacles) {
      const auto it = std::find_if(in_.landmarks.begin(), in_.landmarks.end(),
                                   [&](const active::Landmark& l) { return l.label == label; });
      if (it == in_.landmarks.end())
        throw scenario::ScenarioError{"scenario " + sc_.name + ": no landmark labelled '" + label +
                                      "' in the world file"};
      obstacles_.push_back({it->label, it->position.x(), it->position.z()});
    }
  }

  void drive(const nav::DriveCommand& cmd) {
    robot_.drive(cmd.steer_rad, cmd.speed_mps);
    mapper_.set_control(cmd.speed_mps, cmd.steer_rad);
    speed_mps_ = cmd.speed_mps;
    steer_rad_ = cmd.steer_rad;
  }

  // The base stops: /odom's twist says so from the next step on. (The filter's motion model
  // takes the odometry, not this command, so its estimates do not depend on it.)
  void stop_base() {
    robot_.stop();
    speed_mps_ = 0.0;
  }

  nav::DriveCommand navigate() {
    const PoseVector p = mapper_.pose();
    return navigator_.update({p[0], p[1], p[2]}, obstacles_);
  }

  // §IV: at the end, measure the first feature again; the drift and the uncertainty that grew
  // over the run drop. Reported before and after as extra metrics.
  void refixate_at_end() {
    const auto id = mapper_.refixation_target();
    if (!id) return;
    stop_base();
    const auto error = [this] {
      const auto t = robot_.true_pose();
      const PoseVector e = mapper_.pose();
      return t ? std::hypot(t->x_m - e[0], t->z_m - e[1])
               : std::numeric_limits<double>::quiet_NaN();
    };
    snapshot("before re-fixation");
    const double sigma_before = mapper_.position_sigma_m(), error_before = error();
    mapper_.refixate(*id);
    extra("refixation_sigma_before_m", sigma_before);
    extra("refixation_sigma_after_m", mapper_.position_sigma_m());
    extra("refixation_error_before_m", error_before);
    extra("refixation_error_after_m", error());
  }

  // §V-A at the end of a run: standing still after long tracking of one feature, the choice
  // by V_S (see ActiveMapper::final_selection).
  void final_selection() {
    stop_base();
    const auto s = mapper_.final_selection();
    if (!s) return;
    extra("final_selection_is_tracked", s->chose_the_tracked ? 1.0 : 0.0);
    extra("final_selection_information_rank", s->information_rank);
    extra("final_selection_candidates", s->candidates);
    extra("final_selection_tracked_volume_rank", s->tracked_volume_rank);
  }

  // --- the stream -------------------------------------------------------------------------
  // /slam/step (what the outputs are made of), then the ROS views of the same step for the sinks
  // that want them: /slam/pose, /odom and /tf.
  void publish_step(const active::StepOutcome& o) {
    const topics::Time stamp = topics::Time::from_seconds(o.t_s);
    topics::ActiveStep s;
    s.header.stamp = stamp;
    s.header.frame_id = topics::frame::kWorld;
    s.has_fixation = o.fixated.has_value();
    s.fixated_id = o.fixated.value_or(0);
    s.measured = o.measured;
    s.estimate = ground_pose(mapper_.pose());
    s.pose_covariance = covariance3(mapper_.filter().pose_covariance());
    if (const auto t = robot_.true_pose()) s.truth = topics::to_message(*t);
    for (const auto& [id, volume] : mapper_.visible_volumes()) {
      s.visible_ids.push_back(id);
      s.visible_volumes.push_back(volume);
    }
    if (bus_.wanted(topic::kSlamPose)) bus_.publish(topic::kSlamPose, topics::pose_message(s));
    // Asked whoever listens: what the pipeline asks of its robot must not depend on the sinks
    // (a replay answers the recorded calls in their order).
    const common::GroundPose odometry = robot_.odometry();
    if (bus_.wanted(topic::kOdom)) {
      const double yaw_rate = speed_mps_ * std::tan(steer_rad_) / wheelbase_m_;
      bus_.publish(topic::kOdom, topics::odometry_message(stamp, odometry, speed_mps_, yaw_rate));
    }
    if (bus_.wanted(topic::kTf)) {
      topics::TFMessage tf =
          topics::ground_transforms(stamp, topics::from_message(s.estimate), odometry);
      // The head's links at the last frame's joint angles (no robot call: a replay asks what
      // the run asked).
      for (auto& t : robot::head_transforms(in_.head.geometry, front_.last_joints(), stamp))
        tf.transforms.push_back(std::move(t));
      bus_.publish(topic::kTf, std::move(tf));
    }
    bus_.publish(topic::kSlamStep, std::move(s));
  }

  std::vector<topics::Feature> features() const {
    const slam::Filter& filter = mapper_.filter();
    std::vector<topics::Feature> out;
    for (const auto& r : filter.features()) {
      topics::Feature f;
      f.id = r.id;
      f.position = point(filter.feature_position(r.id));
      f.covariance = covariance3(filter.feature_covariance(r.id));
      f.attempts = r.attempts;
      f.successes = r.successes;
      if (const active::FeatureInfo* i = mapper_.info(r.id)) {
        f.label = i->label;
        f.kind = i->kind;
        if (i->truth) {
          f.has_truth = true;
          f.truth = point(*i->truth);
        }
      }
      out.push_back(std::move(f));
    }
    return out;
  }

  // /slam/features (and /slam/landmarks, its markers): the map and the robot now.
  void snapshot(const std::string& caption) {
    topics::FeatureMap m;
    m.header.stamp = topics::Time::from_seconds(robot_.now_s());
    m.header.frame_id = topics::frame::kWorld;
    m.caption = caption;
    if (const auto t = robot_.true_pose()) m.truth = topics::to_message(*t);
    m.estimate = ground_pose(mapper_.pose());
    m.pose_covariance = covariance3(mapper_.filter().pose_covariance());
    m.features = features();
    if (bus_.wanted(topic::kSlamLandmarks))
      bus_.publish(topic::kSlamLandmarks, topics::landmark_markers(m, mapper_.fixated()));
    bus_.publish(topic::kSlamFeatures, std::move(m));
  }

  void report_progress(const nav::DriveCommand& cmd) {
    Progress p;
    p.sim_time_s = robot_.now_s();
    p.wall_time_s = wall_s();
    p.features = mapper_.filter().feature_count();
    if (const auto id = mapper_.fixated()) {
      const active::FeatureInfo* i = mapper_.info(*id);
      p.fixation = i != nullptr && !i->label.empty() ? i->label : "#" + std::to_string(*id);
    } else {
      p.fixation = "-";
    }
    p.waypoint = cmd.waypoint_index;
    p.lap = cmd.lap;
    in_.progress(p);
  }

  // Everything the run asks of its robot goes through port_, which publishes the calls and
  // their answers (/robot/port) and the frames: a recording of them can stand in for the robot.
  robot::PortRecorder port_;
  RobotPort& robot_;
  const PipelineInputs& in_;
  topics::Bus& bus_;
  const Scenario& sc_;
  double period_s_;
  double wheelbase_m_;  // the robot's
  RobotFrontEnd front_;
  active::ActiveMapper mapper_;
  nav::Navigator navigator_;
  std::vector<nav::LandmarkEstimate> obstacles_;
  double speed_mps_ = 0.0, steer_rad_ = 0.0;  // the base's last command
  topics::RunSummary summary_;
  std::chrono::steady_clock::time_point wall_start_;
  double step_time_s_ = 0.0;  // the current step's time: the stamp of the run's log lines
};

}  // namespace

void run_pipeline(RobotPort& robot, const PipelineInputs& inputs, topics::Bus& bus) {
  Pipeline p{robot, inputs, bus};
  p.run();
}

report::RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs) {
  return run_pipeline(robot, inputs, [](topics::Bus&) {});
}

namespace {

// Every run_pipeline with a collector: `gate` (may be empty) in front of the collector, `detach`
// (may be empty) called before the bus closes.
report::RunRecord run_collected(RobotPort& robot, const PipelineInputs& inputs,
                                const std::function<void(topics::Bus&)>& attach,
                                const SinkGate& gate, const std::function<void()>& detach_hook) {
  const auto detach = [&detach_hook] {
    if (detach_hook) detach_hook();
  };
  topics::Bus bus;
  auto collector = std::make_shared<report::RunCollector>();
  bus.attach_inline(gate ? gate(collector) : collector);
  attach(bus);
  try {
    run_pipeline(robot, inputs, bus);
  } catch (...) {
    detach();
    bus.close();  // the queued sinks end (a recording is closed with what it has)
    throw;
  }
  detach();
  bus.close();
  for (const topics::SinkStats& s : bus.stats()) {
    if (s.dropped > 0)
      Console::err().message("run: %s dropped %llu messages: it could not keep up", s.name.c_str(),
                             static_cast<unsigned long long>(s.dropped));
    if (!s.error.empty())
      Console::err().message("run: %s failed: %s", s.name.c_str(), s.error.c_str());
  }
  return collector->take();
}

}  // namespace

report::RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs,
                               const std::function<void(topics::Bus&)>& attach) {
  return run_collected(robot, inputs, attach, {}, {});
}

report::RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs,
                               const std::function<void(topics::Bus&)>& attach,
                               const std::function<void()>& detach) {
  return run_collected(robot, inputs, attach, {}, detach);
}

report::RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs,
                               const std::function<void(topics::Bus&)>& attach,
                               const SinkGate& gate) {
  return run_collected(robot, inputs, attach, gate, {});
}

}  // namespace vergence::app
