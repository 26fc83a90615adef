#include "vergence/robot/estop_guard.hpp"

#include <chrono>
#include <cstdio>
#include <thread>

namespace vergence::robot {

EstopGuard::EstopGuard(const gpio::LineConfig& line, link::Client& client, Report report)
    : client_(client),
      report_(std::move(report)),
      monitor_(line, [this](const gpio::EstopEvent& e) {
        if (e.engaged) stop_all();
        std::fprintf(
            stderr, "e-stop %s%s\n",
            e.engaged ? "engaged: every axis quick-stopped" : "released (the axes stay stopped)",
            e.engaged && !last_error().empty() ? (" — " + last_error()).c_str() : "");
        if (report_) report_(e);
      }) {
  if (monitor_.engaged()) stop_all();
}

std::string EstopGuard::last_error() const {
  std::lock_guard lock(mutex_);
  return last_error_;
}

void EstopGuard::stop_all() {
  // A few attempts close together: a QuickStop that is lost or refused for a full transmit queue
  // must not leave the head moving.
  std::string error;
  for (int attempt = 0; attempt < 5; ++attempt) {
    try {
      client_.quick_stop(headlink::kAllAxes);
      stops_sent_.fetch_add(1);
      error.clear();
      break;
    } catch (const link::ClientError& e) {
      error = e.what();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::lock_guard lock(mutex_);
  last_error_ = error;
}

}  // namespace vergence::robot
