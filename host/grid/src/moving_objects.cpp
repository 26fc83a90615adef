#include "vergence/grid/moving_objects.hpp"

#include <cmath>
#include <limits>

namespace vergence::grid {
namespace {

MovingObject object_of(const std::vector<Eigen::Vector2d>& pts, std::size_t begin,
                       std::size_t end) {
  MovingObject o;
  o.min = pts[begin];
  o.max = pts[begin];
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (std::size_t i = begin; i < end; ++i) {
    sum += pts[i];
    o.min = o.min.cwiseMin(pts[i]);
    o.max = o.max.cwiseMax(pts[i]);
  }
  o.points = static_cast<int>(end - begin);
  o.centroid = sum / static_cast<double>(o.points);
  return o;
}

bool overlaps(const MovingObject& a, const MovingObject& b, double margin) {
  return a.min.x() - margin <= b.max.x() && b.min.x() - margin <= a.max.x() &&
         a.min.y() - margin <= b.max.y() && b.min.y() - margin <= a.max.y();
}

void absorb(MovingObject& into, const MovingObject& o) {
  const double n = into.points + o.points;
  into.centroid = (into.centroid * into.points + o.centroid * o.points) / n;
  into.min = into.min.cwiseMin(o.min);
  into.max = into.max.cwiseMax(o.max);
  into.points += o.points;
  into.sources |= o.sources;
}

// An obstacle of the map within options.static_margin_cells (Chebyshev) of cell c.
bool near_obstacle(const OccupancyGrid& map, const Eigen::Vector2i& c,
                   const MovingObjectOptions& options) {
  const int m = options.static_margin_cells;
  for (int dy = -m; dy <= m; ++dy) {
    for (int dx = -m; dx <= m; ++dx) {
      if ((dx == 0 && dy == 0) || !map.in_bounds(c.x() + dx, c.y() + dy)) continue;
      if (map.probability(c.x() + dx, c.y() + dy) > options.obstacle_threshold) return true;
    }
  }
  return false;
}

}  // namespace

MovingObjectDetection detect_moving_objects(const LaserScan& scan, const Pose2& sensor_pose,
                                            const OccupancyGrid& map,
                                            const MovingObjectOptions& options) {
  MovingObjectDetection d;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    if (!scan.is_return(i)) continue;
    const double a = scan.beam_angle_rad(i);
    const double r = static_cast<double>(scan.ranges_m[i]);
    const Eigen::Vector2d p = sensor_pose.apply({r * std::cos(a), r * std::sin(a)});
    d.points.push_back(p);
    const auto c = map.cell_of(p);
    d.moving_point.push_back(c && map.is_known(c->x(), c->y()) &&
                             map.probability(c->x(), c->y()) < options.free_threshold &&
                             !near_obstacle(map, *c, options));
  }
  // Segments at range jumps; a segment with more than half moving points is a moving object.
  std::size_t begin = 0;
  for (std::size_t i = 1; i <= d.points.size(); ++i) {
    if (i < d.points.size() && (d.points[i] - d.points[i - 1]).norm() <= options.segment_gap_m) {
      continue;
    }
    const std::size_t len = i - begin;
    if (static_cast<int>(len) >= options.min_segment_points) {
      std::size_t moving = 0;
      for (std::size_t k = begin; k < i; ++k)
        moving += d.moving_point[k] ? 1U : 0U;
      if (static_cast<double>(moving) > options.moving_fraction * static_cast<double>(len)) {
        d.objects.push_back(object_of(d.points, begin, i));
      }
    }
    begin = i;
  }
  return d;
}

MovingObjectMap::MovingObjectMap(const OccupancyGrid& geometry, int count_threshold)
    : geometry_(geometry.width(), geometry.height(), geometry.resolution_m(), geometry.origin()),
      threshold_(count_threshold),
      counts_(
          static_cast<std::size_t>(geometry.width()) * static_cast<std::size_t>(geometry.height()),
          0) {}

void MovingObjectMap::add(const MovingObjectDetection& detection) {
  for (std::size_t i = 0; i < detection.points.size(); ++i) {
    if (!detection.moving_point[i]) continue;
    if (const auto c = geometry_.cell_of(detection.points[i])) {
      ++counts_[geometry_.index(c->x(), c->y())];
    }
  }
}

bool MovingObjectMap::is_dynamic_at(const Eigen::Vector2d& p_map) const {
  const auto c = geometry_.cell_of(p_map);
  return c && is_dynamic(c->x(), c->y());
}

LaserScan without_moving_points(const LaserScan& scan, const MovingObjectDetection& detection) {
  LaserScan out = scan;
  std::size_t k = 0;
  for (std::size_t i = 0; i < out.ranges_m.size(); ++i) {
    if (!scan.is_return(i)) continue;
    if (detection.moving_point[k++]) out.ranges_m[i] = std::numeric_limits<float>::infinity();
  }
  return out;
}

std::vector<MovingObject> transform_objects(const std::vector<MovingObject>& objects,
                                            const Pose2& other_in_ego, std::uint32_t source_bit) {
  std::vector<MovingObject> out;
  out.reserve(objects.size());
  for (const auto& o : objects) {
    MovingObject t = o;
    t.centroid = other_in_ego.apply(o.centroid);
    // The extent's four corners, moved, bound the new extent.
    t.min = t.max = other_in_ego.apply(o.min);
    for (const Eigen::Vector2d& c :
         {Eigen::Vector2d{o.min.x(), o.max.y()}, Eigen::Vector2d{o.max.x(), o.min.y()}, o.max}) {
      const Eigen::Vector2d m = other_in_ego.apply(c);
      t.min = t.min.cwiseMin(m);
      t.max = t.max.cwiseMax(m);
    }
    t.sources = source_bit;
    out.push_back(t);
  }
  return out;
}

std::vector<MovingObject> fuse_moving_objects(const std::vector<MovingObject>& ego,
                                              const std::vector<MovingObject>& other,
                                              double margin_m) {
  std::vector<MovingObject> fused = ego;
  for (const auto& o : other) {
    bool merged = false;
    for (auto& f : fused) {
      if (overlaps(f, o, margin_m)) {
        absorb(f, o);
        merged = true;
        break;
      }
    }
    if (!merged) fused.push_back(o);
  }
  return fused;
}

}  // namespace vergence::grid
