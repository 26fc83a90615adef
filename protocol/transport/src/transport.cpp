#include "vergence/transport/transport.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

namespace vergence::transport {

const char* to_string(IoStatus status) {
  switch (status) {
    case IoStatus::ok:
      return "ok";
    case IoStatus::timeout:
      return "timeout";
    case IoStatus::queue_full:
      return "transmit queue full";
    case IoStatus::bus_off:
      return "bus-off";
    case IoStatus::disconnected:
      return "disconnected";
    case IoStatus::error:
      return "error";
  }
  return "?";
}

const char* to_string(BusState state) {
  switch (state) {
    case BusState::error_active:
      return "error-active";
    case BusState::error_warning:
      return "error-warning";
    case BusState::error_passive:
      return "error-passive";
    case BusState::bus_off:
      return "bus-off";
  }
  return "?";
}

const char* to_string(LinkEvent::Kind kind) {
  switch (kind) {
    case LinkEvent::Kind::bus_state:
      return "bus state";
    case LinkEvent::Kind::bus_restarted:
      return "bus restarted";
    case LinkEvent::Kind::bus_error:
      return "bus error";
    case LinkEvent::Kind::rx_overflow:
      return "receive overflow";
    case LinkEvent::Kind::tx_timeout:
      return "transmit timeout";
    case LinkEvent::Kind::disconnected:
      return "disconnected";
    case LinkEvent::Kind::reconnected:
      return "reconnected";
  }
  return "?";
}

bool is_valid_fd_size(std::size_t size) {
  return size <= 8 || size == 12 || size == 16 || size == 20 || size == 24 || size == 32 ||
         size == 48 || size == 64;
}

std::size_t fd_size_for(std::size_t size) {
  constexpr std::array<std::size_t, 7> kSizes{12, 16, 20, 24, 32, 48, 64};
  if (size <= 8) return size;
  const auto* it = std::find_if(kSizes.begin(), kSizes.end(), [&](auto s) { return s >= size; });
  return it == kSizes.end() ? 64 : *it;
}

std::string to_string(const CanFrame& frame) {
  char head[16];
  std::snprintf(head, sizeof head, frame.extended ? "%08X" : "%03X", frame.id);
  std::string text = head;
  if (frame.fd) {
    text += "##";
    text += static_cast<char>(frame.bitrate_switch ? '1' : '0');
  } else {
    text += '#';
  }
  for (std::size_t i = 0; i < frame.size; ++i) {
    char byte[3];
    std::snprintf(byte, sizeof byte, "%02X", frame.data[i]);
    text += byte;
  }
  return text;
}

std::vector<LinkEvent> Transport::take_events() {
  std::lock_guard lock{mutex_};
  return std::exchange(events_, {});
}

LinkStats Transport::stats() const {
  std::lock_guard lock{mutex_};
  return stats_;
}

std::string Transport::last_error() const {
  std::lock_guard lock{mutex_};
  return last_error_;
}

void Transport::push_event(LinkEvent event) {
  if (event.when == SteadyClock::time_point{}) event.when = SteadyClock::now();
  std::lock_guard lock{mutex_};
  // A consumer that never reads events must not grow memory without bound: keep the newest.
  constexpr std::size_t kMaxEvents = 1024;
  if (events_.size() >= kMaxEvents) events_.erase(events_.begin());
  events_.push_back(std::move(event));
}

void Transport::set_last_error(std::string text) {
  std::lock_guard lock{mutex_};
  last_error_ = std::move(text);
}

Duration Deadline::remaining() const {
  return end_ - SteadyClock::now();
}

int Deadline::poll_ms() const {
  const auto left = remaining();
  if (left <= Duration::zero()) return 0;
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(left).count();
  return static_cast<int>(std::min<long long>(ms, 1'000'000'000));
}

}  // namespace vergence::transport
