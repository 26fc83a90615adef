// Determinism: the same seed gives a bit-identical ground-truth log; another seed does not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "hil_rig.hpp"

namespace vergence::emulator::test {
namespace {

std::string run_and_read(std::uint64_t seed, const std::string& name) {
  const auto path =
      std::filesystem::path(VERGENCE_BINARY_DIR) / ("hil_determinism_" + name + ".csv");
  {
    EmulatorOptions options;
    options.seed = seed;
    options.log_path = path;
    options.log_rate_hz = 1000.0;
    options.faults.push_back(
        parse_fault_flag("encoder_glitch,axis=elevation,counts=3,start_s=0.3"));
    HilRig rig(robot_at_zero(), options);
    rig.enable_all();
    rig.ctl().set_velocity(fw::AxisId::drive, 8.0);
    rig.ctl().move_to(fw::AxisId::steering, 0.3);
    rig.ctl().move_to(fw::AxisId::pan, 0.5);
    rig.run(0.5);
    rig.ctl().move_to(fw::AxisId::pan, -0.2);
    rig.run(0.5);
  }
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Determinism, SameSeedGivesABitIdenticalGroundTruthLog) {
  const std::string a = run_and_read(42, "a");
  const std::string b = run_and_read(42, "b");
  const std::string c = run_and_read(43, "c");
  ASSERT_GT(a.size(), 10000U);
  EXPECT_TRUE(a == b) << "same seed, different logs";
  EXPECT_FALSE(a == c) << "the seed changed nothing";
  // The log is what ground_truth.hpp documents: two comment lines, the header, a row per ms.
  EXPECT_EQ(a.rfind("# vergence-hil ground truth v1\n", 0), 0U);
  EXPECT_NE(a.find("\ntime_us,pan_rad,pan_rad_s,pan_a,pan_duty,"), std::string::npos);
  EXPECT_NE(a.find("start:encoder_glitch:elevation"), std::string::npos);
  std::size_t rows = 0;
  for (char ch : a)
    rows += ch == '\n' ? 1U : 0U;
  EXPECT_EQ(rows, 3U + 1U + 1002U);  // header lines + the power-on row + one per ms
}

}  // namespace
}  // namespace vergence::emulator::test
