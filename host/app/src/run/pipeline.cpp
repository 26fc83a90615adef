#include "vergence/app/run/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "vergence/active/active_mapper.hpp"
#include "vergence/app/console.hpp"
#include "vergence/app/run/robot_front_end.hpp"

namespace vergence::app {
namespace {

using slam::FeatureId;
using slam::PoseVector;

// The far end of a run: within this of the farthest reach from the start.
constexpr double kFarEndStretchM = 1.0;

common::GroundPose to_pose2(const PoseVector& p) {
  return {p[0], p[1], p[2]};
}

// The active-vision policy's options from the scenario, the head model and the landmarks.
active::ActiveMapperOptions mapper_options(const PipelineInputs& in) {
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
  o.seed = in.seed;
  return o;
}

// The wiring of one run: the loop over camera frames, the navigator, and the record of what
// happened (for the outputs). The policy is active::ActiveMapper's.
class Pipeline {
 public:
  Pipeline(RobotPort& robot, const PipelineInputs& in)
      : robot_(robot),
        in_(in),
        sc_(in.scenario),
        period_s_(1.0 / sc_.frame_rate_hz),
        front_(robot, in.head),
        mapper_(front_, mapper_options(in)),
        navigator_(in.plan, vehicle_limits()) {
    record_.scenario = sc_.name;
    record_.seed = in.seed;
    for (const auto& w : in.plan.waypoints)
      record_.waypoints.emplace_back(w.x_m, w.z_m);
    mapper_.on_standing_step = [this](const active::StepOutcome& o) { record_step(o); };
    wall_start_ = std::chrono::steady_clock::now();
  }

  RunRecord run() {
    mapper_.add_landmarks();
    add_obstacles();
    if (sc_.initial_features > 0) mapper_.acquire_features(sc_.initial_features);
    snapshot("start");
    std::size_t next_snapshot = 0;
    std::vector<double> snaps = sc_.snapshot_times_s;
    std::sort(snaps.begin(), snaps.end());
    double next_progress = 0.0;
    double t = robot_.now_s();
    try {
      while (t < sc_.max_sim_time_s && !stop_requested()) {
        t += period_s_;
        robot_.wait_until(t);
        mapper_.predict();
        active::StepOutcome step;
        step.t_s = robot_.now_s();
        mapper_.measure_if_arrived(step);
        mapper_.delete_failing_features();
        mapper_.enter_landmarks_in_reach();
        const nav::DriveCommand cmd = navigate();
        const bool moving = !cmd.finished && !cmd.step_pause && cmd.speed_mps > 0.0;
        if (cmd.finished) {
          record_step(step);
          if (scripted()) refixate_at_end();
          if (sc_.final_selection) final_selection();
          break;
        }
        if (scripted()) {
          drive(cmd);
          mapper_.scripted_fixation(cmd.waypoint_index, cmd.target.x_m, cmd.target.z_m);
        } else if (mapper_.visible_count() < static_cast<std::size_t>(sc_.min_visible_features)) {
          robot_.stop();
          mapper_.acquire_features();
          t = robot_.now_s();
        } else if (cmd.step_pause) {
          robot_.stop();
          mapper_.stationary_measurements();
          navigator_.resume();
          t = robot_.now_s();
        } else {
          drive(cmd);
          mapper_.choose_fixation(moving);
        }
        record_step(step);
        while (next_snapshot < snaps.size() && robot_.now_s() >= snaps[next_snapshot])
          snapshot("t = " + std::to_string(static_cast<int>(snaps[next_snapshot++])) + " s");
        if (in_.progress && robot_.now_s() >= next_progress) {
          report_progress(cmd);
          next_progress = robot_.now_s() + 1.0;
        }
      }
    } catch (const CamerasEnded&) {
      // A finite camera source (a recording) is over: the run ends here, outputs and all.
      record_.extra_metrics.emplace_back("ended_with_the_cameras", 1.0);
    } catch (const EmergencyStop& e) {
      // The e-stop stopped the robot: the run ends with what it has.
      app::Console::err().message("run: %s: the run ends here", e.what());
      record_.extra_metrics.emplace_back("ended_by_emergency_stop", 1.0);
    } catch (const LinkLost& e) {
      // The head controller is gone: nothing can be commanded or waited for; its watchdog has
      // stopped the axes. The run ends with what was known until then.
      record_.head_link_lost_at_s = e.at_s();
      record_.head_link_lost_message = e.what();
    } catch (const HeadFaulted& e) {
      // A head axis faulted: it will not move again until the fault is cleared by hand.
      record_.head_faulted_at_s = e.at_s();
      record_.head_faulted_message = e.what();
    }
    if (!record_.head_link_lost_at_s) {
      try {
        robot_.stop();
        robot_.wait_until(robot_.now_s() + 0.5);
      } catch (const LinkLost& e) {
        record_.head_link_lost_at_s = e.at_s();
        record_.head_link_lost_message = e.what();
      }
    }
    mapper_.predict();
    snapshot("end");
    record_.final_map = features_snapshot();
    const active::ActiveCounters& c = mapper_.counters();
    record_.features_initialised = c.features_initialised;
    record_.features_deleted = c.features_deleted;
    record_.measurements = c.measurements;
    record_.failed_measurements = c.failed_measurements;
    record_.fixation_switches = c.fixation_switches;
    record_.sim_time_s = robot_.now_s();
    record_.wall_time_s = wall_s();
    return std::move(record_);
  }

 private:
  // The base of config/robot/default.yaml: 0.5 m wheelbase, steering switches at +-0.62 rad
  // (the soft limits sit inside them), a drive that reverses for three-point turns.
  static nav::VehicleLimits vehicle_limits() {
    nav::VehicleLimits v;
    v.wheelbase_m = 0.5;
    v.max_steer_rad = 0.55;
    v.max_speed_mps = 0.5;
    v.can_reverse = true;
    return v;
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
        throw PipelineError{"scenario " + sc_.name + ": no landmark labelled '" + label +
                            "' in the world file"};
      obstacles_.push_back({it->label, it->position.x(), it->position.z()});
    }
  }

  void drive(const nav::DriveCommand& cmd) {
    robot_.drive(cmd.steer_rad, cmd.speed_mps);
    mapper_.set_control(cmd.speed_mps, cmd.steer_rad);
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
    robot_.stop();
    const auto error = [this] {
      const auto t = robot_.true_pose();
      const PoseVector e = mapper_.pose();
      return t ? std::hypot(t->x_m - e[0], t->z_m - e[1])
               : std::numeric_limits<double>::quiet_NaN();
    };
    snapshot("before re-fixation");
    const double sigma_before = mapper_.position_sigma_m(), error_before = error();
    mapper_.refixate(*id);
    record_.extra_metrics.emplace_back("refixation_sigma_before_m", sigma_before);
    record_.extra_metrics.emplace_back("refixation_sigma_after_m", mapper_.position_sigma_m());
    record_.extra_metrics.emplace_back("refixation_error_before_m", error_before);
    record_.extra_metrics.emplace_back("refixation_error_after_m", error());
  }

  // §V-A at the end of a run: standing still after long tracking of one feature, the choice
  // by V_S (see ActiveMapper::final_selection).
  void final_selection() {
    robot_.stop();
    const auto s = mapper_.final_selection();
    if (!s) return;
    record_.extra_metrics.emplace_back("final_selection_is_tracked",
                                       s->chose_the_tracked ? 1.0 : 0.0);
    record_.extra_metrics.emplace_back("final_selection_information_rank", s->information_rank);
    record_.extra_metrics.emplace_back("final_selection_candidates", s->candidates);
    record_.extra_metrics.emplace_back("final_selection_tracked_volume_rank",
                                       s->tracked_volume_rank);
  }

  // --- records --------------------------------------------------------------------------------
  void record_step(const active::StepOutcome& o) {
    StepRecord s;
    s.t_s = o.t_s;
    s.fixated = o.fixated;
    s.measured = o.measured;
    s.estimate = to_pose2(mapper_.pose());
    s.pose_covariance = mapper_.filter().pose_covariance();
    if (const auto t = robot_.true_pose()) s.truth = *t;
    s.volumes = mapper_.visible_volumes();
    track_obstacles(s);
    // The error where the robot is farthest from its start (the "far end" of §VI and §VII).
    const double reach = std::hypot(s.truth.x_m, s.truth.z_m);
    if (std::isfinite(reach) && reach >= far_reach_) {
      far_reach_ = reach;
      far_error_ = std::hypot(s.truth.x_m - s.estimate.x_m, s.truth.z_m - s.estimate.z_m);
    }
    record_.steps.push_back(std::move(s));
  }

  // Closest approach of the true robot to each obstacle, and on which side it passed.
  void track_obstacles(const StepRecord& s) {
    if (!std::isfinite(s.truth.x_m)) return;  // a real robot: no truth to judge by
    for (const auto& o : obstacles_) {
      const double dx = o.x_m - s.truth.x_m, dz = o.z_m - s.truth.z_m;
      const double d = std::hypot(dx, dz);
      auto& best = closest_[o.label];
      if (best.first == 0.0 || d < best.first) {
        // Robot's left is (cos phi, -sin phi): obstacle on the right <=> robot passes left of it.
        const double left = dx * std::cos(s.truth.phi_rad) - dz * std::sin(s.truth.phi_rad);
        best = {d, left < 0 ? 1.0 : -1.0};
      }
    }
  }

  std::vector<FeatureSnapshot> features_snapshot() const {
    const slam::Filter& filter = mapper_.filter();
    std::vector<FeatureSnapshot> out;
    for (const auto& r : filter.features()) {
      FeatureSnapshot f;
      f.id = r.id;
      f.position = filter.feature_position(r.id);
      f.covariance = filter.feature_covariance(r.id);
      f.attempts = r.attempts;
      f.successes = r.successes;
      if (const active::FeatureInfo* i = mapper_.info(r.id)) {
        f.label = i->label;
        f.kind = i->kind;
        f.truth = i->truth;
      }
      out.push_back(std::move(f));
    }
    return out;
  }

  void snapshot(const std::string& caption) {
    Snapshot s;
    s.t_s = robot_.now_s();
    s.caption = caption;
    if (const auto t = robot_.true_pose()) s.truth = *t;
    s.estimate = to_pose2(mapper_.pose());
    s.pose_covariance = mapper_.filter().pose_covariance();
    s.features = features_snapshot();
    record_.snapshots.push_back(std::move(s));
    if (caption == "end") {
      const active::ActiveCounters& c = mapper_.counters();
      record_.extra_metrics.emplace_back("acquisition_failures",
                                         static_cast<double>(c.acquisition_failures));
      record_.extra_metrics.emplace_back("far_end_position_error_m", far_error_);
      record_.extra_metrics.emplace_back("far_end_rms_position_error_m", far_end_rms_error());
      record_.extra_metrics.emplace_back("saccades_refused",
                                         static_cast<double>(c.saccades_refused));
      for (const auto& [label, c2] : closest_) {
        record_.extra_metrics.emplace_back("obstacle_" + label + "_min_distance_m", c2.first);
        record_.extra_metrics.emplace_back("obstacle_" + label + "_passed_left", c2.second);
      }
    }
  }

  // The world-frame position error over the far end of the run (§VII): RMS over the steps where
  // the true robot is within kFarEndStretchM of its farthest reach from the start, out and
  // back. Steadier than the single step at the farthest point, which one measurement more or
  // less can halve. NaN on a real robot.
  double far_end_rms_error() const {
    double sum = 0.0;
    int n = 0;
    for (const auto& s : record_.steps) {
      if (!(std::hypot(s.truth.x_m, s.truth.z_m) >= far_reach_ - kFarEndStretchM)) continue;
      const double e = std::hypot(s.truth.x_m - s.estimate.x_m, s.truth.z_m - s.estimate.z_m);
      sum += e * e;
      ++n;
    }
    return n > 0 ? std::sqrt(sum / n) : std::numeric_limits<double>::quiet_NaN();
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

  RobotPort& robot_;
  const PipelineInputs& in_;
  const Scenario& sc_;
  double period_s_;
  RobotFrontEnd front_;
  active::ActiveMapper mapper_;
  nav::Navigator navigator_;
  std::vector<nav::LandmarkEstimate> obstacles_;
  std::map<std::string, std::pair<double, double>> closest_;
  double far_reach_ = 0.0;
  double far_error_ = std::numeric_limits<double>::quiet_NaN();
  RunRecord record_;
  std::chrono::steady_clock::time_point wall_start_;
};

}  // namespace

RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs) {
  Pipeline p{robot, inputs};
  return p.run();
}

}  // namespace vergence::app
