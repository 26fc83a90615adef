// A grid vehicle's recorded run as a replay's sources (docs/recording.md): the inputs it read
// (/<name>/input: scans, GPS fixes, the start heading, odometry increments, exactly) and what it
// took from the other vehicle (/<name>/peer_exchange). Fed back into run_vehicle they give the same
// run, bit for bit: the inputs do not depend on what the vehicle decides, and the other vehicle's
// messages do not depend on this vehicle's merge — so a replay with changed merging or mapping
// options is also a valid run on the recorded data.
#pragma once

#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "vergence/coop/peer_link.hpp"
#include "vergence/coop/vehicle.hpp"
#include "vergence/topics/bus.hpp"
#include "vergence/vision/sources.hpp"

namespace vergence::coop {

// A recording that cannot be replayed: a message that does not make sense, or a replay that
// asked for what the recording does not hold (what and where, in words).
class VehicleLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class VehicleLog {
 public:
  explicit VehicleLog(std::string name);

  // Keeps the message if it is one of this vehicle's inputs or exchanges (true), in recorded
  // order; any other message is not for it (false). Throws VehicleLogError for an input whose
  // values are not those of its kind.
  bool add(const topics::Message& message);

  const std::string& name() const { return name_; }
  std::size_t scans() const { return scans_.size(); }
  std::size_t fixes() const { return fixes_.size(); }
  std::size_t increments() const { return increments_.size(); }
  std::size_t exchanges() const { return exchanges_.size(); }
  bool has_heading() const { return heading_.has_value(); }
  // The time of the last recorded scan (0 with none): where a replay of it can end at most.
  double end_s() const { return scans_.empty() ? 0.0 : scans_.back().time_s; }

 private:
  friend class LoggedInputs;
  friend class ReplayPeerLink;
  struct Increment {
    double t_s = 0.0;
    grid::Pose2 increment;
  };
  std::string name_;
  std::string input_topic_, exchange_topic_;
  std::vector<vision::LaserScan> scans_;
  std::vector<vision::GpsFix> fixes_;
  std::optional<double> heading_;
  std::vector<Increment> increments_;
  std::vector<topics::PeerExchange> exchanges_;
};

// The recorded scans, fixes and odometry as the vehicle's sources, in order. A source ends where
// the recording does, or at `end_s` (included, as a simulated source ends at its duration): a
// replay that ends there reads what a run of that duration read.
class LoggedInputs {
 public:
  explicit LoggedInputs(std::shared_ptr<const VehicleLog> log,
                        double end_s = std::numeric_limits<double>::infinity());
  vision::ScanSource& scans() { return scans_; }
  vision::GpsSource& gps() { return gps_; }
  // increment_to throws VehicleLogError when asked for another time than the next recorded
  // increment's; initial_heading_rad when the recording has none.
  OdometrySource& odometry() { return odometry_; }

 private:
  class Scans final : public vision::ScanSource {
   public:
    Scans(const VehicleLog& log, double end_s) : log_(log), end_s_(end_s) {}
    std::optional<vision::LaserScan> next() override;
    std::string describe() const override;

   private:
    const VehicleLog& log_;
    double end_s_;
    std::size_t next_ = 0;
  };
  class Gps final : public vision::GpsSource {
   public:
    Gps(const VehicleLog& log, double end_s) : log_(log), end_s_(end_s) {}
    std::optional<vision::GpsFix> next() override;
    std::string describe() const override;

   private:
    const VehicleLog& log_;
    double end_s_;
    std::size_t next_ = 0;
  };
  class Odometry final : public OdometrySource {
   public:
    explicit Odometry(const VehicleLog& log) : log_(log) {}
    double initial_heading_rad() override;
    grid::Pose2 increment_to(double t_s) override;

   private:
    const VehicleLog& log_;
    std::size_t next_ = 0;
  };
  std::shared_ptr<const VehicleLog> log_;
  Scans scans_;
  Gps gps_;
  Odometry odometry_;
};

// The other vehicle as recorded: each receive() answers with the next recorded exchange (which
// must be of the same time), publishing goes nowhere, and the recording's end ends the run as a
// stop would. A recorded sample that does not pass the vehicle's checks is left out, and said.
class ReplayPeerLink final : public PeerLink {
 public:
  using Note = std::function<void(const std::string&)>;
  ReplayPeerLink(std::shared_ptr<const VehicleLog> log, std::string robot, std::string other_robot,
                 Note note = {});
  void connect(const std::function<bool()>& /*stop*/) override {}
  void publish_map(const grid::OccupancyGrid& /*map*/, double /*stamp_s*/) override {}
  void publish_pose(const grid::Pose2& /*pose*/, const Eigen::Matrix3d& /*covariance*/,
                    double /*stamp_s*/, const std::string& /*child_frame*/) override {}
  void publish_objects(const std::vector<grid::MovingObject>& /*objects*/,
                       double /*stamp_s*/) override {}
  std::optional<PeerSamples> receive(double t, bool map_expected,
                                     const std::function<bool()>& stop) override;
  DropCounts drops() const override { return drops_; }
  const std::string& other_robot() const override { return other_robot_; }
  const std::string& robot() const override { return robot_; }
  // Whether every exchange of the recording was used.
  bool consumed() const { return next_ == log_->exchanges_.size(); }

 private:
  std::shared_ptr<const VehicleLog> log_;
  std::string robot_, other_robot_;
  Note note_;
  std::size_t next_ = 0;
  DropCounts drops_;
};

}  // namespace vergence::coop
