// One owner per link: the owner lock itself (in one process and across processes, released on
// exit and on SIGKILL), and the serial line and CAN node paths that take it.
#include "vergence/transport/owner_lock.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "shell.hpp"
#include "vergence/transport/connection.hpp"
#include "vergence/transport/serial.hpp"

namespace vergence::transport {
namespace {

namespace fs = std::filesystem;

std::string self() {
  return std::to_string(getpid());
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The message of the LinkBusyError that `f` throws ("" if it throws none).
std::string busy_message(const std::function<void()>& f, int* owner = nullptr) {
  try {
    f();
  } catch (const LinkBusyError& e) {
    if (owner != nullptr) *owner = e.owner_pid();
    return e.what();
  }
  return {};
}

// A child process that runs `take` (which takes a lock), says so through a pipe and then waits
// until it is told to exit (clean exit) or is killed.
class Holder {
 public:
  explicit Holder(const std::function<void()>& take) {
    int ready[2];
    int go[2];
    if (pipe(ready) != 0 || pipe(go) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      close(ready[0]);
      close(go[1]);
      char ok = 'y';
      try {
        take();
      } catch (...) {
        ok = 'n';
      }
      [[maybe_unused]] auto w = write(ready[1], &ok, 1);
      char c = 0;
      [[maybe_unused]] auto r = read(go[0], &c, 1);  // returns when the parent closes its end
      _exit(ok == 'y' ? 0 : 1);
    }
    close(ready[1]);
    close(go[0]);
    go_ = go[1];
    char ok = 0;
    took_ = read(ready[0], &ok, 1) == 1 && ok == 'y';
    close(ready[0]);
  }
  ~Holder() {
    if (go_ >= 0) close(go_);
    if (pid_ > 0) waitpid(pid_, nullptr, 0);
  }
  Holder(const Holder&) = delete;
  Holder& operator=(const Holder&) = delete;

  bool took() const { return took_; }
  pid_t pid() const { return pid_; }
  // Lets the child exit normally and waits for it.
  void finish() {
    close(go_);
    go_ = -1;
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  void kill_hard() {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
  int go_ = -1;
  bool took_ = false;
};

class OwnerLockTest : public ::testing::Test {
 protected:
  OwnerLockTest() : dir_{test::fresh_dir("owner_lock")} {}
  ~OwnerLockTest() override { fs::remove_all(dir_); }
  OwnerLock take(const std::string& key = "vergence-test") const {
    return OwnerLock::acquire(key, "serial:/dev/test", "stop it or pass another device", dir_);
  }
  fs::path dir_;
};

TEST_F(OwnerLockTest, ASecondOpenInTheSameProcessIsRefusedNamingIt) {
  const OwnerLock first = take();
  ASSERT_TRUE(first.held());
  int owner = 0;
  const auto message = busy_message([&] { take(); }, &owner);
  EXPECT_EQ(owner, getpid());
  EXPECT_TRUE(contains(
      message, "serial:/dev/test is in use by pid " + self() + " (transport_owner_lock_test"))
      << message;
  EXPECT_TRUE(contains(message, "stop it or pass another device")) << message;
}

TEST_F(OwnerLockTest, OtherKeysAreIndependentAndAReleasedLockCanBeTakenAgain) {
  OwnerLock a = take("vergence-test-a");
  const OwnerLock b = take("vergence-test-b");
  EXPECT_TRUE(a.held() && b.held());
  a.release();
  EXPECT_FALSE(fs::exists(dir_ / "vergence-test-a.lock"));  // a clean release leaves nothing
  EXPECT_TRUE(take("vergence-test-a").held());
}

TEST_F(OwnerLockTest, TheLockFileRecordsTheOwner) {
  const OwnerLock lock = take();
  std::ifstream in{lock.path()};
  std::string pid;
  std::string command;
  std::getline(in, pid);
  std::getline(in, command);
  EXPECT_EQ(pid, self());
  EXPECT_EQ(command.rfind("transport_owner_lock_test", 0), 0u) << command;
  // Every user can take the file over once its owner is gone.
  EXPECT_EQ(fs::status(lock.path()).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                fs::perms::group_write | fs::perms::others_read | fs::perms::others_write);
}

TEST_F(OwnerLockTest, AnotherProcessIsRefusedUntilTheOwnerExits) {
  Holder holder{[&] { static OwnerLock kept = take(); }};
  ASSERT_TRUE(holder.took());
  int owner = 0;
  const auto message = busy_message([&] { take(); }, &owner);
  EXPECT_EQ(owner, holder.pid());
  EXPECT_TRUE(contains(message, "in use by pid " + std::to_string(holder.pid()) + " (")) << message;
  holder.finish();
  EXPECT_TRUE(take().held());
}

TEST_F(OwnerLockTest, AKilledOwnerLeavesNoLock) {
  Holder holder{[&] { static OwnerLock kept = take(); }};
  ASSERT_TRUE(holder.took());
  EXPECT_FALSE(busy_message([&] { take(); }).empty());
  holder.kill_hard();
  ASSERT_TRUE(fs::exists(dir_ / "vergence-test.lock"));  // left behind with a dead pid in it
  const OwnerLock lock = take();
  EXPECT_TRUE(lock.held());
  std::ifstream in{lock.path()};
  std::string pid;
  std::getline(in, pid);
  EXPECT_EQ(pid, self());
}

TEST_F(OwnerLockTest, AStaleFileWithGarbageIsTakenOver) {
  std::ofstream{dir_ / "vergence-test.lock"} << "not a pid\n";
  EXPECT_TRUE(take().held());
}

TEST(OwnerLockKeys, NameTheDeviceAndTheNode) {
  EXPECT_EQ(serial_lock_key(makedev(136, 3)), "vergence-serial-136-3");
  EXPECT_EQ(can_lock_key("vcan0", 5), "vergence-can-vcan0-node-5");
  EXPECT_EQ(can_lock_key("../x", 5), "vergence-can-.._x-node-5");  // stays in the directory
}

TEST(OwnerLockDirectory, IsOneEveryUserShares) {
  const fs::path dir = default_lock_directory();
  struct stat st {};
  ASSERT_EQ(stat(dir.c_str(), &st), 0) << dir;
  EXPECT_NE(st.st_mode & S_IWOTH, 0u) << dir;
  EXPECT_NE(st.st_mode & S_ISVTX, 0u) << dir;
}

TEST(OwnerLockProcesses, FindsWhoHasAFileOpenAndWhoFlockedIt) {
  const fs::path dir = test::fresh_dir("owner_lock_open");
  const fs::path file = dir / "device";
  std::ofstream{file} << "x";
  Holder holder{[&] {
    const int fd = open(file.c_str(), O_RDONLY);
    if (fd < 0 || flock(fd, LOCK_EX) != 0) throw 1;
  }};
  ASSERT_TRUE(holder.took());
  const auto pids = processes_with_open(file.string());
  EXPECT_EQ(pids, std::vector<int>{holder.pid()});
  struct stat st {};
  ASSERT_EQ(stat(file.c_str(), &st), 0);
  EXPECT_EQ(flock_holder(st.st_dev, st.st_ino), std::optional<int>{holder.pid()});
  EXPECT_TRUE(contains(describe_process(holder.pid()),
                       std::to_string(holder.pid()) + " (transport_owner_lock_test"));
  holder.finish();
  EXPECT_TRUE(processes_with_open(file.string()).empty());
  EXPECT_EQ(flock_holder(st.st_dev, st.st_ino), std::nullopt);
  fs::remove_all(dir);
}

TEST(OwnerLockMessages, SayWhoAndWhatToDo) {
  EXPECT_EQ(in_use_message("serial:/dev/pts/3", 0, "stop it or pass another device"),
            "serial:/dev/pts/3 is in use by another program (its pid is not visible to this "
            "user): stop it or pass another device");
  // A pid whose command line cannot be read is named with what its lock file recorded.
  EXPECT_EQ(in_use_message("can:vcan0 node 5", 999999999, "stop it", "vergence head monitor"),
            "can:vcan0 node 5 is in use by pid 999999999 (vergence head monitor): stop it");
}

// ---- serial lines --------------------------------------------------------------------------

TEST(SerialOwner, ASecondOpenOfThePtyIsRefusedNamingTheFirstAlsoForRoot) {
  auto pty = open_pty();
  auto first = SerialTransport::open(pty.slave_path);
  const auto message = busy_message([&] { SerialTransport::open(pty.slave_path); });
  EXPECT_TRUE(contains(message, "serial:" + pty.slave_path + " is in use by pid " + self() + " ("))
      << message;
  EXPECT_TRUE(contains(message, "stop it or pass another device")) << message;
  first.reset();
  EXPECT_NO_THROW(SerialTransport::open(pty.slave_path));  // the lock went with the first
}

TEST(SerialOwner, AnotherNameOfTheSameDeviceIsTheSameLine) {
  auto pty = open_pty();
  const fs::path dir = test::fresh_dir("serial_owner_alias");
  const fs::path alias = dir / "ttyHEAD";
  fs::create_symlink(pty.slave_path, alias);
  auto first = SerialTransport::open(pty.slave_path);
  EXPECT_FALSE(busy_message([&] { SerialTransport::open(alias.string()); }).empty());
  fs::remove_all(dir);
}

TEST(SerialOwner, NoExclusiveFlagIsLeftOnTheLine) {
  // TIOCEXCL outlives the program that set it on a pty (until the master closes), so a non-root
  // user's next open failed with EBUSY. The owner lock replaces it.
  auto pty = open_pty();
  auto line = SerialTransport::open(pty.slave_path);
  const int probe = open(pty.slave_path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(probe, 0);
  int exclusive = -1;
  ASSERT_EQ(ioctl(probe, TIOCGEXCL, &exclusive), 0);
  EXPECT_EQ(exclusive, 0);
  close(probe);
}

TEST(SerialOwner, AnotherProcessIsRefusedUntilItIsKilled) {
  auto pty = open_pty();
  Holder holder{[&] { static auto kept = SerialTransport::open(pty.slave_path); }};
  ASSERT_TRUE(holder.took());
  int owner = 0;
  const auto message = busy_message([&] { SerialTransport::open(pty.slave_path); }, &owner);
  EXPECT_EQ(owner, holder.pid());
  EXPECT_TRUE(contains(message, "is in use by pid " + std::to_string(holder.pid()))) << message;
  holder.kill_hard();
  EXPECT_NO_THROW(SerialTransport::open(pty.slave_path));
}

TEST(SerialOwner, AProgramThatFlocksTheDeviceIsAnOwnerToo) {
  // As picocom does, or a vergence that uses another lock directory.
  auto pty = open_pty();
  const int other = open(pty.slave_path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(other, 0);
  ASSERT_EQ(flock(other, LOCK_EX | LOCK_NB), 0);
  int owner = 0;
  const auto message = busy_message([&] { SerialTransport::open(pty.slave_path); }, &owner);
  EXPECT_EQ(owner, getpid());
  EXPECT_TRUE(contains(message, "is in use by pid " + self())) << message;
  close(other);
  EXPECT_NO_THROW(SerialTransport::open(pty.slave_path));
}

TEST(SerialOwner, TheEmulatorsEndOfThePtyIsNoOwner) {
  auto pty = open_pty();  // the master end, as vergence-hil --pty holds it
  EXPECT_NO_THROW(SerialTransport::open(pty.slave_path));
}

TEST(SerialOwner, NotExclusiveTakesNoLock) {
  auto pty = open_pty();
  auto first = SerialTransport::open(pty.slave_path);
  EXPECT_NO_THROW(SerialTransport::open(pty.slave_path, {.exclusive = false}));
}

// ---- CAN nodes ------------------------------------------------------------------------------

TEST(CanOwner, TheNodeIsLockedBeforeTheBusIsOpened) {
  // Without a CAN interface here: a program that holds node 5 of "nocan7" makes open_connection
  // refuse that node with the owner's name before it touches the bus, while node 6 gets as far
  // as opening the bus (which fails: there is none).
  const OwnerLock held = OwnerLock::acquire(can_lock_key("nocan7", 5), "can:nocan7 node 5", "-");
  LinkSpec spec;
  spec.kind = LinkSpec::Kind::can;
  spec.target = "nocan7";
  spec.node_id = 5;
  int owner = 0;
  const auto message = busy_message([&] { open_connection(spec); }, &owner);
  EXPECT_EQ(owner, getpid());
  EXPECT_TRUE(contains(message, "can:nocan7 node 5 is in use by pid " + self())) << message;
  EXPECT_TRUE(contains(message, "--node")) << message;
  spec.node_id = 6;
  try {
    open_connection(spec);
    FAIL() << "nocan7 should not exist";
  } catch (const LinkBusyError& e) {
    FAIL() << e.what();
  } catch (const LinkError& e) {
    // No such interface (or, on a kernel without CAN, no CAN socket): not "in use".
    EXPECT_FALSE(contains(e.what(), "in use")) << e.what();
  }
  // The failed open released node 6 again.
  EXPECT_TRUE(OwnerLock::acquire(can_lock_key("nocan7", 6), "can:nocan7 node 6", "-").held());
}

}  // namespace
}  // namespace vergence::transport
