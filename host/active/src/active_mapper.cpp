#include "vergence/active/active_mapper.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

namespace vergence::active {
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
// Features of a script (§IV) are introduced this near, and this far to the side.
constexpr double kIntroduceDistanceM = 2.0;
constexpr double kIntroducePanRad = 0.6;
constexpr double kIntroduceMaxPanRad = 1.2;

// A world point in the robot frame (x left, y up, z forward) for a robot at pose (x, z, phi).
Vec3 world_to_robot(const PoseVector& pose, const Vec3& p) {
  const double dx = p.x() - pose[slam::kPoseX];
  const double dz = p.z() - pose[slam::kPoseZ];
  const double c = std::cos(pose[slam::kPosePhi]);
  const double s = std::sin(pose[slam::kPosePhi]);
  return {dx * c - dz * s, p.y(), dx * s + dz * c};
}

}  // namespace

ActiveMapper::ActiveMapper(FrontEnd& front, ActiveMapperOptions options)
    : front_(front),
      options_(std::move(options)),
      model_(options_.head),
      odometry_model_(options_.odometry),
      bicycle_(options_.bicycle),
      filter_(PoseVector::Zero(), Mat3::Zero()),
      rng_(options_.seed) {
  last_odometry_ = front_.odometry();
}

// --- estimation -------------------------------------------------------------------------------

void ActiveMapper::predict() {
  const common::GroundPose now = front_.odometry();
  const PoseVector a{last_odometry_.x_m, last_odometry_.z_m, last_odometry_.phi_rad};
  const PoseVector b{now.x_m, now.z_m, now.phi_rad};
  last_odometry_ = now;
  const slam::OdometryIncrement u = slam::increment_between(a, b);
  filter_.predict(odometry_model_.step(filter_.pose(), u));
}

std::size_t ActiveMapper::visible_count() const {
  std::size_t n = 0;
  for (const auto& r : filter_.features())
    if (filter_.visibility(r.id, model_) == slam::kVisible) ++n;
  return n;
}

std::vector<std::pair<FeatureId, double>> ActiveMapper::visible_volumes() const {
  std::vector<std::pair<FeatureId, double>> out;
  for (const auto& score : slam::score_features(filter_, model_, slam::SelectionOptions{kNSigma}))
    if (score.visibility == slam::kVisible) out.emplace_back(score.id, score.volume);
  return out;
}

double ActiveMapper::position_sigma_m() const {
  const Eigen::Matrix2d p = filter_.pose_covariance().topLeftCorner<2, 2>();
  return std::sqrt(
      std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(p).eigenvalues().maxCoeff()));
}

const FeatureInfo* ActiveMapper::info(FeatureId id) const {
  const auto it = features_.find(id);
  return it == features_.end() ? nullptr : &it->second;
}

Vec3 ActiveMapper::in_robot(const Vec3& world_point) const {
  return world_to_robot(filter_.pose(), world_point);
}

// Joint angles that fixate a feature from the current estimate.
common::HeadAngles ActiveMapper::fixation_of(FeatureId id) const {
  return front_.fixation_of(in_robot(filter_.feature_position(id)));
}

// Commands a saccade and marks the head busy until it has arrived.
bool ActiveMapper::look_at(const common::HeadAngles& q) {
  const std::optional<double> d = front_.saccade(q);
  if (!d) {
    ++counters_.saccades_refused;
    return false;  // outside the soft limits: not fixated now
  }
  head_busy_until_ = front_.now_s() + *d + kSettleS;
  return true;
}

void ActiveMapper::look_and_wait(const common::HeadAngles& q) {
  if (look_at(q)) front_.wait_until(std::max(front_.now_s(), head_busy_until_));
}

void ActiveMapper::measure_if_arrived(StepOutcome& step) {
  if (fixated_ && front_.now_s() >= head_busy_until_) measure(*fixated_, step);
}

void ActiveMapper::measure(FeatureId id, StepOutcome& step) {
  step.fixated = id;
  if (filter_.visibility(id, model_) != slam::kVisible) return;
  front_.capture();
  const slam::InnovationPrediction p = filter_.predict_measurement(id, model_);
  bool ok = false;
  if (const std::optional<Vec3> z = front_.measure(id, p.prediction.h, p.S))
    ok = filter_.update(id, model_, *z).accepted;
  else
    filter_.record_failed_attempt(id);
  step.measured = ok;
  consecutive_failures_ = ok ? 0 : consecutive_failures_ + 1;
  if (ok)
    ++counters_.measurements;
  else
    ++counters_.failed_measurements;
}

// --- map upkeep (§V-C) ------------------------------------------------------------------------

void ActiveMapper::delete_failing_features() {
  std::vector<FeatureId> doomed;
  for (const auto& r : filter_.features()) {
    if (r.kind == slam::FeatureKind::known) continue;
    if (r.attempts >= static_cast<std::uint32_t>(options_.delete_min_attempts) &&
        2 * r.successes < r.attempts)
      doomed.push_back(r.id);
  }
  for (const FeatureId id : doomed) {
    filter_.remove_feature(id);
    features_.erase(id);
    front_.forget(id);
    if (fixated_ == id) fixated_.reset();
    ++counters_.features_deleted;
  }
}

void ActiveMapper::acquire_features() {
  acquire_features(options_.min_visible_features);
}

// Stands and initialises features in widely spaced directions until enough are visible.
void ActiveMapper::acquire_features(int wanted) {
  static constexpr std::array<double, 7> kPans{1.0, -1.0, 0.5, -0.5, 0.0, 1.3, -1.3};
  std::vector<double> tried_pans;  // directions already tried in this acquisition
  int tries = 0;
  // Up to seven directions, and none once the run's time is up (an acquisition can take
  // seconds: a run's time limit must not be overrun by that much).
  while (visible_count() < static_cast<std::size_t>(wanted) && tries < 7 &&
         front_.now_s() < options_.max_time_s && !stop_requested()) {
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
    const double verge = std::atan(options_.head.interocular_m / 2.0 / kAcquireDepthGuessM);
    if (const auto id = acquire_at({best_pan, 0.0, verge, verge}, 0.5, "")) fixated_ = *id;
  }
  if (fixated_) look_at(fixation_of(*fixated_));
}

// Looks at q and initialises the strongest feature in the central `region_fraction` of the
// left image (§III: Shi-Tomasi patch, epipolar match, fixation iterations); its truth is the
// scene point it was fixated on. None, and counted, if the acquisition failed.
std::optional<FeatureId> ActiveMapper::acquire_at(const common::HeadAngles& q,
                                                  double region_fraction,
                                                  const std::string& label) {
  look_and_wait(q);
  front_.capture();
  const std::optional<Acquisition> a =
      front_.acquire(region_fraction, [this](const common::HeadAngles& next) {
        look_and_wait(next);
        front_.capture();
      });
  predict();
  if (!a) {
    ++counters_.acquisition_failures;
    return std::nullopt;
  }
  const FeatureId id = filter_.add_feature(model_, a->angles);
  front_.adopt(id);
  FeatureInfo f;
  f.label = label;
  f.truth = a->truth;
  features_[id] = std::move(f);
  ++counters_.features_initialised;
  return id;
}

// --- known and prior landmarks (§VII) ---------------------------------------------------------

// A patch can only be matched over a limited change of scale and viewing angle (§III: the
// length ratio and angle of the visibility test), so a landmark enters the map when the robot
// first comes within kLearnDistanceM of it with the head able to fixate it: then its appearance
// is learnt at its predicted projection and its viewpoint of first sight is recorded. Known
// ones enter with zero covariance, prior ones with theirs around a mean drawn from it.
void ActiveMapper::add_landmarks() {
  const auto find = [this](const std::string& label) -> const Landmark& {
    if (const Landmark* l = landmark(label)) return *l;
    throw ActiveError{"scenario " + options_.name + ": no landmark labelled '" + label +
                      "' in the world file"};
  };
  for (const auto& label : options_.known_landmarks) {
    const auto& l = find(label);
    pending_.push_back({label, "known", l.position, l.position, 0.0});
  }
  std::normal_distribution<double> n01{0.0, 1.0};
  for (const auto& prior : options_.prior_landmarks) {
    const auto& l = find(prior.label);
    const Vec3 mean = l.position + prior.sigma_m * Vec3{n01(rng_), n01(rng_), n01(rng_)};
    pending_.push_back({prior.label, "prior", mean, l.position, prior.sigma_m});
  }
}

void ActiveMapper::enter_landmarks_in_reach() {
  for (auto it = pending_.begin(); it != pending_.end();) {
    const Vec3 h = in_robot(it->mean);
    const Vec3 z = model_.predict(filter_.pose(), it->mean).h;
    const bool reachable = h.z() > 0.0 && h.norm() < kLearnDistanceM &&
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
bool ActiveMapper::learn_appearance(FeatureId id, const std::string& label, const std::string& kind,
                                    const Vec3& truth) {
  look_and_wait(fixation_of(id));
  front_.capture();
  predict();
  if (!front_.learn_appearance(id, filter_.pose(), in_robot(filter_.feature_position(id)),
                               kind == "known"))
    return false;  // not in the image after all: try no further
  FeatureInfo f;
  f.label = label;
  f.kind = kind;
  f.truth = truth;
  features_[id] = std::move(f);
  switch_to(id);
  return true;
}

// --- fixation (§V-A, §V-B) --------------------------------------------------------------------

std::optional<FeatureId> ActiveMapper::select_by_volume() const {
  return slam::select_feature(filter_, model_, slam::SelectionOptions{kNSigma});
}

// The visible feature of largest V_S other than `skip`.
std::optional<FeatureId> ActiveMapper::select_excluding(std::optional<FeatureId> skip) const {
  std::optional<FeatureId> best;
  double best_volume = -1.0;
  for (const auto& s : slam::score_features(filter_, model_, slam::SelectionOptions{kNSigma})) {
    if (s.visibility != slam::kVisible || s.id == skip) continue;
    if (s.volume > best_volume) best_volume = s.volume, best = s.id;
  }
  return best;
}

void ActiveMapper::switch_to(FeatureId id) {
  if (fixated_ != id) {
    consecutive_failures_ = 0;
    if (fixated_) ++counters_.fixation_switches;
    fixated_ = id;
  }
  look_at(fixation_of(id));
}

// Standing still: one frame period (or until the head has arrived), then one measurement.
void ActiveMapper::measure_standing(FeatureId id) {
  front_.wait_until(std::max(front_.now_s() + options_.frame_period_s, head_busy_until_));
  predict();
  StepOutcome step;
  step.t_s = front_.now_s();
  measure(id, step);
  if (on_standing_step) on_standing_step(step);
}

void ActiveMapper::stationary_measurements() {
  for (int k = 0; k < options_.stationary_measurements; ++k) {
    const auto id = select_by_volume();
    if (!id) return;
    switch_to(*id);
    measure_standing(*id);
  }
}

void ActiveMapper::choose_fixation(bool moving) {
  if (head_busy()) return;  // mid-saccade: nothing to decide
  // A fixated feature that keeps failing is given up for now (the attempts count towards its
  // deletion); the choice falls to the others.
  const bool current_usable = fixated_ && filter_.visibility(*fixated_, model_) == slam::kVisible &&
                              consecutive_failures_ < kMaxConsecutiveFailures;
  if (!current_usable) {
    if (const auto id = select_excluding(fixated_)) switch_to(*id);
    return;
  }
  if (!moving) {  // §V-A: standing still, the feature of largest V_S
    if (const auto id = select_by_volume()) switch_to(*id);
    return;
  }
  if (options_.fixation == FixationPolicy::track) {
    look_at(fixation_of(*fixated_));
    return;
  }
  // §V-B: the options are staying and a saccade to each other visible feature.
  const common::HeadAngles now = front_.head_angles();
  fixation_options_.assign(1, {*fixated_, 0});
  int horizon = 1;
  for (const auto& r : filter_.features()) {
    if (r.id == *fixated_ || filter_.visibility(r.id, model_) != slam::kVisible) continue;
    const double d = front_.saccade_duration(now, fixation_of(r.id)) + kSettleS;
    const int lost = static_cast<int>(std::ceil(d / options_.frame_period_s));
    fixation_options_.push_back({r.id, lost});
    horizon = std::max(horizon, lost + 1);
  }
  if (fixation_options_.size() == 1) {
    look_at(fixation_of(*fixated_));
    return;
  }
  // The motion over the horizon at the present control.
  steps_.clear();
  PoseVector pose = filter_.pose();
  for (int k = 0; k < horizon; ++k) {
    const slam::BicycleControl u{control_.first, control_.second, options_.frame_period_s};
    steps_.push_back(bicycle_.step(pose, u));
    pose = steps_.back().pose;
  }
  const slam::FixationChoice c =
      slam::choose_fixation(filter_, model_, fixation_options_, steps_, lookahead_, kNSigma);
  switch_to(fixation_options_[c.option].feature);
}

// --- scripted fixation (§IV) ------------------------------------------------------------------

std::optional<FeatureId> ActiveMapper::id_of(const std::string& label) const {
  for (const auto& [id, f] : features_)
    if (f.label == label) return id;
  return std::nullopt;
}

const Landmark* ActiveMapper::landmark(const std::string& label) const {
  for (const auto& l : options_.landmarks)
    if (l.label == label) return &l;
  return nullptr;
}

// The features of the current leg's list in turn: each is tracked while visible; one not yet
// in the map is introduced (stop, look where the world file puts it, acquire the strongest
// corner there, initialise from the measurement) once the robot is near enough to see it.
void ActiveMapper::scripted_fixation(std::size_t leg, double target_x_m, double target_z_m) {
  if (head_busy() || leg >= options_.script.size()) return;
  // Heading along the leg (not turning onto it): only then is a feature behind passed.
  const PoseVector x = filter_.pose();
  const double bearing = slam::wrap_angle(std::atan2(target_x_m - x[0], target_z_m - x[1]) - x[2]);
  const bool on_the_leg = std::abs(bearing) < 0.8;
  if (script_pos_.size() < options_.script.size()) script_pos_.resize(options_.script.size(), 0);
  const auto& list = options_.script[leg];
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
    const Landmark* l = landmark(label);
    if (l == nullptr)
      throw ActiveError{"scenario " + options_.name + ": script names '" + label +
                        "', which the world file does not label"};
    const Vec3 h = in_robot(l->position);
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
    front_.stop();
    if (!introduce(label, l->position)) ++k;
    return;
  }
}

bool ActiveMapper::introduce(const std::string& label, const Vec3& where) {  // where: world file
  // A small region: the feature is the marker there, not the wall texture around it.
  const auto id = acquire_at(front_.fixation_of(in_robot(where)), 0.12, label);
  if (id) switch_to(*id);
  return id.has_value();
}

std::optional<FeatureId> ActiveMapper::refixation_target() const {
  return options_.refixate.empty() ? std::nullopt : id_of(options_.refixate);
}

void ActiveMapper::refixate(FeatureId id) {
  switch_to(id);
  for (int n = 0; n < 5; ++n) {
    measure_standing(id);
    look_at(fixation_of(id));
  }
}

// Standing still after long tracking of one feature, the choice by V_S; ranked by what
// measuring each visible feature would leave of the robot's position uncertainty (simulated,
// 1 = the best; V_S weighs the whole state, not only the robot).
std::optional<FinalSelection> ActiveMapper::final_selection() {
  const auto tracked = fixated_;
  const auto chosen = select_by_volume();
  if (!chosen) return std::nullopt;
  std::vector<std::pair<double, FeatureId>> after;  // det of P_xz after one measurement
  for (const auto& r : filter_.features()) {
    if (filter_.visibility(r.id, model_) != slam::kVisible) continue;
    const FeatureId active[] = {r.id};
    lookahead_.reset(filter_, active);
    lookahead_.update(r.id, model_);
    after.emplace_back(lookahead_.pose_covariance().topLeftCorner<2, 2>().determinant(), r.id);
  }
  std::sort(after.begin(), after.end());
  FinalSelection s;
  s.chose_the_tracked = tracked == chosen;
  for (std::size_t i = 0; i < after.size(); ++i)
    if (after[i].second == *chosen) s.information_rank = static_cast<double>(i + 1);
  s.candidates = static_cast<double>(after.size());
  std::vector<std::pair<double, FeatureId>> volumes;
  for (const auto& sc : slam::score_features(filter_, model_, slam::SelectionOptions{kNSigma}))
    if (sc.visibility == slam::kVisible) volumes.emplace_back(-sc.volume, sc.id);
  std::sort(volumes.begin(), volumes.end());
  for (std::size_t i = 0; i < volumes.size(); ++i)
    if (volumes[i].second == tracked) s.tracked_volume_rank = static_cast<double>(i + 1);
  switch_to(*chosen);
  measure_standing(*chosen);
  return s;
}

}  // namespace vergence::active
