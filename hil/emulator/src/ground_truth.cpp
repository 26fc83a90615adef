#include "vergence/emulator/ground_truth.hpp"

#include <charconv>
#include <stdexcept>
#include <system_error>

namespace vergence::emulator {

namespace {

void append_number(std::string& line, double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  if (ec != std::errc{}) {
    line += "nan";
    return;
  }
  line.append(buffer, end);
}

void append_number(std::string& line, std::uint64_t v) {
  char buffer[24];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  static_cast<void>(ec);
  line.append(buffer, end);
}

}  // namespace

std::vector<std::string> GroundTruthLog::columns(const plant::Plant& plant) {
  std::vector<std::string> cols{"time_us"};
  for (std::size_t i = 0; i < plant.axis_count(); ++i) {
    const std::string& n = plant.axis(i).params().name;
    for (const char* suffix : {"_rad", "_rad_s", "_a", "_duty"})
      cols.push_back(n + suffix);
  }
  for (const char* c : {"x_m", "z_m", "heading_rad", "distance_m", "events"})
    cols.emplace_back(c);
  return cols;
}

void GroundTruthLog::open(const std::filesystem::path& path, const plant::Plant& plant,
                          double log_rate_hz) {
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_)
    throw std::runtime_error(path.string() + ": cannot open the ground-truth log for writing");
  const auto& sim = plant.params().simulation;
  std::string head = "# vergence-hil ground truth v1\n# robot=" + plant.params().name + " seed=";
  append_number(head, sim.seed);
  head += " servo_rate_hz=";
  append_number(head, sim.servo_rate_hz);
  head += " log_rate_hz=";
  append_number(head, log_rate_hz);
  head += "\n";
  const auto cols = columns(plant);
  for (std::size_t i = 0; i < cols.size(); ++i)
    head += (i ? "," : "") + cols[i];
  head += "\n";
  out_ << head;
}

void GroundTruthLog::note_event(std::string event) {
  if (!events_.empty()) events_ += ';';
  events_ += event;
}

void GroundTruthLog::write_row(const plant::Plant& plant) {
  if (!out_.is_open()) return;
  line_.clear();
  append_number(line_, plant.time_us());
  for (std::size_t i = 0; i < plant.axis_count(); ++i) {
    const auto& axis = plant.axis(i);
    const auto& s = axis.state();
    for (double v : {s.output_angle_rad, s.output_speed_rad_s, s.current_a,
                     axis.bridge_enabled() ? axis.duty() : 0.0}) {
      line_ += ',';
      append_number(line_, v);
    }
  }
  double pose[4] = {0.0, 0.0, 0.0, 0.0};
  if (plant.has_vehicle()) {
    const auto& v = plant.vehicle();
    pose[0] = v.pose().x_m;
    pose[1] = v.pose().z_m;
    pose[2] = v.pose().heading_rad;
    pose[3] = v.distance_m();
  }
  for (double v : pose) {
    line_ += ',';
    append_number(line_, v);
  }
  line_ += ',';
  line_ += events_;
  line_ += '\n';
  events_.clear();
  out_ << line_;
}

}  // namespace vergence::emulator
