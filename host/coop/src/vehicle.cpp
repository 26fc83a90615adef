// One vehicle of the cooperative grid mapping (vehicle.hpp): local SLAM, the GPS EKF, the DDS
// exchange, the dynamic GA merge and the fusion of moving objects.
#include "vergence/coop/vehicle.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "vergence/coop/coop_node.hpp"
#include "vergence/coop/vehicle_topics.hpp"
#include "vergence/grid/genetic_merger.hpp"
#include "vergence/grid/gps_ekf.hpp"
#include "vergence/grid/map_merge.hpp"
#include "vergence/topics/names.hpp"

namespace vergence::coop {
namespace {

// The local map frame's pose in the global frame, T = G ∘ L⁻¹, and its covariance to first
// order in G (the local pose is taken as exact: the map frame is what the other vehicle needs).
grid::Pose2 map_frame_in_global(const grid::Pose2& global, const grid::Pose2& local,
                                const Eigen::Matrix3d& cov_global, Eigen::Matrix3d& cov_out) {
  const grid::Pose2 c = local.inverse();
  const double s = std::sin(global.theta);
  const double k = std::cos(global.theta);
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  J(0, 2) = -s * c.x - k * c.y;
  J(1, 2) = k * c.x - s * c.y;
  cov_out = J * cov_global * J.transpose();
  return global.compose(c);
}

long known_cells(const grid::OccupancyGrid& g) {
  long n = 0;
  for (const float l : g.log_odds_data())
    n += l != 0.0F ? 1 : 0;
  return n;
}

// What this vehicle knows of the other, from DDS.
struct PeerState {
  std::optional<grid::OccupancyGrid> map;
  std::optional<grid::Pose2> map_in_global;  // its local map frame in the global frame
  std::optional<grid::Pose2> global;         // the vehicle itself
};

// Waits for the other vehicle's messages of time t: its map-frame pose (reliable) and, in a map
// period, its map (reliable); its objects are best effort, so they get a short grace once the
// rest is there. Returns its objects of time t (empty if they were lost). std::nullopt: `stop`
// asked the run to end while it waited.
std::optional<std::vector<grid::MovingObject>> receive_from_peer(
    CoopNode& node, const std::string& other_robot, double t, bool map_expected, double timeout_s,
    PeerState& peer, const std::function<bool()>& stop) {
  std::vector<grid::MovingObject> objects;
  bool got_pose = false;
  bool got_map = !map_expected;
  bool got_objects = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::optional<std::chrono::steady_clock::time_point> grace;
  while (!(got_pose && got_map && got_objects)) {
    for (auto& m : node.take_maps()) {
      if (std::abs(m.stamp_s - t) < 1e-6) got_map = true;
      peer.map = std::move(m.map);
    }
    for (const auto& p : node.take_poses()) {
      if (p.child_frame_id == other_robot + "/map") {
        peer.map_in_global = p.pose;
        if (std::abs(p.stamp_s - t) < 1e-6) got_pose = true;
      } else {
        peer.global = p.pose;
      }
    }
    for (auto& o : node.take_objects()) {
      if (std::abs(o.stamp_s - t) < 1e-6) {
        objects = std::move(o.objects);
        got_objects = true;
      }
    }
    if (got_pose && got_map && !got_objects) {
      if (!grace) grace = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
      if (std::chrono::steady_clock::now() > *grace) break;
    }
    if (stop && stop()) return std::nullopt;
    if (std::chrono::steady_clock::now() > deadline)
      throw std::runtime_error("no data from the other vehicle (" + other_robot +
                               ") for t = " + std::to_string(t) + " s within " +
                               std::to_string(static_cast<int>(timeout_s)) + " s");
    if (!(got_pose && got_map && got_objects)) node.wait_for_data(0.05);
  }
  return objects;
}

}  // namespace

grid::LaserScan to_grid_scan(const vision::LaserScan& scan) {
  grid::LaserScan g;
  g.angle_min_rad = scan.angle_min_rad;
  g.angle_increment_rad = scan.angle_increment_rad;
  g.range_min_m = 0.05;
  g.range_max_m = scan.max_range_m;
  g.ranges_m = scan.ranges_m;
  return g;
}

Eigen::Vector2d to_grid_xy(const vision::GpsFix& fix) {
  return {fix.z_m, fix.x_m};
}

bool run_vehicle(const VehicleOptions& opt, vision::ScanSource& scans, vision::GpsSource& gps,
                 OdometrySource& odometry, VehicleTruth& truth) {
  const auto stop_requested = [&opt] { return opt.stop_requested && opt.stop_requested(); };
  const std::string& name = opt.name;
  const auto wall_start = std::chrono::steady_clock::now();

  const grid::LocalMapperOptions& mo = opt.mapper;
  grid::LocalMapper mapper{mo};

  // The EKF starts at the first GPS fix with the heading sensor's reading.
  const grid::Pose2 start_truth = truth.pose_at(0.0);
  const grid::Pose2 other_start_truth = truth.other_start();
  const grid::Pose2 truth_other_in_self = start_truth.between(other_start_truth);
  const std::optional<vision::GpsFix> first_fix = gps.next();
  if (!first_fix) throw std::runtime_error("vehicle " + name + ": no GPS fix to start from");
  const Eigen::Vector2d first_xy = to_grid_xy(*first_fix);
  grid::GpsEkfOptions eo;
  eo.gps_sigma_m = opt.gps_sigma_m;
  eo.speed_sigma_mps = 0.05;
  const Eigen::Vector3d x0{first_xy.x(), first_xy.y(), odometry.initial_heading_rad()};
  const Eigen::Vector3d sd0{opt.gps_sigma_m, opt.gps_sigma_m, 0.2};
  grid::GpsEkf ekf{x0, sd0.cwiseAbs2().asDiagonal(), eo};
  std::optional<vision::GpsFix> next_fix = gps.next();

  CoopNodeOptions co;
  co.robot = opt.topic_prefix + name;
  co.domain_id = opt.dds_domain;
  CoopNode node{co};
  const std::string other_robot = opt.topic_prefix + opt.other_name;
  node.subscribe(other_robot);
  {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(opt.peer_timeout_s);
    while (!node.peers_matched()) {
      if (stop_requested()) break;  // the outputs below say that nothing was simulated
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("vehicle " + name + ": the other vehicle (" + opt.other_name +
                                 ") did not appear on DDS within " +
                                 std::to_string(static_cast<int>(opt.peer_timeout_s)) + " s");
      node.wait_for_data(0.02);
    }
  }

  grid::GeneticMerger ga{grid::GeneticMergerOptions{}};
  // A's unknown space scores below a typical match: outdoors most of B's map lies beyond what A
  // has seen, and at the default (0.5, the paper's "unknown") pushing B off A altogether would
  // out-score the true overlap.
  grid::MergeObjectiveOptions merge_options;
  merge_options.unknown_value = opt.merge_unknown_value;
  PeerState peer;
  std::optional<grid::Pose2> estimate;
  double first_merge_s = -1.0;
  double last_merge_error_m = 0.0, last_merge_error_rad = 0.0;  // for the progress line
  bool reference_is_other = false;

  topics::Bus* const bus = opt.bus;
  const VehicleNames names{name};
  grid::Pose2 pose{};  // corrected odometry: the vehicle in its local map frame
  std::vector<grid::MovingObject> ego_objects;
  const long steps_per_exchange =
      std::max(1L, std::lround(opt.exchange_period_s / opt.scan_period_s));
  long k = 0;
  int period = 0;
  double next_progress = 0.0;
  bool stopped = false;
  double last_t = 0.0;
  for (;;) {
    if (stop_requested()) {
      stopped = true;
      break;
    }
    const std::optional<vision::LaserScan> scan = scans.next();
    if (!scan) break;
    const double t = scan->time_s;
    const grid::Pose2 now_truth = truth.pose_at(t);
    const grid::Pose2 inc = odometry.increment_to(t);

    const grid::LaserScan g = to_grid_scan(*scan);
    const grid::Pose2 predicted = pose.compose(inc);
    const grid::Pose2 matched = mapper.match(g, predicted).pose;
    const grid::Pose2 corrected = pose.between(matched);
    pose = matched;
    grid::MovingObjectDetection det;
    if (k > 0) {
      det = grid::detect_moving_objects(g, pose.compose(mo.sensor_in_vehicle), mapper.map(),
                                        opt.detection);
      mapper.insert(grid::without_moving_points(g, det), pose);
    } else {
      mapper.insert(g, pose);
    }
    ego_objects = det.objects;
    if (k > 0) ekf.predict_increment(corrected, opt.scan_period_s);
    while (next_fix && next_fix->time_s <= t + 1e-9) {
      ekf.update_gps(to_grid_xy(*next_fix));
      next_fix = gps.next();
    }
    const grid::Pose2 global = ekf.pose();
    const grid::Pose2 truth_local = start_truth.between(now_truth);
    const topics::Time stamp = topics::Time::from_seconds(t);
    if (bus != nullptr) {
      if (bus->wanted(names.step))
        bus->publish(names.step, topics::VehicleStep{{stamp, names.local_map_frame},
                                                     t,
                                                     pose2d(now_truth),
                                                     pose2d(pose),
                                                     pose2d(global)});
      if (bus->wanted(names.scan)) bus->publish(names.scan, scan_message(*scan, names.laser_frame));
      if (bus->wanted(names.local_pose))
        bus->publish(names.local_pose, planar_pose_message(pose, Eigen::Matrix3d::Zero(), stamp,
                                                           names.local_map_frame));
    }

    if (k > 0 && k % steps_per_exchange == 0) {
      ++period;
      // Publish this vehicle's state at t.
      Eigen::Matrix3d cov_map;
      const grid::Pose2 map_in_global =
          map_frame_in_global(global, pose, ekf.covariance(), cov_map);
      const bool map_period = (period - 1) % opt.map_every == 0;
      if (map_period) node.publish_map(mapper.map(), t);
      node.publish_objects(ego_objects, t);
      node.publish_pose(global, ekf.covariance(), t);
      node.publish_pose(map_in_global, cov_map, t, co.robot + "/map");
      if (bus != nullptr) {
        if (map_period && bus->wanted(names.local_map))
          bus->publish(names.local_map,
                       occupancy_message(mapper.map(), stamp, names.local_map_frame));
        if (bus->wanted(names.global_pose))
          bus->publish(names.global_pose, planar_pose_message(global, ekf.covariance(), stamp,
                                                              std::string{topics::frame::kMap}));
        if (bus->wanted(topics::topic::kTf))
          bus->publish(topics::topic::kTf, vehicle_transforms(names, map_in_global, pose, stamp));
      }
      const std::optional<std::vector<grid::MovingObject>> received = receive_from_peer(
          node, other_robot, t, map_period, opt.peer_timeout_s, peer, opt.stop_requested);
      if (!received) {
        stopped = true;
        last_t = t;
        break;
      }
      const std::vector<grid::MovingObject>& other_objects = *received;

      // Merge when the other is in range (by the GPS estimates) and its map is there.
      std::vector<grid::MovingObject> fused = ego_objects;
      const bool in_range =
          peer.global &&
          (global.translation() - peer.global->translation()).norm() < opt.comm_range_m;
      if (in_range && peer.map && peer.map_in_global) {
        const grid::Pose2 prior = map_in_global.between(*peer.map_in_global);
        // The objective is asymmetric: it scores the points of one map on the other, and
        // points that fall beyond the reference map's known space score low. The reference is
        // the map that knows more (chosen at the first merge and kept, so that the population
        // stays in one parametrisation); the GA then searches the smaller map's frame in it.
        if (!ga.initialised())
          reference_is_other = known_cells(*peer.map) > known_cells(mapper.map());
        const grid::OccupancyGrid& reference = reference_is_other ? *peer.map : mapper.map();
        const grid::OccupancyGrid& aligned = reference_is_other ? mapper.map() : *peer.map;
        const grid::MergeObjective objective{reference, aligned, merge_options};
        const grid::Pose2 searched_prior = reference_is_other ? prior.inverse() : prior;
        if (!ga.initialised()) {
          ga.initialise(searched_prior);
          first_merge_s = t;
        } else {
          // Dynamic scheme: the population carries over; the local map frames are the start
          // poses and do not move, so the change of frames is the identity.
          ga.move_population({}, {});
        }
        // The first period runs the GA to convergence (with its restarts), as an offline merge
        // would; later ones a few generations each, from the population carried over.
        const grid::GeneticResult r =
            ga.run(objective, first_merge_s == t ? 0 : opt.generations_per_period);
        estimate = reference_is_other ? r.b_in_a.inverse() : r.b_in_a;
        last_merge_error_m =
            std::hypot(estimate->x - truth_other_in_self.x, estimate->y - truth_other_in_self.y);
        last_merge_error_rad =
            std::abs(grid::wrap_angle(estimate->theta - truth_other_in_self.theta));
        if (bus != nullptr && bus->wanted(names.merge)) {
          topics::MergeStep m;
          m.header = {stamp, names.local_map_frame};
          m.t_s = t;
          m.prior = pose2d(prior);
          m.estimate = pose2d(*estimate);
          m.truth = pose2d(truth_other_in_self);
          m.score = r.score;
          m.score_at_truth = objective.evaluate(reference_is_other ? truth_other_in_self.inverse()
                                                                   : truth_other_in_self);
          m.reference_is_other = reference_is_other;
          m.points = static_cast<std::uint64_t>(objective.point_count());
          m.evaluations = static_cast<std::uint64_t>(r.evaluations);
          bus->publish(names.merge, std::move(m));
        }
        const auto moved = grid::transform_objects(other_objects, *estimate, 2U);
        fused = grid::fuse_moving_objects(ego_objects, moved);
      }

      truth.score_objects(t, ego_objects, fused, truth_local);
      if (bus != nullptr && bus->wanted(names.moving_objects))
        bus->publish(names.moving_objects,
                     object_markers(ego_objects, fused, stamp, names.local_map_frame));
      if (opt.progress && t + 1e-9 >= next_progress) {
        next_progress = t + 2.0;
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
        if (estimate) {
          std::fprintf(stderr,
                       "run[%s]: t = %5.1f s sim  %5.1f s wall  merge error %6.2f m %5.2f deg  "
                       "%zu objects (%zu fused)\n",
                       name.c_str(), t, wall, last_merge_error_m,
                       last_merge_error_rad * 180.0 / std::numbers::pi, ego_objects.size(),
                       fused.size());
        } else {
          std::fprintf(stderr, "run[%s]: t = %5.1f s sim  %5.1f s wall  not merging yet\n",
                       name.c_str(), t, wall);
        }
      }
    }
    last_t = t;
    ++k;
  }

  // The end (also of a run stopped early: what was known until then), published for the sinks
  // (vehicle_outputs.hpp writes the files from it): the local map as it is now, after a merge the
  // map received and the merged one, then the summary.
  if (bus != nullptr) {
    const topics::Time stamp = topics::Time::from_seconds(stopped ? last_t : opt.duration_s);
    if (bus->wanted(names.local_map))
      bus->publish(names.local_map, occupancy_message(mapper.map(), stamp, names.local_map_frame));
    if (peer.map && estimate) {
      if (bus->wanted(names.received_map))
        bus->publish(names.received_map,
                     occupancy_message(*peer.map, stamp, opt.other_name + "/local_map"));
      if (bus->wanted(names.merged_map))
        bus->publish(names.merged_map,
                     occupancy_message(grid::merge_grids(mapper.map(), *peer.map, *estimate), stamp,
                                       names.local_map_frame));
    }
    topics::VehicleSummary sum;
    sum.header = {stamp, names.local_map_frame};
    sum.name = name;
    sum.other = opt.other_name;
    sum.sim_time_s = stopped ? last_t : opt.duration_s;
    sum.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    sum.interrupted = stopped;
    sum.scans = static_cast<std::uint64_t>(k);
    sum.resolution_m = mo.resolution_m;
    sum.truth_other_in_self = pose2d(truth_other_in_self);
    sum.start_truth = pose2d(start_truth);
    sum.other_start_truth = pose2d(other_start_truth);
    sum.first_merge_s = first_merge_s;
    sum.dds_dropped_maps = node.drops().maps;
    sum.dds_dropped_poses = node.drops().poses;
    sum.dds_dropped_objects = node.drops().objects;
    bus->publish(names.summary, std::move(sum));
  }
  return !stopped;
}

}  // namespace vergence::coop
