// Fuzz target: any bytes given to the robot config parser give either a robot that a Plant can
// be built from, or a ConfigError — never a crash, a hang, another exception or a sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vergence/plant/config.hpp"
#include "vergence/plant/plant.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    vergence::plant::RobotParams robot = vergence::plant::parse_robot_config(text, "fuzz.yaml");
    robot.simulation.substeps = 1;  // a checked config must build; keep the run short
    vergence::plant::Plant plant(robot);
    for (std::size_t i = 0; i < plant.axis_count(); ++i) {
      plant.axis(i).set_bridge_enabled(true);
      plant.axis(i).set_duty(0.5);
    }
    for (int k = 0; k < 10; ++k)
      plant.advance_tick();
  } catch (const vergence::plant::ConfigError&) {
    // The expected outcome for bad input.
  }
  return 0;
}
