// Runs inside the test VM (cases/t_gpio.sh): vergence::gpio against gpio-sim. The simulator's
// sysfs attributes play the outside world: `pull` drives an input, `value` shows an output.
//   VERGENCE_VM_GPIO_CHIP  the simulated chip (gpiochipN)
//   VERGENCE_VM_GPIO_SIM   its sysfs directory (/sys/devices/platform/gpio-sim.0/gpiochipN)
// Lines: 0 ESTOP_N (input, active low), 1 CAM_TRIG, 2 HEAD_NRST (active low), 3 HEAD_BOOT0.
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "vergence/gpio/lines.hpp"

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
