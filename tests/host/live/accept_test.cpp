// The live server when the process has no file descriptor left (EMFILE): a connection waiting in
// the backlog cannot be accepted, and accepting again at once would fail at once — a loop at
// full speed on the io thread. The server pauses 100 ms between attempts, and the client
// waiting in the backlog is served once descriptors are free again.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "vergence/live/server.hpp"

namespace vergence::live {
namespace {

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// In a child process: waits for a byte on `go`, then asks the server for `/` over plain HTTP;
// exits 0 when the answer is an HTTP 200, 1 otherwise (at most 20 s: alarm).
[[noreturn]] void client(int go, std::uint16_t port) {
  ::alarm(20);
  char c = 0;
  if (::read(go, &c, 1) != 1) ::_exit(2);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) ::_exit(3);
  const char request[] = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  if (::write(fd, request, sizeof request - 1) != static_cast<ssize_t>(sizeof request - 1))
    ::_exit(4);
  char answer[16] = {};
  std::size_t got = 0;
  while (got < 12) {
    const ssize_t n = ::read(fd, answer + got, 12 - got);
    if (n <= 0) ::_exit(5);
    got += static_cast<std::size_t>(n);
  }
  ::_exit(std::strncmp(answer, "HTTP/1.1 200", 12) == 0 ? 0 : 1);
}

TEST(LiveServerAccept, NoDescriptorLeftPausesTheAcceptsAndTheWaitingClientIsServedAfter) {
  ServerOptions o;
  o.port = 0;
  Server server{o};
  int go[2];
  ASSERT_EQ(::pipe(go), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) client(go[0], server.port());
  ::close(go[0]);

  // This process's descriptors, all but a few more, then every one of those taken.
  int highest = 0;
  for (const auto& e : std::filesystem::directory_iterator{"/proc/self/fd"})
    highest = std::max(highest, std::stoi(e.path().filename().string()));
  rlimit before{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &before), 0);
  rlimit low = before;
  low.rlim_cur = static_cast<rlim_t>(highest + 16);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &low), 0);
  std::vector<int> taken;
  for (int fd; (fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC)) >= 0;)
    taken.push_back(fd);
  const int open_errno = errno;

  // The client connects (into the backlog: the kernel completes the handshake) and the server
  // cannot accept it. Over a second, the io thread tries about ten times, and spins not.
  ASSERT_EQ(::write(go[1], "x", 1), 1);
  const double cpu_start = process_cpu_s();
  std::this_thread::sleep_for(std::chrono::seconds{1});
  const double cpu = process_cpu_s() - cpu_start;
  const ServerStats starved = server.stats();
  for (const int fd : taken)
    ::close(fd);
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &before), 0);
  EXPECT_EQ(open_errno, EMFILE);
  EXPECT_GE(starved.accept_errors, 3U) << "the server tried to accept";
  EXPECT_LE(starved.accept_errors, 30U) << "a pause between tries, not a loop";
  EXPECT_LT(cpu, 0.3) << "seconds of CPU in the second without descriptors";

  // Descriptors again: the waiting client is accepted and answered.
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ::close(go[1]);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the client in the backlog got its page";
  EXPECT_GE(server.stats().http_requests + server.stats().files_served, 1U);
}

}  // namespace
}  // namespace vergence::live
