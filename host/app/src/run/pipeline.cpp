#include "vergence/app/run/pipeline.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <optional>

#include "vergence/app/console.hpp"
#include "vergence/fw/trajectory.hpp"
#include "vergence/slam/filter.hpp"
#include "vergence/slam/head_model.hpp"
#include "vergence/slam/lookahead.hpp"
#include "vergence/slam/motion_model.hpp"
#include "vergence/slam/selection.hpp"
#include "vergence/vision/patch.hpp"

namespace vergence::app {
namespace {

using slam::FeatureId;
using slam::Mat3;
using slam::PoseVector;
using slam::Vec3;

// After a saccade's planned end, the head settles this long before a frame is exposed.
constexpr double kSettleS = 0.02;
// Sigmas of the V_S ellipsoid and of the search ellipses (SceneLib's NO_SIGMA).
constexpr double kNSigma = 3.0;
// Depth assumed for the vergence of the first look in a new direction.
constexpr double kAcquireDepthGuessM = 1.5;
// Failed searches in a row after which the fixation moves to another feature.
constexpr int kMaxConsecutiveFailures = 2;
// Landmarks of the prior-knowledge file enter the map this near.
constexpr double kLearnDistanceM = 3.0;
// Features of a script (§IV) are introduced this near.
constexpr double kIntroduceDistanceM = 2.0;
// The far end of a run: within this of the farthest reach from the start.
constexpr double kFarEndStretchM = 1.0;
constexpr double kIntroducePanRad = 0.6;
constexpr double kIntroduceMaxPanRad = 1.2;

struct MapFeature {
  cv::Mat patch;
  std::string label;
  std::string kind = "estimated";
  std::optional<Eigen::Vector3d> truth;
};

// A world point in the robot frame (x left, y up, z forward) for a robot at pose (x, z, phi).
Eigen::Vector3d world_to_robot(const PoseVector& pose, const Eigen::Vector3d& p) {
  const double dx = p.x() - pose[slam::kPoseX];
  const double dz = p.z() - pose[slam::kPoseZ];
  const double c = std::cos(pose[slam::kPosePhi]);
  const double s = std::sin(pose[slam::kPosePhi]);
  return {dx * c - dz * s, p.y(), dx * s + dz * c};
}

Pose2 to_pose2(const PoseVector& p) {
  return {p[0], p[1], p[2]};
}

class Pipeline {
 public:
  Pipeline(RobotPort& robot, const PipelineInputs& in)
      : robot_(robot),
        in_(in),
        sc_(in.scenario),
        period_s_(1.0 / sc_.frame_rate_hz),
        model_(head_options(in.head)),
        odometry_model_(odometry_options(in.scenario)),
        filter_(PoseVector::Zero(), Mat3::Zero()),
        navigator_(in.plan, vehicle_limits()),
        rng_(in.seed) {
    record_.scenario = sc_.name;
    record_.seed = in.seed;
    for (const auto& w : in.plan.waypoints)
      record_.waypoints.emplace_back(w.x_m, w.z_m);
    limits_ = robot_.head_limits();
    last_odometry_ = robot_.odometry();
    wall_start_ = std::chrono::steady_clock::now();
  }

  RunRecord run() {
    add_landmarks();
    if (sc_.initial_features > 0) acquire_features(sc_.initial_features);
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
        predict();
        StepRecord step = begin_step();
        if (fixated_ && robot_.now_s() >= head_busy_until_) measure(*fixated_, step);
        upkeep_delete();
        enter_landmarks_in_reach();
        const nav::DriveCommand cmd = navigate();
        const bool moving = !cmd.finished && !cmd.step_pause && cmd.speed_mps > 0.0;
        if (cmd.finished) {
          finish_step(step);
          if (scripted()) refixate_at_end();
          if (sc_.final_selection) final_selection();
          break;
        }
        if (scripted()) {
          robot_.drive(cmd.steer_rad, cmd.speed_mps);
          control_ = {cmd.speed_mps, cmd.steer_rad};
          scripted_fixation(cmd);
        } else if (visible_count() < static_cast<std::size_t>(sc_.min_visible_features)) {
          robot_.stop();
          acquire_features();
          t = robot_.now_s();
        } else if (cmd.step_pause) {
          robot_.stop();
          stationary_measurements();
          navigator_.resume();
          t = robot_.now_s();
        } else {
          robot_.drive(cmd.steer_rad, cmd.speed_mps);
          control_ = {cmd.speed_mps, cmd.steer_rad};
          choose_fixation(moving);
        }
        finish_step(step);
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
    predict();
    snapshot("end");
    record_.final_map = features_snapshot();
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

  static slam::OdometryOptions odometry_options(const Scenario& sc) {
    slam::OdometryOptions o;
    if (sc.odometry_translation_fraction)
      o.translation_noise_fraction = *sc.odometry_translation_fraction;
    if (sc.odometry_rotation_fraction) o.rotation_noise_fraction = *sc.odometry_rotation_fraction;
    if (sc.odometry_rotation_per_m_rad)
      o.rotation_noise_per_m_rad = *sc.odometry_rotation_per_m_rad;
    return o;
  }
  static slam::HeadOptions head_options(const vision::HeadModel& head) {
    slam::HeadOptions o;
    o.interocular_m = head.geometry.interocular_m;
    o.head_height_m = head.geometry.head_height_m;
    return o;
  }

  bool stop_requested() const { return in_.stop_requested && in_.stop_requested(); }

  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  }

  // --- estimation -----------------------------------------------------------------------------
  void predict() {
    const OdometryPose now = robot_.odometry();
    const PoseVector a{last_odometry_.x_m, last_odometry_.z_m, last_odometry_.heading_rad};
    const PoseVector b{now.x_m, now.z_m, now.heading_rad};
    last_odometry_ = now;
    const slam::OdometryIncrement u = slam::increment_between(a, b);
    filter_.predict(odometry_model_.step(filter_.pose(), u));
  }

  std::size_t visible_count() const {
    std::size_t n = 0;
    for (const auto& r : filter_.features())
      if (filter_.visibility(r.id, model_) == slam::kVisible) ++n;
    return n;
  }

  // Joint angles that fixate a feature from the current estimate.
  vision::JointAngles fixation_of(FeatureId id) const {
    const Eigen::Vector3d p = world_to_robot(filter_.pose(), filter_.feature_position(id));
    return vision::fixate(in_.head.geometry, p);
  }

  double saccade_duration(const vision::JointAngles& from, const vision::JointAngles& to) const {
    const std::array<double, 4> a{from.pan_rad, from.elevation_rad, from.vergence_left_rad,
                                  from.vergence_right_rad};
    const std::array<double, 4> b{to.pan_rad, to.elevation_rad, to.vergence_left_rad,
                                  to.vergence_right_rad};
    const auto lim = [](const AxisLimits& l) {
      return fw::MotionLimits{l.max_velocity_rad_s, l.max_accel_rad_s2};
    };
    const std::array<fw::MotionLimits, 4> limits{lim(limits_.pan), lim(limits_.elevation),
                                                 lim(limits_.vergence), lim(limits_.vergence)};
    const auto d = fw::saccade_duration_s(a, b, limits, limits_.servo_rate_hz);
    return d.ok() ? *d.value : 1.0;
  }

  // Commands a saccade and marks the head busy until it has arrived.
  bool look_at(const vision::JointAngles& q) {
    try {
      const double d = robot_.saccade(q);
      head_busy_until_ = robot_.now_s() + d + kSettleS;
      return true;
    } catch (const EmergencyStop&) {
      throw;  // ends the run (run())
    } catch (const LinkLost&) {
      throw;  // ends the run (run())
    } catch (const HeadFaulted&) {
      throw;  // ends the run (run())
    } catch (const std::exception& e) {
      ++saccades_refused_;
      app::Console::err().message("run: saccade refused at t = %.2f s: %s", robot_.now_s(),
                                  e.what());
      return false;  // outside the soft limits (or the head faulted): not fixated now
    }
  }

  void measure(FeatureId id, StepRecord& step) {
    step.fixated = id;
    if (filter_.visibility(id, model_) != slam::kVisible) return;
    const vision::StereoFrame frame = robot_.capture();
    const slam::InnovationPrediction p = filter_.predict_measurement(id, model_);
    const vision::IdealAngles predicted{p.prediction.h[0], p.prediction.h[1], p.prediction.h[2]};
    const auto ellipses = vision::project_innovation(in_.head, frame.joints, predicted, p.S);
    bool ok = false;
    if (ellipses) {
      const vision::FeatureMeasurement m =
          vision::measure_feature(in_.head, frame, features_.at(id).patch, *ellipses, frontend_);
      if (m.ok())
        ok = filter_.update(id, model_, m.measurement.angles.vector()).accepted;
      else
        filter_.record_failed_attempt(id);
    } else {
      filter_.record_failed_attempt(id);
    }
    step.measured = ok;
    consecutive_failures_ = ok ? 0 : consecutive_failures_ + 1;
    if (ok)
      ++record_.measurements;
    else
      ++record_.failed_measurements;
  }

  // --- map upkeep -----------------------------------------------------------------------------
  void upkeep_delete() {
    std::vector<FeatureId> doomed;
    for (const auto& r : filter_.features()) {
      if (r.kind == slam::FeatureKind::kKnown) continue;
      if (r.attempts >= static_cast<std::uint32_t>(sc_.delete_min_attempts) &&
          2 * r.successes < r.attempts)
        doomed.push_back(r.id);
    }
    for (const FeatureId id : doomed) {
      filter_.remove_feature(id);
      features_.erase(id);
      if (fixated_ == id) fixated_.reset();
      ++record_.features_deleted;
    }
  }

  vision::StereoFrame look_and_capture(const vision::JointAngles& q) {
    if (look_at(q)) robot_.wait_until(std::max(robot_.now_s(), head_busy_until_));
    return robot_.capture();
  }

  // Stops and initialises features in widely spaced directions until enough are visible.
  void acquire_features() { acquire_features(sc_.min_visible_features); }

  void acquire_features(int wanted) {
    static constexpr std::array<double, 7> kPans{1.0, -1.0, 0.5, -0.5, 0.0, 1.3, -1.3};
    std::vector<double> tried_pans;  // directions already tried in this acquisition
    int tries = 0;
    // Up to seven directions, and none once the run's time is up (an acquisition can take
    // seconds: --duration must not overrun by that much).
    while (visible_count() < static_cast<std::size_t>(wanted) && tries < 7 &&
           robot_.now_s() < sc_.max_sim_time_s && !stop_requested()) {
      ++tries;
      // The direction farthest (in pan) from every visible feature.
      double best_pan = 0.0, best_gap = -1.0;
      for (const double pan : kPans) {
        double gap = 10.0;
        for (const auto& r : filter_.features()) {
          if (filter_.visibility(r.id, model_) != slam::kVisible) continue;
          const Vec3 h = model_.predict(filter_.pose(), filter_.feature_position(r.id)).h;
          gap = std::min(gap, std::abs(h[0] - pan));
        }
        for (const double tried : tried_pans)
          gap = std::min(gap, std::abs(tried - pan) + 0.2);
        if (gap > best_gap) best_gap = gap, best_pan = pan;
      }
      tried_pans.push_back(best_pan);
      const double verge = std::atan(in_.head.geometry.interocular_m / 2.0 / kAcquireDepthGuessM);
      if (const auto id = acquire_at({best_pan, 0.0, verge, verge}, 0.5, "")) fixated_ = *id;
    }
    if (fixated_) look_at(fixation_of(*fixated_));
  }

  // Looks at q and initialises the strongest feature in the central `region_fraction` of the
  // left image (§III: Shi-Tomasi patch, epipolar match, fixation iterations); its truth is the
  // scene point it was fixated on. None, and counted, if the acquisition failed.
  std::optional<FeatureId> acquire_at(const vision::JointAngles& q, double region_fraction,
                                      const std::string& label) {
    const vision::StereoFrame first = look_and_capture(q);
    const cv::Rect region = vision::central_region(first.left.size(), region_fraction);
    const vision::AcquireResult a = vision::acquire_feature(
        in_.head, first, region,
        [this](const vision::JointAngles& next) { return look_and_capture(next); }, frontend_);
    predict();
    if (!a.ok()) {
      ++acquisition_failures_;
      return std::nullopt;
    }
    const FeatureId id = filter_.add_feature(model_, a.feature.measurement.angles.vector());
    MapFeature f;
    f.patch = a.feature.patch;
    f.label = label;
    f.truth = robot_.true_point_at_left({in_.head.left.cx_px, in_.head.left.cy_px});
    features_[id] = std::move(f);
    ++record_.features_initialised;
    return id;
  }

  // Landmarks of the prior-knowledge file. A patch can only be matched over a limited change of
  // scale and viewing angle (§III: the length ratio and angle of the visibility test), so a
  // landmark enters the map when the robot first comes within kLearnDistanceM of it with the
  // head able to fixate it: then its appearance is learnt at its predicted projection and its
  // viewpoint of first sight is recorded. Known ones enter with zero covariance, prior ones
  // with theirs around a mean drawn from it.
  void add_landmarks() {
    const auto find = [this](const std::string& label) -> const world::Landmark& {
      for (const auto& l : in_.landmarks)
        if (l.label == label) return l;
      throw PipelineError{"scenario " + sc_.name + ": no landmark labelled '" + label +
                          "' in the world file"};
    };
    for (const auto& label : sc_.known_landmarks) {
      const auto& l = find(label);
      pending_.push_back({label, "known", l.position, l.position, 0.0});
    }
    std::normal_distribution<double> n01{0.0, 1.0};
    for (const auto& prior : sc_.prior_landmarks) {
      const auto& l = find(prior.label);
      const Eigen::Vector3d mean =
          l.position + prior.sigma_m * Eigen::Vector3d{n01(rng_), n01(rng_), n01(rng_)};
      pending_.push_back({prior.label, "prior", mean, l.position, prior.sigma_m});
    }
    for (const auto& label : sc_.obstacles) {
      const auto& l = find(label);
      obstacles_.push_back({l.label, l.position.x(), l.position.z()});
    }
  }

  void enter_landmarks_in_reach() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      const Eigen::Vector3d h = world_to_robot(filter_.pose(), it->mean);
      const Vec3 z = model_.predict(filter_.pose(), it->mean).h;
      const bool reachable =
          h.z() > 0.0 && h.norm() < kLearnDistanceM &&
          model_.visibility(filter_.pose(), it->mean, nullptr) == slam::kVisible &&
          std::abs(z[0]) < 1.2;
      if (!reachable) {
        ++it;
        continue;
      }
      const Vec3 view = model_.view_vector(filter_.pose(), it->mean);
      const FeatureId id = it->kind == "known"
                               ? filter_.add_known_feature(it->mean, view)
                               : filter_.add_prior_feature(
                                     it->mean, Mat3::Identity() * it->sigma_m * it->sigma_m, view);
      if (!learn_appearance(id, it->label, it->kind, it->truth)) filter_.remove_feature(id);
      it = pending_.erase(it);
    }
  }

  // The patch of a landmark given by position: fixate it and cut the patch at its projection.
  // The robot drives on during the saccade, so the filter is first brought up to the frame's
  // time: projected from the pose before the saccade (about 0.1 m behind at 0.3 m/s), the patch
  // was cut several centimetres beside the stated point, a bias that the zero covariance of a
  // known landmark then forced onto the robot (issue #9).
  bool learn_appearance(FeatureId id, const std::string& label, const std::string& kind,
                        const Eigen::Vector3d& truth) {
    const vision::StereoFrame f = look_and_capture(fixation_of(id));
    predict();
    const auto proj = vision::project(in_.head, f.joints,
                                      world_to_robot(filter_.pose(), filter_.feature_position(id)));
    MapFeature m;
    m.label = label;
    m.kind = kind;
    m.truth = truth;
    // A patch cut from the robot's own frame is centred where the estimated pose projects the
    // stated point, which is beside it by the robot's error at that instant (1-2 cm): a known
    // landmark's zero covariance is right only for a patch surveyed at the stated point itself.
    // Its survey is taken from the estimated pose with the same head angles, so the point
    // projects where the patch is cut.
    cv::Mat image = f.left;
    if (kind == "known")
      if (auto survey = robot_.surveyed_left_image(to_pose2(filter_.pose()), f.joints))
        image = *survey;
    if (proj.left)
      m.patch = vision::extract_patch(image, *proj.left, frontend_.patch.patch_size_px);
    if (m.patch.empty()) return false;  // not in the image after all: try no further
    features_[id] = std::move(m);
    switch_to(id);
    return true;
  }

  // --- fixation -------------------------------------------------------------------------------
  std::optional<FeatureId> select_by_volume() const {
    return slam::select_feature(filter_, model_, slam::SelectionOptions{kNSigma});
  }

  // The visible feature of largest V_S other than `skip`.
  std::optional<FeatureId> select_excluding(std::optional<FeatureId> skip) const {
    std::optional<FeatureId> best;
    double best_volume = -1.0;
    for (const auto& s : slam::score_features(filter_, model_, slam::SelectionOptions{kNSigma})) {
      if (s.visibility != slam::kVisible || s.id == skip) continue;
      if (s.volume > best_volume) best_volume = s.volume, best = s.id;
    }
    return best;
  }

  void switch_to(FeatureId id) {
    if (fixated_ != id) {
      consecutive_failures_ = 0;
      if (fixated_) ++record_.fixation_switches;
      fixated_ = id;
    }
    look_at(fixation_of(id));
  }

  // Standing still: one frame period (or until the head has arrived), then one measurement.
  void measure_standing(FeatureId id) {
    robot_.wait_until(std::max(robot_.now_s() + period_s_, head_busy_until_));
    predict();
    StepRecord step = begin_step();
    measure(id, step);
    finish_step(step);
  }

  // Standing still (§V-A): measure the feature of largest V_S, a few times.
  void stationary_measurements() {
    for (int k = 0; k < sc_.stationary_measurements; ++k) {
      const auto id = select_by_volume();
      if (!id) return;
      switch_to(*id);
      measure_standing(*id);
    }
  }

  void choose_fixation(bool moving) {
    if (robot_.now_s() < head_busy_until_) return;  // mid-saccade: nothing to decide
    // A fixated feature that keeps failing is given up for now (the attempts count towards its
    // deletion); the choice falls to the others.
    const bool current_usable = fixated_ &&
                                filter_.visibility(*fixated_, model_) == slam::kVisible &&
                                consecutive_failures_ < kMaxConsecutiveFailures;
    if (!current_usable) {
      if (const auto id = select_excluding(fixated_)) switch_to(*id);
      return;
    }
    if (!moving) {  // §V-A: standing still, the feature of largest V_S
      if (const auto id = select_by_volume()) switch_to(*id);
      return;
    }
    if (sc_.fixation == FixationPolicy::kTrack) {
      look_at(fixation_of(*fixated_));
      return;
    }
    // §V-B: the options are staying and a saccade to each other visible feature.
    const vision::JointAngles now = robot_.head_angles();
    options_.assign(1, {*fixated_, 0});
    int horizon = 1;
    for (const auto& r : filter_.features()) {
      if (r.id == *fixated_ || filter_.visibility(r.id, model_) != slam::kVisible) continue;
      const double d = saccade_duration(now, fixation_of(r.id)) + kSettleS;
      const int lost = static_cast<int>(std::ceil(d / period_s_));
      options_.push_back({r.id, lost});
      horizon = std::max(horizon, lost + 1);
    }
    if (options_.size() == 1) {
      look_at(fixation_of(*fixated_));
      return;
    }
    // The motion over the horizon at the present control.
    steps_.clear();
    PoseVector pose = filter_.pose();
    for (int k = 0; k < horizon; ++k) {
      const slam::BicycleControl u{control_.first, control_.second, period_s_};
      steps_.push_back(bicycle_.step(pose, u));
      pose = steps_.back().pose;
    }
    const slam::FixationChoice c =
        slam::choose_fixation(filter_, model_, options_, steps_, lookahead_, kNSigma);
    switch_to(options_[c.option].feature);
  }

  // --- scripted fixation (§IV) ----------------------------------------------------------------
  bool scripted() const { return sc_.fixation == FixationPolicy::kScripted; }

  std::optional<FeatureId> id_of(const std::string& label) const {
    for (const auto& [id, f] : features_)
      if (f.label == label) return id;
    return std::nullopt;
  }

  const world::Landmark* landmark(const std::string& label) const {
    for (const auto& l : in_.landmarks)
      if (l.label == label) return &l;
    return nullptr;
  }

  // The features of the current leg's list in turn: each is tracked while visible; one not yet
  // in the map is introduced (stop, look where the world file puts it, acquire the strongest
  // corner there, initialise from the measurement) once the robot is near enough to see it.
  void scripted_fixation(const nav::DriveCommand& cmd) {
    const std::size_t leg = cmd.waypoint_index;
    if (robot_.now_s() < head_busy_until_ || leg >= sc_.script.size()) return;
    // Heading along the leg (not turning onto it): only then is a feature behind passed.
    const PoseVector x = filter_.pose();
    const double bearing =
        slam::wrap_angle(std::atan2(cmd.target.x_m - x[0], cmd.target.z_m - x[1]) - x[2]);
    const bool on_the_leg = std::abs(bearing) < 0.8;
    if (script_pos_.size() < sc_.script.size()) script_pos_.resize(sc_.script.size(), 0);
    const auto& list = sc_.script[leg];
    std::size_t& k = script_pos_[leg];
    while (k < list.size()) {
      const std::string& label = list[k];
      if (const auto id = id_of(label)) {
        if (filter_.visibility(*id, model_) == slam::kVisible &&
            !(fixated_ == id && consecutive_failures_ >= kMaxConsecutiveFailures)) {
          switch_to(*id);
          return;
        }
        ++k;  // tracked until it went out of view (or kept failing): the next one
        continue;
      }
      const world::Landmark* l = landmark(label);
      if (l == nullptr)
        throw PipelineError{"scenario " + sc_.name + ": script names '" + label +
                            "', which the world file does not label"};
      const Eigen::Vector3d h = world_to_robot(filter_.pose(), l->position);
      const double pan = std::atan2(h.x(), h.z());
      if (on_the_leg && (h.z() < 0.0 || std::abs(pan) > 1.4)) {  // passed unseen: skip it
        ++k;
        continue;
      }
      // Ahead: keep the present fixation until this one is near and well to the side, so that
      // it can be tracked over the 45 degrees of viewpoint change that follow.
      if (h.norm() > kIntroduceDistanceM || std::abs(pan) < kIntroducePanRad ||
          std::abs(pan) > kIntroduceMaxPanRad || h.z() < 0.0)
        return;
      robot_.stop();
      if (!introduce(label, l->position)) ++k;
      return;
    }
  }

  bool introduce(const std::string& label, const Eigen::Vector3d& where) {  // where: world file
    // A small region: the feature is the marker there, not the wall texture around it.
    const auto id = acquire_at(
        vision::fixate(in_.head.geometry, world_to_robot(filter_.pose(), where)), 0.12, label);
    if (id) switch_to(*id);
    return id.has_value();
  }

  // §IV: at the end, measure the first feature again; the drift and the uncertainty that grew
  // over the run drop. Reported before and after as extra metrics.
  void refixate_at_end() {
    const auto id = sc_.refixate.empty() ? std::nullopt : id_of(sc_.refixate);
    if (!id) return;
    robot_.stop();
    const auto sigma = [this] {
      const Eigen::Matrix2d p = filter_.pose_covariance().topLeftCorner<2, 2>();
      return std::sqrt(std::max(
          0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(p).eigenvalues().maxCoeff()));
    };
    const auto error = [this] {
      const auto t = robot_.true_pose();
      const PoseVector e = filter_.pose();
      return t ? std::hypot(t->x_m - e[0], t->z_m - e[1])
               : std::numeric_limits<double>::quiet_NaN();
    };
    snapshot("before re-fixation");
    const double sigma_before = sigma(), error_before = error();
    switch_to(*id);
    for (int n = 0; n < 5; ++n) {
      measure_standing(*id);
      look_at(fixation_of(*id));
    }
    record_.extra_metrics.emplace_back("refixation_sigma_before_m", sigma_before);
    record_.extra_metrics.emplace_back("refixation_sigma_after_m", sigma());
    record_.extra_metrics.emplace_back("refixation_error_before_m", error_before);
    record_.extra_metrics.emplace_back("refixation_error_after_m", error());
  }

  // §V-A at the end of a run: standing still after long tracking of one feature, the choice
  // by V_S; reported: whether it is the tracked one, the tracked one's rank by V_S, and how the
  // choice ranks by what measuring each visible feature would leave of the robot's position
  // uncertainty (simulated, 1 = the best; V_S weighs the whole state, not only the robot).
  void final_selection() {
    robot_.stop();
    const auto tracked = fixated_;
    const auto chosen = select_by_volume();
    if (!chosen) return;
    std::vector<std::pair<double, FeatureId>> after;  // det of P_xz after one measurement
    for (const auto& r : filter_.features()) {
      if (filter_.visibility(r.id, model_) != slam::kVisible) continue;
      const FeatureId active[] = {r.id};
      lookahead_.reset(filter_, active);
      lookahead_.update(r.id, model_);
      after.emplace_back(lookahead_.pose_covariance().topLeftCorner<2, 2>().determinant(), r.id);
    }
    std::sort(after.begin(), after.end());
    double rank = 0;
    for (std::size_t i = 0; i < after.size(); ++i)
      if (after[i].second == *chosen) rank = static_cast<double>(i + 1);
    record_.extra_metrics.emplace_back("final_selection_is_tracked", tracked == chosen ? 1.0 : 0.0);
    record_.extra_metrics.emplace_back("final_selection_information_rank", rank);
    record_.extra_metrics.emplace_back("final_selection_candidates",
                                       static_cast<double>(after.size()));
    // Where the long-tracked feature stands by V_S (1 = largest): the paper finds it last.
    double tracked_rank = 0;
    std::vector<std::pair<double, FeatureId>> volumes;
    for (const auto& sc : slam::score_features(filter_, model_, slam::SelectionOptions{kNSigma}))
      if (sc.visibility == slam::kVisible) volumes.emplace_back(-sc.volume, sc.id);
    std::sort(volumes.begin(), volumes.end());
    for (std::size_t i = 0; i < volumes.size(); ++i)
      if (volumes[i].second == tracked) tracked_rank = static_cast<double>(i + 1);
    record_.extra_metrics.emplace_back("final_selection_tracked_volume_rank", tracked_rank);
    switch_to(*chosen);
    measure_standing(*chosen);
  }

  // --- navigation -----------------------------------------------------------------------------
  nav::DriveCommand navigate() {
    const PoseVector p = filter_.pose();
    const nav::DriveCommand cmd = navigator_.update({p[0], p[1], p[2]}, obstacles_);
    last_cmd_ = cmd;
    return cmd;
  }

  // --- records --------------------------------------------------------------------------------
  StepRecord begin_step() {
    StepRecord s;
    s.t_s = robot_.now_s();
    return s;
  }

  void finish_step(StepRecord& s) {
    s.estimate = to_pose2(filter_.pose());
    s.pose_covariance = filter_.pose_covariance();
    if (const auto t = robot_.true_pose()) s.truth = *t;
    for (const auto& score : slam::score_features(filter_, model_, slam::SelectionOptions{kNSigma}))
      if (score.visibility == slam::kVisible) s.volumes.emplace_back(score.id, score.volume);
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
    std::vector<FeatureSnapshot> out;
    for (const auto& r : filter_.features()) {
      FeatureSnapshot f;
      f.id = r.id;
      f.position = filter_.feature_position(r.id);
      f.covariance = filter_.feature_covariance(r.id);
      f.attempts = r.attempts;
      f.successes = r.successes;
      if (const auto it = features_.find(r.id); it != features_.end()) {
        f.label = it->second.label;
        f.kind = it->second.kind;
        f.truth = it->second.truth;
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
    s.estimate = to_pose2(filter_.pose());
    s.pose_covariance = filter_.pose_covariance();
    s.features = features_snapshot();
    record_.snapshots.push_back(std::move(s));
    if (caption == "end") {
      record_.extra_metrics.emplace_back("acquisition_failures",
                                         static_cast<double>(acquisition_failures_));
      record_.extra_metrics.emplace_back("far_end_position_error_m", far_error_);
      record_.extra_metrics.emplace_back("far_end_rms_position_error_m", far_end_rms_error());
      record_.extra_metrics.emplace_back("saccades_refused",
                                         static_cast<double>(saccades_refused_));
      for (const auto& [label, c] : closest_) {
        record_.extra_metrics.emplace_back("obstacle_" + label + "_min_distance_m", c.first);
        record_.extra_metrics.emplace_back("obstacle_" + label + "_passed_left", c.second);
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
    p.features = filter_.feature_count();
    if (fixated_) {
      const auto it = features_.find(*fixated_);
      p.fixation = it != features_.end() && !it->second.label.empty()
                       ? it->second.label
                       : "#" + std::to_string(*fixated_);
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
  slam::IdealisedHeadModel model_;
  slam::OdometryMotionModel odometry_model_;
  slam::BicycleMotionModel bicycle_;
  slam::Filter filter_;
  slam::Lookahead lookahead_;
  std::vector<slam::FixationOption> options_;
  std::vector<slam::MotionStep> steps_;
  nav::Navigator navigator_;
  nav::DriveCommand last_cmd_;
  struct PendingLandmark {
    std::string label;
    std::string kind;  // "known" or "prior"
    Eigen::Vector3d mean;
    Eigen::Vector3d truth;
    double sigma_m = 0.0;
  };
  std::vector<PendingLandmark> pending_;
  std::vector<nav::LandmarkEstimate> obstacles_;
  std::map<std::string, std::pair<double, double>> closest_;
  vision::FrontEndOptions frontend_;
  HeadLimits limits_;
  OdometryPose last_odometry_;
  std::map<FeatureId, MapFeature> features_;
  std::optional<FeatureId> fixated_;
  double head_busy_until_ = 0.0;
  std::pair<double, double> control_{0.0, 0.0};  // (speed, steering) commanded
  std::uint64_t acquisition_failures_ = 0;
  int consecutive_failures_ = 0;
  std::vector<std::size_t> script_pos_;
  std::uint64_t saccades_refused_ = 0;
  double far_reach_ = 0.0;
  double far_error_ = std::numeric_limits<double>::quiet_NaN();
  std::mt19937_64 rng_;
  RunRecord record_;
  std::chrono::steady_clock::time_point wall_start_;
};

}  // namespace

RunRecord run_pipeline(RobotPort& robot, const PipelineInputs& inputs) {
  Pipeline p{robot, inputs};
  return p.run();
}

}  // namespace vergence::app
