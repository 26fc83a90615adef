// The exception a transport throws when it cannot be opened or configured. Runtime I/O
// outcomes (timeouts, unplug, bus-off) are IoStatus values, not exceptions.
#pragma once

#include <stdexcept>
#include <string>

namespace vergence::transport {

class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "<what>: <strerror(errno)>" for the current errno.
std::string errno_text(const std::string& what);
// Throws LinkError(errno_text(what)).
[[noreturn]] void throw_errno(const std::string& what);

}  // namespace vergence::transport
