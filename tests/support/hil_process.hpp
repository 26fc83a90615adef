// `vergence-hil --pty --realtime` as a child process for the duration of a test (shared by the
// tests that drive the emulator through a real pty: tests/host/app, tests/host/link).
#pragma once

#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace vergence::test {

// Started by posix_spawn with `--pty --realtime --duration D --robot ROBOT` and any `extra`
// arguments, its pty path read from the "pty: PATH" line on its stdout, stopped (SIGTERM, then
// SIGKILL) by its pid.
class HilProcess {
 public:
  HilProcess(const std::string& exe, const std::string& robot, double duration_s,
             const std::vector<std::string>& extra = {}) {
    using namespace std::chrono_literals;
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    const std::string duration = std::to_string(duration_s);
    std::vector<std::string> args{exe,      "--pty",   "--realtime", "--duration",
                                  duration, "--robot", robot};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, exe.c_str(), &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    out_ = fds[0];
    if (pid_ > 0) read_pty_line(5s);
  }
  ~HilProcess() {
    using namespace std::chrono_literals;
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      const auto deadline = std::chrono::steady_clock::now() + 3s;
      while (waitpid(pid_, &status, WNOHANG) == 0) {
        if (std::chrono::steady_clock::now() > deadline) {
          kill(pid_, SIGKILL);
          waitpid(pid_, &status, 0);
          break;
        }
        std::this_thread::sleep_for(20ms);
      }
    }
    if (out_ >= 0) close(out_);
  }
  HilProcess(const HilProcess&) = delete;
  HilProcess& operator=(const HilProcess&) = delete;

  const std::string& pty() const { return pty_; }
  const std::string& output() const { return text_; }
  pid_t pid() const { return pid_; }

 private:
  void read_pty_line(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      std::array<char, 256> buffer{};
      const ssize_t n = read(out_, buffer.data(), buffer.size());
      if (n <= 0) return;  // the child exited
      text_.append(buffer.data(), static_cast<std::size_t>(n));
      const auto at = text_.find("pty: ");
      const auto end = at == std::string::npos ? at : text_.find('\n', at);
      if (end != std::string::npos) {
        pty_ = text_.substr(at + 5, end - at - 5);
        return;
      }
    }
  }

  pid_t pid_ = -1;
  int out_ = -1;
  std::string text_;
  std::string pty_;
};

}  // namespace vergence::test
