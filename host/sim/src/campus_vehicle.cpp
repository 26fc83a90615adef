// One vehicle of the cooperative grid-mapping scenario, simulated (Li & Nashashibi 2012; the
// vehicle's pipeline itself is coop::run_vehicle): laser scans and GPS fixes from hil/world
// through the sensor adapters at the true pose of the scenario's trajectory; odometry simulated
// here (the true increment with slip noise, as wheel odometry would give it) with a compass-grade
// start heading; and the ground truth the run is scored against — the other vehicle's start, the
// pedestrians' paths, the precision and recall of the moving objects.
#include "vergence/coop/vehicle.hpp"
#include "vergence/coop/vehicle_log.hpp"
#include "vergence/coop/vehicle_outputs.hpp"
#include "vergence/sim/campus.hpp"
#include "vergence/sim/sim_sensors.hpp"
#include "vergence/world/laser.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <utility>

namespace vergence::sim {
namespace {

using nlohmann::json;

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

// Pedestrian observations count where the laser can see the pedestrian: `total` where this
// vehicle's can (the denominator of its own recall), `coop_total` where this vehicle's or the
// other's can (of the cooperative recall). A pedestrian behind a vehicle, outside its 270°, or
// hidden behind the other vehicle is no miss of the detector.
struct Counts {
  long single_hits = 0;
  long coop_hits = 0;
  long total = 0;
  long coop_total = 0;
  long unseen = 0;  // moving, within the radius, and seen by neither laser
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
  // detection_radius_m of the vehicle that a laser sees (and of the hidden one while
  // overtaking). `returns(i)`: how many beams of this vehicle's laser and of the other's return
  // from pedestrian i now.
  void score(const std::vector<grid::MovingObject>& own,
             const std::vector<grid::MovingObject>& fused, const grid::Pose2& vehicle_in_map,
             bool overtaking_vehicle, int min_returns,
             const std::function<std::pair<int, int>(std::size_t)>& returns, Counts& counts,
             json& detections) const {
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
    for (std::size_t i = 0; i < pedestrians.size(); ++i) {
      const world::Mover& m = pedestrians[i];
      const Eigen::Vector3d a = m.pose_at(t - 0.25);
      const Eigen::Vector3d b = m.pose_at(t + 0.25);
      if (std::hypot(b[0] - a[0], b[1] - a[1]) < 0.05) continue;  // standing: not moving
      const Eigen::Vector2d p = in_map(m);
      if ((p - vehicle_in_map.translation()).norm() > sc.detection_radius_m) continue;
      const auto [own_returns, other_returns] = returns(i);
      const bool seen_here = own_returns >= min_returns;
      const bool seen_there = other_returns >= min_returns;
      if (!seen_here && !seen_there) {
        ++counts.unseen;
        continue;
      }
      const auto found = [&](const std::vector<grid::MovingObject>& objs) {
        for (const auto& o : objs)
          if (distance_to_extent(o, p) <= sc.detection_match_m) return true;
        return false;
      };
      const bool s1 = found(own);
      const bool s2 = found(fused);
      ++counts.coop_total;
      counts.coop_hits += s2 ? 1 : 0;
      if (seen_here) {
        ++counts.total;
        counts.single_hits += s1 ? 1 : 0;
      }
      if (overtaking && m.name == sc.overtaking_pedestrian) {
        ++counts.hidden_total;
        counts.hidden_single_hits += s1 ? 1 : 0;
        counts.hidden_coop_hits += s2 ? 1 : 0;
      }
    }
  }
};

// A scan source that calls `before` with each scan's time before handing it on.
class PacedScans final : public vision::ScanSource {
 public:
  PacedScans(vision::ScanSource& inner, std::function<void(double)> before)
      : inner_(inner), before_(std::move(before)) {}
  std::optional<vision::LaserScan> next() override {
    std::optional<vision::LaserScan> s = inner_.next();
    if (s && before_) before_(s->time_s);
    return s;
  }
  std::string describe() const override { return inner_.describe(); }

 private:
  vision::ScanSource& inner_;
  std::function<void(double)> before_;
};

// Wheel odometry from the true path: the true increment since the last scan, with slip on the
// distance and a heading error growing with it; the start heading as a compass gives it.
class SimOdometry final : public coop::OdometrySource {
 public:
  SimOdometry(const CampusScenario& sc, const Truth& truth, std::uint64_t seed)
      : sc_(sc), truth_(truth), rng_(seed), prev_truth_(to_grid_pose(truth.at(0.0))) {}

  double initial_heading_rad() override { return prev_truth_.theta + 0.1 * n01_(rng_); }

  grid::Pose2 increment_to(double t_s) override {
    const grid::Pose2 now_truth = to_grid_pose(truth_.at(t_s));
    grid::Pose2 inc = prev_truth_.between(now_truth);
    const double dist = std::hypot(inc.x, inc.y);
    inc.x *= 1.0 + sc_.odometry_slip_sigma * n01_(rng_);
    inc.y *= 1.0 + sc_.odometry_slip_sigma * n01_(rng_);
    inc.theta += sc_.odometry_heading_sigma_rad_per_m * dist * n01_(rng_);
    prev_truth_ = now_truth;
    return inc;
  }

 private:
  const CampusScenario& sc_;
  const Truth& truth_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  grid::Pose2 prev_truth_;
};

// The scenario's ground truth: both vehicles' paths and the movers, and the scores of the moving
// objects against them.
class SimTruth final : public coop::VehicleTruth {
 public:
  // `own_view` and `other_view`: the two vehicles' lasers in worlds with the other vehicle as a
  // mover; `pedestrian_movers`: each pedestrian's index among the scenes' movers.
  SimTruth(const CampusScenario& sc, const std::string& name, const Truth& self, const Truth& other,
           const std::vector<world::Mover>& pedestrians, std::vector<std::size_t> pedestrian_movers,
           const world::LaserScanner& own_view, const world::LaserScanner& other_view,
           int min_returns)
      : sc_(sc),
        overtaking_vehicle_(name == sc.overtaking_vehicle),
        self_(self),
        other_(other),
        pedestrians_(pedestrians),
        pedestrian_movers_(std::move(pedestrian_movers)),
        own_view_(own_view),
        other_view_(other_view),
        min_returns_(min_returns),
        start_truth_(to_grid_pose(self.at(0.0))) {}

  grid::Pose2 pose_at(double t_s) const override { return to_grid_pose(self_.at(t_s)); }
  grid::Pose2 other_start() const override { return to_grid_pose(other_.at(0.0)); }

  void score_objects(double t_s, const std::vector<grid::MovingObject>& own,
                     const std::vector<grid::MovingObject>& fused,
                     const grid::Pose2& truth_in_map) override {
    const GroundTruthView view{sc_, pedestrians_, other_.mover, start_truth_, t_s};
    view.record_paths(mover_paths_);
    const std::vector<int> here = own_view_.returns_per_mover(self_.at(t_s), t_s);
    const std::vector<int> there = other_view_.returns_per_mover(other_.at(t_s), t_s);
    const auto returns = [&](std::size_t i) {
      const std::size_t m = pedestrian_movers_[i];
      return std::pair<int, int>{here[m], there[m]};
    };
    view.score(own, fused, truth_in_map, overtaking_vehicle_, min_returns_, returns, counts_,
               detections_);
  }

  // Adds what score_objects found to the vehicle's results (vehicle-<name>.json).
  void write_scores(json& out) const {
    out["detections"] = detections_;
    out["mover_paths"] = mover_paths_;
    out["counts"] = {{"single_hits", counts_.single_hits},
                     {"coop_hits", counts_.coop_hits},
                     {"total", counts_.total},
                     {"coop_total", counts_.coop_total},
                     {"unseen", counts_.unseen},
                     {"hidden_single_hits", counts_.hidden_single_hits},
                     {"hidden_coop_hits", counts_.hidden_coop_hits},
                     {"hidden_total", counts_.hidden_total},
                     {"single_true", counts_.single_true},
                     {"single_objects", counts_.single_objects},
                     {"coop_true", counts_.coop_true},
                     {"coop_objects", counts_.coop_objects}};
  }

 private:
  const CampusScenario& sc_;
  bool overtaking_vehicle_;
  const Truth& self_;
  const Truth& other_;
  const std::vector<world::Mover>& pedestrians_;
  std::vector<std::size_t> pedestrian_movers_;
  const world::LaserScanner& own_view_;
  const world::LaserScanner& other_view_;
  int min_returns_;
  grid::Pose2 start_truth_;
  Counts counts_;
  json detections_ = json::array();
  json mover_paths_ = json::object();  // name -> [[t, x, y], ...] in the true local map frame
};

// The vehicle of `name` through the scenario: from the simulated sensors and DDS, or (replay
// given) from its recording; the ground truth is the scenario's either way.
bool drive_vehicle(const CampusScenario& sc, const std::string& name,
                   const CampusVehicleOptions& opt, const CampusVehicleReplay* replay) {
  const CampusVehicle* self = sc.find_vehicle(name);
  if (self == nullptr) throw ScenarioError{sc.file.string() + ": no vehicle named '" + name + "'"};
  const std::size_t self_index = self == &sc.vehicles[0] ? 0 : 1;
  const CampusVehicle& other = sc.vehicles[1 - self_index];

  // The world as this vehicle's laser sees it: the other vehicle is one more moving box.
  world::Scene scene = world::load_scene(sc.world.string());
  std::vector<world::Mover> pedestrians;
  std::vector<std::size_t> pedestrian_movers;
  for (std::size_t i = 0; i < scene.movers.size(); ++i) {
    if (scene.movers[i].name.rfind("pedestrian", 0) == 0) {
      pedestrians.push_back(scene.movers[i]);
      pedestrian_movers.push_back(i);
    }
  }
  // The world as the other vehicle's laser sees it, for the ground truth of what it can see.
  world::Scene other_scene = scene;
  other_scene.movers.push_back(self->as_mover());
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
  SimOdometry odometry{sc, truth, seed + 3};
  const world::LaserScanner own_view{scene, lo};
  const world::LaserScanner other_view{other_scene, lo};
  SimTruth ground_truth{sc,          name,        truth,
                        other_truth, pedestrians, pedestrian_movers,
                        own_view,    other_view,  grid::MovingObjectOptions{}.min_segment_points};

  coop::VehicleOptions vo;
  vo.name = name;
  vo.other_name = other.name;
  vo.duration_s = sc.duration_s;
  vo.scan_period_s = sc.scan_period_s;
  vo.exchange_period_s = sc.exchange_period_s;
  vo.map_every = sc.map_every;
  vo.comm_range_m = sc.comm_range_m;
  vo.generations_per_period = sc.generations_per_period;
  vo.merge_unknown_value = sc.merge_unknown_value;
  vo.merge_robust = sc.merge_robust;
  grid::LocalMapperOptions& mo = vo.mapper;
  mo.width_cells = sc.grid_width_cells;
  mo.height_cells = sc.grid_height_cells;
  mo.resolution_m = sc.grid_resolution_m;
  mo.sensor_in_vehicle = {sc.laser_mount_forward_m, 0.0, 0.0};
  vo.laser_height_m = sc.laser_mount_height_m;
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
  vo.footprint_m = {self->size_m.z(), self->size_m.x()};  // length, width
  vo.detection.static_margin_cells = sc.detection_static_margin_cells;
  vo.detection.static_after_s = sc.detection_static_after_s;
  vo.gps_sigma_m = self->gps_noise_sigma_m;
  vo.datum = sc.datum;
  vo.dds_domain = opt.dds_domain;
  vo.topic_prefix = opt.topic_prefix;
  vo.peer_timeout_s = opt.peer_timeout_s;
  vo.progress = opt.progress;
  vo.stop_requested = opt.stop_requested;
  // The vehicle's files are a sink of what it publishes, beside any the caller attached.
  topics::Bus own_bus;
  topics::Bus& bus = opt.bus != nullptr ? *opt.bus : own_bus;
  const auto outputs = std::make_shared<coop::VehicleOutputs>(name);
  bus.attach_inline(outputs);
  vo.bus = &bus;
  bool completed = false;
  if (replay == nullptr) {
    completed = coop::run_vehicle(vo, scans, gps, odometry, ground_truth);
  } else {
    // The scenario's duration ends the recorded sources as it ends the simulated ones: a
    // replay with a shorter one (--to) reads what a run of that duration read.
    coop::LoggedInputs logged{replay->log, sc.duration_s};
    coop::ReplayPeerLink link{replay->log, replay->robot, replay->other_robot, replay->note};
    PacedScans scans_in_time{logged.scans(), replay->before_scan};
    completed =
        coop::run_vehicle(vo, scans_in_time, logged.gps(), logged.odometry(), ground_truth, link);
  }
  outputs->write(opt.out_dir, [&ground_truth](json& out) { ground_truth.write_scores(out); });
  return completed;
}

}  // namespace

bool run_campus_vehicle(const CampusScenario& sc, const std::string& name,
                        const CampusVehicleOptions& opt) {
  return drive_vehicle(sc, name, opt, nullptr);
}

bool replay_campus_vehicle(const CampusScenario& sc, const std::string& name,
                           const CampusVehicleOptions& opt, const CampusVehicleReplay& replay) {
  if (!replay.log) throw std::invalid_argument("replay_campus_vehicle: no recording");
  return drive_vehicle(sc, name, opt, &replay);
}

}  // namespace vergence::sim
