#include "vergence/grid/world2d.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

namespace vergence::grid {

std::vector<Segment> box_segments(const Eigen::Vector2d& centre, const Eigen::Vector2d& half,
                                  double yaw_rad) {
  const Pose2 t{centre.x(), centre.y(), yaw_rad};
  const Eigen::Vector2d c[4] = {t.apply({-half.x(), -half.y()}), t.apply({half.x(), -half.y()}),
                                t.apply({half.x(), half.y()}), t.apply({-half.x(), half.y()})};
  return {{c[0], c[1]}, {c[1], c[2]}, {c[2], c[3]}, {c[3], c[0]}};
}

void World2D::add_box(const Eigen::Vector2d& centre, const Eigen::Vector2d& half_size,
                      double yaw_rad) {
  for (const auto& s : box_segments(centre, half_size, yaw_rad))
    segments_.push_back(s);
}

namespace {

// Ray/segment intersection: the ray parameter t (distance along unit_dir) or +inf.
double intersect(const Eigen::Vector2d& o, const Eigen::Vector2d& d, const Segment& s) {
  const Eigen::Vector2d e = s.b - s.a;
  const double den = d.x() * e.y() - d.y() * e.x();
  if (std::abs(den) < 1e-12) return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d w = s.a - o;
  const double t = (w.x() * e.y() - w.y() * e.x()) / den;
  const double u = (w.x() * d.y() - w.y() * d.x()) / den;
  if (t < 0.0 || u < 0.0 || u > 1.0) return std::numeric_limits<double>::infinity();
  return t;
}

}  // namespace

double World2D::cast(const Eigen::Vector2d& from, const Eigen::Vector2d& dir, double max_range_m,
                     const std::vector<Segment>& extra) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s : segments_)
    best = std::min(best, intersect(from, dir, s));
  for (const auto& s : extra)
    best = std::min(best, intersect(from, dir, s));
  return best <= max_range_m ? best : std::numeric_limits<double>::infinity();
}

LaserScan World2D::scan(const Pose2& sensor_pose, const LaserSpec& spec, std::mt19937_64* noise,
                        const std::vector<Segment>& extra) const {
  LaserScan s;
  s.angle_min_rad = spec.angle_min_rad;
  s.angle_increment_rad = (spec.angle_max_rad - spec.angle_min_rad) / std::max(1, spec.beams - 1);
  s.range_min_m = spec.range_min_m;
  s.range_max_m = spec.range_max_m;
  s.ranges_m.resize(static_cast<std::size_t>(spec.beams));
  std::normal_distribution<double> n(0.0, spec.range_sigma_m);
  for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
    const double a = sensor_pose.theta + s.beam_angle_rad(i);
    double r = cast(sensor_pose.translation(), {std::cos(a), std::sin(a)}, spec.range_max_m, extra);
    if (std::isfinite(r) && noise != nullptr && spec.range_sigma_m > 0.0) r += n(*noise);
    s.ranges_m[i] = static_cast<float>(r);
  }
  return s;
}

World2D make_block_world(std::uint64_t seed, double size_m, int buildings) {
  World2D w;
  const double h = 0.5 * size_m;
  w.add_box({0.0, 0.0}, {h, h});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-h + 4.0, h - 4.0);
  std::uniform_real_distribution<double> side(1.0, 5.0);
  std::uniform_real_distribution<double> yaw(-0.8, 0.8);
  int placed = 0;
  for (int attempt = 0; placed < buildings && attempt < 50 * buildings; ++attempt) {
    const Eigen::Vector2d c{pos(rng), pos(rng)};
    const Eigen::Vector2d half{side(rng), side(rng)};
    const double r = half.norm();
    // Keep the roads (|x| < 5, |y| < 5 bands) clear.
    if (std::abs(c.x()) < 5.0 + r || std::abs(c.y()) < 5.0 + r) continue;
    w.add_box(c, half, yaw(rng));
    ++placed;
  }
  return w;
}

OccupancyGrid render_map(const World2D& world, const std::vector<Pose2>& poses,
                         const LaserSpec& spec, int width, int height, double resolution_m,
                         const Pose2& map_origin, std::uint64_t seed,
                         const std::vector<std::vector<Segment>>& movers_per_pose,
                         double pose_sigma_m, double pose_sigma_rad) {
  OccupancyGrid g(width, height, resolution_m, map_origin);
  std::mt19937_64 rng(seed);
  // The pose errors' own generator: the scans' noise stays what it was without them.
  std::mt19937_64 pose_rng(seed * 6364136223846793005ULL + 1442695040888963407ULL);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const std::vector<Segment> none;
    const auto& movers = k < movers_per_pose.size() ? movers_per_pose[k] : none;
    Pose2 at = poses[k];
    if (pose_sigma_m > 0.0 || pose_sigma_rad > 0.0) {
      at.x += pose_sigma_m * n01(pose_rng);
      at.y += pose_sigma_m * n01(pose_rng);
      at.theta = wrap_angle(at.theta + pose_sigma_rad * n01(pose_rng));
    }
    g.insert_scan(world.scan(poses[k], spec, &rng, movers), at);
  }
  return g;
}

}  // namespace vergence::grid

namespace vergence::grid {
namespace {

// Poses along the cross of roads between x (or y) = lo and hi, in the world frame.
std::vector<Pose2> road_poses(double lo, double hi, double step, bool vertical_too) {
  std::vector<Pose2> poses;
  for (double x = lo; x <= hi; x += step)
    poses.push_back({x, 0.0, 0.0});
  if (vertical_too) {
    for (double y = -40.0; y <= 40.0; y += step)
      poses.push_back({0.0, y, 1.5707963});
  }
  return poses;
}

std::vector<Pose2> to_frame(const Pose2& frame, const std::vector<Pose2>& world_poses) {
  std::vector<Pose2> out;
  const Pose2 inv = frame.inverse();
  for (const auto& p : world_poses)
    out.push_back(inv.compose(p));
  return out;
}

// The arc length of p's projection on s, and its distance to s.
std::pair<double, double> project_on(const Segment& s, const Eigen::Vector2d& p) {
  const Eigen::Vector2d e = s.b - s.a;
  const double len2 = e.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - s.a).dot(e) / len2, 0.0, 1.0) : 0.0;
  return {u * std::sqrt(len2), (s.a + u * e - p).norm()};
}

// Makes `fraction` of the wall cells (p > 0.6) of `g` unknown, in contiguous runs along the
// walls: the cells are ordered by their nearest segment of `walls` (map frame) and the arc length
// on it, and runs of 6-24 cells (1.5-6 m at 0.25 m) of that order are dropped, with the cells
// around them that are not kept walls. Returns {dropped, wall cells before}.
std::pair<int, int> drop_wall_runs(OccupancyGrid& g, const std::vector<Segment>& walls,
                                   double fraction, std::mt19937_64& rng) {
  struct WallCell {
    std::size_t segment;
    double arc_m;
    int ix;
    int iy;
  };
  std::vector<WallCell> cells;
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      if (g.probability(ix, iy) <= 0.6) continue;
      const Eigen::Vector2d p = g.cell_center(ix, iy);
      WallCell best{0, 0.0, ix, iy};
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < walls.size(); ++k) {
        const auto [arc, d] = project_on(walls[k], p);
        if (d < best_d) {
          best_d = d;
          best = {k, arc, ix, iy};
        }
      }
      cells.push_back(best);
    }
  }
  std::sort(cells.begin(), cells.end(), [](const WallCell& a, const WallCell& b) {
    return a.segment != b.segment ? a.segment < b.segment : a.arc_m < b.arc_m;
  });
  const int n = static_cast<int>(cells.size());
  const int target = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * n));
  std::vector<char> drop(cells.size(), 0);
  int dropped = 0;
  if (n > 0) {
    std::uniform_int_distribution<int> start(0, n - 1);
    std::uniform_int_distribution<int> run(6, 24);
    for (int attempt = 0; dropped < target && attempt < 100000; ++attempt) {
      const int s = start(rng);
      const int len = run(rng);
      for (int i = s; i < std::min(n, s + len) && dropped < target; ++i) {
        if (drop[static_cast<std::size_t>(i)] != 0) continue;
        // A run stays on one wall.
        if (cells[static_cast<std::size_t>(i)].segment !=
            cells[static_cast<std::size_t>(s)].segment)
          break;
        drop[static_cast<std::size_t>(i)] = 1;
        ++dropped;
      }
    }
  }
  std::vector<char> kept_wall(g.log_odds_data().size(), 0);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (drop[i] == 0) kept_wall[g.index(cells[i].ix, cells[i].iy)] = 1;
  }
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (drop[i] == 0) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cells[i].ix + dx;
        const int y = cells[i].iy + dy;
        if (g.in_bounds(x, y) && kept_wall[g.index(x, y)] == 0) g.set_log_odds(x, y, 0.0F);
      }
    }
  }
  return {dropped, n};
}

// `count` boxes of 0.5-2 m sides beside the path of `poses` (world frame), 1.2-4.8 m to its
// side (in the road), clear of every pose, where `a` (drawn in the frame a_start) is known free
// at their centre and corners.
std::vector<Segment> place_blobs(int count, const std::vector<Pose2>& poses, const OccupancyGrid& a,
                                 const Pose2& a_start, std::mt19937_64& rng) {
  std::vector<Segment> segs;
  std::vector<Eigen::Vector2d> centres;
  if (count <= 0 || poses.empty()) return segs;
  std::uniform_int_distribution<std::size_t> pick(0, poses.size() - 1);
  std::uniform_real_distribution<double> half(0.25, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_real_distribution<double> yaw(-0.3, 0.3);
  const Pose2 a_inv = a_start.inverse();
  int placed = 0;
  for (int attempt = 0; placed < count && attempt < 500 * count; ++attempt) {
    const Pose2& at = poses[pick(rng)];
    const double h_along = half(rng);
    const double h_across = half(rng);
    const double side = 1.2 + h_across + u01(rng) * (3.6 - 2.0 * h_across);
    const double sign = u01(rng) < 0.5 ? -1.0 : 1.0;
    const Pose2 box = at.compose({(u01(rng) - 0.5) * 2.0, sign * side, yaw(rng)});
    const double r = std::hypot(h_along, h_across);
    bool ok = true;
    for (const auto& p : poses)
      ok = ok && (p.translation() - box.translation()).norm() > r + 0.6;
    for (const auto& c : centres)
      ok = ok && (c - box.translation()).norm() > r + 2.5;
    const Eigen::Vector2d probes[5] = {{0.0, 0.0},
                                       {h_along, h_across},
                                       {-h_along, h_across},
                                       {h_along, -h_across},
                                       {-h_along, -h_across}};
    for (const auto& q : probes) {
      const auto cell = a.cell_of(a_inv.apply(box.apply(q)));
      ok = ok && cell && a.is_known(cell->x(), cell->y()) &&
           a.probability(cell->x(), cell->y()) < 0.4;
    }
    if (!ok) continue;
    for (const auto& s : box_segments(box.translation(), {h_along, h_across}, box.theta))
      segs.push_back(s);
    centres.push_back(box.translation());
    ++placed;
  }
  return segs;
}

// The local SLAM's maps of levels 1-3 (world2d.hpp).
constexpr double kLevelRangeSigmaM = 0.05;
constexpr double kLevelPoseSigmaM = 0.1;
constexpr double kLevelPoseSigmaRad = 0.75 * 3.14159265358979 / 180.0;

}  // namespace

MergeCaseOptions inconsistency_level(int level) {
  MergeCaseOptions o;
  const int l = std::clamp(level, 0, kInconsistencyLevels - 1);
  if (l > 0) {
    o.partial_overlap = true;
    o.laser.range_sigma_m = kLevelRangeSigmaM;
    o.pose_sigma_m = kLevelPoseSigmaM;
    o.pose_sigma_rad = kLevelPoseSigmaRad;
  }
  switch (l) {
    case 1:
      o.missing_wall_fraction = 0.10;
      o.blobs = 4;
      break;
    case 2:
      o.missing_wall_fraction = 0.20;
      o.blobs = 8;
      break;
    case 3:
      o.missing_wall_fraction = 1.0 / 3.0;
      o.blobs = 12;
      break;
    default:
      break;
  }
  return o;
}

MergeCase make_merge_case(std::uint64_t seed, const MergeCaseOptions& o) {
  MergeCase c;
  c.world = make_block_world(seed);
  std::mt19937_64 rng(seed * 7919 + 13);
  std::uniform_real_distribution<double> yaw(-3.14159, 3.14159);
  std::uniform_real_distribution<double> jitter(-3.0, 3.0);
  const auto a_world = o.partial_overlap ? road_poses(-40.0, 10.0, o.pose_step_m, false)
                                         : road_poses(-40.0, 40.0, o.pose_step_m, true);
  const auto b_world = o.partial_overlap ? road_poses(-10.0, 40.0, o.pose_step_m, true)
                                         : road_poses(-40.0, 40.0, o.pose_step_m, true);
  // The map frames: the first pose of each vehicle, with a random heading for B's frame (its
  // odometry started elsewhere) — the maps are then drawn in those frames.
  c.a_start = {a_world.front().x + jitter(rng), jitter(rng), yaw(rng)};
  c.b_start = {b_world.front().x + jitter(rng), jitter(rng), yaw(rng)};
  c.truth_b_in_a = c.a_start.inverse().compose(c.b_start);
  const double half_w = 0.5 * o.width_cells * o.resolution_m;
  const double half_h = 0.5 * o.height_cells * o.resolution_m;
  // Each grid is centred on the world's centre expressed in its own frame, axis-aligned with it.
  auto origin_for = [&](const Pose2& start) {
    const Eigen::Vector2d centre = start.inverse().apply({0.0, 0.0});
    return Pose2{centre.x() - half_w, centre.y() - half_h, 0.0};
  };
  // Movers: small boxes on the roads, a different place at each of B's poses.
  std::vector<std::vector<Segment>> movers_b;
  if (o.movers > 0) {
    std::uniform_real_distribution<double> along(-40.0, 40.0);
    std::uniform_real_distribution<double> across(-3.0, 3.0);
    std::vector<Eigen::Vector2d> at(static_cast<std::size_t>(o.movers));
    for (auto& p : at)
      p = {along(rng), across(rng)};
    for (std::size_t k = 0; k < b_world.size(); ++k) {
      std::vector<Segment> segs;
      for (std::size_t m = 0; m < at.size(); ++m) {
        Eigen::Vector2d p = at[m] + Eigen::Vector2d{0.7 * static_cast<double>(k), 0.0};
        p.x() = std::fmod(p.x() + 40.0, 80.0) - 40.0;
        if (m % 2 == 1) p = {p.y(), p.x()};  // every other one walks the vertical road
        for (const auto& s : box_segments(p, {0.3, 0.3}))
          segs.push_back(s);
      }
      movers_b.push_back(std::move(segs));
    }
  }
  // Render in each vehicle's frame: the world's segments are moved into it.
  auto world_in = [&](const Pose2& frame) {
    World2D w;
    const Pose2 inv = frame.inverse();
    for (const auto& s : c.world.segments())
      w.add_segment({inv.apply(s.a), inv.apply(s.b)});
    return w;
  };
  const World2D wa = world_in(c.a_start);
  const World2D wb = world_in(c.b_start);
  const Pose2 b_inv = c.b_start.inverse();
  for (auto& segs : movers_b) {
    for (auto& s : segs)
      s = {b_inv.apply(s.a), b_inv.apply(s.b)};
  }
  c.a = render_map(wa, to_frame(c.a_start, a_world), o.laser, o.width_cells, o.height_cells,
                   o.resolution_m, origin_for(c.a_start), seed + 1, {}, o.pose_sigma_m,
                   o.pose_sigma_rad);
  // Inconsistency: its own generator, so that the clean maps of a seed stay what they were.
  std::mt19937_64 inconsistency(seed * 104729 + 71);
  if (o.missing_wall_fraction > 0.0 && !o.missing_walls_in_b) {
    std::tie(c.walls_dropped_cells, c.walls_cells_before) =
        drop_wall_runs(c.a, wa.segments(), o.missing_wall_fraction, inconsistency);
  }
  c.blobs_world = place_blobs(o.blobs, b_world, c.a, c.a_start, inconsistency);
  if (!c.blobs_world.empty()) {
    std::vector<Segment> blobs_b;
    for (const auto& s : c.blobs_world)
      blobs_b.push_back({b_inv.apply(s.a), b_inv.apply(s.b)});
    movers_b.resize(b_world.size());
    for (auto& segs : movers_b)
      segs.insert(segs.end(), blobs_b.begin(), blobs_b.end());
  }
  c.b = render_map(wb, to_frame(c.b_start, b_world), o.laser, o.width_cells, o.height_cells,
                   o.resolution_m, origin_for(c.b_start), seed + 2, movers_b, o.pose_sigma_m,
                   o.pose_sigma_rad);
  if (o.missing_wall_fraction > 0.0 && o.missing_walls_in_b) {
    std::tie(c.walls_dropped_cells, c.walls_cells_before) =
        drop_wall_runs(c.b, wb.segments(), o.missing_wall_fraction, inconsistency);
  }
  return c;
}

}  // namespace vergence::grid
