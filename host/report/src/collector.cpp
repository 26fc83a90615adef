#include "vergence/report/collector.hpp"

#include <cmath>
#include <limits>

#include "vergence/topics/convert.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::report {
namespace {

// The far end of a run: within this of the farthest reach from the start.
constexpr double kFarEndStretchM = 1.0;

Eigen::Matrix3d matrix(const topics::Covariance3& c) {
  Eigen::Matrix3d m;
  for (Eigen::Index i = 0; i < 3; ++i)
    for (Eigen::Index j = 0; j < 3; ++j)
      m(i, j) = c[static_cast<std::size_t>(i * 3 + j)];
  return m;
}

Eigen::Vector3d vector(const topics::Point& p) {
  return {p.x, p.y, p.z};
}

}  // namespace

FeatureSnapshot to_feature_snapshot(const topics::Feature& f) {
  FeatureSnapshot s;
  s.id = f.id;
  s.label = f.label;
  s.kind = f.kind;
  s.position = vector(f.position);
  s.covariance = matrix(f.covariance);
  if (f.has_truth) s.truth = vector(f.truth);
  s.attempts = f.attempts;
  s.successes = f.successes;
  return s;
}

bool RunCollector::wants(std::string_view topic) const {
  namespace t = topics::topic;
  return topic == t::kRunInfo || topic == t::kSlamStep || topic == t::kSlamFeatures ||
         topic == t::kRunSummary;
}

void RunCollector::receive(const topics::Message& message) {
  if (const auto* info = message.get<topics::RunInfo>()) {
    record_.scenario = info->scenario;
    record_.seed = info->seed;
    for (const auto& w : info->waypoints)
      record_.waypoints.emplace_back(w.x_m, w.z_m);
    for (const auto& s : info->scene_outline)
      record_.scene_outline.push_back({s.x0_m, s.z0_m, s.x1_m, s.z1_m});
    obstacles_ = info->obstacles;
  } else if (const auto* step = message.get<topics::ActiveStep>()) {
    on_step(*step);
  } else if (const auto* map = message.get<topics::FeatureMap>()) {
    on_features(*map);
  } else if (const auto* summary = message.get<topics::RunSummary>()) {
    on_summary(*summary);
  }
}

void RunCollector::on_step(const topics::ActiveStep& m) {
  StepRecord s;
  s.t_s = m.header.stamp.seconds();
  if (m.has_fixation) s.fixated = m.fixated_id;
  s.measured = m.measured;
  s.estimate = topics::from_message(m.estimate);
  s.pose_covariance = matrix(m.pose_covariance);
  s.truth = topics::from_message(m.truth);
  for (std::size_t i = 0; i < m.visible_ids.size() && i < m.visible_volumes.size(); ++i)
    s.volumes.emplace_back(m.visible_ids[i], m.visible_volumes[i]);
  // Closest approach of the true robot to each obstacle, and on which side it passed (none on
  // a real robot: no truth to judge by).
  if (std::isfinite(s.truth.x_m)) {
    for (const auto& o : obstacles_) {
      const double dx = o.x_m - s.truth.x_m, dz = o.z_m - s.truth.z_m;
      const double d = std::hypot(dx, dz);
      auto& best = closest_[o.label];
      if (best.first == 0.0 || d < best.first) {
        // The robot's left is (cos φ, -sin φ): obstacle on the right ⇔ the robot passes left.
        const double left = dx * std::cos(s.truth.phi_rad) - dz * std::sin(s.truth.phi_rad);
        best = {d, left < 0 ? 1.0 : -1.0};
      }
    }
  }
  // The error where the robot is farthest from its start (the "far end" of §VI and §VII).
  const double reach = std::hypot(s.truth.x_m, s.truth.z_m);
  if (std::isfinite(reach) && reach >= far_reach_) {
    far_reach_ = reach;
    far_error_ = std::hypot(s.truth.x_m - s.estimate.x_m, s.truth.z_m - s.estimate.z_m);
  }
  record_.steps.push_back(std::move(s));
}

void RunCollector::on_features(const topics::FeatureMap& m) {
  if (m.caption == topics::FeatureMap::kLiveCaption) return;  // for live views, not the report
  Snapshot s;
  s.t_s = m.header.stamp.seconds();
  s.caption = m.caption;
  s.truth = topics::from_message(m.truth);
  s.estimate = topics::from_message(m.estimate);
  s.pose_covariance = matrix(m.pose_covariance);
  for (const auto& f : m.features)
    s.features.push_back(to_feature_snapshot(f));
  if (m.caption == "end") record_.final_map = s.features;
  record_.snapshots.push_back(std::move(s));
}

void RunCollector::on_summary(const topics::RunSummary& m) {
  record_.features_initialised = m.features_initialised;
  record_.features_deleted = m.features_deleted;
  record_.measurements = m.measurements;
  record_.failed_measurements = m.failed_measurements;
  record_.fixation_switches = m.fixation_switches;
  record_.sim_time_s = m.sim_time_s;
  record_.wall_time_s = m.wall_time_s;
  if (m.head_link_lost) {
    record_.head_link_lost_at_s = m.head_link_lost_at_s;
    record_.head_link_lost_message = m.head_link_lost_message;
  }
  if (m.head_faulted) {
    record_.head_faulted_at_s = m.head_faulted_at_s;
    record_.head_faulted_message = m.head_faulted_message;
  }
  auto& extra = record_.extra_metrics;
  for (std::size_t i = 0; i < m.metric_names.size() && i < m.metric_values.size(); ++i)
    extra.emplace_back(m.metric_names[i], m.metric_values[i]);
  extra.emplace_back("acquisition_failures", static_cast<double>(m.acquisition_failures));
  extra.emplace_back("far_end_position_error_m", far_error_);
  extra.emplace_back("far_end_rms_position_error_m", far_end_rms_error());
  extra.emplace_back("saccades_refused", static_cast<double>(m.saccades_refused));
  for (const auto& [label, c] : closest_) {
    extra.emplace_back("obstacle_" + label + "_min_distance_m", c.first);
    extra.emplace_back("obstacle_" + label + "_passed_left", c.second);
  }
}

// The world-frame position error over the far end of the run (§VII): RMS over the steps where
// the true robot is within kFarEndStretchM of its farthest reach from the start, out and back.
// Steadier than the single step at the farthest point, which one measurement more or less can
// halve. NaN on a real robot.
double RunCollector::far_end_rms_error() const {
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

}  // namespace vergence::report
