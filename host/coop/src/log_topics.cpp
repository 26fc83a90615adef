#include "vergence/coop/log_topics.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "vergence/topics/convert.hpp"

namespace vergence::coop {
namespace {

constexpr std::size_t kExamples = 5;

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
  if (const auto* s = m.get<topics::LaserScan>()) {
    if (topics_.scan.empty()) topics_.scan = m.topic;
    if (m.topic != topics_.scan) return;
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
  return std::move(log_);
}

}  // namespace vergence::coop
