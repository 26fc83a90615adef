// A TCP port of the loopback interface that nothing listens on now: the kernel's pick for a
// socket bound to port 0, closed again (for a test that starts a server on a port it names).
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>

namespace vergence::test {

// Whether a socket can be bound to `port` of 127.0.0.1 now.
inline bool port_is_free(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

// A free port whose next one is free too (a server per vehicle on consecutive ports).
inline int free_port_pair() {
  int p = free_port();
  for (int attempt = 0; attempt < 50 && (p >= 65535 || !port_is_free(p + 1)); ++attempt)
    p = free_port();
  return p;
}

}  // namespace vergence::test
