// The active-vision SLAM policy of Davison & Murray 2002 (SceneLib keeps it in its scene class):
// the EKF with its odometry and idealised-head models, and the decisions around it —
//   - measurement: when the head has arrived on the fixated feature, search it in the frame and
//     update, counting the attempt (§II, §III);
//   - map upkeep (§V-C): delete features that failed more than half of at least N attempts
//     where they were expected visible; when fewer than `min_visible_features` are visible,
//     stop and acquire new ones in widely spaced directions;
//   - selection (§V-A): standing still, measure the visible feature of largest V_S;
//   - fixation switching (§V-B): moving, weigh staying against a saccade to each other visible
//     feature by simulating the covariance over the longest saccade's horizon;
//   - scripted fixation (§IV): the features of each plan leg in turn, introduced near their
//     surveyed place; re-fixation of the first at the end;
//   - known and prior landmarks (§VII): they enter the map with zero (known) or their own
//     covariance when the robot first comes near enough to learn their appearance.
// The robot is seen only through active::FrontEnd; what a run records is read back through the
// accessors (and each standing measurement is reported to `on_standing_step`).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "vergence/active/front_end.hpp"
#include "vergence/slam/filter.hpp"
#include "vergence/slam/head_model.hpp"
#include "vergence/slam/lookahead.hpp"
#include "vergence/slam/motion_model.hpp"
#include "vergence/slam/selection.hpp"

namespace vergence::active {

class ActiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class FixationPolicy {
  switching,  // §V-B: weigh a saccade to each visible feature against staying
  track,      // never switch while moving
  scripted,   // §IV: the script's features, leg by leg
};

// A labelled point of the prior-knowledge file (the world's landmarks).
struct Landmark {
  std::string label;
  slam::Vec3 position = slam::Vec3::Zero();
};

struct PriorLandmark {
  std::string label;
  double sigma_m = 0.1;
};

struct ActiveMapperOptions {
  std::string name = "active";  // the scenario, for messages
  double frame_period_s = 0.1;  // one measurement per camera frame
  FixationPolicy fixation = FixationPolicy::switching;
  int min_visible_features = 2;
  int delete_min_attempts = 10;
  int stationary_measurements = 4;
  std::vector<std::vector<std::string>> script;  // scripted: labels per plan leg
  std::string refixate;                          // scripted: measured again at the end
  std::vector<std::string> known_landmarks;
  std::vector<PriorLandmark> prior_landmarks;
  std::vector<Landmark> landmarks;  // where the labels above are
  double max_time_s = 300.0;        // no acquisition starts after this
  std::function<bool()> stop_requested;
  slam::OdometryOptions odometry;
  slam::HeadOptions head;
  slam::BicycleOptions bicycle;  // the base, for the lookahead of fixation switching (§V-B)
  std::uint64_t seed = 1;        // the prior landmarks' means are drawn from it
};

// What one step measured: the feature searched for (if any) and whether it was found.
struct StepOutcome {
  double t_s = 0.0;
  std::optional<slam::FeatureId> fixated;
  bool measured = false;
};

// What the policy knows of each feature beyond the filter.
struct FeatureInfo {
  std::string label;               // a landmark's label; empty for features it found itself
  std::string kind = "estimated";  // "estimated", "prior" or "known"
  std::optional<slam::Vec3> truth;
};

struct ActiveCounters {
  std::uint64_t features_initialised = 0;
  std::uint64_t features_deleted = 0;
  std::uint64_t measurements = 0;         // accepted updates
  std::uint64_t failed_measurements = 0;  // searches that found nothing or were gated out
  std::uint64_t fixation_switches = 0;
  std::uint64_t acquisition_failures = 0;
  std::uint64_t saccades_refused = 0;
};

// §V-A at the end of a run (final_selection): how the choice by V_S ranks.
struct FinalSelection {
  bool chose_the_tracked = false;
  double information_rank = 0;  // by the robot's position uncertainty left (1 = best)
  double candidates = 0;
  double tracked_volume_rank = 0;  // where the long-tracked feature stands by V_S (1 = largest)
};

class ActiveMapper {
 public:
  // Starts with the robot at the origin with zero covariance; `front` must outlive the mapper.
  ActiveMapper(FrontEnd& front, ActiveMapperOptions options);

  // Each standing measurement (stationary_measurements, refixate, final_selection) as it is
  // taken, after its update.
  std::function<void(const StepOutcome&)> on_standing_step;

  // The known and prior landmarks, waiting to be near enough (the prior means drawn now).
  void add_landmarks();
  // Stands and acquires features until `wanted` (default min_visible_features) are visible.
  void acquire_features();
  void acquire_features(int wanted);

  // The filter's prediction with the odometry since the last call.
  void predict();
  // If the head has arrived on the fixated feature: search it in a new frame and update.
  void measure_if_arrived(StepOutcome& step);
  // §V-C: deletes the features that fail too often.
  void delete_failing_features();
  // §VII: the pending landmarks that are now in reach enter the map.
  void enter_landmarks_in_reach();
  // The drive the robot was given (the lookahead of §V-B simulates it).
  void set_control(double speed_mps, double steering_rad) { control_ = {speed_mps, steering_rad}; }
  // §V-A / §V-B: where to look next, standing (`moving` false) or driving.
  void choose_fixation(bool moving);
  // §V-A: standing, the feature of largest V_S, stationary_measurements times.
  void stationary_measurements();
  // §IV: the script's features of plan leg `leg`, whose target waypoint is (x, z).
  void scripted_fixation(std::size_t leg, double target_x_m, double target_z_m);
  // §IV: the feature to measure again at the end (the script's `refixate`), if in the map.
  std::optional<slam::FeatureId> refixation_target() const;
  // Fixates it and measures it five times, standing.
  void refixate(slam::FeatureId id);
  // §V-A at the end: the choice by V_S, ranked; then fixated and measured once. nullopt if no
  // feature is visible.
  std::optional<FinalSelection> final_selection();

  const slam::Filter& filter() const { return filter_; }
  slam::PoseVector pose() const { return filter_.pose(); }
  std::size_t visible_count() const;
  // V_S of every visible feature, by id.
  std::vector<std::pair<slam::FeatureId, double>> visible_volumes() const;
  // The largest standard deviation of the robot's position (x, z).
  double position_sigma_m() const;
  std::optional<slam::FeatureId> fixated() const { return fixated_; }
  bool head_busy() const { return front_.now_s() < head_busy_until_; }
  const FeatureInfo* info(slam::FeatureId id) const;
  const ActiveCounters& counters() const { return counters_; }
  FixationPolicy policy() const { return options_.fixation; }

 private:
  slam::Vec3 in_robot(const slam::Vec3& world_point) const;
  common::HeadAngles fixation_of(slam::FeatureId id) const;
  bool look_at(const common::HeadAngles& q);
  void look_and_wait(const common::HeadAngles& q);
  void measure(slam::FeatureId id, StepOutcome& step);
  void measure_standing(slam::FeatureId id);
  std::optional<slam::FeatureId> acquire_at(const common::HeadAngles& q, double region_fraction,
                                            const std::string& label);
  bool learn_appearance(slam::FeatureId id, const std::string& label, const std::string& kind,
                        const slam::Vec3& truth);
  std::optional<slam::FeatureId> select_by_volume() const;
  std::optional<slam::FeatureId> select_excluding(std::optional<slam::FeatureId> skip) const;
  void switch_to(slam::FeatureId id);
  std::optional<slam::FeatureId> id_of(const std::string& label) const;
  const Landmark* landmark(const std::string& label) const;
  bool introduce(const std::string& label, const slam::Vec3& where);
  bool stop_requested() const { return options_.stop_requested && options_.stop_requested(); }

  struct PendingLandmark {
    std::string label;
    std::string kind;  // "known" or "prior"
    slam::Vec3 mean;
    slam::Vec3 truth;
    double sigma_m = 0.0;
  };

  FrontEnd& front_;
  ActiveMapperOptions options_;
  slam::IdealisedHeadModel model_;
  slam::OdometryMotionModel odometry_model_;
  slam::BicycleMotionModel bicycle_;
  slam::Filter filter_;
  slam::Lookahead lookahead_;
  std::vector<slam::FixationOption> fixation_options_;
  std::vector<slam::MotionStep> steps_;
  std::vector<PendingLandmark> pending_;
  common::GroundPose last_odometry_;
  std::map<slam::FeatureId, FeatureInfo> features_;
  std::optional<slam::FeatureId> fixated_;
  double head_busy_until_ = 0.0;
  std::pair<double, double> control_{0.0, 0.0};  // (speed, steering) commanded
  int consecutive_failures_ = 0;
  std::vector<std::size_t> script_pos_;
  ActiveCounters counters_;
  std::mt19937_64 rng_;
};

}  // namespace vergence::active
