// A grid vehicle's files from its topics (vehicle_outputs.hpp).
#include "vergence/coop/vehicle_outputs.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "vergence/grid/map_io.hpp"
#include "vergence/grid/map_merge.hpp"
#include "vergence/grid/pose2.hpp"

namespace vergence::coop {
namespace {

using nlohmann::json;

json pose_json(const topics::Pose2D& p) {
  return json::array({p.x, p.y, p.theta});
}

void write_image(const std::filesystem::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image))
    throw std::runtime_error(path.string() + ": cannot write");
}

json merge_json(const topics::MergeStep& m) {
  const topics::Pose2D& truth = m.truth;
  const double ex = m.estimate.x - truth.x;
  const double ey = m.estimate.y - truth.y;
  const double px = m.prior.x - truth.x;
  const double py = m.prior.y - truth.y;
  return {{"t_s", m.t_s},
          {"prior_translation_error_m", std::hypot(px, py)},
          {"prior_rotation_error_rad", std::abs(grid::wrap_angle(m.prior.theta - truth.theta))},
          {"estimate", pose_json(m.estimate)},
          {"prior", pose_json(m.prior)},
          {"score", m.score},
          {"score_at_truth", m.score_at_truth},
          {"reference_is_other", m.reference_is_other},
          {"points", m.points},
          {"translation_error_m", std::hypot(ex, ey)},
          {"rotation_error_rad", std::abs(grid::wrap_angle(m.estimate.theta - truth.theta))},
          {"evaluations", m.evaluations}};
}

}  // namespace

VehicleOutputs::VehicleOutputs(const std::string& vehicle_name)
    : names_{vehicle_name}, vehicle_{vehicle_name} {}

std::string VehicleOutputs::name() const {
  return "vehicle outputs (" + vehicle_ + ")";
}

bool VehicleOutputs::wants(std::string_view topic) const {
  return topic == names_.step || topic == names_.merge || topic == names_.local_map ||
         topic == names_.received_map || topic == names_.merged_map || topic == names_.summary;
}

void VehicleOutputs::receive(const topics::Message& message) {
  const std::lock_guard lock{mutex_};
  const std::string& topic = message.topic;
  if (const auto* step = message.get<topics::VehicleStep>(); step && topic == names_.step) {
    steps_.push_back(*step);
  } else if (const auto* merge = message.get<topics::MergeStep>(); merge && topic == names_.merge) {
    merges_.push_back(*merge);
  } else if (const auto* map = message.get<topics::OccupancyGrid>()) {
    if (topic == names_.local_map) local_map_ = *map;
    if (topic == names_.received_map) received_map_ = *map;
    if (topic == names_.merged_map) merged_map_ = *map;
  } else if (const auto* summary = message.get<topics::VehicleSummary>();
             summary && topic == names_.summary) {
    summary_ = *summary;
  }
}

bool VehicleOutputs::complete() const {
  const std::lock_guard lock{mutex_};
  return summary_.has_value();
}

void VehicleOutputs::write(const std::filesystem::path& out_dir,
                           const std::function<void(json&)>& add_scores) const {
  const std::lock_guard lock{mutex_};
  const std::string stem = "vehicle-" + vehicle_;
  if (!summary_)
    throw std::runtime_error(stem + ": the vehicle published no summary (its run did not end)");
  const topics::VehicleSummary& s = *summary_;
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir.string() + ": cannot create: " + ec.message());

  if (local_map_) save_map_files(*local_map_, out_dir / (stem + "-local.yaml"), s.resolution_m);
  json out;
  out["name"] = s.name;
  out["other"] = s.other;
  out["sim_time_s"] = s.sim_time_s;
  out["interrupted"] = s.interrupted;
  out["wall_time_s"] = s.wall_time_s;
  out["scans"] = s.scans;
  out["resolution_m"] = s.resolution_m;
  out["truth_other_in_self"] = pose_json(s.truth_other_in_self);
  out["start_truth"] = pose_json(s.start_truth);
  out["other_start_truth"] = pose_json(s.other_start_truth);
  out["first_merge_s"] = s.first_merge_s;
  json merges = json::array();
  for (const topics::MergeStep& m : merges_)
    merges.push_back(merge_json(m));
  out["merges"] = std::move(merges);
  json trajectory = json::array();
  for (const topics::VehicleStep& st : steps_)
    trajectory.push_back({st.t_s, pose_json(st.truth), pose_json(st.local), pose_json(st.global)});
  out["trajectory"] = std::move(trajectory);
  if (add_scores) add_scores(out);
  out["dds_dropped"] = {{"maps", s.dds_dropped_maps},
                        {"poses", s.dds_dropped_poses},
                        {"objects", s.dds_dropped_objects}};
  if (local_map_ && received_map_ && merged_map_ && !merges_.empty()) {
    save_map_files(*merged_map_, out_dir / (stem + "-merged.yaml"), s.resolution_m);
    save_map_files(*received_map_, out_dir / (stem + "-received.yaml"), s.resolution_m);
    const grid::OccupancyGrid local = grid_of(*local_map_, s.resolution_m);
    const grid::OccupancyGrid received = grid_of(*received_map_, s.resolution_m);
    const topics::Pose2D& before = merges_.front().prior;
    const topics::Pose2D& after = merges_.back().estimate;
    write_image(out_dir / (stem + "-overlay-before.png"),
                grid::overlay_image(local, received, {before.x, before.y, before.theta}));
    write_image(out_dir / (stem + "-overlay-after.png"),
                grid::overlay_image(local, received, {after.x, after.y, after.theta}));
    out["maps"] = {{"local", stem + "-local.yaml"},
                   {"received", stem + "-received.yaml"},
                   {"merged", stem + "-merged.yaml"},
                   {"overlay_before", stem + "-overlay-before.png"},
                   {"overlay_after", stem + "-overlay-after.png"}};
  } else {
    out["maps"] = {{"local", stem + "-local.yaml"}};
  }
  const std::filesystem::path json_path = out_dir / (stem + ".json");
  std::ofstream f{json_path};
  f << out.dump(1) << "\n";
  if (!f) throw std::runtime_error(json_path.string() + ": cannot write");
}

}  // namespace vergence::coop
