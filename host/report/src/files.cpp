// The data files of a run's outputs (report.hpp): metrics.json, the TUM trajectories, map.yaml,
// and write_run_outputs, which writes them and report.html.
#include "vergence/report/report.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "detail.hpp"
#include "vergence/common/angles.hpp"

namespace vergence::report {
namespace {

using namespace detail;

nlohmann::ordered_json json_number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

// The shortest text that reads back as the same double; YAML's .nan/.inf for the others.
std::string yaml_number(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", v);
}

void emit_vector(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i)
    out << yaml_number(v(i));
  out << YAML::EndSeq;
}

}  // namespace

using namespace detail;

void write_metrics_json(const Metrics& m, const RunRecord& run, const fs::path& file) {
  nlohmann::ordered_json j;
  j["scenario"] = run.scenario;
  j["seed"] = run.seed;
  j["final_position_error_m"] = json_number(m.final_position_error_m);
  j["final_heading_error_rad"] = json_number(m.final_heading_error_rad);
  j["max_position_error_m"] = json_number(m.max_position_error_m);
  j["mean_robot_nees"] = json_number(m.mean_robot_nees);
  j["robot_nees_bound_95"] = json_number(m.robot_nees_bound_95);
  j["robot_nees_inside_95"] = json_number(m.robot_nees_inside_95);
  j["nees_steps"] = m.nees_steps;
  j["features_initialised"] = m.features_initialised;
  j["features_deleted"] = m.features_deleted;
  j["measurements"] = m.measurements;
  j["failed_measurements"] = run.failed_measurements;
  j["fixation_switches"] = m.fixation_switches;
  j["sim_time_s"] = json_number(m.sim_time_s);
  j["wall_time_s"] = json_number(m.wall_time_s);
  j["real_time_factor"] = json_number(m.real_time_factor);
  // How the run ended: stopped by a signal, or with the head controller lost.
  j["interrupted"] = !run.interrupted_by.empty();
  j["interrupted_by"] = run.interrupted_by.empty() ? nlohmann::ordered_json{}
                                                   : nlohmann::ordered_json(run.interrupted_by);
  j["head_link_lost"] = run.head_link_lost_at_s.has_value();
  j["head_link_lost_at_s"] =
      run.head_link_lost_at_s ? json_number(*run.head_link_lost_at_s) : nlohmann::ordered_json{};
  j["head_faulted"] = run.head_faulted_at_s.has_value();
  j["head_faulted_at_s"] =
      run.head_faulted_at_s ? json_number(*run.head_faulted_at_s) : nlohmann::ordered_json{};
  auto extra = nlohmann::ordered_json::object();
  for (const auto& [name, v] : m.extra)
    extra[name] = json_number(v);
  for (const auto& [name, v] : m.extra) {
    if (std::find(std::begin(kStandardKeys), std::end(kStandardKeys), name) ==
        std::end(kStandardKeys)) {
      j[name] = json_number(v);
    }
  }
  j["extra"] = std::move(extra);
  if (run.replay) {
    const ReplayInfo& r = *run.replay;
    nlohmann::ordered_json replay;
    replay["recording"] = r.recording;
    replay["from_s"] = r.from_s ? json_number(*r.from_s) : nlohmann::ordered_json{};
    replay["to_s"] = r.to_s ? json_number(*r.to_s) : nlohmann::ordered_json{};
    replay["realtime"] = r.realtime;
    replay["set"] = r.settings;
    replay["exact"] = r.exact;
    j["replay"] = std::move(replay);
  }
  // The strings come from our own configuration but need not be UTF-8; replace, never throw.
  const std::string text = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  write_file(file, [&](std::ostream& out) { out << text << '\n'; });
}

void write_tum(const RunRecord& run, bool truth, const fs::path& file) {
  std::string text = "# t x y z qx qy qz qw\n";
  auto out = std::back_inserter(text);
  for (const auto& s : run.steps) {
    const common::GroundPose& p = truth ? s.truth : s.estimate;
    if (!std::isfinite(s.t_s) || !std::isfinite(p.x_m) || !std::isfinite(p.z_m) ||
        !std::isfinite(p.phi_rad)) {
      continue;
    }
    const double half = 0.5 * wrap_heading(p.phi_rad);
    // + 0.0 turns -0 into 0.
    fmt::format_to(out, "{:.9g} {:.9g} 0 {:.9g} 0 {:.9g} 0 {:.9g}\n", s.t_s + 0.0, p.x_m + 0.0,
                   p.z_m + 0.0, std::sin(half) + 0.0, std::cos(half) + 0.0);
  }
  write_file(file, [&](std::ostream& o) { o << text; });
}

void write_map_yaml(const RunRecord& run, const fs::path& file) {
  YAML::Emitter out;
  out << YAML::Comment(
      "Vergence feature map. World frame W: x left, y up, z forward; metres. covariance: "
      "world-frame 3x3, rows.");
  out << YAML::BeginMap;
  out << YAML::Key << "scenario" << YAML::Value << YAML::DoubleQuoted << run.scenario;
  out << YAML::Key << "seed" << YAML::Value << run.seed;
  out << YAML::Key << "features" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : run.final_map) {
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << f.id;
    out << YAML::Key << "label" << YAML::Value << YAML::DoubleQuoted << f.label;
    out << YAML::Key << "kind" << YAML::Value << YAML::DoubleQuoted << f.kind;
    out << YAML::Key << "position" << YAML::Value;
    emit_vector(out, f.position);
    out << YAML::Key << "covariance" << YAML::Value << YAML::BeginSeq;
    for (int r = 0; r < 3; ++r)
      emit_vector(out, f.covariance.row(r).transpose());
    out << YAML::EndSeq;
    out << YAML::Key << "attempts" << YAML::Value << f.attempts;
    out << YAML::Key << "successes" << YAML::Value << f.successes;
    if (f.truth) {
      out << YAML::Key << "truth" << YAML::Value;
      emit_vector(out, *f.truth);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::EndMap;
  if (!out.good()) {
    throw std::runtime_error("cannot emit " + file.string() + ": " + out.GetLastError());
  }
  write_file(file, [&](std::ostream& o) { o << out.c_str() << '\n'; });
}

void write_run_outputs(const RunRecord& run, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw std::runtime_error("cannot create directory " + dir.string() + ": " + ec.message());
  }
  const Metrics m = compute_metrics(run);
  write_metrics_json(m, run, dir / "metrics.json");
  write_tum(run, false, dir / "trajectory_est.tum");
  write_tum(run, true, dir / "trajectory_gt.tum");
  write_map_yaml(run, dir / "map.yaml");
  write_report_html(m, run, dir / "report.html");
}

}  // namespace vergence::report
