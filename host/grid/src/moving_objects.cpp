#include "vergence/grid/moving_objects.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>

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

// The map has seen cell c free.
bool is_free(const OccupancyGrid& map, const Eigen::Vector2i& c, const MovingObjectOptions& o) {
  return map.is_known(c.x(), c.y()) && map.probability(c.x(), c.y()) < o.free_threshold;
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

// Segments at range jumps; a segment with more than half moving points is a moving object.
void segment_objects(MovingObjectDetection& d, const MovingObjectOptions& options) {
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
}

}  // namespace

MovingObjectDetection detect_moving_objects(const LaserScan& scan, const Pose2& sensor_pose,
                                            const OccupancyGrid& map,
                                            const MovingObjectOptions& options) {
  MovingObjectDetection d;
  for (const Eigen::Vector2d& q : scan.points()) {
    const Eigen::Vector2d p = sensor_pose.apply(q);
    d.points.push_back(p);
    const auto c = map.cell_of(p);
    d.moving_point.push_back(c && is_free(map, *c, options) && !near_obstacle(map, *c, options));
  }
  segment_objects(d, options);
  return d;
}

MovingObjectDetector::MovingObjectDetector(const OccupancyGrid& geometry,
                                           const MovingObjectOptions& options)
    : geometry_(geometry.width(), geometry.height(), geometry.resolution_m(), geometry.origin()),
      options_(options),
      cells_(static_cast<std::size_t>(geometry.width()) *
             static_cast<std::size_t>(geometry.height())) {
  if (!(options.static_after_s > 0.0)) {
    throw std::invalid_argument("MovingObjectDetector: static_after_s must be positive");
  }
}

bool MovingObjectDetector::is_static(int ix, int iy, const OccupancyGrid& map) const {
  const Cell& h = cells_[geometry_.index(ix, iy)];
  return h.hits >= options_.static_min_hits &&
         static_cast<double>(h.last_s - h.first_s) >= options_.static_after_s &&
         !is_free(map, {ix, iy}, options_);
}

bool MovingObjectDetector::static_near(const Eigen::Vector2i& c, const OccupancyGrid& map) const {
  const int m = options_.static_margin_cells;
  for (int dy = -m; dy <= m; ++dy) {
    for (int dx = -m; dx <= m; ++dx) {
      if (geometry_.in_bounds(c.x() + dx, c.y() + dy) && is_static(c.x() + dx, c.y() + dy, map)) {
        return true;
      }
    }
  }
  return false;
}

MovingObjectDetection MovingObjectDetector::detect(const LaserScan& scan, const Pose2& sensor_pose,
                                                   const OccupancyGrid& map, double t_s) {
  if (map.width() != geometry_.width() || map.height() != geometry_.height() ||
      map.resolution_m() != geometry_.resolution_m()) {
    throw std::invalid_argument(
        "MovingObjectDetector::detect: the map is not of the detector's "
        "geometry");
  }
  if (!t0_) t0_ = t_s;
  const auto t = static_cast<float>(t_s - *t0_);
  const auto after = static_cast<float>(options_.static_after_s);
  MovingObjectDetection d;
  std::vector<std::ptrdiff_t> cell_of_point;  // -1: outside the map
  std::vector<bool> free_now_of_point;
  for (const Eigen::Vector2d& q : scan.points()) {
    const Eigen::Vector2d p = sensor_pose.apply(q);
    d.points.push_back(p);
    const auto c = geometry_.cell_of(p);
    bool moving = false;
    bool free_now = false;
    std::ptrdiff_t index = -1;
    if (c) {
      index = static_cast<std::ptrdiff_t>(geometry_.index(c->x(), c->y()));
      const Cell& h = cells_[static_cast<std::size_t>(index)];
      free_now = is_free(map, *c, options_);
      // A new run of returns: the first, or the first since the cell was vacated and seen free.
      const bool fresh = h.hits == 0 || (free_now && t - h.last_s > after);
      const bool free_before = fresh ? free_now : h.free_before;
      const float first = fresh ? t : h.first_s;
      moving = free_before && t - first < after && !static_near(*c, map);
    }
    d.moving_point.push_back(moving);
    cell_of_point.push_back(index);
    free_now_of_point.push_back(free_now);
  }
  // The history takes this scan's returns only now: a return does not vouch for its neighbours
  // in its own scan.
  for (std::size_t k = 0; k < cell_of_point.size(); ++k) {
    if (cell_of_point[k] < 0) continue;
    Cell& h = cells_[static_cast<std::size_t>(cell_of_point[k])];
    if (h.hits == 0 || (free_now_of_point[k] && t - h.last_s > after)) {
      h.first_s = t;
      h.free_before = free_now_of_point[k];
      h.hits = 0;
    }
    if (h.hits < std::numeric_limits<std::uint16_t>::max()) ++h.hits;
    h.last_s = t;
  }
  segment_objects(d, options_);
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

namespace {
constexpr float kDroppedBeam = -1.0F;
}  // namespace

LaserScan without_moving_points(const LaserScan& scan, const MovingObjectDetection& detection) {
  LaserScan out = scan;
  std::size_t k = 0;
  for (std::size_t i = 0; i < out.ranges_m.size(); ++i) {
    if (!scan.is_return(i)) continue;
    // Below range_min: no return, and (unlike a beam without a return) nothing cleared. A moving
    // point on a wall taken for a non-return would clear the space behind the wall.
    if (detection.moving_point[k++]) out.ranges_m[i] = kDroppedBeam;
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

std::vector<MovingObject> objects_off(std::vector<MovingObject> objects, const Pose2& body,
                                      const Eigen::Vector2d& size_m, double margin_m) {
  if (size_m.x() <= 0.0 || size_m.y() <= 0.0) return objects;
  const Pose2 to_body = body.inverse();
  const Eigen::Vector2d half = 0.5 * size_m + Eigen::Vector2d::Constant(margin_m);
  std::erase_if(objects, [&](const MovingObject& o) {
    const Eigen::Vector2d p = to_body.apply(o.centroid);
    return std::abs(p.x()) <= half.x() && std::abs(p.y()) <= half.y();
  });
  return objects;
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
