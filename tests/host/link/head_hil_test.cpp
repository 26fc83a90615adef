// `vergence head` against the emulated head controller: the CLI against `vergence-hil --pty`
// (the firmware core, and the board's bootloader logic over its emulated application slot) —
// status, enable, moves, saccades, stop, faults, the monitor table, parameters, flashing (a
// synthetic image of another version and the real head-controller.bin of the firmware build),
// and the client's reconnection after the emulated controller resets.
#include <gtest/gtest.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <csignal>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "headlink/image.hpp"
#include "hil_process.hpp"
#include "shell.hpp"
#include "test_image.hpp"
#include "vergence/link/client.hpp"
#include "vergence/transport/channel.hpp"
#include "vergence/transport/serial.hpp"

namespace {

namespace fs = std::filesystem;
namespace image = headlink::image;

using vergence::test::fresh_dir;
using vergence::test::Output;
using vergence::test::run;

fs::path write_image(const fs::path& path, image::Version v, std::size_t payload = 30000) {
  const auto img = vergence::boot::test::make_image(v, payload);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
  return path;
}

// The position `vergence head status` prints for an axis ("  pan  holding  0.200000 ...").
double status_position(const std::string& status, const std::string& axis) {
  std::istringstream lines(status);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string name, mode;
    double position = 0;
    if (words >> name >> mode >> position && name == axis) return position;
  }
  return std::nan("");
}

class HeadFlash : public ::testing::Test {
 protected:
  explicit HeadFlash(std::vector<std::string> extra = {})
      : dir_(fresh_dir("head_hil")),
        hil_(VERGENCE_HIL_EXE, VERGENCE_SOURCE_DIR "/config/robot/default.yaml", 120.0,
             with_slot(extra, dir_)) {}
  static std::vector<std::string> with_slot(std::vector<std::string> extra, const fs::path& dir) {
    extra.insert(extra.end(), {"--app-slot", (dir / "slot.bin").string()});
    return extra;
  }
  ~HeadFlash() override { fs::remove_all(dir_); }

  std::string head(const std::string& args) const {
    return std::string(VERGENCE_EXE) + " head " + args + " --serial " + hil_.pty();
  }

  fs::path dir_;
  vergence::test::HilProcess hil_;
};

TEST_F(HeadFlash, UpdatesTheControllerAndItReportsTheNewVersion) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const auto img = write_image(dir_ / "v2.bin", {2, 3, 4});
  const Output flash = run(head("flash " + img.string()));
  ASSERT_EQ(flash.status, 0) << flash.text;
  EXPECT_NE(flash.text.find("image: head-controller 2.3.4"), std::string::npos) << flash.text;
  EXPECT_NE(flash.text.find("flash: writing"), std::string::npos) << flash.text;
  EXPECT_NE(flash.text.find("100%"), std::string::npos) << flash.text;
  EXPECT_NE(flash.text.find("flashed 2.3.4 (was " VERGENCE_VERSION_TEXT ")"), std::string::npos)
      << flash.text;
  EXPECT_NE(flash.text.find("parameters: "), std::string::npos) << flash.text;
  const Output status = run(head("status"));
  ASSERT_EQ(status.status, 0) << status.text;
  EXPECT_NE(status.text.find("firmware 2.3.4"), std::string::npos) << status.text;
}

TEST_F(HeadFlash, TheFirmwareBuildsOwnImageFlashesToo) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const fs::path real = fs::path(VERGENCE_FIRMWARE_DIR) / "head-controller.bin";
  ASSERT_TRUE(fs::exists(real)) << real
                                << " is missing: build the firmware preset first "
                                   "(scripts/test does)";
  const Output flash = run(head("flash --quiet " + real.string()));
  ASSERT_EQ(flash.status, 0) << flash.text;
  EXPECT_NE(flash.text.find("flashed " VERGENCE_VERSION_TEXT), std::string::npos) << flash.text;
}

TEST_F(HeadFlash, ABadImageIsRefusedBeforeAnythingIsSent) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const auto img = write_image(dir_ / "bad.bin", {9, 0, 0});
  {
    std::fstream f(img, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(image::kHeaderAreaBytes) + 1000);
    f.put('\x55');
  }
  const Output flash = run(head("flash " + img.string()));
  EXPECT_NE(flash.status, 0);
  EXPECT_NE(flash.text.find("not a head-controller image"), std::string::npos) << flash.text;
  const Output missing = run(head("flash " + (dir_ / "nothing.bin").string()));
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.text.find("no such image file"), std::string::npos) << missing.text;
  const Output status = run(head("status"));
  ASSERT_EQ(status.status, 0) << status.text;
  EXPECT_NE(status.text.find("firmware " VERGENCE_VERSION_TEXT), std::string::npos) << status.text;
}

// Images the bootloader would refuse only after erasing the application (linked for another
// address, a vector table that cannot start, a board this release does not know) are refused
// before anything is sent (exit 2), and the application answers as before.
TEST_F(HeadFlash, AnImageTheBootloaderWouldRefuseNeverErasesTheApplication) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const auto save = [&](const char* name, const std::vector<std::uint8_t>& img) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary)
        .write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
    return p;
  };
  using vergence::boot::test::kSlot;
  auto bad_sp = vergence::boot::test::make_image({9, 0, 0}, 4096);
  vergence::boot::test::put_u32(bad_sp, image::kHeaderAreaBytes, 0x3000'0000u);
  EXPECT_EQ(image::stamp(bad_sp, kSlot, {9, 0, 0}, "head-controller"), image::Check::ok);
  const std::vector<std::pair<fs::path, std::string>> images{
      {save("address.bin", vergence::boot::test::make_image(
                               4096, 1, image::Slot{kSlot.board, 0x0802'0000u, kSlot.capacity})),
       "linked for flash address 0x08020000"},
      {save("sp.bin", bad_sp), "vector table cannot start"},
      {save("board.bin", vergence::boot::test::make_image({9, 0, 0}, 4096, 7)),
       "built for board 7"},
  };
  for (const auto& [img, why] : images) {
    const Output flash = run(head("flash " + img.string()));
    EXPECT_EQ(flash.status, 2) << flash.text;
    EXPECT_NE(flash.text.find(why), std::string::npos) << flash.text;
    EXPECT_NE(flash.text.find("nothing was sent"), std::string::npos) << flash.text;
    const Output status = run(head("status"));
    ASSERT_EQ(status.status, 0) << status.text;
    EXPECT_NE(status.text.find("firmware " VERGENCE_VERSION_TEXT ","), std::string::npos)
        << status.text;
    EXPECT_NE(status.text.find("mode operational"), std::string::npos) << status.text;
  }
}

// 5 % of the frames lost each way: the default flash (parameters kept) still goes through.
class HeadFlashLossy : public HeadFlash {
 protected:
  HeadFlashLossy() : HeadFlash({"--fault", "frame_loss,probability=0.05"}) {}
};

TEST_F(HeadFlashLossy, TheDefaultFlashGoesThroughWithFivePercentFrameLoss) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const auto img = write_image(dir_ / "v3.bin", {3, 0, 0}, 60000);
  const Output flash = run(head("flash --quiet " + img.string()));
  ASSERT_EQ(flash.status, 0) << flash.text;
  EXPECT_NE(flash.text.find("flashed 3.0.0"), std::string::npos) << flash.text;
  EXPECT_NE(flash.text.find("parameters: "), std::string::npos) << flash.text;
  EXPECT_EQ(flash.text.find("not checked"), std::string::npos) << flash.text;
}

// A child process whose stdout and stderr are read line by line (`vergence head flash`, whose
// progress lines say how far the update is).
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    out_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      wait();
    }
    if (out_ >= 0) close(out_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // Reads until a line containing `text` arrived (true) or the output ended or `timeout` passed.
  bool wait_for_line(const std::string& text, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (text_.find(text, scanned_) != std::string::npos) {
        scanned_ = text_.find(text, scanned_) + text.size();
        return true;
      }
      pollfd p{out_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      std::array<char, 512> buffer{};
      const ssize_t n = read(out_, buffer.data(), buffer.size());
      if (n <= 0) return false;
      text_.append(buffer.data(), static_cast<std::size_t>(n));
    }
    return false;
  }
  // The exit status (after reading the rest of the output); -1 if it did not exit normally.
  int wait() {
    while (wait_for_line("\x01never\x01", std::chrono::milliseconds(30000))) {
    }
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  const std::string& text() const { return text_; }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  std::string text_;
  std::size_t scanned_ = 0;
};

// `vergence-hil` killed (SIGKILL, the real process) at several points of a flash and started
// again with the same --app-slot file: it always starts, the slot file keeps its size, and the
// node runs the old image or the new one — or, killed between the erase and the verify, waits
// in its bootloader and takes the same flash again. Never a truncated slot that stops the
// emulator from starting.
TEST(HeadFlashKilled, TheEmulatorKilledMidFlashStartsAgainWithTheOldOrTheNewImage) {
  const fs::path dir = fresh_dir("head_flash_killed");
  const fs::path slot = dir / "slot.bin";
  const std::vector<std::string> slot_args{"--app-slot", slot.string()};
  const std::string robot = VERGENCE_SOURCE_DIR "/config/robot/default.yaml";
  // Where each run is killed: the line of `vergence head flash` (a log: a line per phase and per
  // 10 % of the writing) after which SIGKILL goes to the emulator.
  const std::vector<std::string> kill_after{"flash: entering the bootloader",
                                            "flash: erasing",
                                            "flash: writing",
                                            "]  10%",
                                            "]  30%",
                                            "]  50%",
                                            "]  70%",
                                            "]  90%",
                                            "flash: verifying",
                                            "flash: rebooting"};
  std::string running = VERGENCE_VERSION_TEXT;  // the factory image
  int major = 20;
  for (const std::string& point : kill_after) {
    SCOPED_TRACE("killed after \"" + point + "\"");
    const std::string version = std::to_string(++major) + ".0.0";
    const auto img =
        write_image(dir / (version + ".bin"), {static_cast<std::uint8_t>(major), 0, 0}, 150000);
    {
      vergence::test::HilProcess hil(VERGENCE_HIL_EXE, robot, 120.0, slot_args);
      ASSERT_FALSE(hil.pty().empty()) << hil.output();
      Child flash({VERGENCE_EXE, "head", "flash", img.string(), "--serial", hil.pty()});
      const bool reached = flash.wait_for_line(point, std::chrono::milliseconds(60000));
      ASSERT_EQ(kill(hil.pid(), SIGKILL), 0);
      flash.wait();
      if (!reached) {
        // The flash finished before that line (the last ones come fast): killed after it.
        EXPECT_NE(flash.text().find("flashed " + version), std::string::npos) << flash.text();
      }
    }
    // The same slot file, a fresh process: it must start, whatever the kill interrupted.
    ASSERT_EQ(fs::file_size(slot), 192u * 1024u);
    vergence::test::HilProcess hil(VERGENCE_HIL_EXE, robot, 120.0, slot_args);
    ASSERT_FALSE(hil.pty().empty()) << "the emulator did not start again: " << hil.output();
    const std::string head = std::string(VERGENCE_EXE) + " head ";
    const std::string on = " --serial " + hil.pty();
    const Output status = run(head + "status" + on);
    ASSERT_EQ(status.status, 0) << status.text;
    if (status.text.find("mode bootloader") != std::string::npos) {
      // Between the erase and the header: no image in the slot, and the update goes through.
      const Output again = run(head + "flash --quiet " + img.string() + on);
      ASSERT_EQ(again.status, 0) << again.text;
      EXPECT_NE(again.text.find("flashed " + version), std::string::npos) << again.text;
      running = version;
    } else {
      const bool old_image = status.text.find("firmware " + running + ",") != std::string::npos;
      const bool new_image = status.text.find("firmware " + version + ",") != std::string::npos;
      EXPECT_TRUE(old_image || new_image)
          << "neither " << running << " nor " << version << ": " << status.text;
      if (new_image) running = version;
    }
  }
  fs::remove_all(dir);
}

using HeadOnEmulator = HeadFlash;

TEST_F(HeadOnEmulator, StatusEnableMoveSaccadeStopAndFaults) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const Output status = run(head("status"));
  ASSERT_EQ(status.status, 0) << status.text;
  EXPECT_NE(status.text.find("board 2"), std::string::npos) << status.text;
  EXPECT_NE(status.text.find("mode operational"), std::string::npos) << status.text;
  // Each command is its own session: the watchdog stops the axes after the previous one
  // exited, and the next motion command clears that and enables what it drives.
  const Output move = run(head("move pan 0.2"));
  ASSERT_EQ(move.status, 0) << move.text;
  const Output moved = run(head("status"));
  EXPECT_NEAR(status_position(moved.text, "pan"), 0.2, 0.002) << moved.text;
  EXPECT_NE(moved.text.find("mode safe_stop"), std::string::npos) << moved.text;  // watchdog
  const Output saccade = run(head("saccade --pan -0.1 --elevation 0.05"));
  ASSERT_EQ(saccade.status, 0) << saccade.text;
  EXPECT_NE(saccade.text.find(" ms"), std::string::npos) << saccade.text;
  const Output after = run(head("status"));
  EXPECT_NEAR(status_position(after.text, "pan"), -0.1, 0.002) << after.text;
  EXPECT_NEAR(status_position(after.text, "elevation"), 0.05, 0.002) << after.text;
  const Output enable = run(head("enable --hold 0.3"));
  EXPECT_EQ(enable.status, 0) << enable.text;
  EXPECT_EQ(run(head("stop")).status, 0);
  const Output faults = run(head("faults"));
  EXPECT_EQ(faults.status, 0) << faults.text;
  EXPECT_NE(faults.text.find("watchdog"), std::string::npos) << faults.text;
  EXPECT_EQ(run(head("faults --clear")).status, 0);
  EXPECT_EQ(run(head("disable")).status, 0);
  const Output bad_axis = run(head("enable tilt"));
  EXPECT_NE(bad_axis.status, 0);
  EXPECT_NE(bad_axis.text.find("unknown axis 'tilt'"), std::string::npos) << bad_axis.text;
}

TEST_F(HeadOnEmulator, MonitorPrintsTheAxisTableAndLinkStatistics) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const Output monitor = run(head("monitor --duration 0.7"));
  ASSERT_EQ(monitor.status, 0) << monitor.text;
  EXPECT_NE(monitor.text.find("mode operational"), std::string::npos) << monitor.text;
  for (const char* axis : {"pan", "elevation", "vergence_left", "vergence_right", "steering"})
    EXPECT_NE(monitor.text.find(axis), std::string::npos) << axis;
  EXPECT_NE(monitor.text.find("axis states: "), std::string::npos) << monitor.text;
  EXPECT_EQ(monitor.text.find("axis states: 0 received"), std::string::npos) << monitor.text;
}

TEST_F(HeadOnEmulator, ParamsDumpHoldsTheNodeAndEveryAxisAndLoadsBack) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const fs::path file = dir_ / "params.yaml";
  const Output dump = run(head("params dump " + file.string()));
  ASSERT_EQ(dump.status, 0) << dump.text;
  std::ifstream in(file);
  const std::string yaml{std::istreambuf_iterator<char>{in}, {}};
  EXPECT_NE(yaml.find("  1: {type: float32"), std::string::npos) << yaml;     // heartbeat timeout
  EXPECT_NE(yaml.find("  257: {type: bool"), std::string::npos) << yaml;      // pan fitted
  EXPECT_NE(yaml.find("  1544: {type: float32"), std::string::npos) << yaml;  // drive's 0x08
  const Output set = run(head("params set 264 2.5"));                         // pan max velocity
  ASSERT_EQ(set.status, 0) << set.text;
  EXPECT_NE(set.text.find("264 float32 2.5"), std::string::npos) << set.text;
  ASSERT_EQ(run(head("params load " + file.string())).status, 0);
  const Output get = run(head("params get 264"));
  EXPECT_EQ(get.text.find("264 float32 2.5"), std::string::npos) << get.text;  // restored
}

// Parameters by the catalogue's names, against the firmware core: dump writes them beside the
// ids, get and set take them, a file may be keyed by them, and a wrong one is refused with the
// nearest right ones.
TEST_F(HeadOnEmulator, ParametersGoByTheirCatalogueNames) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  const fs::path file = dir_ / "named.yaml";
  ASSERT_EQ(run(head("params dump " + file.string())).status, 0);
  std::string yaml;
  {
    std::ifstream in(file);
    yaml.assign(std::istreambuf_iterator<char>{in}, {});
  }
  EXPECT_NE(yaml.find("  264: {type: float32, value: 8, name: pan.max_velocity_rad_s}"),
            std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("name: heartbeat_timeout_s}"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("name: drive.homing_max_travel_rad}"), std::string::npos) << yaml;

  const Output set = run(head("params set pan.max_velocity_rad_s 2.5"));
  ASSERT_EQ(set.status, 0) << set.text;
  EXPECT_NE(set.text.find("264 float32 2.5 (pan.max_velocity_rad_s, rad/s)"), std::string::npos)
      << set.text;
  const Output by_id = run(head("params get 264"));
  EXPECT_NE(by_id.text.find("264 float32 2.5 (pan.max_velocity_rad_s, rad/s)"), std::string::npos)
      << by_id.text;

  const Output typo = run(head("params get pan.max_velocity"));
  EXPECT_EQ(typo.status, 2) << typo.text;
  EXPECT_NE(typo.text.find("unknown parameter 'pan.max_velocity'"), std::string::npos) << typo.text;
  EXPECT_NE(typo.text.find("pan.max_velocity_rad_s"), std::string::npos) << typo.text;

  const fs::path named = dir_ / "by_name.yaml";
  std::ofstream{named} << "headlink_params: 1\nparams:\n"
                          "  pan.max_velocity_rad_s: {type: float32, value: 3}\n"
                          "  265: {type: float32, value: 100, name: pan.max_accel_rad_s2}\n";
  const Output load = run(head("params load " + named.string()));
  ASSERT_EQ(load.status, 0) << load.text;
  EXPECT_NE(run(head("params get pan.max_velocity_rad_s")).text.find("264 float32 3 "),
            std::string::npos);
  EXPECT_NE(run(head("params get 265")).text.find("265 float32 100 "), std::string::npos);

  // A name beside an id must be that id's: a file edited by hand is refused before anything
  // is sent, naming the key and the right name.
  std::ofstream{named} << "headlink_params: 1\nparams:\n"
                          "  264: {type: float32, value: 4, name: pan.max_accel_rad_s2}\n";
  const Output mismatch = run(head("params load " + named.string()));
  EXPECT_NE(mismatch.status, 0);
  EXPECT_NE(mismatch.text.find(":3: 'pan.max_accel_rad_s2' is not the name of parameter 264 "
                               "('pan.max_velocity_rad_s') (params.264.name)"),
            std::string::npos)
      << mismatch.text;
  EXPECT_NE(run(head("params get 264")).text.find("264 float32 3 "), std::string::npos);
}

class HeadOnResettingEmulator : public HeadFlash {
 protected:
  HeadOnResettingEmulator() : HeadFlash({"--fault", "reset,start_s=1.5"}) {}
};

TEST_F(HeadOnResettingEmulator, TheClientReconnectsAfterTheControllerResets) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  auto serial = vergence::transport::SerialTransport::open(hil_.pty());
  auto channel = vergence::transport::make_stream_channel(*serial);
  vergence::link::Client client(*channel);
  client.connect();
  const std::uint32_t boot = client.node_hello().boot_counter;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(6);
  while (client.node_resets() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(client.node_resets(), 1u);
  EXPECT_EQ(client.node_hello().boot_counter, boot + 1);
  // The session works again: commands are answered.
  EXPECT_NO_THROW(client.param_get(0x0001));
  EXPECT_NO_THROW(client.enable_axes(headlink::kHeadAxes, true));
}

}  // namespace
