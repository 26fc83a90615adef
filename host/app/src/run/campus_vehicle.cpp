// One vehicle of the cooperative grid-mapping scenario (Li & Nashashibi 2012): laser scans and
// GPS fixes from hil/world through the sensor adapters at the true pose of the scenario's
// trajectory; odometry simulated here, on the host side (the true increment with slip noise, as
// wheel odometry would give it); ML scan matching into the local grid (§II-A); the GPS EKF on
// the corrected odometry (§II-B); moving objects by inconsistency (§IV). Every exchange period
// it publishes its grid, poses and objects over DDS, waits for the other vehicle's of the same
// simulated time (so both processes advance in lockstep and the run is deterministic), and, when
// the other is in range, runs a few generations of the dynamic GA (§III-C) and fuses the
// objects.
#include "vergence/app/run/campus.hpp"
#include "vergence/app/run/sim_sensors.hpp"
#include "vergence/coop/coop_node.hpp"
#include "vergence/grid/genetic_merger.hpp"
#include "vergence/grid/gps_ekf.hpp"
#include "vergence/grid/local_mapper.hpp"
#include "vergence/grid/map_io.hpp"
#include "vergence/grid/map_merge.hpp"
#include "vergence/grid/moving_objects.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>

namespace vergence::app {
namespace {

using nlohmann::json;

json pose_json(const grid::Pose2& p) {
  return json::array({p.x, p.y, p.theta});
}

struct Truth {
  world::Mover mover;
  world::GroundPose at(double t) const {
    const Eigen::Vector3d p = mover.pose_at(t);
    return {p[0], p[1], p[2]};
  }
};

// Distance from a point to an object's axis-aligned extent (0 inside).
double distance_to_extent(const grid::MovingObject& o, const Eigen::Vector2d& p) {
  const double dx = std::max({o.min.x() - p.x(), 0.0, p.x() - o.max.x()});
  const double dy = std::max({o.min.y() - p.y(), 0.0, p.y() - o.max.y()});
  return std::hypot(dx, dy);
}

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

struct Counts {
  long single_hits = 0;
  long coop_hits = 0;
  long total = 0;
  long hidden_single_hits = 0;
  long hidden_coop_hits = 0;
  long hidden_total = 0;
  long single_true = 0;
  long single_objects = 0;
  long coop_true = 0;
  long coop_objects = 0;
};

// The ground truth of the movers at one time, in this vehicle's true local map frame (its
// start pose), and the scoring of detections against it.
struct GroundTruthView {
  const CampusScenario& sc;
  const std::vector<world::Mover>& pedestrians;
  world::Mover other_vehicle;
  grid::Pose2 start_truth;
  double t;

  Eigen::Vector2d in_map(const world::Mover& m) const {
    const Eigen::Vector3d p = m.pose_at(t);
    return start_truth.inverse().apply(Eigen::Vector2d{p[1], p[0]});
  }
  // A detection is true when it lies on a pedestrian or on the other vehicle.
  bool is_true(const grid::MovingObject& o) const {
    for (const auto& m : pedestrians)
      if (distance_to_extent(o, in_map(m)) <= sc.detection_match_m) return true;
    return distance_to_extent(o, in_map(other_vehicle)) <=
           sc.detection_match_m +
               0.5 * std::max(other_vehicle.size_m.x(), other_vehicle.size_m.z());
  }
  void record_paths(json& paths) const {
    for (const auto& m : pedestrians) {
      const Eigen::Vector2d p = in_map(m);
      paths[m.name].push_back({t, p.x(), p.y()});
    }
    const Eigen::Vector2d p = in_map(other_vehicle);
    paths[other_vehicle.name].push_back({t, p.x(), p.y()});
  }
  // Precision of the own and the fused detections; recall of the moving pedestrians within
  // detection_radius_m of the vehicle (and of the hidden one while overtaking).
  void score(const std::vector<grid::MovingObject>& own,
             const std::vector<grid::MovingObject>& fused, const grid::Pose2& vehicle_in_map,
             bool overtaking_vehicle, Counts& counts, json& detections) const {
    for (const auto& o : own) {
      ++counts.single_objects;
      counts.single_true += is_true(o) ? 1 : 0;
    }
    for (const auto& o : fused) {
      ++counts.coop_objects;
      const bool ok = is_true(o);
      counts.coop_true += ok ? 1 : 0;
      detections.push_back({{"t_s", t},
                            {"x", o.centroid.x()},
                            {"y", o.centroid.y()},
                            {"sources", o.sources},
                            {"true", ok}});
    }
    const bool overtaking =
        overtaking_vehicle && t >= sc.overtaking_from_s && t <= sc.overtaking_to_s;
    for (const auto& m : pedestrians) {
      const Eigen::Vector3d a = m.pose_at(t - 0.25);
      const Eigen::Vector3d b = m.pose_at(t + 0.25);
      if (std::hypot(b[0] - a[0], b[1] - a[1]) < 0.05) continue;  // standing: not moving
      const Eigen::Vector2d p = in_map(m);
      if ((p - vehicle_in_map.translation()).norm() > sc.detection_radius_m) continue;
      const auto seen = [&](const std::vector<grid::MovingObject>& objs) {
        for (const auto& o : objs)
          if (distance_to_extent(o, p) <= sc.detection_match_m) return true;
        return false;
      };
      const bool s1 = seen(own);
      const bool s2 = seen(fused);
      ++counts.total;
      counts.single_hits += s1 ? 1 : 0;
      counts.coop_hits += s2 ? 1 : 0;
      if (overtaking && m.name == sc.overtaking_pedestrian) {
        ++counts.hidden_total;
        counts.hidden_single_hits += s1 ? 1 : 0;
        counts.hidden_coop_hits += s2 ? 1 : 0;
      }
    }
  }
};

// What this vehicle knows of the other, from DDS.
struct PeerState {
  std::optional<grid::OccupancyGrid> map;
  std::optional<grid::Pose2> map_in_global;  // its local map frame in the global frame
  std::optional<grid::Pose2> global;         // the vehicle itself
};

// Waits for the other vehicle's messages of simulated time t: its map-frame pose (reliable)
// and, in a map period, its map (reliable); its objects are best effort, so they get a short
// grace once the rest is there. Returns its objects of time t (empty if they were lost).
// std::nullopt: `stop` asked the run to end while it waited.
std::optional<std::vector<grid::MovingObject>> receive_from_peer(
    coop::CoopNode& node, const std::string& other_robot, double t, bool map_expected,
    double timeout_s, PeerState& peer, const std::function<bool()>& stop) {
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

bool run_campus_vehicle(const CampusScenario& sc, const std::string& name,
                        const CampusVehicleOptions& opt) {
  const auto stop_requested = [&opt] { return opt.stop_requested && opt.stop_requested(); };
  const CampusVehicle* self = sc.find_vehicle(name);
  if (self == nullptr) throw ScenarioError{sc.file.string() + ": no vehicle named '" + name + "'"};
  const std::size_t self_index = self == &sc.vehicles[0] ? 0 : 1;
  const CampusVehicle& other = sc.vehicles[1 - self_index];
  const auto wall_start = std::chrono::steady_clock::now();

  // The world as this vehicle's laser sees it: the other vehicle is one more moving box.
  world::Scene scene = world::load_scene(sc.world.string());
  std::vector<world::Mover> pedestrians;
  for (const auto& m : scene.movers)
    if (m.name.rfind("pedestrian", 0) == 0) pedestrians.push_back(m);
  scene.movers.push_back(other.as_mover());
  const Truth truth{self->as_mover()};
  const Truth other_truth{other.as_mover()};
  const TruePoseAt true_pose = [&truth](double t) { return truth.at(t); };

  const std::uint64_t seed = opt.seed * 1000003ULL + 7919ULL * (self_index + 1);
  world::LaserOptions lo;
  lo.angle_min_rad = -0.5 * sc.laser_fov_rad;
  lo.angle_max_rad = 0.5 * sc.laser_fov_rad;
  lo.resolution_rad = sc.laser_resolution_rad;
  lo.range_sigma_m = sc.laser_range_sigma_m;
  lo.max_range_m = sc.laser_max_range_m;
  lo.mount_height_m = sc.laser_mount_height_m;
  lo.mount_forward_m = sc.laser_mount_forward_m;
  lo.seed = seed + 1;
  SimScanSource scans{scene, lo, true_pose, {0.0, sc.scan_period_s, sc.duration_s}};
  world::GpsOptions go;
  go.noise_sigma_m = self->gps_noise_sigma_m;
  go.bias_offset_x_m = self->gps_bias_x_m;
  go.bias_offset_z_m = self->gps_bias_z_m;
  go.bias_sigma_m = 0.0;  // the paper's degradation: a constant bias plus white noise
  go.seed = seed + 2;
  SimGpsSource gps{go, true_pose, {0.0, sc.gps_period_s, sc.duration_s}};
  std::mt19937_64 odo_rng{seed + 3};
  std::normal_distribution<double> n01{0.0, 1.0};

  grid::LocalMapperOptions mo;
  mo.width_cells = sc.grid_width_cells;
  mo.height_cells = sc.grid_height_cells;
  mo.resolution_m = sc.grid_resolution_m;
  mo.sensor_in_vehicle = {sc.laser_mount_forward_m, 0.0, 0.0};
  // Only cells hit by several scans attract the matcher: a vehicle driving ahead moves its back
  // by about a cell per scan and is never seen moving by inconsistency (it drives into its own
  // shadow), so at the default threshold (one hit) it drags the matched pose along with it.
  mo.matcher.occupied_threshold = sc.slam_occupied_threshold;
  // Outdoors walls are mostly seen at grazing angles, where the beams that hit farther along
  // cross the wall's own cells: a hit must outweigh several such misses or the walls fade.
  mo.sensor_model.prob_hit = sc.slam_prob_hit;
  mo.sensor_model.prob_miss = sc.slam_prob_miss;
  mo.matcher.prior_sigma_xy_m = sc.slam_prior_sigma_xy_m;
  mo.matcher.prior_sigma_theta_rad = sc.slam_prior_sigma_theta_rad;
  grid::LocalMapper mapper{mo};
  grid::MovingObjectOptions detection_options;
  detection_options.static_margin_cells = sc.detection_static_margin_cells;

  // The EKF starts at the first GPS fix with a rough heading (a compass-grade 0.1 rad).
  const grid::Pose2 start_truth = to_grid_pose(truth.at(0.0));
  const grid::Pose2 other_start_truth = to_grid_pose(other_truth.at(0.0));
  const grid::Pose2 truth_other_in_self = start_truth.between(other_start_truth);
  std::optional<vision::GpsFix> first_fix = gps.next();
  const Eigen::Vector2d first_xy = to_grid_xy(*first_fix);
  grid::GpsEkfOptions eo;
  eo.gps_sigma_m = self->gps_noise_sigma_m;
  eo.speed_sigma_mps = 0.05;
  const Eigen::Vector3d x0{first_xy.x(), first_xy.y(), start_truth.theta + 0.1 * n01(odo_rng)};
  const Eigen::Vector3d sd0{self->gps_noise_sigma_m, self->gps_noise_sigma_m, 0.2};
  grid::GpsEkf ekf{x0, sd0.cwiseAbs2().asDiagonal(), eo};

  coop::CoopNodeOptions co;
  co.robot = opt.topic_prefix + self->name;
  co.domain_id = opt.dds_domain;
  coop::CoopNode node{co};
  const std::string other_robot = opt.topic_prefix + other.name;
  node.subscribe(other_robot);
  {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(opt.peer_timeout_s);
    while (!node.peers_matched()) {
      if (stop_requested()) break;  // the outputs below say that nothing was simulated
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("vehicle " + name + ": the other vehicle (" + other.name +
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
  merge_options.unknown_value = sc.merge_unknown_value;
  PeerState peer;
  std::optional<grid::Pose2> estimate;
  std::optional<grid::Pose2> first_prior;
  Counts counts;
  json merges = json::array();
  json detections = json::array();
  json trajectory = json::array();
  json mover_paths = json::object();  // name -> [[t, x, y], ...] in the true local map frame
  double first_merge_s = -1.0;
  bool reference_is_other = false;

  grid::Pose2 pose{};  // corrected odometry: the vehicle in its local map frame
  grid::Pose2 prev_truth = start_truth;
  std::vector<grid::MovingObject> ego_objects;
  const long steps_per_exchange =
      std::max(1L, std::lround(sc.exchange_period_s / sc.scan_period_s));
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
    const grid::Pose2 now_truth = to_grid_pose(truth.at(t));
    // Odometry: the true increment with slip on the distance and a heading error growing with it.
    grid::Pose2 inc = prev_truth.between(now_truth);
    const double dist = std::hypot(inc.x, inc.y);
    inc.x *= 1.0 + sc.odometry_slip_sigma * n01(odo_rng);
    inc.y *= 1.0 + sc.odometry_slip_sigma * n01(odo_rng);
    inc.theta += sc.odometry_heading_sigma_rad_per_m * dist * n01(odo_rng);
    prev_truth = now_truth;

    const grid::LaserScan g = to_grid_scan(*scan);
    const grid::Pose2 predicted = pose.compose(inc);
    const grid::Pose2 matched = mapper.match(g, predicted).pose;
    const grid::Pose2 corrected = pose.between(matched);
    pose = matched;
    grid::MovingObjectDetection det;
    if (k > 0) {
      det = grid::detect_moving_objects(g, pose.compose(mo.sensor_in_vehicle), mapper.map(),
                                        detection_options);
      mapper.insert(grid::without_moving_points(g, det), pose);
    } else {
      mapper.insert(g, pose);
    }
    ego_objects = det.objects;
    if (k > 0) ekf.predict_increment(corrected, sc.scan_period_s);
    while (gps.next_time_s() <= t + 1e-9) {
      const std::optional<vision::GpsFix> f = gps.next();
      if (!f) break;
      ekf.update_gps(to_grid_xy(*f));
    }
    const grid::Pose2 global = ekf.pose();
    const grid::Pose2 truth_local = start_truth.between(now_truth);
    trajectory.push_back({t, pose_json(now_truth), pose_json(pose), pose_json(global)});

    if (k > 0 && k % steps_per_exchange == 0) {
      ++period;
      // Publish this vehicle's state at t.
      Eigen::Matrix3d cov_map;
      const grid::Pose2 map_in_global =
          map_frame_in_global(global, pose, ekf.covariance(), cov_map);
      const bool map_period = (period - 1) % sc.map_every == 0;
      if (map_period) node.publish_map(mapper.map(), t);
      node.publish_objects(ego_objects, t);
      node.publish_pose(global, ekf.covariance(), t);
      node.publish_pose(map_in_global, cov_map, t, co.robot + "/map");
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
          (global.translation() - peer.global->translation()).norm() < sc.comm_range_m;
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
          first_prior = prior;
          first_merge_s = t;
        } else {
          // Dynamic scheme: the population carries over; the local map frames are the start
          // poses and do not move, so the change of frames is the identity.
          ga.move_population({}, {});
        }
        // The first period runs the GA to convergence (with its restarts), as an offline merge
        // would; later ones a few generations each, from the population carried over.
        const grid::GeneticResult r =
            ga.run(objective, first_merge_s == t ? 0 : sc.generations_per_period);
        estimate = reference_is_other ? r.b_in_a.inverse() : r.b_in_a;
        const double ex = estimate->x - truth_other_in_self.x;
        const double ey = estimate->y - truth_other_in_self.y;
        const double px = prior.x - truth_other_in_self.x;
        const double py = prior.y - truth_other_in_self.y;
        merges.push_back({{"t_s", t},
                          {"prior_translation_error_m", std::hypot(px, py)},
                          {"prior_rotation_error_rad",
                           std::abs(grid::wrap_angle(prior.theta - truth_other_in_self.theta))},
                          {"estimate", pose_json(*estimate)},
                          {"prior", pose_json(prior)},
                          {"score", r.score},
                          {"score_at_truth",
                           objective.evaluate(reference_is_other ? truth_other_in_self.inverse()
                                                                 : truth_other_in_self)},
                          {"reference_is_other", reference_is_other},
                          {"points", objective.point_count()},
                          {"translation_error_m", std::hypot(ex, ey)},
                          {"rotation_error_rad",
                           std::abs(grid::wrap_angle(estimate->theta - truth_other_in_self.theta))},
                          {"evaluations", r.evaluations}});
        const auto moved = grid::transform_objects(other_objects, *estimate, 2U);
        fused = grid::fuse_moving_objects(ego_objects, moved);
      }

      const GroundTruthView truth_view{sc, pedestrians, other.as_mover(), start_truth, t};
      truth_view.record_paths(mover_paths);
      truth_view.score(ego_objects, fused, truth_local, name == sc.overtaking_vehicle, counts,
                       detections);
      if (opt.progress && t + 1e-9 >= next_progress) {
        next_progress = t + 2.0;
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
        if (!merges.empty()) {
          std::fprintf(stderr,
                       "run[%s]: t = %5.1f s sim  %5.1f s wall  merge error %6.2f m %5.2f deg  "
                       "%zu objects (%zu fused)\n",
                       name.c_str(), t, wall, merges.back()["translation_error_m"].get<double>(),
                       merges.back()["rotation_error_rad"].get<double>() * 180.0 / std::numbers::pi,
                       ego_objects.size(), fused.size());
        } else {
          std::fprintf(stderr, "run[%s]: t = %5.1f s sim  %5.1f s wall  not merging yet\n",
                       name.c_str(), t, wall);
        }
      }
    }
    last_t = t;
    ++k;
  }

  // Outputs (also of a run stopped early: what was known until then): the local map (before
  // merging), the merged map, overlays, the numbers.
  std::filesystem::create_directories(opt.out_dir);
  const std::string stem = "vehicle-" + name;
  grid::save_map(mapper.map(), opt.out_dir / (stem + "-local.yaml"));
  json out;
  out["name"] = name;
  out["other"] = other.name;
  out["sim_time_s"] = stopped ? last_t : sc.duration_s;
  out["interrupted"] = stopped;
  out["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  out["scans"] = k;
  out["resolution_m"] = sc.grid_resolution_m;
  out["truth_other_in_self"] = pose_json(truth_other_in_self);
  out["start_truth"] = pose_json(start_truth);
  out["other_start_truth"] = pose_json(other_start_truth);
  out["first_merge_s"] = first_merge_s;
  out["merges"] = merges;
  out["detections"] = detections;
  out["trajectory"] = trajectory;
  out["mover_paths"] = mover_paths;
  out["counts"] = {{"single_hits", counts.single_hits},
                   {"coop_hits", counts.coop_hits},
                   {"total", counts.total},
                   {"hidden_single_hits", counts.hidden_single_hits},
                   {"hidden_coop_hits", counts.hidden_coop_hits},
                   {"hidden_total", counts.hidden_total},
                   {"single_true", counts.single_true},
                   {"single_objects", counts.single_objects},
                   {"coop_true", counts.coop_true},
                   {"coop_objects", counts.coop_objects}};
  out["dds_dropped"] = {{"maps", node.drops().maps},
                        {"poses", node.drops().poses},
                        {"objects", node.drops().objects}};
  if (peer.map && estimate && first_prior) {
    grid::save_map(grid::merge_grids(mapper.map(), *peer.map, *estimate),
                   opt.out_dir / (stem + "-merged.yaml"));
    grid::save_map(*peer.map, opt.out_dir / (stem + "-received.yaml"));
    cv::imwrite((opt.out_dir / (stem + "-overlay-before.png")).string(),
                grid::overlay_image(mapper.map(), *peer.map, *first_prior));
    cv::imwrite((opt.out_dir / (stem + "-overlay-after.png")).string(),
                grid::overlay_image(mapper.map(), *peer.map, *estimate));
    out["maps"] = {{"local", stem + "-local.yaml"},
                   {"received", stem + "-received.yaml"},
                   {"merged", stem + "-merged.yaml"},
                   {"overlay_before", stem + "-overlay-before.png"},
                   {"overlay_after", stem + "-overlay-after.png"}};
  } else {
    out["maps"] = {{"local", stem + "-local.yaml"}};
  }
  std::ofstream f{opt.out_dir / (stem + ".json")};
  f << out.dump(1) << "\n";
  if (!f) throw std::runtime_error((opt.out_dir / (stem + ".json")).string() + ": cannot write");
  return !stopped;
}

}  // namespace vergence::app
