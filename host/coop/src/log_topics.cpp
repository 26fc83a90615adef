#include "vergence/coop/log_topics.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "vergence/topics/convert.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::coop {
namespace {

constexpr std::size_t kExamples = 5;

// The ground projection of a transform: x, y and the yaw.
grid::Pose2 ground(const topics::Transform& t) {
  return {t.translation.x, t.translation.y, topics::yaw_of(t.rotation)};
}

// The pose of frame `to` in frame `from` through a chain of transforms (parent header.frame_id,
// child child_frame_id), searched from `from` down the tree; none without a chain.
std::optional<grid::Pose2> chain(const std::vector<topics::TransformStamped>& edges,
                                 const std::string& from, const std::string& to) {
  if (from == to) return grid::Pose2{};
  // Depth-first with a bound: a recording's tree is small, and a cycle must not loop.
  std::vector<std::pair<std::string, grid::Pose2>> stack{{from, grid::Pose2{}}};
  for (std::size_t visited = 0; !stack.empty() && visited <= edges.size(); ++visited) {
    const auto [frame, pose] = stack.back();
    stack.pop_back();
    for (const auto& e : edges) {
      if (e.header.frame_id != frame) continue;
      const grid::Pose2 next = pose.compose(ground(e.transform));
      if (e.child_frame_id == to) return next;
      stack.emplace_back(e.child_frame_id, next);
    }
  }
  return std::nullopt;
}

}  // namespace

LaserLogBuilder::LaserLogBuilder(std::string file, LogTopics topics) : topics_(std::move(topics)) {
  log_.file = std::move(file);
}

void LaserLogBuilder::add(const topics::Message& m) {
  ++log_.messages[m.topic];
  const auto skip = [&](const std::string& why) {
    ++log_.skipped;
    if (log_.skipped_examples.size() < kExamples)
      log_.skipped_examples.push_back(log_.file + ": " + m.topic + " at " +
                                      std::to_string(m.stamp.seconds()) + " s: " + why);
  };
  if (const auto* tf = m.get<topics::TFMessage>()) {
    if (m.topic != topics::topic::kTfStatic) return;
    for (const auto& t : tf->transforms) {
      const auto& v = t.transform.translation;
      const auto& q = t.transform.rotation;
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(q.x) ||
          !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w) ||
          q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w < 1e-12) {
        skip("a transform " + t.header.frame_id + " -> " + t.child_frame_id +
             " that is not finite or has no rotation");
        continue;
      }
      static_transforms_.push_back(t);
    }
    return;
  }
  if (const auto* s = m.get<topics::LaserScan>()) {
    if (topics_.scan.empty()) topics_.scan = m.topic;
    if (m.topic != topics_.scan) return;
    if (laser_frame_.empty()) laser_frame_ = s->header.frame_id;
    if (s->ranges.empty() || !std::isfinite(s->angle_increment) || s->angle_increment == 0.0F ||
        !std::isfinite(s->angle_min) || !(s->range_max > 0.0F) || !std::isfinite(s->range_max)) {
      skip("not a scan (" + std::to_string(s->ranges.size()) + " beams, angle step " +
           std::to_string(s->angle_increment) + ", range_max " + std::to_string(s->range_max) +
           ")");
      return;
    }
    grid::LogScan g;
    g.t_s = s->header.stamp.seconds();
    g.angle_min_rad = static_cast<double>(s->angle_min);
    g.angle_increment_rad = static_cast<double>(s->angle_increment);
    g.max_range_m = static_cast<double>(s->range_max);
    g.ranges_m.reserve(s->ranges.size());
    for (const float r : s->ranges)  // NaN and −inf are no return, as +inf is (REP-117)
      g.ranges_m.push_back(std::isnan(r) || r < 0.0F ? std::numeric_limits<float>::infinity() : r);
    log_.scans.push_back(std::move(g));
    return;
  }
  if (const auto* o = m.get<topics::Odometry>()) {
    if (topics_.odom.empty()) topics_.odom = m.topic;
    if (m.topic != topics_.odom) return;
    if (base_frame_.empty()) base_frame_ = o->child_frame_id;
    const auto& p = o->pose.pose;
    if (!std::isfinite(p.position.x) || !std::isfinite(p.position.y)) {
      skip("a position that is not finite");
      return;
    }
    log_.odometry.push_back(
        {o->header.stamp.seconds(), {p.position.x, p.position.y, topics::yaw_of(p.orientation)}});
    return;
  }
  if (const auto* f = m.get<topics::NavSatFix>()) {
    if (topics_.fix.empty()) topics_.fix = m.topic;
    if (m.topic != topics_.fix || f->status.status < topics::NavSatStatus::kStatusFix) return;
    grid::LogFix x;
    x.t_s = f->header.stamp.seconds();
    x.where = {f->latitude, f->longitude, std::isfinite(f->altitude) ? f->altitude : 0.0};
    if (const std::string why = grid::check_geo_point(x.where); !why.empty()) {
      skip(why);
      return;
    }
    const double var = f->position_covariance[0];
    x.sigma_m = std::isfinite(var) && var > 0.0 ? std::sqrt(var) : 5.0;
    log_.fixes.push_back(x);
  }
}

grid::LaserLog LaserLogBuilder::finish() {
  log_.laser = topics_.scan;
  if (log_.scans.empty()) {
    std::string seen;
    for (const auto& [t, n] : log_.messages)
      seen += (seen.empty() ? "" : ", ") + t + " " + std::to_string(n);
    throw grid::LaserLogError{log_.file + ": no sensor_msgs/LaserScan" +
                              (topics_.scan.empty() ? std::string{} : " on " + topics_.scan) +
                              " to build a map from; the recording holds " +
                              (seen.empty() ? "no messages" : seen)};
  }
  if (!laser_frame_.empty() && !base_frame_.empty()) {
    if (const auto mount = chain(static_transforms_, base_frame_, laser_frame_)) {
      for (auto& scan : log_.scans)
        scan.laser_in_robot = *mount;
      log_.mount_source = std::string{topics::topic::kTfStatic};
    }
  }
  return std::move(log_);
}

}  // namespace vergence::coop
