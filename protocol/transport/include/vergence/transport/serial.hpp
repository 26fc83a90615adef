// Serial lines (termios) and pseudo-terminals. The head controller's USB CDC port and its debug
// UART are serial lines; ptys join the emulator and the host in tests.
#pragma once

#include <memory>
#include <string>

#include "vergence/transport/error.hpp"
#include "vergence/transport/owner_lock.hpp"
#include "vergence/transport/transport.hpp"

namespace vergence::transport {

struct SerialOptions {
  int baud = 1'000'000;  // ignored by ptys and USB CDC, but must be one termios knows
  // One owner (owner_lock.hpp): a second program that opens the line is refused, naming this one,
  // instead of stealing its bytes. Nothing is left on the line when this one closes or dies.
  bool exclusive = true;
};

// A byte stream over a file descriptor the transport owns (a tty, a pty master or slave).
class SerialTransport final : public StreamTransport {
 public:
  // Opens `path` in raw mode (8N1, no flow control, no echo). Throws LinkBusyError if another
  // program owns the line, LinkError on any other failure.
  static std::unique_ptr<SerialTransport> open(const std::string& path, SerialOptions options = {});
  // Takes ownership of an already open descriptor (e.g. a pty master) and makes it raw.
  static std::unique_ptr<SerialTransport> adopt(int fd, std::string name);
  ~SerialTransport() override;

  std::string name() const override { return name_; }
  IoResult write(std::span<const std::uint8_t> bytes, Duration timeout) override;
  IoResult read(std::span<std::uint8_t> buffer, Duration timeout) override;
  int fd() const { return fd_; }

 private:
  SerialTransport(int fd, std::string name) : fd_{fd}, name_{std::move(name)} {}
  int fd_;
  std::string name_;
  OwnerLock lock_;  // released after fd_ is closed
};

// A new pseudo-terminal: `master` is the end a program keeps (e.g. the emulator), `slave_path`
// (/dev/pts/N) the one another opens as if it were a serial device.
struct Pty {
  std::unique_ptr<SerialTransport> master;
  std::string slave_path;
};
Pty open_pty();

// The termios speed constant for a baud rate, or throws LinkError naming the rate.
unsigned baud_constant(int baud);

}  // namespace vergence::transport
