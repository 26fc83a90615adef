// `vergence head` against the emulated head controller: the CLI against `vergence-hil --pty`
// (the firmware core, and the board's bootloader logic over its emulated application slot) —
// status, enable, moves, saccades, stop, faults, the monitor table, parameters, flashing (a
// synthetic image of another version and the real head-controller.bin of the firmware build),
// and the client's reconnection after the emulated controller resets.
#include <gtest/gtest.h>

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
#include "vergence/link/channel.hpp"
#include "vergence/link/client.hpp"
#include "vergence/link/serial.hpp"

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

class HeadOnResettingEmulator : public HeadFlash {
 protected:
  HeadOnResettingEmulator() : HeadFlash({"--fault", "reset,start_s=1.5"}) {}
};

TEST_F(HeadOnResettingEmulator, TheClientReconnectsAfterTheControllerResets) {
  ASSERT_FALSE(hil_.pty().empty()) << hil_.output();
  auto serial = vergence::link::SerialTransport::open(hil_.pty());
  auto channel = vergence::link::make_stream_channel(*serial);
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
