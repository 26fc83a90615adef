// `vergence-hil` as a user starts it (issue 16): from outside the repository with its defaults,
// serving on a pty until it is stopped, and refusing numbers it cannot use by the option's name.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <spawn.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

using namespace std::chrono_literals;

// The child's stdout and stderr through one pipe each, read until a pattern or the child's end.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& cwd) {
    int out[2];
    int err[2];
    if (pipe(out) != 0 || pipe(err) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);
    for (const int fd : {out[0], out[1], err[0], err[1]})
      posix_spawn_file_actions_addclose(&actions, fd);
    std::vector<std::string> copy = args;
    std::vector<char*> argv;
    for (auto& a : copy)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, copy[0].c_str(), &actions, nullptr, argv.data(), environ) != 0)
      pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    close(err[1]);
    out_ = out[0];
    err_ = err[0];
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) close(out_);
    if (err_ >= 0) close(err_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& out() const { return out_text_; }
  const std::string& err() const { return err_text_; }

  // Reads both pipes until stdout holds `pattern`, both pipes are closed (the child exited) or
  // `timeout` passed. True when the pattern was seen.
  bool read_until(const std::string& pattern, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out_text_.find(pattern) == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || (out_ < 0 && err_ < 0)) return false;
      std::array<pollfd, 2> p{pollfd{out_, POLLIN, 0}, pollfd{err_, POLLIN, 0}};
      if (poll(p.data(), p.size(), static_cast<int>(left.count())) <= 0) continue;
      drain(p[0], out_, out_text_);
      drain(p[1], err_, err_text_);
    }
    return true;
  }

  // Waits for the exit (bounded): the exit code, or -1 when it did not exit in time. The pipes
  // close when the child exits; only then is it reaped, with a blocking wait.
  int wait_exit(std::chrono::milliseconds timeout) {
    read_until("\x01never printed\x01", timeout);
    if (out_ >= 0 || err_ >= 0) return -1;  // still running
    int status = 0;
    if (waitpid(pid_, &status, 0) != pid_) return -1;
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  // Reads the child's pipes until `fd` is readable (true), or the child exits or `timeout`
  // passes (false).
  bool wait_readable(int fd, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out_ >= 0 || err_ >= 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      std::array<pollfd, 3> p{pollfd{fd, POLLIN, 0}, pollfd{out_, POLLIN, 0},
                              pollfd{err_, POLLIN, 0}};
      if (poll(p.data(), p.size(), static_cast<int>(left.count())) <= 0) continue;
      drain(p[1], out_, out_text_);
      drain(p[2], err_, err_text_);
      if ((p[0].revents & POLLIN) != 0) return true;
    }
    return false;
  }

 private:
  static void drain(const pollfd& p, int& fd, std::string& text) {
    if (fd < 0 || (p.revents & (POLLIN | POLLHUP)) == 0) return;
    std::array<char, 4096> buffer{};
    const ssize_t n = read(fd, buffer.data(), buffer.size());
    if (n <= 0) {
      close(fd);
      fd = -1;
      return;
    }
    text.append(buffer.data(), static_cast<std::size_t>(n));
  }

  pid_t pid_ = -1;
  int out_ = -1;
  int err_ = -1;
  bool reaped_ = false;
  std::string out_text_;
  std::string err_text_;
};

std::string outside_the_repository() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("vergence-hil-cli-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

// The simulated time of the last complete row of a ground-truth log, in seconds (0 before one).
double last_logged_s(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string line;
  std::string last;
  while (std::getline(in, line)) {
    if (!in.eof() && !line.empty() && line[0] != '#' && line.rfind("time_us", 0) != 0) last = line;
  }
  return last.empty() ? 0.0 : std::stod(last.substr(0, last.find(','))) * 1e-6;
}

TEST(VergenceHilCli, StartsOutsideTheRepositoryAndServesUntilSigterm) {
  // No --robot, no --duration: the robot file is found from a folder outside the repository,
  // and the served emulator does not stop on its own. It used to fail at once
  // ("config/robot/default.yaml: cannot open"), and with --robot it ended after the default
  // 10 simulated seconds. Its ground-truth log tells the simulated time as it runs (inotify on
  // the file: no polling), whatever the machine's load makes of the wall clock.
  const std::filesystem::path dir = outside_the_repository();
  const std::filesystem::path log = dir / "truth.csv";
  std::filesystem::remove(log);
  Child hil({VERGENCE_HIL_EXE, "--pty", "--log", log.string(), "--log-rate", "10"}, dir.string());
  ASSERT_GT(hil.pid(), 0);
  ASSERT_TRUE(hil.read_until("pty: ", 30s)) << hil.err();
  const int watch = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  ASSERT_GE(watch, 0);
  ASSERT_GE(inotify_add_watch(watch, log.c_str(), IN_MODIFY), 0);
  const auto deadline = std::chrono::steady_clock::now() + 240s;
  double simulated_s = last_logged_s(log);
  while (simulated_s < 10.5 && std::chrono::steady_clock::now() < deadline) {
    if (!hil.wait_readable(watch, 5s)) {
      if (hil.wait_exit(0s) != -1) break;  // it exited
      continue;
    }
    std::array<char, 4096> events{};
    while (read(watch, events.data(), events.size()) > 0) {
    }
    simulated_s = last_logged_s(log);
  }
  close(watch);
  // Past the old default of 10 s it is still serving (its exit would have closed the pipes).
  ASSERT_GE(simulated_s, 10.5) << "stopped at " << simulated_s << " s: " << hil.err();
  ASSERT_EQ(hil.wait_exit(0s), -1) << "exited on its own: " << hil.err();
  ASSERT_EQ(kill(hil.pid(), SIGTERM), 0);
  EXPECT_EQ(hil.wait_exit(30s), 0) << hil.err();
  EXPECT_NE(hil.err().find("vergence-hil: ran "), std::string::npos) << hil.err();
}

TEST(VergenceHilCli, TheConfigFolderComesFromVergenceConfigWhenSet) {
  const std::string dir = outside_the_repository();
  ::setenv("VERGENCE_CONFIG", "/nonexistent/config", 1);
  Child hil({VERGENCE_HIL_EXE, "--duration", "0.01"}, dir);
  ::unsetenv("VERGENCE_CONFIG");
  EXPECT_EQ(hil.wait_exit(30s), 2) << hil.err();
  EXPECT_NE(hil.err().find("/nonexistent/config/robot/default.yaml"), std::string::npos)
      << hil.err();
  EXPECT_NE(hil.err().find("VERGENCE_CONFIG"), std::string::npos) << hil.err();
  // Unset, the source tree's config/ serves from anywhere: a short run without a transport.
  Child plain({VERGENCE_HIL_EXE, "--duration", "0.01"}, dir);
  EXPECT_EQ(plain.wait_exit(30s), 0) << plain.err();
}

TEST(VergenceHilCli, NumbersItCannotUseAreRefusedByTheOptionsName) {
  // `--duration nan` used to pass CLI11's NonNegativeNumber and spin at 96 % CPU forever.
  const std::string dir = outside_the_repository();
  const std::vector<std::vector<std::string>> cases{
      {"--duration", "nan"},   {"--duration", "inf"}, {"--duration", "-1"},
      {"--log-rate", "nan"},   {"--log-rate", "0"},   {"--boot-time", "inf"},
      {"--boot-time", "-0.5"}, {"--seed", "-1"},      {"--seed", "18446744073709551616"},
      {"--duration", "1e999"}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c[0] + " " + c[1]);
    Child hil({VERGENCE_HIL_EXE, c[0], c[1], "--pty"}, dir);
    EXPECT_EQ(hil.wait_exit(30s), 2) << hil.err();
    EXPECT_NE(hil.err().find(c[0] + ": expected "), std::string::npos) << hil.err();
    EXPECT_EQ(hil.out().find("pty: "), std::string::npos) << "it started: " << hil.out();
  }
}

}  // namespace
