// One vehicle of the cooperative grid mapping (vehicle.hpp): local SLAM, the GPS EKF, the DDS
// exchange, the dynamic GA merge and the fusion of moving objects.
#include "vergence/coop/vehicle.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "vergence/coop/coop_node.hpp"
#include "vergence/coop/peer_link.hpp"
#include "vergence/coop/vehicle_log.hpp"
#include "vergence/coop/vehicle_topics.hpp"
#include "vergence/grid/genetic_merger.hpp"
#include "vergence/grid/gps_ekf.hpp"
#include "vergence/grid/map_merge.hpp"
#include "vergence/topics/convert.hpp"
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

// The other's messages of one exchange applied as the vehicle keeps them: the last map, the last
// pose of each frame, and the objects of time t (none when they were lost).
std::vector<grid::MovingObject> apply_samples(const PeerSamples& samples, const std::string& other,
                                              double t, PeerState& peer) {
  std::vector<grid::MovingObject> objects;
  for (const auto& m : samples.maps)
    if (auto v = from_message(m); auto* map = std::get_if<StampedMap>(&v))
      peer.map = std::move(map->map);
  for (const auto& m : samples.poses) {
    auto v = from_message(m);
    const auto* p = std::get_if<StampedPose>(&v);
    if (p == nullptr) continue;
    if (p->child_frame_id == other + "/map") {
      peer.map_in_global = p->pose;
    } else {
      peer.global = p->pose;
    }
  }
  for (const auto& m : samples.objects) {
    auto v = from_message(m);
    auto* o = std::get_if<StampedObjects>(&v);
    if (o != nullptr && std::abs(o->stamp_s - t) < 1e-6) objects = std::move(o->objects);
  }
  return objects;
}

// An input of time t read at time `read_s` (the header's stamp: a GPS fix is read ahead, at the
// scan before its time, and the stream's stamps never go back).
topics::VehicleInput input_message(std::uint8_t kind, double t, double read_s,
                                   std::vector<double> values, const std::string& frame) {
  topics::VehicleInput m;
  m.header = {topics::Time::from_seconds(std::max(0.0, read_s)), frame};
  m.kind = kind;
  m.t_s = t;
  m.values = std::move(values);
  return m;
}

// The other's objects within this of the footprint are on this vehicle: the merge's error and
// the points of its outline that the other sees.
constexpr double kFootprintMarginM = 0.5;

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
  DdsPeerLinkOptions lo;
  lo.robot = opt.topic_prefix + opt.name;
  lo.other_robot = opt.topic_prefix + opt.other_name;
  lo.domain_id = opt.dds_domain;
  lo.timeout_s = opt.peer_timeout_s;
  const std::unique_ptr<PeerLink> link = make_dds_peer_link(lo);
  return run_vehicle(opt, scans, gps, odometry, truth, *link);
}

bool run_vehicle(const VehicleOptions& opt, vision::ScanSource& scans, vision::GpsSource& gps,
                 OdometrySource& odometry, VehicleTruth& truth, PeerLink& link) {
  const auto stop_requested = [&opt] { return opt.stop_requested && opt.stop_requested(); };
  const std::string& name = opt.name;
  const auto wall_start = std::chrono::steady_clock::now();
  topics::Bus* const bus = opt.bus;
  const VehicleNames names{name};

  // The laser's mount, once: <name>/base_link → <name>/laser on /tf_static (as a ROS driver
  // would publish it), so that a reader of the recording places the scans on the vehicle.
  if (bus != nullptr && bus->wanted(topics::topic::kTfStatic)) {
    const grid::Pose2& m = opt.mapper.sensor_in_vehicle;
    topics::TransformStamped mount;
    mount.header = {topics::Time::from_seconds(0.0), names.base_frame};
    mount.child_frame_id = names.laser_frame;
    mount.transform.translation = {m.x, m.y, opt.laser_height_m};
    mount.transform.rotation = topics::yaw_quaternion(m.theta);
    bus->publish(topics::topic::kTfStatic, topics::TFMessage{{mount}});
  }

  // Every input as it is read, onto the stream (/<name>/input) for a recording to replay.
  const bool record_inputs = bus != nullptr && bus->wanted(names.input);
  double read_s = 0.0;  // the time of the last scan read
  // The raw sensors as ROS sees them: each fix as NavSatFix on the datum's tangent plane, the
  // odometry as the increments composed (/<name>/odom, and odom → base_link in /tf).
  const grid::LocalTangentPlane plane{opt.datum};
  grid::Pose2 odometry_pose{};
  std::optional<double> odometry_t;  // the time of the last increment
  const auto next_fix = [&]() -> std::optional<vision::GpsFix> {
    std::optional<vision::GpsFix> f = gps.next();
    if (f && record_inputs)
      bus->publish(names.input, input_message(topics::VehicleInput::kGpsFix, f->time_s, read_s,
                                              {f->x_m, f->z_m, f->sigma_m}, names.base_frame));
    return f;
  };
  // A fix goes out when the vehicle uses it, at the scan of time `used_s` (the fix's time or
  // later): stamped with its own time, on the stream (its log time) at `used_s`, so that the
  // stream's times never go back. The one read ahead past the end is never used, nor sent.
  const auto publish_fix = [&](const vision::GpsFix& f, double used_s) {
    if (bus == nullptr || !bus->wanted(names.gps_fix)) return;
    bus->publish_payload(names.gps_fix, topics::Time::from_seconds(used_s),
                         std::make_shared<const topics::Payload>(gps_fix_message(
                             to_grid_xy(f), f.sigma_m, plane, topics::Time::from_seconds(f.time_s),
                             names.base_frame)));
  };
  const auto next_scan = [&]() -> std::optional<vision::LaserScan> {
    std::optional<vision::LaserScan> s = scans.next();
    if (!s) return s;
    read_s = std::max(read_s, s->time_s);
    if (record_inputs) {
      topics::VehicleInput m = input_message(
          topics::VehicleInput::kScan, s->time_s, read_s,
          {s->angle_min_rad, s->angle_increment_rad, s->max_range_m}, names.laser_frame);
      m.ranges = s->ranges_m;
      bus->publish(names.input, std::move(m));
    }
    return s;
  };
  const auto odometry_to = [&](double t) {
    const grid::Pose2 inc = odometry.increment_to(t);
    if (record_inputs)
      bus->publish(names.input, input_message(topics::VehicleInput::kIncrement, t, read_s,
                                              {inc.x, inc.y, inc.theta}, names.base_frame));
    odometry_pose = odometry_pose.compose(inc);
    if (bus != nullptr && bus->wanted(names.odom))
      bus->publish(names.odom, vehicle_odometry_message(names, odometry_pose, inc,
                                                        odometry_t ? t - *odometry_t : 0.0,
                                                        topics::Time::from_seconds(t)));
    odometry_t = t;
    return inc;
  };
  const auto initial_heading = [&]() {
    const double h = odometry.initial_heading_rad();
    if (record_inputs)
      bus->publish(names.input, input_message(topics::VehicleInput::kHeading, 0.0, read_s, {h},
                                              names.base_frame));
    return h;
  };

  const grid::LocalMapperOptions& mo = opt.mapper;
  grid::LocalMapper mapper{mo};
  // With a history (static_after_s) the detector of a street; without, the paper's test alone.
  std::optional<grid::MovingObjectDetector> detector;
  if (opt.detection.static_after_s > 0.0) detector.emplace(mapper.map(), opt.detection);

  // The EKF starts at the first GPS fix with the heading sensor's reading.
  const grid::Pose2 start_truth = truth.pose_at(0.0);
  const grid::Pose2 other_start_truth = truth.other_start();
  const grid::Pose2 truth_other_in_self = start_truth.between(other_start_truth);
  const std::optional<vision::GpsFix> first_fix = next_fix();
  if (!first_fix) throw std::runtime_error("vehicle " + name + ": no GPS fix to start from");
  publish_fix(*first_fix, first_fix->time_s);
  const Eigen::Vector2d first_xy = to_grid_xy(*first_fix);
  grid::GpsEkfOptions eo;
  eo.gps_sigma_m = opt.gps_sigma_m;
  eo.speed_sigma_mps = 0.05;
  const Eigen::Vector3d x0{first_xy.x(), first_xy.y(), initial_heading()};
  const Eigen::Vector3d sd0{opt.gps_sigma_m, opt.gps_sigma_m, 0.2};
  grid::GpsEkf ekf{x0, sd0.cwiseAbs2().asDiagonal(), eo};
  std::optional<vision::GpsFix> pending_fix = next_fix();

  const std::string& other_robot = link.other_robot();
  try {
    link.connect(stop_requested);  // stopped: the outputs below say that nothing was simulated
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("vehicle " + name + ": " + e.what());
  }

  grid::GeneticMerger ga{grid::GeneticMergerOptions{}};
  // A's unknown space scores below a typical match: outdoors most of B's map lies beyond what A
  // has seen, and at the default (0.5, the paper's "unknown") pushing B off A altogether would
  // out-score the true overlap.
  grid::MergeObjectiveOptions merge_options =
      opt.merge_robust ? grid::MergeObjectiveOptions::robust() : grid::MergeObjectiveOptions{};
  merge_options.unknown_value = opt.merge_unknown_value;
  PeerState peer;
  std::optional<grid::Pose2> estimate;
  double first_merge_s = -1.0;
  double last_merge_error_m = 0.0, last_merge_error_rad = 0.0;  // for the progress line
  bool reference_is_other = false;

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
    const std::optional<vision::LaserScan> scan = next_scan();
    if (!scan) break;
    const double t = scan->time_s;
    const grid::Pose2 now_truth = truth.pose_at(t);
    const grid::Pose2 inc = odometry_to(t);

    const grid::LaserScan g = to_grid_scan(*scan);
    const grid::Pose2 predicted = pose.compose(inc);
    const grid::Pose2 matched = mapper.match(g, predicted).pose;
    const grid::Pose2 corrected = pose.between(matched);
    pose = matched;
    grid::MovingObjectDetection det;
    if (detector) {
      det = detector->detect(g, pose.compose(mo.sensor_in_vehicle), mapper.map(), t);
      mapper.insert(grid::without_moving_points(g, det), pose);
    } else if (k > 0) {
      det = grid::detect_moving_objects(g, pose.compose(mo.sensor_in_vehicle), mapper.map(),
                                        opt.detection);
      mapper.insert(grid::without_moving_points(g, det), pose);
    } else {
      mapper.insert(g, pose);
    }
    ego_objects = det.objects;
    if (k > 0) ekf.predict_increment(corrected, opt.scan_period_s);
    while (pending_fix && pending_fix->time_s <= t + 1e-9) {
      ekf.update_gps(to_grid_xy(*pending_fix));
      publish_fix(*pending_fix, t);
      pending_fix = next_fix();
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
      if (map_period) link.publish_map(mapper.map(), t);
      link.publish_objects(ego_objects, t);
      link.publish_pose(global, ekf.covariance(), t, {});
      link.publish_pose(map_in_global, cov_map, t, link.robot() + "/map");
      if (bus != nullptr) {
        if (map_period && bus->wanted(names.local_map))
          bus->publish(names.local_map,
                       occupancy_message(mapper.map(), stamp, names.local_map_frame));
        if (bus->wanted(names.global_pose))
          bus->publish(names.global_pose, planar_pose_message(global, ekf.covariance(), stamp,
                                                              std::string{topics::frame::kMap}));
        if (bus->wanted(topics::topic::kTf))
          bus->publish(topics::topic::kTf,
                       vehicle_transforms(names, map_in_global, pose, odometry_pose, stamp));
      }
      std::optional<PeerSamples> received;
      try {
        received = link.receive(t, map_period, stop_requested);
      } catch (const VehicleLogError& e) {
        throw VehicleLogError{"vehicle " + name + ": " + e.what()};
      } catch (const std::runtime_error& e) {
        throw std::runtime_error("vehicle " + name + ": " + e.what());
      }
      if (!received) {
        stopped = true;
        last_t = t;
        break;
      }
      if (bus != nullptr && bus->wanted(names.peer_exchange)) {
        topics::PeerExchange x;
        x.header = {stamp, names.local_map_frame};
        x.t_s = t;
        x.maps = received->maps;
        x.poses = received->poses;
        x.objects = received->objects;
        const DropCounts d = link.drops();
        x.dropped_maps = d.maps;
        x.dropped_poses = d.poses;
        x.dropped_objects = d.objects;
        bus->publish(names.peer_exchange, std::move(x));
      }
      const std::vector<grid::MovingObject> other_objects =
          apply_samples(*received, other_robot, t, peer);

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
        // The other sees this vehicle too: what it reports on this vehicle's body is not news.
        const auto moved = grid::objects_off(grid::transform_objects(other_objects, *estimate, 2U),
                                             pose, opt.footprint_m, kFootprintMarginM);
        fused = grid::fuse_moving_objects(ego_objects, moved);
      }

      // The merged map as it stands, in the map periods after the first merge (a live view
      // watches it grow); the end publishes the last one again.
      if (bus != nullptr && map_period && peer.map && estimate && bus->wanted(names.merged_map))
        bus->publish(names.merged_map,
                     occupancy_message(grid::merge_grids(mapper.map(), *peer.map, *estimate), stamp,
                                       names.local_map_frame));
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
    const DropCounts drops = link.drops();
    sum.dds_dropped_maps = drops.maps;
    sum.dds_dropped_poses = drops.poses;
    sum.dds_dropped_objects = drops.objects;
    bus->publish(names.summary, std::move(sum));
  }
  return !stopped;
}

}  // namespace vergence::coop
