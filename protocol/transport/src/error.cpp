#include "vergence/transport/error.hpp"

#include <cerrno>
#include <cstring>

namespace vergence::transport {

std::string errno_text(const std::string& what) {
  const int e = errno;
  return what + ": " + std::strerror(e);
}

void throw_errno(const std::string& what) {
  throw LinkError{errno_text(what)};
}

}  // namespace vergence::transport
