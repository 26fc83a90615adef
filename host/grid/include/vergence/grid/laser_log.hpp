// A laser log: what a robot with a 2D laser recorded — its scans, its wheel odometry and, where
// it had one, its GPS — read from the CARMEN log format of the public 2D-laser datasets (this
// file) or from an MCAP recording (coop/log_topics.hpp), for the local SLAM of §II-A
// (`vergence grid slam`, docs/grid.md).
//
// CARMEN: one message per line, "NAME fields... ipc_timestamp ipc_hostname logger_timestamp",
// '#' comments. Read here:
//   ODOM x y theta tv rv accel
//   FLASER / RLASER n ranges... x y theta odom_x odom_y odom_theta       (old; 180° field)
//   RAWLASER1..4 type start_angle fov resolution max_range accuracy remission_mode
//                n ranges... n_remissions remissions...
//   ROBOTLASER1..2 type start_angle fov resolution max_range accuracy remission_mode
//                n ranges... [n_remissions remissions...] laser_x laser_y laser_theta
//                robot_x robot_y robot_theta tv rv forward_safety side_safety [turn_axis]
//   NMEAGGA gpsnr utc latitude N|S longitude E|W quality satellites hdop sea_level altitude
//                geo_sea_level geo_sep data_age                    (fixes of quality >= 1)
// Other messages (PARAM, SYNC, TRUEPOS, NMEARMC, ...) are counted and passed over. A line that
// does not parse is skipped and counted, its file and line named; a truncated last line is one.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "vergence/grid/geodesy.hpp"
#include "vergence/grid/pose2.hpp"

namespace vergence::grid {

class LaserLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LogScan {
  double t_s = 0.0;  // the scan's own timestamp (CARMEN: its ipc_timestamp)
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  double max_range_m = 0.0;  // a reading at or beyond it is no return: free space up to it
  std::vector<float> ranges_m;
  // The robot's odometry pose when the scan was taken, where the message carries it (FLASER,
  // RLASER, ROBOTLASER); otherwise the odometry is interpolated from the ODOM messages.
  std::optional<Pose2> odometry;
  Pose2 laser_in_robot{};  // the laser's mount (from the message's laser and robot poses)
};

struct LogOdometry {
  double t_s = 0.0;
  Pose2 pose{};  // in the odometry frame
};

struct LogFix {
  double t_s = 0.0;
  GeoPoint where{};
  double sigma_m = 5.0;  // horizontal SD (CARMEN: HDOP × the receiver's UERE, 5 m if unknown)
};

struct LaserLog {
  std::string file;
  std::string laser;  // the message the scans came from ("FLASER", "ROBOTLASER1", "/scan")
  std::vector<LogScan> scans;
  std::vector<LogOdometry> odometry;
  std::vector<LogFix> fixes;
  std::size_t lines = 0;                        // lines read (comments and blank ones included)
  std::size_t skipped = 0;                      // lines that did not parse
  std::vector<std::string> skipped_examples;    // the first few, "FILE:LINE: why"
  std::map<std::string, std::size_t> messages;  // every message name seen, with its count
  // Where the scans' laser_in_robot came from: the laser message ("ROBOTLASER1", "FLASER":
  // their laser and robot poses), "/tf_static" (a recording's static transforms), or "none"
  // (the laser at the robot's origin).
  std::string mount_source = "none";
};

struct CarmenOptions {
  // The laser message to read ("FLASER", "RLASER", "RAWLASER2", "ROBOTLASER1", ...); empty: the
  // first of ROBOTLASER1, FLASER, RAWLASER1 the log holds (a log often holds the same front
  // laser twice, as ROBOTLASER1 and as FLASER; reading both would insert every scan twice).
  std::string laser;
  // The range of the old FLASER/RLASER messages, which do not say it (a SICK LMS: 81.9 m).
  double flaser_max_range_m = 81.0;
  // What a GPS fix's HDOP is multiplied by for its SD.
  double uere_m = 5.0;
};

// Parses a CARMEN log's text. Throws LaserLogError naming the file for what makes it no log:
// no laser message at all, or a laser the options name that it does not hold.
LaserLog parse_carmen_log(std::string_view text, const std::string& file,
                          const CarmenOptions& options = {});
// Reads the file (at most 4 GiB; a FIFO or a folder is refused) and parses it.
LaserLog load_carmen_log(const std::filesystem::path& file, const CarmenOptions& options = {});

// Whether the first bytes look like a CARMEN log (its lines begin with its message names or
// '#'), for a command that takes either format.
bool looks_like_carmen(std::string_view head);

// The log as CARMEN text: a ROBOTLASER1 line per scan (its laser and robot poses: the odometry
// at the scan, the mount composed on it) and an ODOM line per odometry message, in time order,
// every number written so that it reads back to the same value (%.17g; ranges %.9g, float; a
// beam with no return, +inf or NaN, as the maximum range, which reads back as no return too).
// The laser's type, accuracy and remission mode are 0; the hostname is "vergence".
std::string carmen_text(const LaserLog& log);

// What a log must be for the SLAM: at least one scan, scan times that never go back, odometry
// times that never go back. Throws LaserLogError naming the file, the message and the times.
void check_laser_log(const LaserLog& log);

// The odometry pose at time t: the scan's own where it has one, else interpolated between the
// ODOM messages around t (held at the ends). nullopt when the log has neither.
std::optional<Pose2> odometry_at(const LaserLog& log, const LogScan& scan);

}  // namespace vergence::grid
