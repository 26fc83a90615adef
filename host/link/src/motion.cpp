#include "vergence/link/motion.hpp"

#include "headlink/params.hpp"

#include <cmath>
#include <cstdio>
#include <thread>
#include <tuple>

namespace vergence::link {

using namespace std::chrono_literals;

// FaultClear for one code (or all). The node refuses to clear watchdog_expired while it has not
// heard a heartbeat within its timeout, and a new session's first heartbeats may still be on
// their way: the refusal is retried for a few heartbeat periods before it stands.
void clear_faults(Client& client, std::optional<headlink::FaultCode> code) {
  for (int attempt = 0;; ++attempt) {
    std::this_thread::sleep_for(50ms);
    try {
      if (code) {
        client.fault_clear(static_cast<std::uint16_t>(*code));
      } else {
        client.fault_clear();
      }
      return;
    } catch (const link::ClientError& e) {
      if (e.kind() != link::ClientError::Kind::refused || attempt >= 5) throw;
    }
  }
}

namespace {

// Returns once the node has taken this session's first heartbeat: connect() sent it before
// anything else, and the node handles what it receives in order, so its answer to a request
// sent now comes after it. (A ParamGet of heartbeat_timeout_s: a request without effects.)
void await_first_heartbeat_taken(Client& client) {
  static_cast<void>(client.param_get(headlink::find_param("heartbeat_timeout_s")->id));
}

}  // namespace

headlink::AxisMode mode_of(const headlink::AxisStates& s, std::size_t i) {
  return headlink::status_mode(s.status[i]);
}
bool homed(const headlink::AxisStates& s, std::size_t i) {
  return (headlink::status_faults(s.status[i]) & headlink::axis_fault::kNotHomed) == 0;
}
bool driving(headlink::AxisMode m) {
  return m == headlink::AxisMode::holding || m == headlink::AxisMode::moving ||
         m == headlink::AxisMode::velocity;
}
std::string axis_name(std::size_t i) {
  return enum_name(static_cast<headlink::AxisId>(i));
}
double position_of(const headlink::AxisStates& s, std::size_t i) {
  return headlink::units::from_micro(s.position[i]);
}

// "pan at 0.500012 (holding, faults: following_error)" — one axis as a sentence part.
std::optional<headlink::AxisId> axis_of(std::string_view name) {
  const auto& names = headlink::EnumTraits<headlink::AxisId>::kNames;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<headlink::AxisId>(i);
  return std::nullopt;
}

std::pair<headlink::AxisStates, bool> wait_for_homing(MotionWatch& w, std::uint8_t mask,
                                                      std::uint64_t after,
                                                      transport::SteadyClock::time_point started,
                                                      transport::SteadyClock::time_point deadline) {
  const auto finished = [&](const headlink::AxisStates& now) {
    bool done = true, stopped = false;
    for_axes(mask, [&](std::size_t i) {
      const auto m = mode_of(now, i);
      if (m == headlink::AxisMode::homing) {
        done = false;
      } else if (m == headlink::AxisMode::fault || m == headlink::AxisMode::quick_stop) {
        stopped = true;
      } else if (!homed(now, i)) {
        done = false;
        stopped = stopped || transport::SteadyClock::now() - started > kSettleTime;
      }
    });
    return done || stopped;
  };
  return w.wait(after, deadline, finished);
}

std::pair<headlink::AxisStates, bool> wait_for_rest(MotionWatch& w, std::uint8_t mask,
                                                    std::uint64_t after,
                                                    transport::SteadyClock::time_point deadline) {
  const auto at_rest = [&](const headlink::AxisStates& now) {
    bool rest = true;
    for_axes(mask, [&](std::size_t i) {
      const auto m = mode_of(now, i);
      rest = rest && m != headlink::AxisMode::moving && m != headlink::AxisMode::velocity &&
             m != headlink::AxisMode::quick_stop;
    });
    return rest;
  };
  return w.wait(after, deadline, at_rest);
}

std::string axis_report(const MotionWatch& w, const headlink::AxisStates& s, std::size_t i) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s at %.6f", axis_name(i).c_str(), position_of(s, i));
  std::string out = std::string{buf} + " (" + enum_name(mode_of(s, i));
  if (const auto f = w.faults_of(i, s.status[i]); !f.empty()) out += ", faults: " + f;
  return out + ")";
}

// Clears the watchdog fault the previous command left on the axes of `mask`, then, with
// `enable`, enables those that are off and waits until the node holds them. Every other
// obstacle ends the command with Exit::device and what to do.
void prepare_motion(Client& client, MotionWatch& w, std::uint8_t mask, transport::Duration timeout,
                    bool enable) {
  const auto deadline = transport::SteadyClock::now() + std::max<transport::Duration>(timeout, 1s);
  const auto any = [](const headlink::AxisStates&) { return true; };
  auto waited = w.wait(0, deadline, any);
  headlink::AxisStates& s = waited.first;
  bool& got = waited.second;
  if (!got)
    throw ClientError(ClientError::Kind::timeout,
                      "no AxisStates from the head controller within the timeout (--timeout)");
  for_axes(mask, [&](std::size_t i) {
    if (mode_of(s, i) == headlink::AxisMode::absent)
      throw ClientError(ClientError::Kind::not_fitted,
                        axis_name(i) + " is not fitted on this head controller");
  });
  // The samples so far may predate the node's taking this session's first heartbeat: the
  // previous session's watchdog (heartbeat_timeout_s after its last heartbeat) may fire after
  // they were sent, and a motion decided on them is refused or stopped by a fault this command
  // would have cleared. Decide on a sample sent after it; an axis the watchdog is stopping
  // shows quick_stop for a moment, then fault: wait for the fault.
  await_first_heartbeat_taken(client);
  std::tie(s, got) = w.wait(w.count(), deadline, [&](const headlink::AxisStates& now) {
    bool settled = true;
    for_axes(mask, [&](std::size_t i) {
      settled = settled && !(mode_of(now, i) == headlink::AxisMode::quick_stop &&
                             w.reported(i, headlink::FaultCode::watchdog_expired));
    });
    return settled;
  });
  bool faulted = false;
  for_axes(mask,
           [&](std::size_t i) { faulted = faulted || mode_of(s, i) == headlink::AxisMode::fault; });
  if (faulted) {
    clear_faults(client, headlink::FaultCode::watchdog_expired);
    const auto after = w.count();
    std::tie(s, got) = w.wait(after, deadline, [&](const headlink::AxisStates& now) {
      bool clear = true;
      for_axes(mask, [&](std::size_t i) {
        clear = clear && mode_of(now, i) != headlink::AxisMode::fault;
      });
      return clear;
    });
    if (!got) {
      std::string which;
      for_axes(mask, [&](std::size_t i) {
        if (mode_of(s, i) == headlink::AxisMode::fault)
          which += (which.empty() ? "" : "; ") + axis_report(w, s, i);
      });
      throw ClientError(ClientError::Kind::motion,
                        "a latched fault that a motion command does not clear: " + which +
                            ". Find its cause, then `vergence head faults --clear`");
    }
  }
  if (!enable) return;
  std::uint8_t off = 0;
  std::string unhomed;
  for_axes(mask, [&](std::size_t i) {
    if (driving(mode_of(s, i))) return;
    off = static_cast<std::uint8_t>(off | (1U << i));
    if (!homed(s, i)) unhomed += (unhomed.empty() ? "" : ", ") + axis_name(i);
  });
  if (!unhomed.empty())
    throw ClientError(ClientError::Kind::motion,
                      unhomed + " not homed: run `vergence head home` first");
  if (off == 0) return;
  client.enable_axes(off, true);
  const auto after = w.count();
  std::tie(s, got) = w.wait(after, deadline, [&](const headlink::AxisStates& now) {
    bool on = true;
    for_axes(off, [&](std::size_t i) { on = on && driving(mode_of(now, i)); });
    return on;
  });
  if (!got) {
    std::string which;
    for_axes(off, [&](std::size_t i) {
      if (!driving(mode_of(s, i))) which += (which.empty() ? "" : "; ") + axis_report(w, s, i);
    });
    throw ClientError(ClientError::Kind::motion, "the head controller did not enable " + which);
  }
}

headlink::AxisStates wait_for_arrival(MotionWatch& w, std::uint8_t mask,
                                      const std::array<std::int32_t, headlink::kAxisCount>& target,
                                      std::uint64_t after, transport::Duration timeout) {
  const auto deadline = transport::SteadyClock::now() + timeout;
  std::array<std::optional<transport::SteadyClock::time_point>, headlink::kAxisCount> held_off{};
  const auto at_target = [&](const headlink::AxisStates& s, std::size_t i) {
    return mode_of(s, i) == headlink::AxisMode::holding &&
           std::abs(std::int64_t{s.position[i]} - target[i]) <= kArrivalToleranceWire;
  };
  auto waited = w.wait(after, deadline, [&](const headlink::AxisStates& now) {
    bool all = true, stopped = false;
    const auto t = transport::SteadyClock::now();
    for_axes(mask, [&](std::size_t i) {
      const auto m = mode_of(now, i);
      if (at_target(now, i)) return;
      all = false;
      if (m == headlink::AxisMode::holding) {
        if (!held_off[i]) held_off[i] = t;
        stopped = stopped || t - *held_off[i] > kSettleTime;
      } else if (m == headlink::AxisMode::moving) {
        held_off[i].reset();
      } else {
        stopped = true;  // fault, quick stop, disabled
      }
    });
    return all || stopped;
  });
  headlink::AxisStates& s = waited.first;
  bool& got = waited.second;
  bool arrived = true;
  for_axes(mask, [&](std::size_t i) { arrived = arrived && at_target(s, i); });
  if (!arrived) {
    // Let the axes that stop come to rest, for their final positions and fault reports.
    std::tie(s, got) =
        w.wait(w.count(), transport::SteadyClock::now() + 1s, [&](const headlink::AxisStates& now) {
          bool rest = true;
          for_axes(mask, [&](std::size_t i) {
            const auto m = mode_of(now, i);
            rest = rest && m != headlink::AxisMode::moving && m != headlink::AxisMode::quick_stop;
          });
          return rest;
        });
    std::string what;
    for_axes(mask, [&](std::size_t i) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s target %.6f: ", axis_name(i).c_str(),
                    headlink::units::from_micro(target[i]));
      what += std::string{"\n  "} + buf + (at_target(s, i) ? "arrived, " : "NOT REACHED, ") +
              axis_report(w, s, i);
    });
    char tolerance[32];
    std::snprintf(tolerance, sizeof tolerance, "%g", kArrivalToleranceRad);
    throw ClientError(ClientError::Kind::motion,
                      std::string{"the head did not reach its target (within "} + tolerance +
                          " rad):" + what +
                          "\n  `vergence head faults` shows the latched faults; clear them with "
                          "`--clear` once their cause is gone");
  }
  return s;
}

void hold_axes(MotionWatch& w, std::uint8_t mask, double hold_s) {
  headlink::AxisStates s{};
  bool got = false;
  if (hold_s <= 0) return;
  const auto until =
      transport::SteadyClock::now() +
      std::chrono::duration_cast<transport::Duration>(std::chrono::duration<double>{hold_s});
  std::tie(s, got) = w.wait(w.count(), until, [&](const headlink::AxisStates& now) {
    bool lost = false;
    for_axes(mask, [&](std::size_t i) { lost = lost || !driving(mode_of(now, i)); });
    return lost;
  });
  if (got) {
    std::string what;
    for_axes(mask, [&](std::size_t i) { what += "\n  " + axis_report(w, s, i); });
    throw ClientError(ClientError::Kind::motion, "the head stopped holding during --hold:" + what);
  }
}

}  // namespace vergence::link
