// A grid vehicle's recorded run as a replay's sources (vehicle_log.hpp).
#include "vergence/coop/vehicle_log.hpp"

#include <cmath>
#include <cstdio>
#include <utility>
#include <variant>

#include "vergence/coop/messages.hpp"

namespace vergence::coop {
namespace {

std::string seconds(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f s", t);
  return b;
}

const char* kind_name(std::uint8_t k) {
  switch (k) {
    case topics::VehicleInput::kScan:
      return "scan";
    case topics::VehicleInput::kGpsFix:
      return "gps_fix";
    case topics::VehicleInput::kHeading:
      return "heading";
    case topics::VehicleInput::kIncrement:
      return "increment";
    default:
      return "unknown";
  }
}

std::size_t values_of(std::uint8_t k) {
  return k == topics::VehicleInput::kHeading ? 1U : 3U;
}

}  // namespace

VehicleLog::VehicleLog(std::string name)
    : name_(std::move(name)),
      input_topic_("/" + name_ + "/input"),
      exchange_topic_("/" + name_ + "/peer_exchange") {}

bool VehicleLog::add(const topics::Message& m) {
  if (m.topic == exchange_topic_) {
    const auto* x = m.get<topics::PeerExchange>();
    if (x == nullptr)
      throw VehicleLogError{exchange_topic_ + ": a message of another type (" +
                            std::string{m.ros_type()} + ")"};
    exchanges_.push_back(*x);
    return true;
  }
  if (m.topic != input_topic_) return false;
  const auto* in = m.get<topics::VehicleInput>();
  if (in == nullptr)
    throw VehicleLogError{input_topic_ + ": a message of another type (" +
                          std::string{m.ros_type()} + ")"};
  const std::uint8_t k = in->kind;
  if (k > topics::VehicleInput::kIncrement)
    throw VehicleLogError{input_topic_ + " at " + seconds(in->t_s) + ": unknown input kind " +
                          std::to_string(k)};
  if (in->values.size() != values_of(k))
    throw VehicleLogError{input_topic_ + " at " + seconds(in->t_s) + ": a " + kind_name(k) +
                          " has " + std::to_string(values_of(k)) + " values, this one " +
                          std::to_string(in->values.size())};
  const auto& v = in->values;
  switch (k) {
    case topics::VehicleInput::kScan:
      scans_.push_back({in->t_s, v[0], v[1], v[2], in->ranges});
      break;
    case topics::VehicleInput::kGpsFix:
      fixes_.push_back({in->t_s, v[0], v[1], v[2]});
      break;
    case topics::VehicleInput::kHeading:
      if (heading_)
        throw VehicleLogError{input_topic_ + ": a second start heading at " + seconds(in->t_s)};
      heading_ = v[0];
      break;
    default:
      increments_.push_back({in->t_s, {v[0], v[1], v[2]}});
      break;
  }
  return true;
}

LoggedInputs::LoggedInputs(std::shared_ptr<const VehicleLog> log, double end_s)
    : log_(std::move(log)), scans_(*log_, end_s), gps_(*log_, end_s), odometry_(*log_) {}

// The simulated sources' end: a sample at end_s is the last (sim_sensors.hpp).
constexpr double kEndTolerance_s = 1e-9;

std::optional<vision::LaserScan> LoggedInputs::Scans::next() {
  if (next_ >= log_.scans_.size() || log_.scans_[next_].time_s > end_s_ + kEndTolerance_s)
    return std::nullopt;
  return log_.scans_[next_++];
}

std::string LoggedInputs::Scans::describe() const {
  return "the recorded scans of vehicle " + log_.name_ + " (" + std::to_string(log_.scans_.size()) +
         ")";
}

std::optional<vision::GpsFix> LoggedInputs::Gps::next() {
  if (next_ >= log_.fixes_.size() || log_.fixes_[next_].time_s > end_s_ + kEndTolerance_s)
    return std::nullopt;
  return log_.fixes_[next_++];
}

std::string LoggedInputs::Gps::describe() const {
  return "the recorded GPS fixes of vehicle " + log_.name_ + " (" +
         std::to_string(log_.fixes_.size()) + ")";
}

double LoggedInputs::Odometry::initial_heading_rad() {
  if (!log_.heading_)
    throw VehicleLogError{log_.input_topic_ + ": the recording holds no start heading"};
  return *log_.heading_;
}

grid::Pose2 LoggedInputs::Odometry::increment_to(double t_s) {
  if (next_ >= log_.increments_.size())
    throw VehicleLogError{log_.input_topic_ + ": the replay asked for the odometry to " +
                          seconds(t_s) + ", the recording has no more"};
  const auto& inc = log_.increments_[next_];
  if (inc.t_s != t_s)
    throw VehicleLogError{log_.input_topic_ + ": the replay asked for the odometry to " +
                          seconds(t_s) + ", the recording's next is to " + seconds(inc.t_s)};
  ++next_;
  return inc.increment;
}

ReplayPeerLink::ReplayPeerLink(std::shared_ptr<const VehicleLog> log, std::string robot,
                               std::string other_robot, Note note)
    : log_(std::move(log)),
      robot_(std::move(robot)),
      other_robot_(std::move(other_robot)),
      note_(std::move(note)) {}

std::optional<PeerSamples> ReplayPeerLink::receive(double t, bool /*map_expected*/,
                                                   const std::function<bool()>& stop) {
  if (stop && stop()) return std::nullopt;
  if (next_ >= log_->exchanges_.size()) return std::nullopt;  // the recording ends here
  const topics::PeerExchange& x = log_->exchanges_[next_];
  if (x.t_s != t)
    throw VehicleLogError{log_->exchange_topic_ + ": the replay exchanges at " + seconds(t) +
                          ", the recording's next exchange is at " + seconds(x.t_s)};
  ++next_;
  drops_ = {x.dropped_maps, x.dropped_poses, x.dropped_objects};
  // A sample the vehicle would refuse (a damaged recording) is left out, as DDS's would be.
  const auto keep = [&](const auto& sample, const char* what) {
    const auto v = from_message(sample);
    if (const auto* r = std::get_if<Rejected>(&v)) {
      if (note_)
        note_(log_->exchange_topic_ + " at " + seconds(t) + ": a recorded " + what +
              " left out: " + r->reason);
      return false;
    }
    return true;
  };
  PeerSamples s;
  for (const auto& m : x.maps)
    if (keep(m, "map")) s.maps.push_back(m);
  for (const auto& m : x.poses)
    if (keep(m, "pose")) s.poses.push_back(m);
  for (const auto& m : x.objects)
    if (keep(m, "objects message")) s.objects.push_back(m);
  return s;
}

}  // namespace vergence::coop
