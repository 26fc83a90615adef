#include "vergence/grid/laser_log.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "vergence/common/read_file.hpp"

namespace vergence::grid {
namespace {

constexpr std::size_t kTrailer = 3;  // ipc_timestamp ipc_hostname logger_timestamp
constexpr std::size_t kExamples = 5;
constexpr double kMaxPlausibleMount_m = 2.0;

std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r'))
      ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r')
      ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

// A line that does not parse, and why.
struct Bad {
  std::string why;
};

double number(std::string_view t, const char* what) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc{} || end != t.data() + t.size() || !std::isfinite(v))
    throw Bad{std::string{what} + " '" + std::string{t} + "' is not a number"};
  return v;
}

std::size_t count(std::string_view t, const char* what, std::size_t max) {
  std::size_t v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc{} || end != t.data() + t.size() || v > max)
    throw Bad{std::string{what} + " '" + std::string{t} + "' is not a count up to " +
              std::to_string(max)};
  return v;
}

void expect_tokens(const std::vector<std::string_view>& t, std::size_t want, const char* layout) {
  if (t.size() != want)
    throw Bad{std::to_string(t.size()) + " fields where " + layout + " has " +
              std::to_string(want)};
}

std::vector<float> ranges_of(const std::vector<std::string_view>& t, std::size_t first,
                             std::size_t n) {
  std::vector<float> r(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string_view tok = t[first + i];
    // "inf" is no return, as a reading at the maximum range is (a log converted from ROS).
    if (tok == "inf" || tok == "+inf") {
      r[i] = std::numeric_limits<float>::infinity();
      continue;
    }
    const double v = number(tok, "a range");
    if (v < 0.0) throw Bad{"a negative range " + std::string{tok}};
    r[i] = static_cast<float>(v);
  }
  return r;
}

Pose2 pose_at(const std::vector<std::string_view>& t, std::size_t first, const char* what) {
  return {number(t[first], what), number(t[first + 1], what),
          wrap_angle(number(t[first + 2], what))};
}

double stamp_of(const std::vector<std::string_view>& t) {
  return number(t[t.size() - kTrailer], "the timestamp");
}

// The laser's mount from the message's laser pose and robot pose. A laser pose in another frame
// than the odometry (a log written with localisation running) gives no plausible mount: none.
Pose2 mount_of(const Pose2& robot, const Pose2& laser) {
  const Pose2 m = robot.between(laser);
  if (std::hypot(m.x, m.y) > kMaxPlausibleMount_m) return {};
  return m;
}

// FLASER / RLASER: n ranges over 180°, from −90° (the laser's own frame; RLASER's pose turns it
// backwards). An odd count has a beam at both ends (181: 1°), an even one does not (180: 1°).
LogScan old_laser(const std::vector<std::string_view>& t, const CarmenOptions& o) {
  if (t.size() < 2) throw Bad{"no reading count"};
  const std::size_t n = count(t[1], "the reading count", 100000);
  expect_tokens(t, 2 + n + 6 + kTrailer, "n, n ranges, laser and odometry poses, the trailer");
  LogScan s;
  s.ranges_m = ranges_of(t, 2, n);
  const Pose2 laser = pose_at(t, 2 + n, "the laser pose");
  const Pose2 robot = pose_at(t, 2 + n + 3, "the odometry pose");
  s.odometry = robot;
  s.laser_in_robot = mount_of(robot, laser);
  s.angle_min_rad = -std::numbers::pi / 2.0;
  s.angle_increment_rad =
      n < 2 ? 0.0 : std::numbers::pi / static_cast<double>(n % 2 == 1 ? n - 1 : n);
  s.max_range_m = o.flaser_max_range_m;
  s.t_s = stamp_of(t);
  return s;
}

// The configuration every new laser message starts with, and its n ranges (from token 9).
LogScan new_laser_head(const std::vector<std::string_view>& t, std::size_t& n) {
  if (t.size() < 9) throw Bad{"a laser configuration of " + std::to_string(t.size()) + " fields"};
  LogScan s;
  s.angle_min_rad = number(t[2], "the start angle");
  (void)number(t[3], "the field of view");
  s.angle_increment_rad = number(t[4], "the angular resolution");
  s.max_range_m = number(t[5], "the maximum range");
  if (!(s.max_range_m > 0.0)) throw Bad{"a maximum range of " + std::string{t[5]}};
  n = count(t[8], "the reading count", 100000);
  if (t.size() < 9 + n + kTrailer)
    throw Bad{std::to_string(t.size()) + " fields for " + std::to_string(n) + " readings"};
  s.ranges_m = ranges_of(t, 9, n);
  return s;
}

LogScan raw_laser(const std::vector<std::string_view>& t) {
  std::size_t n = 0;
  LogScan s = new_laser_head(t, n);
  const std::size_t remissions = count(t[9 + n], "the remission count", 100000);
  expect_tokens(t, 9 + n + 1 + remissions + kTrailer,
                "the configuration, n ranges, the remissions, the trailer");
  s.t_s = stamp_of(t);
  return s;
}

LogScan robot_laser(const std::vector<std::string_view>& t) {
  std::size_t n = 0;
  LogScan s = new_laser_head(t, n);
  // After the ranges: [n_remissions remissions...] then 6 pose numbers, tv rv forward_safety
  // side_safety [turn_axis] and the trailer: 13 or 14 fields without remissions.
  std::size_t at = 9 + n;
  const std::size_t rest = t.size() - at;
  if (rest != 13 && rest != 14) {
    const std::size_t remissions = count(t[at], "the remission count", 100000);
    at += 1 + remissions;
    if (t.size() < at || (t.size() - at != 13 && t.size() - at != 14))
      throw Bad{std::to_string(t.size()) + " fields: not a ROBOTLASER of " + std::to_string(n) +
                " readings"};
  }
  const Pose2 laser = pose_at(t, at, "the laser pose");
  const Pose2 robot = pose_at(t, at + 3, "the robot pose");
  s.odometry = robot;
  s.laser_in_robot = mount_of(robot, laser);
  s.t_s = stamp_of(t);
  return s;
}

LogOdometry odom(const std::vector<std::string_view>& t) {
  expect_tokens(t, 7 + kTrailer, "ODOM x y theta tv rv accel and the trailer");
  return {stamp_of(t), pose_at(t, 1, "the pose")};
}

// NMEA's ddmm.mmmm, or decimal degrees where the value cannot be that.
double degrees_of(double v, double limit) {
  if (std::abs(v) <= limit) return v;
  const double a = std::abs(v);
  const double d = std::floor(a / 100.0) + std::fmod(a, 100.0) / 60.0;
  return v < 0.0 ? -d : d;
}

std::optional<LogFix> gga(const std::vector<std::string_view>& t, const CarmenOptions& o) {
  expect_tokens(t, 15 + kTrailer, "NMEAGGA's 14 fields and the trailer");
  const int quality = static_cast<int>(number(t[7], "the fix quality"));
  if (quality < 1) return std::nullopt;  // no fix
  LogFix f;
  f.t_s = stamp_of(t);
  double lat = degrees_of(number(t[3], "the latitude"), 90.0);
  double lon = degrees_of(number(t[5], "the longitude"), 180.0);
  if (t[4] == "S" || t[4] == "s") lat = -lat;
  if (t[6] == "W" || t[6] == "w") lon = -lon;
  f.where = {lat, lon, number(t[11], "the altitude")};
  if (const std::string why = check_geo_point(f.where); !why.empty()) throw Bad{why};
  const double hdop = number(t[9], "the HDOP");
  f.sigma_m = hdop > 0.0 ? hdop * o.uere_m : o.uere_m;
  return f;
}

bool is_laser(std::string_view name) {
  return name == "FLASER" || name == "RLASER" || name.starts_with("RAWLASER") ||
         name.starts_with("ROBOTLASER");
}

}  // namespace

LaserLog parse_carmen_log(std::string_view text, const std::string& file,
                          const CarmenOptions& options) {
  LaserLog log;
  log.file = file;
  // The laser to read: the option's, or the first of the preferred front lasers present.
  std::string laser = options.laser;
  if (laser.empty()) {
    for (const char* name : {"ROBOTLASER1", "FLASER", "RAWLASER1"}) {
      const std::string head = std::string{name} + " ";
      if (text.starts_with(head) || text.find("\n" + head) != std::string_view::npos) {
        laser = name;
        break;
      }
    }
  }
  log.laser = laser;
  // FLASER, RLASER and ROBOTLASER lines carry the laser's pose and the robot's: its mount.
  if (!laser.empty() && !laser.starts_with("RAWLASER")) log.mount_source = laser;
  std::size_t at = 0;
  std::size_t line_no = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view line = text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    ++log.lines;
    const std::vector<std::string_view> t = tokens_of(line);
    if (t.empty() || t[0].starts_with("#")) continue;
    const std::string name{t[0]};
    ++log.messages[name];
    try {
      if (name == laser) {
        LogScan s = name == "FLASER" || name == "RLASER" ? old_laser(t, options)
                    : name.starts_with("RAWLASER")       ? raw_laser(t)
                                                         : robot_laser(t);
        log.scans.push_back(std::move(s));
      } else if (name == "ODOM") {
        log.odometry.push_back(odom(t));
      } else if (name == "NMEAGGA") {
        if (auto f = gga(t, options)) log.fixes.push_back(*f);
      }  // another laser than the one read, and every other message: counted only
    } catch (const Bad& b) {
      ++log.skipped;
      if (log.skipped_examples.size() < kExamples)
        log.skipped_examples.push_back(file + ":" + std::to_string(line_no) + ": " + name + ": " +
                                       b.why);
    }
  }
  if (laser.empty() || log.messages.find(laser) == log.messages.end()) {
    std::string seen;
    for (const auto& [n, c] : log.messages)
      seen += (seen.empty() ? "" : ", ") + n + " " + std::to_string(c);
    throw LaserLogError{
        file + ": " +
        (laser.empty() ? std::string{"no laser messages"} : "no " + laser + " messages") +
        " (FLASER, RLASER, RAWLASER1..4 or ROBOTLASER1..2); the log holds " +
        (seen.empty() ? std::string{"no messages"} : seen)};
  }
  return log;
}

LaserLog load_carmen_log(const std::filesystem::path& file, const CarmenOptions& options) {
  const common::FileText text = common::read_file_bounded(file, std::uintmax_t{4} << 30U);
  if (!text.ok) throw LaserLogError{file.string() + ": " + text.error};
  return parse_carmen_log(text.text, file.string(), options);
}

bool looks_like_carmen(std::string_view head) {
  std::size_t at = 0;
  while (at < head.size()) {
    const std::size_t end = std::min(head.find('\n', at), head.size());
    const std::vector<std::string_view> t = tokens_of(head.substr(at, end - at));
    at = end + 1;
    if (t.empty()) continue;
    if (t[0].starts_with("#")) return true;
    static constexpr std::array<std::string_view, 7> kNames{"PARAM", "SYNC",   "ODOM",  "TRUEPOS",
                                                            "NMEA",  "FLASER", "RLASER"};
    if (is_laser(t[0])) return true;
    for (const std::string_view n : kNames)
      if (t[0].starts_with(n)) return true;
    return false;
  }
  return false;
}

std::string carmen_text(const LaserLog& log) {
  std::string out = "# CARMEN Logfile, written by vergence from " + log.file + "\n";
  char num[40];
  const auto put = [&](double v) {
    std::snprintf(num, sizeof num, " %.17g", v);
    out += num;
  };
  const auto put_float = [&](float v) {
    std::snprintf(num, sizeof num, " %.9g", static_cast<double>(v));
    out += num;
  };
  const auto pose = [&](const Pose2& p) {
    put(p.x);
    put(p.y);
    put(p.theta);
  };
  const auto trailer = [&](double t) {
    put(t);
    out += " vergence";
    put(t);
    out += "\n";
  };
  std::size_t o = 0;
  const auto odometry_until = [&](double t) {
    for (; o < log.odometry.size() && log.odometry[o].t_s <= t; ++o) {
      out += "ODOM";
      pose(log.odometry[o].pose);
      out += " 0 0 0";
      trailer(log.odometry[o].t_s);
    }
  };
  for (const LogScan& s : log.scans) {
    odometry_until(s.t_s);
    const Pose2 robot = odometry_at(log, s).value_or(Pose2{});
    const double fov = s.ranges_m.empty()
                           ? 0.0
                           : s.angle_increment_rad * static_cast<double>(s.ranges_m.size() - 1);
    out += "ROBOTLASER1 0";
    put(s.angle_min_rad);
    put(fov);
    put(s.angle_increment_rad);
    put(s.max_range_m);
    out += " 0 0 " + std::to_string(s.ranges_m.size());
    for (const float r : s.ranges_m)  // no return (inf, NaN) as CARMEN writes it: the maximum
      put_float(std::isfinite(r) ? r : static_cast<float>(s.max_range_m));
    out += " 0";  // no remissions
    pose(robot.compose(s.laser_in_robot));
    pose(robot);
    out += " 0 0 0 0 0";
    trailer(s.t_s);
  }
  odometry_until(std::numeric_limits<double>::infinity());
  return out;
}

void check_laser_log(const LaserLog& log) {
  if (log.scans.empty())
    throw LaserLogError{
        log.file + ": no " + log.laser + " scan parsed (all its lines were malformed: " +
        (log.skipped_examples.empty() ? std::string{"none read"} : log.skipped_examples.front()) +
        ")"};
  const auto went_back = [&](const char* what, std::size_t i, double t, double before) {
    char text[160];
    std::snprintf(text, sizeof text, "%s %zu at %.6f s is before the one before it (%.6f s)", what,
                  i, t, before);
    throw LaserLogError{log.file + ": " + text + ": the log's timestamps go back"};
  };
  for (std::size_t i = 1; i < log.scans.size(); ++i)
    if (log.scans[i].t_s < log.scans[i - 1].t_s)
      went_back((log.laser + " scan").c_str(), i, log.scans[i].t_s, log.scans[i - 1].t_s);
  for (std::size_t i = 1; i < log.odometry.size(); ++i)
    if (log.odometry[i].t_s < log.odometry[i - 1].t_s)
      went_back("odometry message", i, log.odometry[i].t_s, log.odometry[i - 1].t_s);
}

std::optional<Pose2> odometry_at(const LaserLog& log, const LogScan& scan) {
  if (scan.odometry) return scan.odometry;
  const auto& o = log.odometry;
  if (o.empty()) return std::nullopt;
  const auto after = std::lower_bound(o.begin(), o.end(), scan.t_s,
                                      [](const LogOdometry& m, double t) { return m.t_s < t; });
  if (after == o.begin()) return o.front().pose;
  if (after == o.end()) return o.back().pose;
  const LogOdometry& b = *after;
  const LogOdometry& a = *(after - 1);
  const double span = b.t_s - a.t_s;
  const double f = span > 0.0 ? (scan.t_s - a.t_s) / span : 1.0;
  return Pose2{a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y),
               wrap_angle(a.pose.theta + f * wrap_angle(b.pose.theta - a.pose.theta))};
}

}  // namespace vergence::grid
