// One owner per link, end to end: the `vergence` executable against `vergence-hil --pty` (the
// firmware core behind a real pty). Commands one after another all get the line, also for a
// user who is not root (the TIOCEXCL that used to be left on the pty refused the second); a
// program that holds the line (`head monitor`) makes another fail with exit code 3 and a
// message naming it, for root as well, and once it is killed the line is free again.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <string>
#include <vector>

#include "hil_process.hpp"
#include "shell.hpp"

namespace {

using vergence::test::Output;
using vergence::test::run;

const std::string kVergence = VERGENCE_EXE;

// A user other than the one running the test: `nobody` through setpriv when the test runs as
// root; when it does not, the test's own user already is one.
std::string as_other_user() {
  return geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
}

// `vergence head monitor --json` on the pty until killed; started once it printed its first
// message, that is once it holds the link.
class Monitor {
 public:
  Monitor(const std::string& pty, const std::string& prefix) {
    using namespace std::chrono_literals;
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    const std::string command =
        "exec " + prefix + kVergence + " head monitor --json --duration 120 --serial " + pty;
    std::vector<std::string> args{"/bin/sh", "-c", command};
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, "/bin/sh", &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    out_ = fds[0];
    // Bounded wait for the first JSON line (the session is open then).
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (pid_ > 0 && text_.find('{') == std::string::npos &&
           std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char buffer[4096];
      const ssize_t n = read(out_, buffer, sizeof buffer);
      if (n <= 0) break;  // it exited
      text_.append(buffer, static_cast<std::size_t>(n));
    }
  }
  ~Monitor() { kill_hard(); }
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;

  bool running() const { return text_.find('{') != std::string::npos; }
  pid_t pid() const { return pid_; }
  const std::string& output() const { return text_; }
  // SIGKILL: the monitor gets no chance to clean up, as in a crash.
  void kill_hard() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
    if (out_ >= 0) close(out_);
    out_ = -1;
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::string text_;
};

class LinkOwner : public ::testing::Test {
 protected:
  LinkOwner() : hil_{VERGENCE_HIL_EXE, VERGENCE_SOURCE_DIR "/config/robot/default.yaml", 120.0} {
    // vergence-hil makes the pty for its own user (mode 0620); let the other user open it.
    if (!hil_.pty().empty()) chmod(hil_.pty().c_str(), 0666);
  }
  std::string status(const std::string& prefix = "") const {
    return prefix + kVergence + " head status --serial " + hil_.pty();
  }
  vergence::test::HilProcess hil_;
};

TEST_F(LinkOwner, CommandsOneAfterAnotherAllGetTheLine) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  for (int i = 0; i < 2; ++i) {
    const Output out = run(status());
    ASSERT_EQ(out.status, 0) << "run " << i << ": " << out.text;
    EXPECT_NE(out.text.find("mode operational"), std::string::npos) << out.text;
  }
}

TEST_F(LinkOwner, CommandsOneAfterAnotherAllGetTheLineForAUserWhoIsNotRoot) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  for (int i = 0; i < 3; ++i) {
    const Output out = run(status(as_other_user()));
    ASSERT_EQ(out.status, 0) << "run " << i << ": " << out.text;
    EXPECT_NE(out.text.find("mode operational"), std::string::npos) << out.text;
  }
  // And root (or the test's user) after them.
  const Output out = run(status());
  EXPECT_EQ(out.status, 0) << out.text;
}

TEST_F(LinkOwner, AHeldLinkRefusesASecondProgramNamingItUntilItIsKilled) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  Monitor monitor{hil_.pty(), ""};
  ASSERT_TRUE(monitor.running()) << monitor.output();
  const Output refused = run(status());
  EXPECT_EQ(refused.status, 3) << refused.text;
  const std::string owner = "serial:" + hil_.pty() + " is in use by pid " +
                            std::to_string(monitor.pid()) + " (vergence head monitor --json";
  EXPECT_NE(refused.text.find(owner), std::string::npos) << refused.text;
  EXPECT_NE(refused.text.find("stop it or pass another device"), std::string::npos) << refused.text;
  monitor.kill_hard();
  const Output after = run(status());
  EXPECT_EQ(after.status, 0) << after.text;
}

TEST_F(LinkOwner, TheOwnerOfAnotherUserIsRespectedAndNamedBothWays) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  {
    Monitor theirs{hil_.pty(), as_other_user()};
    ASSERT_TRUE(theirs.running()) << theirs.output();
    const Output refused = run(status());
    EXPECT_EQ(refused.status, 3) << refused.text;
    EXPECT_NE(refused.text.find("is in use by pid " + std::to_string(theirs.pid()) +
                                " (vergence head monitor"),
              std::string::npos)
        << refused.text;
  }
  {
    Monitor mine{hil_.pty(), ""};
    ASSERT_TRUE(mine.running()) << mine.output();
    const Output refused = run(status(as_other_user()));
    EXPECT_EQ(refused.status, 3) << refused.text;
    EXPECT_NE(refused.text.find("serial:" + hil_.pty() + " is in use by "), std::string::npos)
        << refused.text;
  }
  const Output after = run(status(as_other_user()));
  EXPECT_EQ(after.status, 0) << after.text;
}

}  // namespace
