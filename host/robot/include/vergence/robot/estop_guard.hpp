// The robot PC's e-stop input wired to the head controller. On the active edge every axis is
// quick-stopped at once: QuickStop for all axes, sent from the GPIO monitor's thread (woken by
// the kernel's line event, not by a poll), repeated while the link does not take it. The event
// is reported (stderr and the callback) and counted; while the e-stop is engaged,
// motion_allowed() is false, and whoever commands motion (the run pipeline) stops doing so.
// Releasing the e-stop moves nothing: the axes stay stopped until commanded again.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "vergence/gpio/lines.hpp"
#include "vergence/link/client.hpp"

namespace vergence::robot {

class EstopGuard {
 public:
  using Report = std::function<void(const gpio::EstopEvent&)>;
  // Throws gpio::GpioError if the line cannot be requested. An e-stop already engaged when the
  // guard starts stops the axes at once.
  EstopGuard(const gpio::LineConfig& line, link::Client& client, Report report = {});

  bool engaged() const { return monitor_.engaged(); }
  bool motion_allowed() const { return !engaged(); }
  std::uint64_t stops_sent() const { return stops_sent_.load(); }
  std::uint64_t edges() const { return monitor_.edges(); }
  // Why the last stop could not be sent (empty when every one went out).
  std::string last_error() const;

 private:
  void stop_all();

  link::Client& client_;
  Report report_;
  std::atomic<std::uint64_t> stops_sent_{0};
  mutable std::mutex mutex_;
  std::string last_error_;
  gpio::EstopMonitor monitor_;  // last: its thread calls back into the members above
};

}  // namespace vergence::robot
