// The transports between the robot PC and the head controller. Two shapes share one interface:
//   - FrameTransport carries CAN frames (SocketCAN; the in-process frame pair), where headlink's
//     CAN fragmentation sits on top;
//   - StreamTransport carries bytes (USB bulk endpoints, serial lines and ptys, the in-process
//     stream pair, the FunctionFS device side), where headlink's COBS + CRC framing sits on top.
// Every call takes a timeout and returns as soon as the operation completes or the kernel (or the
// peer) says it cannot; nothing sleeps to wait for data. Bus and connection conditions (error
// frames, bus-off, restart, unplug, reconnection) are queued as LinkEvents for the caller.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <vector>

namespace vergence::transport {

using SteadyClock = std::chrono::steady_clock;
using Duration = std::chrono::nanoseconds;

// Outcome of one transport call.
enum class IoStatus : std::uint8_t {
  ok,            // done (for a read: at least one byte / one frame arrived)
  timeout,       // nothing (or, for a write, not everything) happened within the timeout
  queue_full,    // the kernel's transmit queue stayed full until the timeout (CAN ENOBUFS)
  bus_off,       // the CAN controller is bus-off; nothing can be sent until it restarts
  disconnected,  // the device went away (USB unplug, pty closed, peer gone); may come back
  error,         // any other failure; see Transport::last_error()
};
const char* to_string(IoStatus status);

struct IoResult {
  IoStatus status = IoStatus::ok;
  std::size_t bytes = 0;  // bytes moved, also when the status is not ok (a partial write)
};

// One classic or FD CAN frame.
struct CanFrame {
  static constexpr std::size_t kMaxClassic = 8;
  static constexpr std::size_t kMaxFd = 64;

  std::uint32_t id = 0;         // 11-bit (standard) or 29-bit (extended) identifier
  bool extended = false;        // 29-bit identifier
  bool fd = false;              // CAN FD frame (up to 64 bytes)
  bool bitrate_switch = false;  // FD frames only: data phase at the higher bit rate
  std::uint8_t size = 0;        // payload bytes; an FD size must be a valid FD length
  std::array<std::uint8_t, kMaxFd> data{};
  // Kernel receive time of a received frame (CLOCK_REALTIME, from SO_TIMESTAMPNS), or 0 when the
  // transport has none (the in-process link stamps the steady clock instead).
  std::chrono::nanoseconds rx_timestamp{0};

  std::span<const std::uint8_t> payload() const { return {data.data(), size}; }
};

// True if `size` is a length a CAN FD frame can carry (0..8, 12, 16, 20, 24, 32, 48, 64).
bool is_valid_fd_size(std::size_t size);
// The smallest valid FD length that holds `size` bytes (size <= 64).
std::size_t fd_size_for(std::size_t size);
// "123#1122" / "12345678##1AABB" — the candump/cansend notation, for logs and error messages.
std::string to_string(const CanFrame& frame);

// CAN controller states, as the kernel reports them in error frames.
enum class BusState : std::uint8_t { error_active, error_warning, error_passive, bus_off };
const char* to_string(BusState state);

struct LinkEvent {
  enum class Kind : std::uint8_t {
    bus_state,      // the controller changed state (warning, passive, bus-off, back to active)
    bus_restarted,  // the controller restarted after bus-off
    bus_error,      // a protocol, ACK, transceiver or arbitration error frame
    rx_overflow,    // frames were lost in the controller or the socket (overrun)
    tx_timeout,     // the driver reported a transmit timeout
    disconnected,   // the device went away
    reconnected,    // the device is back and the transport reopened it
  };
  Kind kind = Kind::bus_error;
  BusState state = BusState::error_active;  // the state after the event (bus events)
  std::string detail;                       // human-readable detail ("no ACK on transmission")
  SteadyClock::time_point when{};
};
const char* to_string(LinkEvent::Kind kind);

struct LinkStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_received = 0;
  std::uint64_t error_frames = 0;   // CAN error frames received
  std::uint64_t tx_queue_full = 0;  // ENOBUFS answers that were retried
  std::uint64_t tx_dropped = 0;     // sends given up (reported to the caller, never silent)
  std::uint64_t bus_off_count = 0;  // times the controller went bus-off
  std::uint64_t disconnects = 0;    // times the device went away
  std::uint64_t reconnects = 0;     // times it came back
};

class Transport {
 public:
  Transport() = default;
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;
  virtual ~Transport() = default;

  // "can:vcan0", "usb:1209:4856:SN123", "serial:/dev/ttyACM0", "inproc:a" — for messages.
  virtual std::string name() const = 0;

  // Events since the last call, oldest first.
  std::vector<LinkEvent> take_events();
  LinkStats stats() const;
  // A description of the last IoStatus::error (errno text and what was being done).
  std::string last_error() const;

 protected:
  void push_event(LinkEvent event);
  void set_last_error(std::string text);
  template <class F>
  void update_stats(F&& f) {
    std::lock_guard lock{mutex_};
    f(stats_);
  }

 private:
  mutable std::mutex mutex_;
  std::vector<LinkEvent> events_;
  LinkStats stats_;
  std::string last_error_;
};

class FrameTransport : public Transport {
 public:
  // Largest payload one frame carries on this link: 8 (classic CAN) or 64 (CAN FD).
  virtual std::size_t max_payload() const = 0;
  // Sends one frame. On a full transmit queue the frame is retried until the timeout; if it still
  // cannot go, queue_full is returned and the frame was not sent (it is never dropped silently).
  virtual IoStatus send(const CanFrame& frame, Duration timeout) = 0;
  // Waits up to `timeout` for one frame.
  virtual IoStatus receive(CanFrame& frame, Duration timeout) = 0;
};

class StreamTransport : public Transport {
 public:
  // Writes all of `bytes` unless the timeout passes first (then `bytes` in the result says how
  // many went out).
  virtual IoResult write(std::span<const std::uint8_t> bytes, Duration timeout) = 0;
  // Waits up to `timeout` for at least one byte and returns what is available (up to the size of
  // `buffer`).
  virtual IoResult read(std::span<std::uint8_t> buffer, Duration timeout) = 0;
};

// A deadline for loops that make several system calls under one timeout.
class Deadline {
 public:
  explicit Deadline(Duration timeout) : end_{SteadyClock::now() + timeout} {}
  Duration remaining() const;
  bool expired() const { return remaining() <= Duration::zero(); }
  // Milliseconds for poll(2), rounded up so that a positive remainder never becomes 0.
  int poll_ms() const;

 private:
  SteadyClock::time_point end_;
};

}  // namespace vergence::transport
