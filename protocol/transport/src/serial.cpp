#include "vergence/transport/serial.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <optional>
#include <utility>

namespace vergence::transport {
namespace {

void make_raw(int fd, int baud, const std::string& name) {
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) throw_errno("tcgetattr " + name);
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  // VMIN 1 with O_NONBLOCK: "no data" is EAGAIN, so a read of 0 bytes always means hangup
  // (with VMIN 0 the kernel would return 0 for both).
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  if (baud > 0) {
    const auto speed = static_cast<speed_t>(baud_constant(baud));
    cfsetispeed(&tio, speed);
    cfsetospeed(&tio, speed);
  }
  if (tcsetattr(fd, TCSANOW, &tio) != 0) throw_errno("tcsetattr " + name);
}

constexpr const char* kAdvice = "stop it or pass another device";

// The owner lock of the line at `path`, keyed by its device number, so that every name of one
// device (/dev/ttyACM0, a /dev/serial/by-id link to it) is one lock.
OwnerLock lock_line(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw_errno("cannot open serial device " + path);
  const std::string key =
      S_ISCHR(st.st_mode) ? serial_lock_key(st.st_rdev)
                          : "vergence-file-" + std::to_string(major(st.st_dev)) + "-" +
                                std::to_string(minor(st.st_dev)) + "-" + std::to_string(st.st_ino);
  return OwnerLock::acquire(key, "serial:" + path, kAdvice);
}

// The device itself is flocked too: that also keeps out a program that uses another lock
// directory, and tools that flock the line (picocom does).
void flock_device(int fd, const std::string& path) {
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return;
  if (errno != EWOULDBLOCK) throw_errno("cannot lock serial device " + path);
  struct stat st {};
  std::optional<int> holder;
  if (::fstat(fd, &st) == 0) holder = flock_holder(st.st_dev, st.st_ino);
  const int pid = holder.value_or(0);
  throw LinkBusyError{in_use_message("serial:" + path, pid, kAdvice), pid};
}

// read/write errors that mean the other end is gone (pty peer closed, USB CDC unplugged).
bool is_hangup(int e) {
  return e == EIO || e == ENXIO || e == ENODEV || e == EPIPE;
}

}  // namespace

unsigned baud_constant(int baud) {
  struct Entry {
    int baud;
    speed_t constant;
  };
  static constexpr std::array<Entry, 19> kTable{{{1200, B1200},
                                                 {2400, B2400},
                                                 {4800, B4800},
                                                 {9600, B9600},
                                                 {19200, B19200},
                                                 {38400, B38400},
                                                 {57600, B57600},
                                                 {115200, B115200},
                                                 {230400, B230400},
                                                 {460800, B460800},
                                                 {500000, B500000},
                                                 {576000, B576000},
                                                 {921600, B921600},
                                                 {1000000, B1000000},
                                                 {1500000, B1500000},
                                                 {2000000, B2000000},
                                                 {2500000, B2500000},
                                                 {3000000, B3000000},
                                                 {4000000, B4000000}}};
  for (const auto& e : kTable)
    if (e.baud == baud) return e.constant;
  throw LinkError{"unsupported serial baud rate " + std::to_string(baud) +
                  " (expected one of 9600, 115200, 230400, 460800, 921600, 1000000, 2000000, "
                  "3000000, 4000000, ...)"};
}

std::unique_ptr<SerialTransport> SerialTransport::open(const std::string& path,
                                                       SerialOptions options) {
  // The lock comes first, so that a line in use is not even opened (opening a serial line can
  // raise DTR, which resets some boards).
  OwnerLock lock = options.exclusive ? lock_line(path) : OwnerLock{};
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0 && errno == EBUSY)
    throw LinkError{errno_text("cannot open serial device " + path) +
                    " (another program holds it with TIOCEXCL; on a pty that flag outlives the "
                    "program that set it until the other end, e.g. vergence-hil, is restarted)"};
  if (fd < 0) throw_errno("cannot open serial device " + path);
  try {
    if (options.exclusive) flock_device(fd, path);
    make_raw(fd, options.baud, path);
    tcflush(fd, TCIOFLUSH);
  } catch (...) {
    ::close(fd);
    throw;
  }
  std::unique_ptr<SerialTransport> line{new SerialTransport{fd, "serial:" + path}};
  line->lock_ = std::move(lock);
  return line;
}

std::unique_ptr<SerialTransport> SerialTransport::adopt(int fd, std::string name) {
  const int flags = fcntl(fd, F_GETFL);
  if (flags < 0 || fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
    const auto text = errno_text("cannot make " + name + " non-blocking");
    ::close(fd);
    throw LinkError{text};
  }
  if (isatty(fd)) {
    try {
      make_raw(fd, 0, name);
    } catch (...) {
      ::close(fd);
      throw;
    }
  }
  return std::unique_ptr<SerialTransport>{new SerialTransport{fd, std::move(name)}};
}

SerialTransport::~SerialTransport() {
  if (fd_ >= 0) ::close(fd_);
}

IoResult SerialTransport::write(std::span<const std::uint8_t> bytes, Duration timeout) {
  const Deadline deadline{timeout};
  std::size_t done = 0;
  IoStatus status = IoStatus::ok;
  while (done < bytes.size()) {
    const auto n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN) {
      status = is_hangup(errno) ? IoStatus::disconnected : IoStatus::error;
      set_last_error(errno_text("write to " + name_));
      break;
    }
    if (deadline.expired()) {
      status = IoStatus::timeout;
      break;
    }
    pollfd p{fd_, POLLOUT, 0};
    const int r = ::poll(&p, 1, deadline.poll_ms());
    if (r < 0 && errno != EINTR) {
      status = IoStatus::error;
      set_last_error(errno_text("poll " + name_));
      break;
    }
    if (r > 0 && (p.revents & (POLLHUP | POLLERR)) != 0 && (p.revents & POLLOUT) == 0) {
      status = IoStatus::disconnected;
      break;
    }
  }
  update_stats([&](LinkStats& s) { s.bytes_sent += done; });
  return {status, done};
}

IoResult SerialTransport::read(std::span<std::uint8_t> buffer, Duration timeout) {
  if (buffer.empty()) return {IoStatus::ok, 0};
  const Deadline deadline{timeout};
  for (;;) {
    const auto n = ::read(fd_, buffer.data(), buffer.size());
    if (n > 0) {
      update_stats([&](LinkStats& s) { s.bytes_received += static_cast<std::size_t>(n); });
      return {IoStatus::ok, static_cast<std::size_t>(n)};
    }
    if (n == 0) return {IoStatus::disconnected, 0};  // end of file: the other end closed
    if (errno == EINTR) continue;
    if (errno != EAGAIN) {
      set_last_error(errno_text("read from " + name_));
      return {is_hangup(errno) ? IoStatus::disconnected : IoStatus::error, 0};
    }
    if (deadline.expired()) return {IoStatus::timeout, 0};
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, deadline.poll_ms());
    if (r < 0 && errno != EINTR) {
      set_last_error(errno_text("poll " + name_));
      return {IoStatus::error, 0};
    }
    if (r > 0 && (p.revents & POLLIN) == 0 && (p.revents & (POLLHUP | POLLERR)) != 0)
      return {IoStatus::disconnected, 0};
  }
}

Pty open_pty() {
  const int fd = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw_errno("posix_openpt");
  if (grantpt(fd) != 0 || unlockpt(fd) != 0) {
    const auto text = errno_text("grantpt/unlockpt");
    ::close(fd);
    throw LinkError{text};
  }
  std::array<char, 128> path{};
  if (ptsname_r(fd, path.data(), path.size()) != 0) {
    const auto text = errno_text("ptsname_r");
    ::close(fd);
    throw LinkError{text};
  }
  std::string slave = path.data();
  auto master = SerialTransport::adopt(fd, "pty:" + slave);
  return {std::move(master), std::move(slave)};
}

}  // namespace vergence::transport
