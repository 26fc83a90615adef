#include "vergence/world/laser.hpp"

#include <cmath>
#include <cstddef>

namespace vergence::world {

std::vector<GroundSegment> slice(const Quad& q, double height_m) {
  // Points o + s u + r v, (s, r) in [0, 1]^2, with y = height: a line in (s, r) clipped to the
  // unit square, found where it crosses the square's four edges.
  const double dy0 = height_m - q.origin.y();
  std::vector<Eigen::Vector3d> pts;
  const auto add = [&](double s, double r) {
    if (s < -1e-12 || s > 1 + 1e-12 || r < -1e-12 || r > 1 + 1e-12) return;
    const Eigen::Vector3d p = q.origin + s * q.u + r * q.v;
    for (const auto& e : pts) {
      if ((e - p).norm() < 1e-9) return;
    }
    pts.push_back(p);
  };
  const double uy = q.u.y();
  const double vy = q.v.y();
  if (std::abs(uy) < 1e-12 && std::abs(vy) < 1e-12) return {};  // horizontal
  for (const double r : {0.0, 1.0}) {
    if (std::abs(uy) > 1e-12) add((dy0 - r * vy) / uy, r);
  }
  for (const double s : {0.0, 1.0}) {
    if (std::abs(vy) > 1e-12) add(s, (dy0 - s * uy) / vy);
  }
  if (pts.size() < 2) return {};
  return {{{pts[0].x(), pts[0].z()}, {pts[1].x(), pts[1].z()}}};
}

LaserScanner::LaserScanner(const Scene& scene, LaserOptions options)
    : scene_(scene), options_(options), rng_(options.seed) {
  for (const auto& q : scene_.quads) {
    const auto s = slice(q, options_.mount_height_m);
    static_segments_.insert(static_segments_.end(), s.begin(), s.end());
  }
}

int LaserScanner::beams() const {
  return static_cast<int>(std::floor(
             (options_.angle_max_rad - options_.angle_min_rad) / options_.resolution_rad + 1e-9)) +
         1;
}

template <typename Visit>
void LaserScanner::cast(const GroundPose& robot, const std::vector<GroundSegment>& segments,
                        Visit visit) const {
  const int n = beams();
  const Eigen::Vector2d forward{std::sin(robot.heading_rad), std::cos(robot.heading_rad)};
  const Eigen::Vector2d origin =
      Eigen::Vector2d{robot.x_m, robot.z_m} + options_.mount_forward_m * forward;
  for (int i = 0; i < n; ++i) {
    const double a = robot.heading_rad + options_.angle_min_rad + i * options_.resolution_rad;
    const Eigen::Vector2d d{std::sin(a), std::cos(a)};
    double best = options_.max_range_m;
    std::ptrdiff_t best_segment = -1;
    for (std::size_t k = 0; k < segments.size(); ++k) {
      const GroundSegment& s = segments[k];
      // origin + t d = s.a + w (s.b - s.a)
      const Eigen::Vector2d e = s.b - s.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w0 = s.a - origin;
      const double t = (w0.x() * e.y() - w0.y() * e.x()) / den;
      const double w = (w0.x() * d.y() - w0.y() * d.x()) / den;
      if (t > 0.0 && t < best && w >= 0.0 && w <= 1.0) {
        best = t;
        best_segment = static_cast<std::ptrdiff_t>(k);
      }
    }
    visit(i, best, best_segment);
  }
}

SimScan LaserScanner::scan(const GroundPose& robot, double t_s) {
  std::vector<GroundSegment> segments = static_segments_;
  for (const auto& m : scene_.movers) {
    for (const auto& f : m.faces_at(t_s)) {
      const auto s = slice(f, options_.mount_height_m);
      segments.insert(segments.end(), s.begin(), s.end());
    }
  }
  SimScan out;
  out.time_s = t_s;
  out.angle_min_rad = options_.angle_min_rad;
  out.angle_increment_rad = options_.resolution_rad;
  out.max_range_m = options_.max_range_m;
  out.ranges_m.resize(static_cast<std::size_t>(beams()));
  cast(robot, segments, [&](int i, double best, std::ptrdiff_t) {
    if (best < options_.max_range_m) {
      best = std::max(0.0, best + rng_.gaussian(options_.range_sigma_m));
      best = std::min(best, options_.max_range_m - 1e-6);
    }
    out.ranges_m[static_cast<std::size_t>(i)] = static_cast<float>(best);
  });
  return out;
}

std::vector<int> LaserScanner::returns_per_mover(const GroundPose& robot, double t_s) const {
  std::vector<GroundSegment> segments = static_segments_;
  std::vector<std::ptrdiff_t> mover_of_segment(segments.size(), -1);
  for (std::size_t m = 0; m < scene_.movers.size(); ++m) {
    for (const auto& f : scene_.movers[m].faces_at(t_s)) {
      for (const auto& s : slice(f, options_.mount_height_m)) {
        segments.push_back(s);
        mover_of_segment.push_back(static_cast<std::ptrdiff_t>(m));
      }
    }
  }
  std::vector<int> counts(scene_.movers.size(), 0);
  cast(robot, segments, [&](int, double, std::ptrdiff_t k) {
    if (k >= 0 && mover_of_segment[static_cast<std::size_t>(k)] >= 0) {
      ++counts[static_cast<std::size_t>(mover_of_segment[static_cast<std::size_t>(k)])];
    }
  });
  return counts;
}

}  // namespace vergence::world
