// Config parsing of the GPIO lines; the lines themselves are tested against gpio-sim in the VM
// (tests/vm/vm_gpio_test.cpp).
#include "vergence/gpio/lines.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace vergence::gpio {
namespace {

GpioConfig parse(const std::string& text) {
  return parse_gpio_config(YAML::Load(text)["gpio"], "robot.yaml");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const GpioError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(GpioConfigParse, FullConfig) {
  const auto c = parse(R"(
gpio:
  camera_trigger: {chip: gpiochip0, line: 17}
  trigger_pulse_us: 250
  estop: {chip: gpiochip0, line: ESTOP_N, active_low: true}
  head_reset: {chip: gpiochip1, line: 22, active_low: true}
  head_boot0: {chip: gpiochip1, line: 23}
  reset_hold_ms: 50
)");
  ASSERT_TRUE(c.camera_trigger);
  EXPECT_EQ(c.camera_trigger->chip, "gpiochip0");
  EXPECT_EQ(c.camera_trigger->offset, 17U);
  EXPECT_FALSE(c.camera_trigger->active_low);
  EXPECT_EQ(c.trigger_pulse.count(), 250);
  ASSERT_TRUE(c.estop);
  EXPECT_FALSE(c.estop->offset);
  EXPECT_EQ(c.estop->line_name, "ESTOP_N");
  EXPECT_TRUE(c.estop->active_low);
  ASSERT_TRUE(c.head_reset && c.head_boot0);
  EXPECT_EQ(c.head_boot0->offset, 23U);
  EXPECT_EQ(c.reset_hold.count(), 50);
}

TEST(GpioConfigParse, EmptyOrMissingSectionHasNoLines) {
  const auto c = parse("other: 1\n");
  EXPECT_FALSE(c.camera_trigger || c.estop || c.head_reset || c.head_boot0);
  EXPECT_EQ(c.trigger_pulse.count(), 100);  // documented default
}

// Every problem: the file and line, what was expected and what was found, and the key path.
TEST(GpioConfigParse, ErrorsNameFileKeyAndExpectation) {
  const auto has = [](const std::string& text, const std::string& part) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find(part), std::string::npos) << "'" << part << "' not in: " << e;
  };
  has("gpio: 3\n", "robot.yaml:1: expected a mapping of named lines, got '3' (gpio)");
  has("gpio: {estop: {line: 3}}\n",
      "expected a chip name such as gpiochip0, got nothing (gpio.estop.chip)");
  has("gpio: {estop: {chip: c}}\n", "(gpio.estop.line)");
  has("gpio: {estop: {chip: c, line: 1, active_low: maybe}}\n",
      "expected true or false, got 'maybe' (gpio.estop.active_low)");
  has("gpio: {estop: {chip: c, line: 1, pin: 2}}\n",
      "unknown key; expected one of: chip, line, active_low (gpio.estop.pin)");
  has("gpio: {trigger: {chip: c, line: 1}}\n", "unknown key");
  has("gpio: {trigger: {chip: c, line: 1}}\n", "(gpio.trigger)");
  has("gpio: {trigger_pulse_us: -5}\n",
      "expected an integer in [1, 10000000], got '-5' (gpio.trigger_pulse_us)");
  has("gpio: {trigger_pulse_us: fast}\n", "got 'fast'");
  has("gpio: {head_boot0: {chip: c, line: 1}}\n", "needs gpio.head_reset");
  has("gpio: {estop: {chip: c, line: 123456}}\n", "expected an integer in [0, 9999], got '123456'");
  has("gpio:\n  estop:\n    chip: c\n    line: 1\n    pin: 2\n", "robot.yaml:5:");
}

TEST(GpioConfigLoad, MissingFileIsNamed) {
  try {
    load_gpio_config("/nonexistent/robot.yaml");
    FAIL();
  } catch (const GpioError& e) {
    EXPECT_NE(std::string{e.what()}.find("/nonexistent/robot.yaml"), std::string::npos);
  }
}

}  // namespace
}  // namespace vergence::gpio
