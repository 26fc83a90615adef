// SocketCAN: raw CAN sockets on Linux (can0, vcan0, ...). CAN FD is used when the interface's
// MTU allows it (72) and the options ask for it; error frames are decoded into LinkEvents and the
// controller state (active, warning, passive, bus-off) is tracked; a full transmit queue (ENOBUFS)
// is retried until the caller's timeout and then reported; received frames carry the kernel's
// receive timestamp.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "vergence/transport/error.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::transport {

// One receive filter: a frame passes when (frame id & mask) == (id & mask) and the id type
// (standard/extended) matches; `invert` passes the frames that do not match instead.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
  bool invert = false;
};

struct SocketCanOptions {
  bool use_fd = true;              // CAN FD when the interface MTU is 72 (CANFD_MTU)
  std::vector<CanFilter> filters;  // empty: receive every frame
  bool receive_own = false;        // also receive the frames this socket sent
  bool error_frames = true;        // subscribe to all error frames (bus state, bus errors)
  bool timestamps = true;          // kernel receive timestamps (SO_TIMESTAMPNS)
  int send_buffer_bytes = 0;       // SO_SNDBUF; 0 keeps the kernel's default
};

class SocketCanTransport : public FrameTransport {
 public:
  // Opens a raw CAN socket bound to `interface`. Throws LinkError if there is no such CAN
  // interface, the kernel has no CAN support, or a socket option is refused.
  static std::unique_ptr<SocketCanTransport> open(const std::string& interface,
                                                  SocketCanOptions options = {});
  ~SocketCanTransport() override;

  std::string name() const override { return "can:" + interface_; }
  std::size_t max_payload() const override { return fd_enabled_ ? CanFrame::kMaxFd : 8; }
  IoStatus send(const CanFrame& frame, Duration timeout) override;
  // Returns data frames only; error frames that arrive meanwhile become events.
  IoStatus receive(CanFrame& frame, Duration timeout) override;

  bool fd_enabled() const { return fd_enabled_; }
  BusState bus_state() const;
  int socket_fd() const { return fd_; }

 protected:
  SocketCanTransport(int fd, std::string interface, bool fd_enabled);
  // The write(2) of one frame; a seam so that tests can make the kernel's queue "full".
  virtual long sys_write(int fd, const void* buffer, std::size_t size);

 private:
  int fd_;
  std::string interface_;
  bool fd_enabled_;
  mutable std::mutex state_mutex_;
  BusState state_ = BusState::error_active;
  std::uint32_t dropped_by_kernel_ = 0;  // last SO_RXQ_OVFL count seen
};

// Decodes one CAN error frame (can_id with CAN_ERR_FLAG, 8 data bytes; see linux/can/error.h)
// into events, updating `state` (the controller state before the frame) as it goes.
std::vector<LinkEvent> decode_can_error_frame(std::uint32_t can_id,
                                              std::span<const std::uint8_t> data, BusState& state);

// Network interfaces of type CAN (ARPHRD_CAN) as listed in /sys/class/net.
std::vector<std::string> list_can_interfaces();

}  // namespace vergence::transport
