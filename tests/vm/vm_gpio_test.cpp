// Runs inside the test VM (cases/t_gpio.sh): vergence::gpio against gpio-sim. The simulator's
// sysfs attributes play the outside world: `pull` drives an input, `value` shows an output.
//   VERGENCE_VM_GPIO_CHIP  the simulated chip (gpiochipN)
//   VERGENCE_VM_GPIO_SIM   its sysfs directory (/sys/devices/platform/gpio-sim.0/gpiochipN)
// Lines: 0 ESTOP_N (input, active low), 1 CAM_TRIG, 2 HEAD_NRST (active low), 3 HEAD_BOOT0.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "emulated_node.hpp"
#include "vergence/gpio/lines.hpp"
#include "vergence/link/client.hpp"
#include "vergence/robot/estop_guard.hpp"
#include "vergence/transport/channel.hpp"

namespace vergence::gpio {
namespace {

using namespace std::chrono_literals;

std::string env(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr ? value : "";
}
const std::string kChip = env("VERGENCE_VM_GPIO_CHIP");
const std::string kSim = env("VERGENCE_VM_GPIO_SIM");

void pull(unsigned offset, bool up) {
  std::ofstream{kSim + "/sim_gpio" + std::to_string(offset) + "/pull"}
      << (up ? "pull-up" : "pull-down");
}
int level(unsigned offset) {
  std::string s;
  std::ifstream{kSim + "/sim_gpio" + std::to_string(offset) + "/value"} >> s;
  return s == "1" ? 1 : 0;
}
LineConfig line(unsigned offset, bool active_low = false) {
  return {kChip, offset, {}, active_low};
}

TEST(VmGpio, CameraTriggerPulsesAreSeenOnTheLine) {
  CameraTrigger trigger{line(1), 200us};
  EXPECT_EQ(level(1), 0);
  EXPECT_EQ(trigger.begin_pulse(), 1U);
  EXPECT_EQ(level(1), 1);
  trigger.end_pulse();
  EXPECT_EQ(level(1), 0);
  EXPECT_EQ(trigger.pulse(), 2U);
  EXPECT_EQ(level(1), 0);
  EXPECT_EQ(trigger.pulses(), 2U);
}

TEST(VmGpio, EstopEdgeStopsMotionAndIsReported) {
  pull(0, true);  // released: the active-low input reads high
  std::mutex m;
  std::condition_variable cv;
  std::vector<EstopEvent> events;
  std::atomic<bool> moving{true};
  LineConfig estop{kChip, std::nullopt, "ESTOP_N", true};  // found by name
  EstopMonitor monitor{estop, [&](const EstopEvent& e) {
                         if (e.engaged) moving = false;  // what the app wires to "stop all axes"
                         std::lock_guard lock{m};
                         events.push_back(e);
                         cv.notify_all();
                       }};
  EXPECT_FALSE(monitor.engaged());
  pull(0, false);  // pressed
  {
    std::unique_lock lock{m};
    ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return events.size() >= 1; }));
  }
  EXPECT_FALSE(moving.load());
  EXPECT_TRUE(monitor.engaged());
  EXPECT_TRUE(events[0].engaged);
  EXPECT_GT(events[0].timestamp.count(), 0);
  pull(0, true);  // released again
  {
    std::unique_lock lock{m};
    ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return events.size() >= 2; }));
  }
  EXPECT_FALSE(events[1].engaged);
  EXPECT_FALSE(monitor.engaged());
  EXPECT_EQ(monitor.edges(), 2U);
}

// The wiring the robot relies on: an e-stop edge on the real kernel's GPIO quick-stops the
// emulated head controller's moving axis (firmware core and plant, over a headlink session), it
// stays stopped, and releasing the e-stop moves nothing.
TEST(VmGpio, EstopGuardQuickStopsAMovingHead) {
  pull(0, true);  // released
  vergence::test::EmulatedNode node("/config/robot/default.yaml");
  auto channel = vergence::transport::make_stream_channel(node.host_end());
  vergence::link::Client client(*channel);
  client.connect();
  client.enable_axes(headlink::kHeadAxes, true);
  std::this_thread::sleep_for(200ms);
  // A slow move that would last about 3 s.
  client.move_axis(headlink::AxisId::pan, 1'000'000, 300'000);
  auto wait_for = [](const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!done() && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(5ms);
    return done();
  };
  ASSERT_TRUE(wait_for([&] { return node.pan_rad_s() > 0.25; }, 3s)) << node.pan_rad_s();

  std::atomic<int> reports{0};
  vergence::robot::EstopGuard guard(line(0, true), client,
                                    [&](const EstopEvent&) { reports.fetch_add(1); });
  EXPECT_TRUE(guard.motion_allowed());
  pull(0, false);  // pressed
  ASSERT_TRUE(wait_for([&] { return guard.stops_sent() == 1; }, 2s));
  EXPECT_FALSE(guard.motion_allowed());
  EXPECT_TRUE(guard.last_error().empty()) << guard.last_error();
  ASSERT_TRUE(wait_for([&] { return std::abs(node.pan_rad_s()) < 0.005; }, 2s)) << node.pan_rad_s();
  const double stopped_at = node.pan_rad();
  EXPECT_LT(stopped_at, 0.9);  // well short of the target
  std::this_thread::sleep_for(300ms);
  EXPECT_NEAR(node.pan_rad(), stopped_at, 0.002);
  pull(0, true);  // released: nothing moves by itself
  ASSERT_TRUE(wait_for([&] { return reports.load() == 2; }, 2s));
  EXPECT_TRUE(guard.motion_allowed());
  std::this_thread::sleep_for(300ms);
  EXPECT_NEAR(node.pan_rad(), stopped_at, 0.002);
  EXPECT_EQ(guard.stops_sent(), 1u);
}

TEST(VmGpio, RomBootloaderRecoveryDrivesBoot0AndPulsesReset) {
  HeadRecovery recovery{line(2, true), line(3), 400ms};
  EXPECT_EQ(level(2), 1);  // NRST released (active low)
  EXPECT_EQ(level(3), 0);
  std::atomic<bool> saw_reset_low{false};
  std::atomic<bool> boot0_high_during_reset{false};
  std::thread watcher{[&] {
    for (int i = 0; i < 2000 && !saw_reset_low; ++i) {
      if (level(2) == 0) {
        saw_reset_low = true;
        boot0_high_during_reset = level(3) == 1;
      }
      std::this_thread::sleep_for(1ms);  // sampling an external line, not waiting for our code
    }
  }};
  recovery.reset_to_rom_bootloader();
  watcher.join();
  EXPECT_TRUE(saw_reset_low.load());
  EXPECT_TRUE(boot0_high_during_reset.load());
  EXPECT_EQ(level(2), 1);
  EXPECT_EQ(level(3), 1);  // BOOT0 stays high until released
  EXPECT_TRUE(recovery.boot0_active());
  recovery.release_boot0();
  EXPECT_EQ(level(3), 0);
  recovery.reset_to_application();
  EXPECT_EQ(level(3), 0);
  EXPECT_EQ(level(2), 1);
}

TEST(VmGpio, MissingLinesAreClearErrors) {
  try {
    CameraTrigger trigger{line(99), 100us};
    FAIL();
  } catch (const GpioError& e) {
    EXPECT_NE(std::string{e.what()}.find("no line 99"), std::string::npos) << e.what();
  }
  try {
    EstopMonitor monitor{{kChip, std::nullopt, "NO_SUCH_LINE", false}, {}};
    FAIL();
  } catch (const GpioError& e) {
    EXPECT_NE(std::string{e.what()}.find("'NO_SUCH_LINE'"), std::string::npos) << e.what();
  }
  try {
    CameraTrigger trigger{{"gpiochip-none", 0U, {}, false}, 100us};
    FAIL();
  } catch (const GpioError& e) {
    EXPECT_NE(std::string{e.what()}.find("gpiochip-none"), std::string::npos) << e.what();
  }
}

TEST(VmGpio, ALineInUseIsRefusedWithItsConsumer) {
  CameraTrigger first{line(1), 100us};
  try {
    CameraTrigger second{line(1), 100us};
    FAIL();
  } catch (const GpioError& e) {
    EXPECT_NE(std::string{e.what()}.find("vergence-trigger"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vergence::gpio
