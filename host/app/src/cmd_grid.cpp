// vergence grid slam LOG --out DIR: the local maximum-likelihood scan-matching SLAM of Li &
// Nashashibi §II-A on a recorded laser log — a CARMEN log of the public 2D datasets or an MCAP
// recording (sensor_msgs/LaserScan + nav_msgs/Odometry) — written as map.yaml + map.pgm
// (map_server), trajectory.tum (one pose per scan, at the scan's own time), odometry.tum,
// metrics.json and report.html (the map with both paths). Nothing is written until the run
// ended; a log that cannot be used is refused before anything runs.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "vergence/app/cli_checks.hpp"
#include "vergence/app/command.hpp"
#include "vergence/app/console.hpp"
#include "vergence/common/base64.hpp"
#include "vergence/common/read_file.hpp"
#include "vergence/coop/log_topics.hpp"
#include "vergence/grid/genetic_merger.hpp"
#include "vergence/grid/laser_log.hpp"
#include "vergence/grid/log_slam.hpp"
#include "vergence/grid/map_io.hpp"
#include "vergence/grid/map_merge.hpp"
#include "vergence/record/reader.hpp"
#include "vergence/record/replay_options.hpp"
#include "vergence/record/stream_reader.hpp"

namespace {

namespace app = vergence::app;
namespace grid = vergence::grid;
namespace fs = std::filesystem;
using json = nlohmann::json;

struct SlamArgs {
  std::string log;
  std::string out;
  std::string laser;
  std::string scan_topic, odom_topic;
  std::string write_carmen;  // the log as read, as CARMEN text (an MCAP recording for CARMEN tools)
  double resolution_m = 0.1;
  double max_range_m = 81.0;
  bool realtime = false;
  bool progress = false;
};

std::atomic<int> g_stop{0};
extern "C" void on_stop(int sig) {
  g_stop = sig;
}

bool is_mcap(const fs::path& file) {
  std::ifstream in{file, std::ios::binary};
  char magic[8] = {};
  in.read(magic, sizeof magic);
  return in.gcount() == 8 && std::string_view{magic, 8} == std::string_view{"\x89MCAP0\r\n", 8};
}

grid::LaserLog read_log(const SlamArgs& a, std::string& format) {
  const fs::path file{a.log};
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    throw app::usage_error(a.log + ": not a file (a CARMEN log or an MCAP recording)");
  try {
    if (is_mcap(file)) {
      format = "mcap";
      const vergence::record::Reader reader{a.log};
      vergence::coop::LaserLogBuilder builder{a.log, {a.scan_topic, a.odom_topic, {}}};
      (void)vergence::record::read_stream(
          reader, {}, [&builder](const vergence::topics::Message& m) { builder.add(m); });
      return builder.finish();
    }
    const vergence::common::FileText head =
        vergence::common::read_file_bounded(file, std::uintmax_t{4} << 30U);
    if (!head.ok) throw app::usage_error(a.log + ": " + head.error);
    if (!grid::looks_like_carmen(head.text))
      throw app::usage_error(a.log +
                             ": neither an MCAP recording nor a CARMEN log (its first line is no "
                             "CARMEN message: ODOM, FLASER, ROBOTLASER1, ... or a # comment)");
    format = "carmen";
    grid::CarmenOptions o;
    o.laser = a.laser;
    o.flaser_max_range_m = a.max_range_m;
    return grid::parse_carmen_log(head.text, a.log, o);
  } catch (const app::CommandError&) {
    throw;
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
}

double path_length(const std::vector<grid::TimedPose>& path) {
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i)
    s += std::hypot(path[i].pose.x - path[i - 1].pose.x, path[i].pose.y - path[i - 1].pose.y);
  return s;
}

// The map (the part of it that is known) with the scan-matched path in red and the odometry's in
// blue, as PNG bytes.
std::string map_png(const grid::OccupancyGrid& map, const grid::LogSlamResult& r) {
  int x0 = map.width(), y0 = map.height(), x1 = -1, y1 = -1;
  for (int y = 0; y < map.height(); ++y)
    for (int x = 0; x < map.width(); ++x)
      if (map.is_known(x, y)) {
        x0 = std::min(x0, x);
        y0 = std::min(y0, y);
        x1 = std::max(x1, x);
        y1 = std::max(y1, y);
      }
  if (x1 < 0) x0 = y0 = 0, x1 = map.width() - 1, y1 = map.height() - 1;
  const int margin = 10;
  x0 = std::max(0, x0 - margin);
  y0 = std::max(0, y0 - margin);
  x1 = std::min(map.width() - 1, x1 + margin);
  y1 = std::min(map.height() - 1, y1 + margin);
  cv::Mat img(y1 - y0 + 1, x1 - x0 + 1, CV_8UC3);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const auto v = static_cast<std::uint8_t>(
          map.is_known(x, y) ? std::lround(255.0 * (1.0 - map.probability(x, y))) : 205);
      img.at<cv::Vec3b>(y1 - y, x - x0) = {v, v, v};  // row 0 is the top: y up
    }
  const auto polyline = [&](const std::vector<grid::TimedPose>& path, const cv::Scalar& colour) {
    std::vector<cv::Point> pts;
    for (const auto& p : path) {
      const Eigen::Vector2d g = map.map_to_grid(p.pose.translation());
      pts.emplace_back(static_cast<int>(g.x()) - x0, y1 - static_cast<int>(g.y()));
    }
    if (pts.size() > 1) cv::polylines(img, pts, false, colour, 1, cv::LINE_AA);
  };
  polyline(r.odometry, {200, 90, 30});
  polyline(r.trajectory, {30, 30, 220});
  std::vector<std::uint8_t> png;
  cv::imencode(".png", img, png);
  return {png.begin(), png.end()};
}

std::string report_html(const json& m, const std::string& png) {
  std::string rows;
  for (const char* k : {"log", "format", "laser", "scans", "odometry_messages", "gps_fixes",
                        "skipped_lines", "duration_s", "path_length_m", "odometry_path_length_m",
                        "end_from_odometry_m", "scans_per_second"}) {
    if (!m.contains(k)) continue;
    rows += "<tr><th>" + std::string{k} + "</th><td>" + m[k].dump() + "</td></tr>\n";
  }
  return "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>vergence grid slam: " +
         m["log"].get<std::string>() +
         "</title>\n<style>body{font-family:sans-serif;margin:2em}th{text-align:left;padding-right:"
         "1em}</style></head><body>\n<h1>Local SLAM of a laser log</h1>\n<p>The map (" +
         std::to_string(m["map"]["resolution_m"].get<double>()) +
         " m cells; black occupied, white free, grey unknown) with the scan-matched path "
         "(<span style=\"color:#dc1e1e\">red</span>) and the odometry's from the same start "
         "(<span style=\"color:#1e5ac8\">blue</span>).</p>\n<img alt=\"map\" "
         "src=\"data:image/png;base64," +
         vergence::common::base64(png) +
         "\" style=\"max-width:100%;image-rendering:pixelated\">\n<table>\n" + rows +
         "</table>\n</body></html>\n";
}

void run_slam(const SlamArgs& a) {
  auto& console = app::Console::err();
  std::string format;
  grid::LaserLog log = read_log(a, format);
  try {
    grid::check_laser_log(log);
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  if (log.skipped > 0) {
    console.message("grid slam: %s: %zu lines skipped that do not parse; the first:", a.log.c_str(),
                    log.skipped);
    for (const auto& e : log.skipped_examples)
      console.message("  %s", e.c_str());
  }
  if (!a.write_carmen.empty()) {
    std::ofstream out{a.write_carmen};
    out << grid::carmen_text(log);
    if (!out) throw app::usage_error("--write-carmen " + a.write_carmen + ": cannot be written");
    console.message("grid slam: the log as CARMEN: %s (%zu scans, %zu odometry messages)",
                    a.write_carmen.c_str(), log.scans.size(), log.odometry.size());
  }
  // The output folder before the run: one that cannot be written fails now, not at the end.
  try {
    fs::create_directories(a.out);
    const fs::path probe = fs::path{a.out} / ".vergence-write-test";
    std::ofstream{probe} << "";
    if (!fs::exists(probe)) throw std::runtime_error{"cannot write into it"};
    fs::remove(probe);
  } catch (const std::exception& e) {
    throw app::usage_error("--out " + a.out + ": " + e.what());
  }
  console.message(
      "grid slam: %s (%s): %zu %s scans over %.1f s, %zu odometry messages%s", a.log.c_str(),
      format.c_str(), log.scans.size(), log.laser.c_str(),
      log.scans.back().t_s - log.scans.front().t_s, log.odometry.size(),
      log.fixes.empty() ? "" : (", " + std::to_string(log.fixes.size()) + " GPS fixes").c_str());
  grid::LogSlamOptions o;
  o.mapper.resolution_m = a.resolution_m;
  std::optional<vergence::record::Pacer> pacer;
  if (a.realtime) pacer.emplace(0.0);
  const double t0 = log.scans.front().t_s;
  const auto wall0 = std::chrono::steady_clock::now();
  o.progress = [&](std::size_t done, std::size_t total) {
    if (pacer) pacer->at(log.scans[done - 1].t_s - t0);
    if (!a.progress || (done % 50 != 0 && done != total)) return;
    const int width = 30;
    const int filled = static_cast<int>(width * done / total);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    char line[160];
    std::snprintf(line, sizeof line, "grid slam: [%s%s] %zu/%zu scans  %.0f scans/s",
                  std::string(static_cast<std::size_t>(filled), '#').c_str(),
                  std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), done, total,
                  wall > 0.0 ? static_cast<double>(done) / wall : 0.0);
    console.status(line);
  };
  g_stop = 0;
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  o.stop_requested = [] { return g_stop != 0; };
  const grid::LogSlamResult r = grid::run_log_slam(log, o);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  console.end_status();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  json m;
  m["log"] = a.log;
  m["format"] = format;
  m["laser"] = log.laser;
  if (!log.scans.empty()) {
    const auto& mount = log.scans.front().laser_in_robot;
    m["laser_mount"] = {
        {"x_m", mount.x}, {"y_m", mount.y}, {"yaw_rad", mount.theta}, {"source", log.mount_source}};
  }
  m["scans"] = r.scans;
  m["scans_in_log"] = log.scans.size();
  m["odometry_messages"] = log.odometry.size();
  m["gps_fixes"] = log.fixes.size();
  m["skipped_lines"] = log.skipped;
  m["scans_without_odometry"] = r.scans_without_odometry;
  m["duration_s"] = r.trajectory.empty() ? 0.0 : r.trajectory.back().t_s - r.trajectory.front().t_s;
  m["path_length_m"] = path_length(r.trajectory);
  m["odometry_path_length_m"] = path_length(r.odometry);
  if (!r.trajectory.empty() && !r.odometry.empty())
    m["end_from_odometry_m"] = std::hypot(r.trajectory.back().pose.x - r.odometry.back().pose.x,
                                          r.trajectory.back().pose.y - r.odometry.back().pose.y);
  m["map"] = {{"width_cells", r.map.width()},
              {"height_cells", r.map.height()},
              {"resolution_m", r.map.resolution_m()}};
  if (r.datum) {
    m["gps"] = {{"datum",
                 {{"latitude_deg", r.datum->latitude_deg},
                  {"longitude_deg", r.datum->longitude_deg},
                  {"altitude_m", r.datum->altitude_m}}},
                {"fixes", r.gps_fixes.size()},
                {"fixes_gated", r.gps_fixes_gated},
                {"track_poses", r.gps_track.size()},
                {"track_starts_s", r.gps_track.empty() ? -1.0 : r.gps_track.front().t_s}};
  }
  m["stopped"] = r.stopped;
  m["wall_time_s"] = wall;
  m["scans_per_second"] = wall > 0.0 ? static_cast<double>(r.scans) / wall : 0.0;
  try {
    const fs::path out{a.out};
    grid::save_map(r.map, out / "map.yaml");
    grid::save_tum(
        r.trajectory, out / "trajectory.tum",
        "vergence grid slam " + a.log + ": the scan-matched pose at each scan (map frame)");
    grid::save_tum(r.odometry, out / "odometry.tum",
                   "vergence grid slam " + a.log + ": the odometry alone, from the same start");
    if (r.datum) {
      char datum[96];
      std::snprintf(datum, sizeof datum, "%.9f, %.9f, %.3f m", r.datum->latitude_deg,
                    r.datum->longitude_deg, r.datum->altitude_m);
      grid::save_tum(
          r.gps_fixes, out / "gps_fixes.tum",
          "vergence grid slam " + a.log + ": the GPS fixes, x east, y north (m) of " + datum);
      grid::save_tum(
          r.gps_track, out / "gps_track.tum",
          "vergence grid slam " + a.log + ": the GPS EKF (§II-B), x east, y north (m) of " + datum);
    }
    std::ofstream{out / "metrics.json"} << m.dump(2) << "\n";
    std::ofstream{out / "report.html"} << report_html(m, map_png(r.map, r));
  } catch (const std::exception& e) {
    throw app::job_error(std::string{"--out: "} + e.what());
  }
  std::printf(
      "grid slam: %zu scans%s in %.1f s (%.0f scans/s); outputs in %s (report: %s/report.html)\n",
      r.scans, r.stopped ? " (stopped)" : "", wall, m["scans_per_second"].get<double>(),
      a.out.c_str(), a.out.c_str());
  if (r.stopped) throw app::CommandError{"grid slam: interrupted; what was built is written", 130};
}

// --- grid merge-logs ------------------------------------------------------------------------

struct MergeLogsArgs {
  SlamArgs a, b;  // the two logs, with the reading options both take
  std::string out;
  std::string init;  // X,Y,THETA: the prior pose of B's map in A's, else GPS, else 0,0,0
  std::uint64_t seed = 1;
};

std::optional<grid::Pose2> parse_pose(const std::string& text) {
  double x = 0, y = 0, th = 0;
  char c1 = 0, c2 = 0;
  std::istringstream in{text};
  if (!(in >> x >> c1 >> y >> c2 >> th) || c1 != ',' || c2 != ',' || !in.eof() ||
      !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(th))
    return std::nullopt;
  return grid::Pose2{x, y, th};
}

// A map frame in the GPS frame: the EKF's pose composed with the inverse of the scan-matched
// pose at the same scan (the last one tracked).
std::optional<grid::Pose2> map_in_gps(const grid::LogSlamResult& r) {
  if (r.gps_track.empty()) return std::nullopt;
  const grid::TimedPose& g = r.gps_track.back();
  for (auto it = r.trajectory.rbegin(); it != r.trajectory.rend(); ++it)
    if (it->t_s == g.t_s) return g.pose.compose(it->pose.inverse());
  return std::nullopt;
}

void run_merge_logs(MergeLogsArgs args) {
  auto& console = app::Console::err();
  std::optional<grid::Pose2> init;
  if (!args.init.empty()) {
    init = parse_pose(args.init);
    if (!init) throw app::usage_error("--init " + args.init + ": expected X,Y,THETA (m, m, rad)");
  }
  args.a.out = args.b.out = args.out;
  std::string format_a, format_b;
  grid::LaserLog log_a = read_log(args.a, format_a);
  grid::LaserLog log_b = read_log(args.b, format_b);
  try {
    grid::check_laser_log(log_a);
    grid::check_laser_log(log_b);
    fs::create_directories(args.out);
  } catch (const std::exception& e) {
    throw app::usage_error(e.what());
  }
  grid::LogSlamOptions o;
  o.mapper.resolution_m = args.a.resolution_m;
  const grid::LogSlamResult a = grid::run_log_slam(log_a, o);
  // B's fixes on A's tangent plane: both EKFs in one frame, so that they give the prior.
  grid::LogSlamOptions ob = o;
  ob.datum = a.datum;
  const grid::LogSlamResult b = grid::run_log_slam(log_b, ob);
  console.message("grid merge-logs: %s: %zu scans, %s: %zu scans", args.a.log.c_str(), a.scans,
                  args.b.log.c_str(), b.scans);
  grid::Pose2 prior{};
  std::string prior_from = "none (0, 0, 0)";
  if (init) {
    prior = *init;
    prior_from = "--init";
  } else if (const auto ga = map_in_gps(a), gb = map_in_gps(b); ga && gb) {
    prior = ga->inverse().compose(*gb);
    prior_from = "gps";
  }
  grid::GeneticMergerOptions ga;
  ga.seed = args.seed;
  if (!grid::merge_extent_bound(a.map, b.map, prior, ga.init_spread_xy_m).fits())
    throw app::usage_error("the two maps merged could be too large (" + args.a.log + ", " +
                           args.b.log + "): a coarser --resolution");
  const auto t0 = std::chrono::steady_clock::now();
  const grid::GeneticResult r = grid::merge_maps(a.map, b.map, prior, ga);
  const double time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json j = {{"a", args.a.log},
                  {"b", args.b.log},
                  {"x", r.b_in_a.x},
                  {"y", r.b_in_a.y},
                  {"theta", r.b_in_a.theta},
                  {"score", r.score},
                  {"objective", "robust"},
                  {"paper_score", r.paper_score},
                  {"prior", {{"x", prior.x}, {"y", prior.y}, {"theta", prior.theta}}},
                  {"prior_from", prior_from},
                  {"generations", r.generations},
                  {"evaluations", r.evaluations},
                  {"time_s", time_s},
                  {"scans_a", a.scans},
                  {"scans_b", b.scans}};
  try {
    const fs::path out{args.out};
    grid::save_map(a.map, out / "map-a.yaml");
    grid::save_map(b.map, out / "map-b.yaml");
    grid::save_map(grid::merge_grids(a.map, b.map, r.b_in_a), out / "merged.yaml");
    grid::save_tum(a.trajectory, out / "trajectory-a.tum",
                   "vergence grid merge-logs: " + args.a.log);
    grid::save_tum(b.trajectory, out / "trajectory-b.tum",
                   "vergence grid merge-logs: " + args.b.log);
    if (!cv::imwrite((out / "overlay.png").string(),
                     grid::overlay_before_after(a.map, b.map, prior, r.b_in_a)))
      throw std::runtime_error{"overlay.png cannot be written"};
    std::ofstream{out / "merge.json"} << j.dump(2) << "\n";
  } catch (const std::exception& e) {
    throw app::job_error(std::string{"--out: "} + e.what());
  }
  std::printf(
      "grid merge-logs: B's map in A's: x = %.3f m, y = %.3f m, theta = %.4f rad (prior from %s), "
      "score %.4f, %.2f s; outputs in %s\n",
      r.b_in_a.x, r.b_in_a.y, r.b_in_a.theta, prior_from.c_str(), r.score, time_s,
      args.out.c_str());
}

const vergence::app::CommandRegistration reg{
    "grid", [](CLI::App& top) {
      auto* g = top.add_subcommand(
          "grid", "The grid half (Li & Nashashibi 2012) on recorded data: laser logs to maps");
      g->require_subcommand(1);
      auto args = std::make_shared<SlamArgs>();
      auto* c = g->add_subcommand(
          "slam",
          "Build the map of a laser log with the local scan-matching SLAM (§II-A): map.yaml + "
          "map.pgm, trajectory.tum, odometry.tum, metrics.json, report.html");
      c->add_option("LOG", args->log,
                    "a CARMEN log (ODOM, FLASER/RLASER, RAWLASER1..4, ROBOTLASER1..2 lines) or an "
                    "MCAP recording (sensor_msgs/LaserScan + nav_msgs/Odometry)")
          ->required();
      c->add_option("--out", args->out, "output directory")->required();
      c->add_option("--laser", args->laser,
                    "CARMEN: the laser message to read (default: the first of ROBOTLASER1, "
                    "FLASER, RAWLASER1 the log holds)");
      c->add_option("--scan-topic", args->scan_topic,
                    "MCAP: the LaserScan topic (default: the first LaserScan topic)");
      c->add_option("--odom-topic", args->odom_topic,
                    "MCAP: the Odometry topic (default: the first Odometry topic)");
      c->add_option("--resolution", args->resolution_m, "the map's cell size, m")
          ->capture_default_str()
          ->check(CLI::Range(0.02, 2.0));
      c->add_option("--max-range", args->max_range_m,
                    "CARMEN FLASER/RLASER: the laser's range, m (readings at or beyond it are "
                    "free space, not obstacles; the newer messages state their own)")
          ->capture_default_str()
          ->check(CLI::Range(1.0, 1000.0));
      c->add_option("--write-carmen", args->write_carmen,
                    "also write the log as read as a CARMEN log (ROBOTLASER1 and ODOM lines, "
                    "numbers exact): an MCAP recording for CARMEN tools");
      c->add_flag("--realtime", args->realtime, "pace the scans to the log's own times");
      c->add_flag("--progress", args->progress, "a progress bar on stderr");
      c->callback([args] { run_slam(*args); });

      auto margs = std::make_shared<MergeLogsArgs>();
      auto* m = g->add_subcommand(
          "merge-logs",
          "Build the local maps of two laser logs (§II-A) and merge them with the dynamic GA "
          "(§III): merged.yaml, both maps, the pose of B's map in A's (merge.json), overlay.png");
      m->add_option("A", margs->a.log, "the first log (CARMEN or MCAP): the reference")->required();
      m->add_option("B", margs->b.log, "the second log")->required();
      m->add_option("--out", margs->out, "output directory")->required();
      m->add_option("--init", margs->init,
                    "prior pose of B's map in A's, X,Y,THETA (m, m, rad); default: from both logs' "
                    "GPS when they have it, else 0,0,0; searched ±30 m, ±30° around it");
      m->add_option("--resolution", margs->a.resolution_m, "the maps' cell size, m")
          ->capture_default_str()
          ->check(CLI::Range(0.02, 2.0));
      m->add_option("--seed", margs->seed, "random seed of the genetic algorithm")
          ->capture_default_str()
          ->check(vergence::app::unsigned_integer());
      m->callback([margs] {
        margs->b.resolution_m = margs->a.resolution_m;
        run_merge_logs(*margs);
      });
    }};

}  // namespace
