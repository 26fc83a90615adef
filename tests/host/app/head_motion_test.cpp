// `vergence head move`, `saccade`, `home` and `stop` as a user runs them, against the firmware
// core in a `vergence-hil --pty` child process: each waits for the outcome, prints where every
// axis ended and exits 0 only when it got there; a fault (injected in the emulator's plant)
// ends it with Exit::device (3), naming the fault and where the axis stopped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include "hil_process.hpp"
#include "shell.hpp"

namespace {

namespace fs = std::filesystem;

#if defined(VERGENCE_HIL_EXE) && defined(VERGENCE_EXE)

const std::string kRobot = std::string{VERGENCE_CONFIG_DIR} + "/robot/default.yaml";

// `vergence-hil --pty --realtime --duration 0` (served until the test stops it) with `extra`.
class Hil : public vergence::test::HilProcess {
 public:
  explicit Hil(const std::vector<std::string>& extra = {})
      : vergence::test::HilProcess(VERGENCE_HIL_EXE, kRobot, 0.0, extra) {}
};

vergence::test::Output vergence_head(const Hil& hil, const std::string& args) {
  return vergence::test::run(std::string{VERGENCE_EXE} + " head " + args + " --serial " +
                             hil.pty());
}

// For the tests whose subject is not the watchdog: the node's heartbeat timeout (parameter 1,
// heartbeat_timeout_s) from 0.1 s to 0.5 s. The emulator runs its simulated time in bursts to
// catch up when the machine is loaded (run_realtime), and a burst longer than 0.1 s without the
// host's heartbeats, which arrive at the wall clock's pace, trips heartbeat_lost: on a machine
// with a load of 12 on 2 cores that happened twice in about 100 commands.
void relax_watchdog(const Hil& hil) {
  const auto r = vergence_head(hil, "params set 1 0.5");
  ASSERT_EQ(r.status, 0) << r.text;
}

// The position printed for `axis` in a "<axis> at <position>" or "<axis> homed, at <position>"
// line, NaN if none. (No <regex>: GCC 12 warns inside it under the asan preset.)
double printed_at(const std::string& text, const std::string& axis) {
  for (const std::string& lead : {axis + " at ", axis + " homed, at "}) {
    const auto at = text.find(lead);
    if (at == std::string::npos) continue;
    const char* begin = text.c_str() + at + lead.size();
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end != begin) return v;
  }
  return std::nan("");
}

// True if `text` has "faults: " followed later on the same line by one of `names`.
bool names_fault(const std::string& text, std::initializer_list<const char*> names) {
  for (auto at = text.find("faults: "); at != std::string::npos;
       at = text.find("faults: ", at + 1)) {
    const auto eol = text.find('\n', at);
    const std::string line = text.substr(at, eol == std::string::npos ? eol : eol - at);
    for (const char* name : names)
      if (line.find(name) != std::string::npos) return true;
  }
  return false;
}

// With the node's own 0.1 s watchdog: each move after the first finds the watchdog fault the
// previous one left when its session ended (a new process takes longer than 0.1 s to start),
// clears it and moves. A first session lets the emulator catch up with the wall clock after
// the time its pty had no reader (see relax_watchdog).
TEST(HeadMotion, MoveWaitsForArrivalAndScriptsCanChainMoves) {
  Hil hil;
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  ASSERT_EQ(vergence_head(hil, "status").status, 0);
  for (const double target : {0.5, -0.3, 0.1}) {
    const auto r = vergence_head(hil, "move pan " + std::to_string(target));
    ASSERT_EQ(r.status, 0) << r.text;
    EXPECT_NEAR(printed_at(r.text, "pan"), target, 1e-3) << r.text;
  }
}

TEST(HeadMotion, MoveOfAJammedAxisExitsDeviceNamingTheFault) {
  Hil hil{{"--fault", "motor_jam,axis=pan"}};
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  relax_watchdog(hil);
  const auto r = vergence_head(hil, "move pan 1.0");
  EXPECT_EQ(r.status, 3) << r.text;
  EXPECT_NE(r.text.find("pan target 1.000000: NOT REACHED"), std::string::npos) << r.text;
  EXPECT_TRUE(names_fault(r.text, {"following_error", "overcurrent"})) << r.text;
  EXPECT_NEAR(printed_at(r.text, "pan"), 0.0, 0.1) << r.text;  // it stayed near its start
}

TEST(HeadMotion, MoveWithADeadEncoderExitsDevice) {
  Hil hil{{"--fault", "encoder_dead,axis=elevation"}};
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  relax_watchdog(hil);
  const auto r = vergence_head(hil, "move elevation 0.4");
  EXPECT_EQ(r.status, 3) << r.text;
  EXPECT_NE(r.text.find("elevation target 0.400000: NOT REACHED"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("faults: "), std::string::npos) << r.text;
}

TEST(HeadMotion, MoveIntoAStuckLimitSwitchExitsDevice) {
  Hil hil{{"--fault", "limit_stuck,axis=pan,switch=max,state=active"}};
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  relax_watchdog(hil);
  const auto r = vergence_head(hil, "move pan 1.0");
  EXPECT_EQ(r.status, 3) << r.text;
  EXPECT_NE(r.text.find("limit_switch"), std::string::npos) << r.text;
}

// The link goes silent 8 s into the emulator's run, while a slow move (12.5 s) is under way.
// The fault's time is the emulator's, which runs from its start: the margin before it covers
// relax_watchdog and the start of `vergence head move` on a loaded machine (at 3 s, a CI machine
// under load once reached the bus-off before the move's Hello).
TEST(HeadMotion, MoveExitsDeviceWhenTheHeadControllerFallsSilent) {
  Hil hil{{"--fault", "bus_off,start_s=8"}};
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  relax_watchdog(hil);
  const auto r = vergence_head(hil, "move pan 2.5 --velocity 0.2");
  EXPECT_EQ(r.status, 3) << r.text;
  EXPECT_NE(r.text.find("no telemetry from the head controller for 1 s"), std::string::npos)
      << r.text;
}

// The case: three saccades on a fresh emulator, each refused before (the watchdog
// fault) or returning before the head arrived.
TEST(HeadMotion, SaccadeOnAFreshEmulatorArrivesEveryTime) {
  Hil hil;
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  relax_watchdog(hil);
  for (int k = 0; k < 3; ++k) {
    const double pan = k % 2 == 0 ? 0.5 : -0.2;
    const auto r = vergence_head(hil, "saccade --pan " + std::to_string(pan) +
                                          " --elevation 0.2 --vergence-left 0.05 "
                                          "--vergence-right -0.05");
    ASSERT_EQ(r.status, 0) << "try " << k << ": " << r.text;
    EXPECT_NEAR(printed_at(r.text, "pan"), pan, 1e-3) << r.text;
    EXPECT_NEAR(printed_at(r.text, "elevation"), 0.2, 1e-3) << r.text;
    EXPECT_NEAR(printed_at(r.text, "vergence_left"), 0.05, 1e-3) << r.text;
    EXPECT_NEAR(printed_at(r.text, "vergence_right"), -0.05, 1e-3) << r.text;
  }
}

TEST(HeadMotion, SaccadeOfAJammedAxisExitsDevice) {
  Hil hil{{"--fault", "motor_jam,axis=elevation"}};
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  relax_watchdog(hil);
  const auto r = vergence_head(hil, "saccade --pan 0.3 --elevation 0.3");
  EXPECT_EQ(r.status, 3) << r.text;
  EXPECT_NE(r.text.find("elevation target 0.300000: NOT REACHED"), std::string::npos) << r.text;
}

TEST(HeadMotion, HomeOnAFreshEmulatorAndAfterAMove) {
  Hil hil;
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  relax_watchdog(hil);
  auto r = vergence_head(hil, "home");
  ASSERT_EQ(r.status, 0) << r.text;
  for (const char* axis : {"pan", "elevation", "vergence_left", "vergence_right"})
    EXPECT_FALSE(std::isnan(printed_at(r.text, axis))) << axis << ": " << r.text;
  // Homing method none: where each axis is becomes its offset (0).
  EXPECT_NEAR(printed_at(r.text, "pan"), 0.0, 1e-4) << r.text;
  ASSERT_EQ(vergence_head(hil, "move pan 0.4").status, 0);
  r = vergence_head(hil, "home pan");
  ASSERT_EQ(r.status, 0) << r.text;
  EXPECT_NEAR(printed_at(r.text, "pan"), 0.0, 1e-4) << r.text;
}

// A head that homes pan on its encoder index: the parameters are saved in the emulator's flash
// file, and the emulator restarted with it boots with pan not homed.
class IndexHoming : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = vergence::test::fresh_dir("head_motion_index");
    flash_ = (dir_ / "flash.bin").string();
    Hil hil{{"--flash", flash_}};
    ASSERT_FALSE(hil.pty().empty()) << hil.output();
    // 0x100·(axis+1) + field: pan's homing_method (0x16) = 1 (index).
    const auto set = vergence_head(hil, "params set 278 1");
    ASSERT_EQ(set.status, 0) << set.text;
    relax_watchdog(hil);  // saved with it
    const auto save = vergence_head(hil, "params save");
    ASSERT_EQ(save.status, 0) << save.text;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string flash_;
};

TEST_F(IndexHoming, EnableIsRefusedUntilHomeHasHomedOnTheIndex) {
  Hil hil{{"--flash", flash_}};
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  auto r = vergence_head(hil, "move pan 0.2");
  EXPECT_EQ(r.status, 3) << r.text;
  EXPECT_NE(r.text.find("pan not homed: run `vergence head home` first"), std::string::npos)
      << r.text;
  r = vergence_head(hil, "home pan");
  ASSERT_EQ(r.status, 0) << r.text;
  EXPECT_NE(r.text.find("pan homed, at"), std::string::npos) << r.text;
  r = vergence_head(hil, "move pan 0.2");
  ASSERT_EQ(r.status, 0) << r.text;
  EXPECT_NEAR(printed_at(r.text, "pan"), 0.2, 1e-3) << r.text;
}

TEST_F(IndexHoming, ASearchWithAJammedMotorExitsDeviceNamingTheFault) {
  Hil hil{{"--flash", flash_, "--fault", "motor_jam,axis=pan"}};
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  const auto r = vergence_head(hil, "home pan");
  EXPECT_EQ(r.status, 3) << r.text;
  EXPECT_NE(r.text.find("homing failed:"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("NOT HOMED, pan at"), std::string::npos) << r.text;
  EXPECT_TRUE(names_fault(r.text, {"following_error", "overcurrent"})) << r.text;
}

TEST(HeadMotion, StopPrintsWhereTheAxesStopped) {
  Hil hil;
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  relax_watchdog(hil);
  const auto r = vergence_head(hil, "stop pan elevation");
  ASSERT_EQ(r.status, 0) << r.text;
  EXPECT_FALSE(std::isnan(printed_at(r.text, "pan"))) << r.text;
  EXPECT_FALSE(std::isnan(printed_at(r.text, "elevation"))) << r.text;
}

TEST(HeadMotion, BadUsageExitsTwo) {
  Hil hil;
  ASSERT_FALSE(hil.pty().empty()) << hil.output();
  EXPECT_EQ(vergence_head(hil, "move tilt 0.1").status, 2);
  EXPECT_EQ(vergence_head(hil, "saccade").status, 2);
}

#endif

}  // namespace
