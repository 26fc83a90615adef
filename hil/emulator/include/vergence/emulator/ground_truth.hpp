// The ground-truth log: what really happened, for tests and reports to compare against what the
// firmware and the host believed.
//
// Format (CSV, one header line, '#' lines are comments; read it with any CSV reader that skips
// comments, e.g. pandas.read_csv(path, comment='#')):
//   # vergence-hil ground truth v1
//   # robot=<name> seed=<seed> servo_rate_hz=<rate> log_rate_hz=<rate>
//   time_us,<axis>_rad,<axis>_rad_s,<axis>_a,<axis>_duty,...,x_m,z_m,heading_rad,distance_m,events
// with, for every axis of the robot in config order, its true output angle (rad), output speed
// (rad/s), winding current (A) and applied duty (−1..1, 0 when the bridge is off); the vehicle's
// true pose (world frame: x left, z forward, heading from +z towards +x) and distance; and the
// events since the previous row (fault starts and ends, resets, boots) separated by ';'.
// Numbers are printed in the shortest form that reads back to the same double, so the same run
// gives a byte-identical file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "vergence/plant/plant.hpp"

namespace vergence::emulator {

class GroundTruthLog {
 public:
  GroundTruthLog() = default;
  // Opens (truncates) the file and writes the header. Throws std::runtime_error on failure.
  void open(const std::filesystem::path& path, const plant::Plant& plant, double log_rate_hz);
  bool is_open() const { return out_.is_open(); }

  void note_event(std::string event);
  void write_row(const plant::Plant& plant);
  void flush() { out_.flush(); }

  // The columns of the header line (also for readers in tests).
  static std::vector<std::string> columns(const plant::Plant& plant);

 private:
  std::ofstream out_;
  std::string line_;
  std::string events_;
};

}  // namespace vergence::emulator
