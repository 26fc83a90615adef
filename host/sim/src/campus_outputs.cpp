// metrics.json and report.html of a cooperative-grid run, from the two vehicles' results
// (vehicle-<name>.json, written by run_campus_vehicle). Field meanings: docs/run-outputs.md.
#include "vergence/common/base64.hpp"
#include "vergence/sim/campus.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace vergence::sim {
namespace {

using nlohmann::json;

json read_json(const std::filesystem::path& p) {
  std::ifstream in{p};
  if (!in) throw std::runtime_error(p.string() + ": missing (did the vehicle process fail?)");
  return json::parse(in);
}

double ratio(long num, long den) {
  return den > 0 ? static_cast<double>(num) / static_cast<double>(den)
                 : std::numeric_limits<double>::quiet_NaN();
}

json number_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

// The time from the first merge after which every estimate stays within the tolerance.
double converged_after(const json& v, double tol_xy_m, double tol_theta_rad) {
  const json& m = v["merges"];
  if (m.empty()) return std::numeric_limits<double>::quiet_NaN();
  double since = std::numeric_limits<double>::quiet_NaN();
  for (const auto& e : m) {
    const bool ok = e["translation_error_m"].get<double>() <= tol_xy_m &&
                    e["rotation_error_rad"].get<double>() <= tol_theta_rad;
    if (!ok) {
      since = std::numeric_limits<double>::quiet_NaN();
    } else if (std::isnan(since)) {
      since = e["t_s"].get<double>();
    }
  }
  return std::isnan(since) ? since : since - v["first_merge_s"].get<double>();
}

json vehicle_metrics(const json& v) {
  const json& c = v["counts"];
  const double res = v["resolution_m"].get<double>();
  json m;
  const json& merges = v["merges"];
  if (!merges.empty()) {
    m["merge_translation_error_m"] = merges.back()["translation_error_m"];
    m["merge_rotation_error_rad"] = merges.back()["rotation_error_rad"];
    m["merge_prior_translation_error_m"] = merges.front()["prior_translation_error_m"];
    m["merge_prior_rotation_error_rad"] = merges.front()["prior_rotation_error_rad"];
    m["merge_estimate"] = merges.back()["estimate"];
    m["merge_periods"] = merges.size();
  } else {
    m["merge_translation_error_m"] = nullptr;
    m["merge_rotation_error_rad"] = nullptr;
  }
  m["merge_truth"] = v["truth_other_in_self"];
  m["merge_started_s"] = v["first_merge_s"];
  m["merge_converged_after_s"] =
      number_or_null(converged_after(v, 2.0 * res, std::numbers::pi / 180.0));
  const auto l = [&](const char* k) { return c[k].get<long>(); };
  m["moving_objects_recall_single"] = number_or_null(ratio(l("single_hits"), l("total")));
  m["moving_objects_recall_coop"] = number_or_null(ratio(l("coop_hits"), l("coop_total")));
  m["moving_objects_precision_single"] =
      number_or_null(ratio(l("single_true"), l("single_objects")));
  m["moving_objects_precision_coop"] = number_or_null(ratio(l("coop_true"), l("coop_objects")));
  m["pedestrian_observations"] = l("total");
  m["pedestrian_observations_coop"] = l("coop_total");
  m["pedestrian_unseen"] = l("unseen");
  // Trajectory errors: local SLAM (map frame) and GPS EKF (global), mean over the run.
  double slam = 0.0;
  double ekf = 0.0;
  const json& tr = v["trajectory"];
  const double sx = v["start_truth"][0].get<double>();
  const double sy = v["start_truth"][1].get<double>();
  const double st = v["start_truth"][2].get<double>();
  for (const auto& e : tr) {
    const double tx = e[1][0].get<double>() - sx;
    const double ty = e[1][1].get<double>() - sy;
    const double lx = std::cos(st) * tx + std::sin(st) * ty;
    const double ly = -std::sin(st) * tx + std::cos(st) * ty;
    slam = std::hypot(e[2][0].get<double>() - lx, e[2][1].get<double>() - ly);
    ekf += std::hypot(e[3][0].get<double>() - e[1][0].get<double>(),
                      e[3][1].get<double>() - e[1][1].get<double>());
  }
  m["slam_final_position_error_m"] = slam;
  m["gps_ekf_mean_position_error_m"] = tr.empty() ? 0.0 : ekf / static_cast<double>(tr.size());
  m["wall_time_s"] = v["wall_time_s"];
  m["dds_dropped"] = v["dds_dropped"];
  return m;
}

std::string embedded_png(const std::filesystem::path& p) {
  std::ifstream in{p, std::ios::binary};
  if (!in) return "<p>(" + p.filename().string() + " missing)</p>";
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  return "<img alt=\"" + p.filename().string() + "\" src=\"data:image/png;base64," +
         common::base64(bytes) + "\" style=\"max-width:100%\">";
}

// Top view in the vehicle's map frame: its path, the other's path (true, moved into this frame),
// and the fused detections coloured by who saw them.
std::string detections_svg(const json& v) {
  const double w = 900;
  const double h = 300;
  double xmin = -20;
  double xmax = 120;
  double ymin = -25;
  double ymax = 25;
  const auto X = [&](double x) { return (x - xmin) / (xmax - xmin) * w; };
  const auto Y = [&](double y) { return h - (y - ymin) / (ymax - ymin) * h; };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
    << "\" style=\"background:#fafafa;border:1px solid #ccc\">";
  const double sx = v["start_truth"][0].get<double>();
  const double sy = v["start_truth"][1].get<double>();
  const double st = v["start_truth"][2].get<double>();
  s << "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"2\" points=\"";
  for (const auto& e : v["trajectory"]) {
    const double tx = e[1][0].get<double>() - sx;
    const double ty = e[1][1].get<double>() - sy;
    s << X(std::cos(st) * tx + std::sin(st) * ty) << ","
      << Y(-std::sin(st) * tx + std::cos(st) * ty) << " ";
  }
  s << "\"/>";
  if (v.contains("mover_paths")) {
    for (const auto& [mover, path] : v["mover_paths"].items()) {
      const bool vehicle = mover.rfind("vehicle_", 0) == 0;
      s << "<polyline fill=\"none\" stroke=\"" << (vehicle ? "#9467bd" : "#888")
        << "\" stroke-width=\"1.5\" stroke-dasharray=\"4 3\" points=\"";
      for (const auto& e : path)
        s << X(e[1].get<double>()) << "," << Y(e[2].get<double>()) << " ";
      s << "\"><title>" << mover << "</title></polyline>";
    }
  }
  // A 10 m scale bar.
  s << "<line x1=\"10\" y1=\"" << h - 12 << "\" x2=\"" << 10 + X(10) - X(0) << "\" y2=\"" << h - 12
    << "\" stroke=\"black\" stroke-width=\"2\"/><text x=\"12\" y=\"" << h - 16
    << "\" font-size=\"11\">10 m</text>";
  for (const auto& d : v["detections"]) {
    const unsigned src = d["sources"].get<unsigned>();
    const char* colour = src == 1 ? "#d62728" : src == 2 ? "#2ca02c" : "#ff7f0e";
    s << "<circle cx=\"" << X(d["x"].get<double>()) << "\" cy=\"" << Y(d["y"].get<double>())
      << "\" r=\"3\" fill=\"" << colour << "\" fill-opacity=\""
      << (d["true"].get<bool>() ? 0.9 : 0.3) << "\"/>";
  }
  s << "<text x=\"8\" y=\"16\" font-size=\"12\">X forward to the right, Y left up the page. "
       "Blue: this vehicle's true path; dashed: the pedestrians' (grey) and the other "
       "vehicle's (violet) true paths; detections: red by itself, green through the other "
       "vehicle only, orange by both (faint: false)</text>";
  s << "</svg>";
  return s.str();
}

}  // namespace

std::string write_campus_outputs(const CampusScenario& sc, const std::filesystem::path& out,
                                 std::uint64_t seed, double wall_time_s,
                                 const std::string& interrupted_by) {
  json vehicles = json::object();
  std::vector<json> raw;
  for (const auto& v : sc.vehicles) {
    raw.push_back(read_json(out / ("vehicle-" + v.name + ".json")));
    vehicles[v.name] = vehicle_metrics(raw.back());
  }
  const std::string lead =
      sc.overtaking_vehicle.empty() ? sc.vehicles[0].name : sc.overtaking_vehicle;
  const json& L = vehicles[lead];
  json m;
  m["scenario"] = sc.name;
  m["seed"] = seed;
  // A run stopped early: the vehicles' own ends (they stop at their next scan, so within one
  // scan period of each other); the shorter is what both saw.
  double sim_time_s = sc.duration_s;
  for (const auto& r : raw)
    sim_time_s = std::min(sim_time_s, r.value("sim_time_s", sc.duration_s));
  m["sim_time_s"] = sim_time_s;
  m["interrupted"] = !interrupted_by.empty();
  m["interrupted_by"] = interrupted_by.empty() ? json(nullptr) : json(interrupted_by);
  m["wall_time_s"] = wall_time_s;
  m["merging_vehicle"] = lead;
  for (const char* k :
       {"merge_translation_error_m", "merge_rotation_error_rad", "merge_converged_after_s",
        "merge_prior_translation_error_m", "merge_prior_rotation_error_rad"})
    m[k] = L.contains(k) ? L[k] : json(nullptr);
  // Moving objects: both vehicles' observations together.
  long single = 0, coop = 0, total = 0, coop_total = 0, st = 0, so = 0, ct = 0, co = 0;
  long hs = 0, hc = 0, ht = 0;
  for (const auto& r : raw) {
    const json& c = r["counts"];
    single += c["single_hits"].get<long>();
    coop += c["coop_hits"].get<long>();
    total += c["total"].get<long>();
    coop_total += c["coop_total"].get<long>();
    st += c["single_true"].get<long>();
    so += c["single_objects"].get<long>();
    ct += c["coop_true"].get<long>();
    co += c["coop_objects"].get<long>();
    hs += c["hidden_single_hits"].get<long>();
    hc += c["hidden_coop_hits"].get<long>();
    ht += c["hidden_total"].get<long>();
  }
  m["moving_objects_recall_single"] = number_or_null(ratio(single, total));
  m["moving_objects_recall_coop"] = number_or_null(ratio(coop, coop_total));
  m["moving_objects_precision_single"] = number_or_null(ratio(st, so));
  m["moving_objects_precision_coop"] = number_or_null(ratio(ct, co));
  m["overtaking_hidden_recall_single"] = number_or_null(ratio(hs, ht));
  m["overtaking_hidden_recall_coop"] = number_or_null(ratio(hc, ht));
  m["overtaking_hidden_observations"] = ht;
  m["vehicles"] = vehicles;
  {
    std::ofstream f{out / "metrics.json"};
    f << m.dump(2) << "\n";
    if (!f) throw std::runtime_error((out / "metrics.json").string() + ": cannot write");
  }

  std::ostringstream html;
  const auto num = [](const json& j) {
    if (j.is_null()) return std::string("–");
    std::ostringstream s;
    s.precision(3);
    s << j.get<double>();
    return s.str();
  };
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>" << sc.name
       << "</title><style>body{font-family:sans-serif;max-width:960px;margin:auto}"
          "td,th{padding:2px 8px;text-align:right}</style></head><body>";
  html << "<h1>" << sc.name << "</h1><p>" << sc.description << " (seed " << seed << ", "
       << m["sim_time_s"].get<double>() << " s simulated in " << num(json(wall_time_s)) << " s"
       << (interrupted_by.empty() ? "" : "; interrupted by " + interrupted_by) << ")</p>";
  html << "<h2>Merging (vehicle " << lead << " aligns the other's map)</h2><table>"
       << "<tr><th>translation error</th><td>" << num(m["merge_translation_error_m"])
       << " m</td></tr><tr><th>rotation error</th><td>" << num(m["merge_rotation_error_rad"])
       << " rad</td></tr><tr><th>GPS prior's error</th><td>"
       << num(m["merge_prior_translation_error_m"]) << " m, "
       << num(m["merge_prior_rotation_error_rad"])
       << " rad</td></tr><tr><th>converged (2 cells, 1°) after</th><td>"
       << num(m["merge_converged_after_s"]) << " s</td></tr></table>";
  html << "<h2>Moving objects</h2><table><tr><th></th><th>alone</th><th>cooperating</th></tr>"
       << "<tr><th>recall (pedestrians within " << sc.detection_radius_m << " m)</th><td>"
       << num(m["moving_objects_recall_single"]) << "</td><td>"
       << num(m["moving_objects_recall_coop"]) << "</td></tr><tr><th>precision</th><td>"
       << num(m["moving_objects_precision_single"]) << "</td><td>"
       << num(m["moving_objects_precision_coop"])
       << "</td></tr><tr><th>hidden pedestrian while overtaking</th><td>"
       << num(m["overtaking_hidden_recall_single"]) << "</td><td>"
       << num(m["overtaking_hidden_recall_coop"]) << "</td></tr></table>";
  for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
    const json& r = raw[i];
    const std::string& n = sc.vehicles[i].name;
    html << "<h2>Vehicle " << n << "</h2>";
    if (r["maps"].contains("overlay_before")) {
      html << "<p>Its map (red) and the other's (green; yellow where they agree), before "
              "merging (GPS prior) and after:</p>"
           << embedded_png(out / r["maps"]["overlay_before"].get<std::string>())
           << embedded_png(out / r["maps"]["overlay_after"].get<std::string>());
    }
    html << "<p>Detections at the exchange times, in its map frame:</p>" << detections_svg(r);
  }
  html << "</body></html>\n";
  std::ofstream f{out / "report.html"};
  f << html.str();
  if (!f) throw std::runtime_error((out / "report.html").string() + ": cannot write");
  return m.dump(2);
}

std::string write_campus_seeds_summary(const CampusScenario& sc, const std::filesystem::path& out,
                                       const std::vector<std::uint64_t>& seeds,
                                       double wall_time_s) {
  static constexpr std::array<const char*, 7> kKeys{
      "moving_objects_precision_coop",   "moving_objects_recall_coop",
      "moving_objects_precision_single", "moving_objects_recall_single",
      "merge_translation_error_m",       "merge_rotation_error_rad",
      "merge_converged_after_s"};
  const double tol_m = 2.0 * sc.grid_resolution_m;
  const double tol_rad = std::numbers::pi / 180.0;
  json per_seed = json::array();
  std::array<double, kKeys.size()> sum{};
  std::array<int, kKeys.size()> count{};
  int within = 0;
  for (const std::uint64_t seed : seeds) {
    const std::string dir = "seed-" + std::to_string(seed);
    const json m = read_json(out / dir / "metrics.json");
    json row{{"seed", seed}, {"out", dir}};
    for (std::size_t k = 0; k < kKeys.size(); ++k) {
      const json& v = m.contains(kKeys[k]) ? m[kKeys[k]] : json(nullptr);
      row[kKeys[k]] = v;
      if (v.is_number()) {
        sum[k] += v.get<double>();
        ++count[k];
      }
    }
    const bool ok = m["merge_translation_error_m"].is_number() &&
                    m["merge_translation_error_m"].get<double>() <= tol_m &&
                    m["merge_rotation_error_rad"].get<double>() <= tol_rad;
    row["merge_within_tolerance"] = ok;
    within += ok ? 1 : 0;
    per_seed.push_back(row);
  }
  json mean = json::object();
  for (std::size_t k = 0; k < kKeys.size(); ++k)
    mean[kKeys[k]] = count[k] > 0 ? json(sum[k] / count[k]) : json(nullptr);
  json m{{"scenario", sc.name},
         {"seeds", seeds},
         {"per_seed", per_seed},
         {"mean", mean},
         {"merge_tolerance", {{"translation_m", tol_m}, {"rotation_rad", tol_rad}}},
         {"merges_within_tolerance", within},
         {"wall_time_s", wall_time_s}};
  {
    std::ofstream f{out / "metrics.json"};
    f << m.dump(2) << "\n";
    if (!f) throw std::runtime_error((out / "metrics.json").string() + ": cannot write");
  }
  const auto num = [](const json& j) {
    if (!j.is_number()) return std::string("–");
    std::ostringstream t;
    t.precision(3);
    t << j.get<double>();
    return t.str();
  };
  std::ostringstream html;
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>" << sc.name
       << ", seeds</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
          "td,th{padding:2px 8px;text-align:right}</style></head><body>";
  html << "<h1>" << sc.name << " over " << seeds.size() << " seeds</h1><p>" << sc.description
       << ". Merges within two cells (" << tol_m << " m) and 1&deg; at the end: " << within
       << " of " << seeds.size() << ". Recall counts the moving pedestrians within "
       << sc.detection_radius_m << " m that a laser sees (docs/run-outputs.md).</p>";
  html << "<table><tr><th>seed</th><th>precision (coop)</th><th>recall (coop)</th>"
          "<th>precision (alone)</th><th>recall (alone)</th><th>merge error (m)</th>"
          "<th>merge error (rad)</th><th>converged after (s)</th></tr>";
  const auto cells = [&](const json& row) {
    for (const char* k : kKeys)
      html << "<td>" << num(row[k]) << "</td>";
  };
  for (const auto& row : per_seed) {
    html << "<tr><td><a href=\"" << row["out"].get<std::string>() << "/report.html\">"
         << row["seed"].get<std::uint64_t>() << "</a></td>";
    cells(row);
    html << "</tr>";
  }
  html << "<tr><th>mean</th>";
  cells(mean);
  html << "</tr></table></body></html>\n";
  std::ofstream f{out / "report.html"};
  f << html.str();
  if (!f) throw std::runtime_error((out / "report.html").string() + ": cannot write");
  return m.dump(2);
}

}  // namespace vergence::sim
