#include "vergence/transport/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>

#ifndef CAN_ERR_CNT
#define CAN_ERR_CNT 0x00000200U  // error counters in data[6] (tx) and data[7] (rx), Linux 6.0+
#endif

namespace vergence::transport {
namespace {

void set_option(int fd, int level, int name, const void* value, socklen_t size,
                const std::string& what) {
  if (setsockopt(fd, level, name, value, size) != 0) throw_errno("setsockopt " + what);
}

std::string controller_detail(std::uint8_t bits) {
  std::string text;
  auto add = [&](std::uint8_t bit, const char* name) {
    if ((bits & bit) == 0) return;
    if (!text.empty()) text += ", ";
    text += name;
  };
  add(CAN_ERR_CRTL_RX_OVERFLOW, "receive buffer overflow");
  add(CAN_ERR_CRTL_TX_OVERFLOW, "transmit buffer overflow");
  add(CAN_ERR_CRTL_RX_WARNING, "receive error warning");
  add(CAN_ERR_CRTL_TX_WARNING, "transmit error warning");
  add(CAN_ERR_CRTL_RX_PASSIVE, "receive error passive");
  add(CAN_ERR_CRTL_TX_PASSIVE, "transmit error passive");
  add(CAN_ERR_CRTL_ACTIVE, "back to error active");
  return text;
}

}  // namespace

std::vector<LinkEvent> decode_can_error_frame(std::uint32_t can_id,
                                              std::span<const std::uint8_t> data, BusState& state) {
  std::vector<LinkEvent> events;
  const auto byte = [&](std::size_t i) -> std::uint8_t { return i < data.size() ? data[i] : 0; };
  const auto add = [&](LinkEvent::Kind kind, std::string detail) {
    events.push_back({kind, state, std::move(detail), SteadyClock::now()});
  };
  const std::uint32_t cls = can_id & CAN_ERR_MASK;
  if ((cls & CAN_ERR_TX_TIMEOUT) != 0) add(LinkEvent::Kind::tx_timeout, "transmit timeout");
  if ((cls & CAN_ERR_LOSTARB) != 0)
    add(LinkEvent::Kind::bus_error, "lost arbitration at bit " + std::to_string(byte(0)));
  if ((cls & CAN_ERR_CRTL) != 0) {
    const std::uint8_t bits = byte(1);
    BusState next = state;
    if ((bits & CAN_ERR_CRTL_ACTIVE) != 0) next = BusState::error_active;
    if ((bits & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0)
      next = BusState::error_warning;
    if ((bits & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0)
      next = BusState::error_passive;
    if ((bits & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0)
      add(LinkEvent::Kind::rx_overflow,
          controller_detail(bits & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)));
    if (next != state) {
      state = next;
      add(LinkEvent::Kind::bus_state, controller_detail(bits));
    }
  }
  if ((cls & CAN_ERR_PROT) != 0) {
    char text[96];
    std::snprintf(text, sizeof text, "protocol violation (type 0x%02X at location 0x%02X)", byte(2),
                  byte(3));
    add(LinkEvent::Kind::bus_error, text);
  }
  if ((cls & CAN_ERR_TRX) != 0) {
    char text[64];
    std::snprintf(text, sizeof text, "transceiver error (0x%02X)", byte(4));
    add(LinkEvent::Kind::bus_error, text);
  }
  if ((cls & CAN_ERR_ACK) != 0)
    add(LinkEvent::Kind::bus_error, "no ACK on transmission (is another node on the bus?)");
  if ((cls & CAN_ERR_BUSERROR) != 0) add(LinkEvent::Kind::bus_error, "bus error");
  if ((cls & CAN_ERR_BUSOFF) != 0 && state != BusState::bus_off) {
    state = BusState::bus_off;
    add(LinkEvent::Kind::bus_state, "bus-off: the controller left the bus");
  }
  if ((cls & CAN_ERR_RESTARTED) != 0) {
    state = BusState::error_active;
    add(LinkEvent::Kind::bus_restarted, "controller restarted after bus-off");
  }
  if ((cls & CAN_ERR_CNT) != 0 && !events.empty()) {
    events.back().detail +=
        " (tx errors " + std::to_string(byte(6)) + ", rx errors " + std::to_string(byte(7)) + ")";
  }
  return events;
}

std::unique_ptr<SocketCanTransport> SocketCanTransport::open(const std::string& interface,
                                                             SocketCanOptions options) {
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    throw LinkError{"invalid CAN interface name '" + interface + "'"};
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    throw LinkError{errno_text("cannot open a raw CAN socket") +
                    " (does this kernel have CAN support? try `modprobe can-raw`)"};
  }
  try {
    const unsigned index = if_nametoindex(interface.c_str());
    if (index == 0)
      throw LinkError{"no network interface named '" + interface +
                      "' (see `ip link show`; for a virtual bus: `ip link add dev " + interface +
                      " type vcan && ip link set " + interface + " up`)"};
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
    if (ioctl(fd, SIOCGIFMTU, &ifr) != 0) throw_errno("SIOCGIFMTU " + interface);
    const bool fd_capable = ifr.ifr_mtu == static_cast<int>(CANFD_MTU);
    const bool fd_enabled = options.use_fd && fd_capable;
    if (fd_enabled) {
      const int on = 1;
      set_option(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on, "CAN_RAW_FD_FRAMES");
    }
    if (!options.filters.empty()) {
      std::vector<can_filter> filters;
      for (const auto& f : options.filters) {
        can_filter k{};
        k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0U) | (f.invert ? CAN_INV_FILTER : 0U);
        // Also match on the id type and never on RTR, so 0x123 does not pass 0x00000123.
        k.can_mask = (f.mask & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | CAN_EFF_FLAG;
        filters.push_back(k);
      }
      set_option(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                 static_cast<socklen_t>(filters.size() * sizeof(can_filter)), "CAN_RAW_FILTER");
    }
    const int own = options.receive_own ? 1 : 0;
    set_option(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, "CAN_RAW_RECV_OWN_MSGS");
    if (options.error_frames) {
      const can_err_mask_t mask = CAN_ERR_MASK;
      set_option(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask, "CAN_RAW_ERR_FILTER");
    }
    if (options.timestamps) {
      const int on = 1;
      set_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS");
    }
    const int on = 1;
    set_option(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL");
    if (options.send_buffer_bytes > 0)
      set_option(fd, SOL_SOCKET, SO_SNDBUF, &options.send_buffer_bytes,
                 sizeof options.send_buffer_bytes, "SO_SNDBUF");
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(index);
    if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
      throw_errno("cannot bind a CAN socket to " + interface);
    return std::unique_ptr<SocketCanTransport>{new SocketCanTransport{fd, interface, fd_enabled}};
  } catch (...) {
    ::close(fd);
    throw;
  }
}

SocketCanTransport::SocketCanTransport(int fd, std::string interface, bool fd_enabled)
    : fd_{fd}, interface_{std::move(interface)}, fd_enabled_{fd_enabled} {}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

long SocketCanTransport::sys_write(int fd, const void* buffer, std::size_t size) {
  return ::write(fd, buffer, size);
}

BusState SocketCanTransport::bus_state() const {
  std::lock_guard lock{state_mutex_};
  return state_;
}

IoStatus SocketCanTransport::send(const CanFrame& frame, Duration timeout) {
  const std::uint32_t id_mask = frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
  if ((frame.id & ~id_mask) != 0 || (frame.fd && (!fd_enabled_ || !is_valid_fd_size(frame.size))) ||
      (!frame.fd && frame.size > CAN_MAX_DLEN)) {
    set_last_error("frame " + to_string(frame) + " cannot be sent on " + name() +
                   (fd_enabled_ ? "" : " (classic CAN: at most 8 bytes, no FD)"));
    return IoStatus::error;
  }
  if (bus_state() == BusState::bus_off) {
    update_stats([](LinkStats& s) { ++s.tx_dropped; });
    set_last_error(name() + " is bus-off: restart the controller (`ip link set " + interface_ +
                   " type can restart`, or configure restart-ms)");
    return IoStatus::bus_off;
  }
  canfd_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U);
  raw.len = frame.size;
  raw.flags = frame.fd && frame.bitrate_switch ? CANFD_BRS : 0;
  std::memcpy(raw.data, frame.data.data(), frame.size);
  const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;

  const Deadline deadline{timeout};
  bool counted_full = false;
  for (;;) {
    const long n = sys_write(fd_, &raw, size);
    if (n == static_cast<long>(size)) break;
    if (n >= 0) {
      set_last_error("short write of a CAN frame on " + name());
      return IoStatus::error;
    }
    const int e = errno;
    if (e == EINTR) continue;
    if (e == ENOBUFS || e == EAGAIN) {
      // The interface's queue (txqueuelen) is full. The kernel gives no wake-up when it drains,
      // so the retry waits for the socket to be writable, at most 1 ms per step, until the
      // caller's deadline; then the caller is told and decides (the frame is not sent).
      if (!counted_full) {
        counted_full = true;
        update_stats([](LinkStats& s) { ++s.tx_queue_full; });
      }
      if (deadline.expired()) {
        update_stats([](LinkStats& s) { ++s.tx_dropped; });
        set_last_error("transmit queue of " + interface_ +
                       " stayed full (is any node acknowledging frames? raise `txqueuelen`)");
        return IoStatus::queue_full;
      }
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, std::min(deadline.poll_ms(), 1));
      continue;
    }
    set_last_error(errno_text("write to " + name()));
    if (e == ENETDOWN) return IoStatus::disconnected;
    return IoStatus::error;
  }
  update_stats([&](LinkStats& s) {
    ++s.frames_sent;
    s.bytes_sent += frame.size;
  });
  return IoStatus::ok;
}

IoStatus SocketCanTransport::receive(CanFrame& frame, Duration timeout) {
  const Deadline deadline{timeout};
  for (;;) {
    canfd_frame raw{};
    iovec iov{&raw, sizeof raw};
    alignas(cmsghdr)
        std::array<char, CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))>
            control{};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.data();
    msg.msg_controllen = control.size();
    const auto n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EINTR) continue;
      if (e != EAGAIN) {
        set_last_error(errno_text("read from " + name()));
        return e == ENETDOWN || e == ENODEV ? IoStatus::disconnected : IoStatus::error;
      }
      if (deadline.expired()) return IoStatus::timeout;
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, deadline.poll_ms());
      if (r < 0 && errno != EINTR) {
        set_last_error(errno_text("poll " + name()));
        return IoStatus::error;
      }
      if (r > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0)
        return IoStatus::disconnected;
      continue;
    }
    std::chrono::nanoseconds stamp{0};
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        stamp = std::chrono::seconds{ts.tv_sec} + std::chrono::nanoseconds{ts.tv_nsec};
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        if (dropped != dropped_by_kernel_) {
          const std::uint32_t lost = dropped - dropped_by_kernel_;
          dropped_by_kernel_ = dropped;
          push_event({LinkEvent::Kind::rx_overflow, bus_state(),
                      std::to_string(lost) + " frame(s) dropped by the socket receive queue",
                      SteadyClock::now()});
        }
      }
    }
    if (n != static_cast<long>(CAN_MTU) && n != static_cast<long>(CANFD_MTU)) continue;
    if ((raw.can_id & CAN_ERR_FLAG) != 0) {
      update_stats([](LinkStats& s) { ++s.error_frames; });
      std::vector<LinkEvent> events;
      {
        std::lock_guard lock{state_mutex_};
        const BusState before = state_;
        events = decode_can_error_frame(raw.can_id, {raw.data, CAN_ERR_DLC}, state_);
        if (state_ == BusState::bus_off && before != BusState::bus_off)
          update_stats([](LinkStats& s) { ++s.bus_off_count; });
      }
      for (auto& event : events)
        push_event(std::move(event));
      continue;
    }
    if ((raw.can_id & CAN_RTR_FLAG) != 0) continue;  // headlink never uses remote frames
    {
      // A controller that receives a data frame is on the bus again.
      std::lock_guard lock{state_mutex_};
      if (state_ == BusState::bus_off) state_ = BusState::error_active;
    }
    frame = CanFrame{};
    frame.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
    frame.id = raw.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    frame.fd = n == static_cast<long>(CANFD_MTU);
    frame.bitrate_switch = frame.fd && (raw.flags & CANFD_BRS) != 0;
    frame.size = std::min<std::uint8_t>(raw.len, frame.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
    std::memcpy(frame.data.data(), raw.data, frame.size);
    frame.rx_timestamp = stamp;
    update_stats([&](LinkStats& s) {
      ++s.frames_received;
      s.bytes_received += frame.size;
    });
    return IoStatus::ok;
  }
}

std::vector<std::string> list_can_interfaces() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator{"/sys/class/net", ec}) {
    std::ifstream type_file{entry.path() / "type"};
    int type = 0;
    if (type_file >> type && type == 280) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace vergence::transport
