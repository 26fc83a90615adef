// One-shot motion of the head controller's axes over a session, as `vergence head move`,
// `saccade`, `home` and `stop` (and any program or script) need it: watch the telemetry, clear
// the watchdog fault a previous command left, enable what is off, request the motion, wait
// until every axis has arrived, or say axis by axis where it stopped and which faults it has.
// Every failure is a ClientError: Kind::timeout (no telemetry), Kind::refused (the node said
// no), Kind::not_fitted (an axis this head controller does not have), Kind::motion (an axis did
// not get there or stopped holding).
//
// Why: the head controller's watchdog stops every axis heartbeat_timeout_s (0.1 s) after the
// last heartbeat, that is right after a one-shot program exits, and latches watchdog_expired.
// For continuous control, keep one session (link::Client, or `vergence run`).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "headlink/faults.hpp"
#include "headlink/messages.hpp"
#include "headlink/units.hpp"
#include "vergence/link/client.hpp"

namespace vergence::link {

// A catalogue enumerator's name ("holding", "watchdog_expired"), or its number if unnamed.
template <class E>
std::string enum_name(E e) {
  const auto i = static_cast<std::size_t>(e);
  const auto& names = headlink::EnumTraits<E>::kNames;
  return i < names.size() ? std::string{names[i]} : std::to_string(i);
}

// Waits (bounded) for the first message of type M from the node.
template <class M>
std::optional<M> first(Client& client, transport::Duration timeout) {
  std::mutex m;
  std::condition_variable cv;
  std::optional<M> got;
  const int id = client.subscribe<M>([&](const M& msg, const link::TelemetryMeta&) {
    std::lock_guard lock{m};
    if (!got) got = msg;
    cv.notify_all();
  });
  {
    std::unique_lock lock{m};
    cv.wait_for(lock, timeout, [&] { return got.has_value(); });
  }
  client.unsubscribe(id);
  std::lock_guard lock{m};
  return got;
}

// FaultClear for one code (or all). The node refuses to clear watchdog_expired while it has not
// heard a heartbeat within its timeout, and a new session's first heartbeats may still be on
// their way: the refusal is retried for a few heartbeat periods before it stands.
void clear_faults(Client& client, std::optional<headlink::FaultCode> code = std::nullopt);

// An axis has arrived when the node holds it (its profile has ended) within this of the target.
// The firmware has no arrival tolerance of its own (its position loop settles to a few encoder
// counts, 1e-4 rad on the default head); 1 mrad is what the vision's fixation needs.
inline constexpr double kArrivalToleranceRad = 1e-3;
inline constexpr std::int32_t kArrivalToleranceWire = 1000;  // µrad (µm on drive)
// An axis held off its target this long after its profile ended has not arrived.
inline constexpr auto kSettleTime = std::chrono::milliseconds{500};
// No AxisStates for this long (the node sends 100 a second): the node or the link is gone.
inline constexpr auto kTelemetrySilence = std::chrono::seconds{1};  // (the message below says so)

// The session's latest AxisStates and the faults the node reported since the command started.
class MotionWatch {
 public:
  explicit MotionWatch(Client& client) : client_(client) {
    states_id_ = client.subscribe<headlink::AxisStates>(
        [this](const headlink::AxisStates& m, const link::TelemetryMeta&) {
          std::lock_guard lock{m_};
          latest_ = m;
          ++count_;
          cv_.notify_all();
        });
    faults_id_ = client.subscribe<headlink::FaultReport>(
        [this](const headlink::FaultReport& m, const link::TelemetryMeta&) {
          std::lock_guard lock{m_};
          if (m.active) reports_.push_back(m);
        });
  }
  ~MotionWatch() {
    client_.unsubscribe(states_id_);
    client_.unsubscribe(faults_id_);
  }
  MotionWatch(const MotionWatch&) = delete;
  MotionWatch& operator=(const MotionWatch&) = delete;

  // AxisStates received so far.
  std::uint64_t count() const {
    std::lock_guard lock{m_};
    return count_;
  }
  // Waits for an AxisStates received after the first `after` ones for which done(states)
  // holds. Returns it with true, or the latest with false once `deadline` passes. Throws
  // Exit::device when none arrives for kTelemetrySilence.
  template <class Done>
  std::pair<headlink::AxisStates, bool> wait(std::uint64_t after,
                                             transport::SteadyClock::time_point deadline,
                                             Done&& done) {
    std::unique_lock lock{m_};
    std::uint64_t seen = 0;
    auto last_rx = transport::SteadyClock::now();
    for (;;) {
      const auto silent_at = last_rx + kTelemetrySilence;
      cv_.wait_until(lock, std::min(deadline, silent_at), [&] { return count_ != seen; });
      const auto now = transport::SteadyClock::now();
      if (count_ != seen) {
        seen = count_;
        last_rx = now;
        if (count_ > after && done(latest_)) return {latest_, true};
      }
      if (now >= deadline && count_ > 0) return {latest_, false};
      if (now >= silent_at)
        throw ClientError(
            ClientError::Kind::timeout,
            "no telemetry from the head controller for 1 s: it stopped answering or the link "
            "was lost (check it with `vergence head status`)");
    }
  }
  // Whether the node reported `code` active on axis i (or on the node) since the command started.
  bool reported(std::size_t i, headlink::FaultCode code) const {
    std::lock_guard lock{m_};
    return std::any_of(reports_.begin(), reports_.end(), [&](const headlink::FaultReport& r) {
      return r.code == code && (r.axis == i || r.axis == headlink::kNoAxis);
    });
  }
  // The faults reported on axis i (or on the node) since the command started, by name.
  std::string faults_of(std::size_t i, std::uint8_t status) const {
    std::vector<std::string> names;
    {
      std::lock_guard lock{m_};
      for (const auto& r : reports_) {
        if (r.axis != i && r.axis != headlink::kNoAxis) continue;
        auto n = enum_name(r.code);
        if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
      }
    }
    // The status bits, for a fault the node reported before this session (or a lost report).
    namespace af = headlink::axis_fault;
    const auto bits = headlink::status_faults(status);
    const std::pair<std::uint16_t, const char*> known[] = {{af::kLimitSwitch, "limit_switch"},
                                                           {af::kFollowingError, "following_error"},
                                                           {af::kOvercurrent, "overcurrent"},
                                                           {af::kEncoder, "encoder"}};
    for (const auto& [bit, n] : known)
      if ((bits & bit) != 0 && std::find(names.begin(), names.end(), n) == names.end())
        names.emplace_back(n);
    std::string out;
    for (const auto& n : names)
      out += (out.empty() ? "" : ", ") + n;
    return out;
  }

 private:
  Client& client_;
  int states_id_ = -1;
  int faults_id_ = -1;
  mutable std::mutex m_;
  std::condition_variable cv_;
  headlink::AxisStates latest_{};
  std::uint64_t count_ = 0;
  std::vector<headlink::FaultReport> reports_;
};

// Per-axis views of an AxisStates.
headlink::AxisMode mode_of(const headlink::AxisStates& s, std::size_t i);
bool homed(const headlink::AxisStates& s, std::size_t i);
bool driving(headlink::AxisMode m);  // holding, moving or in velocity mode
std::string axis_name(std::size_t i);
double position_of(const headlink::AxisStates& s, std::size_t i);  // rad, or m for drive
template <class F>
void for_axes(std::uint8_t mask, F&& f) {
  for (std::size_t i = 0; i < headlink::kAxisCount; ++i)
    if ((mask & (1U << i)) != 0) f(i);
}

// The axis named "pan", "elevation", "vergence_left", "vergence_right", "steering" or "drive".
std::optional<headlink::AxisId> axis_of(std::string_view name);

// "pan at 0.500012 (holding, faults: following_error)" — one axis as a sentence part.
std::string axis_report(const MotionWatch& w, const headlink::AxisStates& s, std::size_t i);

// Sends a motion request; when the node refuses it, says where each axis of `mask` is and
// what its faults are (an axis may fault between the preparation and the request).
template <class F>
auto request_motion(MotionWatch& w, std::uint8_t mask, F&& send) {
  try {
    return send();
  } catch (const ClientError& e) {
    if (e.kind() != ClientError::Kind::refused) throw;
    auto waited = w.wait(w.count(), transport::SteadyClock::now() + std::chrono::milliseconds{200},
                         [](const headlink::AxisStates&) { return true; });
    headlink::AxisStates& s = waited.first;
    std::string what;
    for_axes(mask, [&](std::size_t i) { what += "\n  " + axis_report(w, s, i); });
    throw ClientError(ClientError::Kind::refused, std::string{e.what()} + what);
  }
}

// Clears the watchdog fault the previous command left on the axes of `mask`, then, with
// `enable`, enables those that are off and waits until the node holds them. Every other
// obstacle ends the command with Exit::device and what to do. What it decides on is the state
// the node shows after it has taken this session's first heartbeat: the previous session's
// watchdog may fire while this one connects, after the first AxisStates it receives were sent.
void prepare_motion(Client& client, MotionWatch& w, std::uint8_t mask, transport::Duration timeout,
                    bool enable = true);

// Waits until every axis of `mask` holds within kArrivalToleranceRad of its `target` (wire
// units, µrad) and returns the states then; throws ClientError (Kind::motion) naming the faults
// and where each axis stopped when one stopped short (a fault, a quick stop, a disable, or held
// off its target for kSettleTime) or `timeout` passed.
headlink::AxisStates wait_for_arrival(MotionWatch& w, std::uint8_t mask,
                                      const std::array<std::int32_t, headlink::kAxisCount>& target,
                                      std::uint64_t after, transport::Duration timeout);

// Waits until the homing requested of the axes of `mask` (at `started`, after the first `after`
// AxisStates) has finished: no axis searches any more and each is homed, or one stopped (a
// fault, a quick stop), or one is still idle and not homed kSettleTime after the request (it
// never started). Returns the states then, and false when `deadline` passed first.
std::pair<headlink::AxisStates, bool> wait_for_homing(MotionWatch& w, std::uint8_t mask,
                                                      std::uint64_t after,
                                                      transport::SteadyClock::time_point started,
                                                      transport::SteadyClock::time_point deadline);

// Waits until no axis of `mask` moves, runs in velocity mode or brakes in a quick stop (an axis
// in fault is at rest too: its bridge is off), judged on AxisStates after the first `after`.
// Returns the states then, and false when `deadline` passed first.
std::pair<headlink::AxisStates, bool> wait_for_rest(MotionWatch& w, std::uint8_t mask,
                                                    std::uint64_t after,
                                                    transport::SteadyClock::time_point deadline);

// Keeps the axes of `mask` held `hold_s` seconds more (with the session's heartbeat); throws
// ClientError (Kind::motion) when one stops holding.
void hold_axes(MotionWatch& w, std::uint8_t mask, double hold_s);

}  // namespace vergence::link
