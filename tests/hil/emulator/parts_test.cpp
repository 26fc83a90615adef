// Unit tests of the emulator's parts: the faulty in-process link, fault specs from YAML and
// flags, the simulated flash and the HAL binding.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "hil_rig.hpp"
#include "vergence/emulator/faults.hpp"
#include "vergence/emulator/flash.hpp"
#include "vergence/emulator/link.hpp"
#include "vergence/emulator/plant_hal.hpp"

namespace vergence::emulator::test {
namespace {

// Every frame offered is delivered, counted as lost for a reason, or still in flight.
void expect_accounted(const LinkStats& s, std::size_t in_flight) {
  EXPECT_EQ(s.sent + s.duplicated,
            s.delivered + s.lost + s.corrupt + s.bus_off + s.silenced + s.queue_full + in_flight);
}

std::vector<LinkMessage> drain(LinkChannel& ch, std::uint64_t now_us) {
  std::vector<LinkMessage> out;
  while (auto m = ch.receive(now_us))
    out.push_back(std::move(*m));
  return out;
}

LinkMessage numbered(std::uint8_t n) {
  return {n, {n}, 0, 0};
}

TEST(Link, LossAndCorruptionDropAtTheirRatesAndAreCounted) {
  LinkChannel ch(100000, 1);
  LinkConditions c;
  c.loss_probability = 0.2;
  c.corruption_probability = 0.1;
  for (int i = 0; i < 20000; ++i)
    ASSERT_TRUE(ch.send(numbered(1), 0, c));
  const auto got = drain(ch, 0);
  EXPECT_NEAR(static_cast<double>(ch.stats().lost), 4000.0, 5 * std::sqrt(20000 * 0.16));
  EXPECT_NEAR(static_cast<double>(ch.stats().corrupt), 1600.0, 5 * std::sqrt(16000 * 0.09));
  expect_accounted(ch.stats(), 0);
  EXPECT_EQ(got.size(), ch.stats().delivered);
}

TEST(Link, DelayAndJitterShiftDeliveryInSimulatedTime) {
  LinkChannel ch(100, 1);
  LinkConditions c;
  c.delay_s = 0.005;
  ch.send(numbered(7), 1000, c);
  EXPECT_FALSE(ch.receive(5999));
  ASSERT_TRUE(ch.receive(6000));
  c.jitter_s = 0.010;
  for (std::uint8_t i = 0; i < 50; ++i)
    ch.send(numbered(i), 0, c);
  EXPECT_TRUE(drain(ch, 4999).empty());
  const auto got = drain(ch, 15000);
  EXPECT_EQ(got.size(), 50U);
  bool out_of_order = false;
  for (std::size_t i = 1; i < got.size(); ++i)
    out_of_order |= got[i].message_id < got[i - 1].message_id;
  EXPECT_TRUE(out_of_order);  // jitter larger than the spacing reorders
}

TEST(Link, DuplicationAndReorderKeepEveryFrame) {
  LinkChannel ch(1000, 3);
  LinkConditions c;
  c.duplication_probability = 0.3;
  c.reorder_probability = 0.3;
  for (std::uint8_t i = 0; i < 200; ++i)
    ch.send(numbered(i), 0, c);
  const auto got = drain(ch, LinkChannel::kMaxHoldUs);
  EXPECT_GT(ch.stats().duplicated, 30U);
  EXPECT_GT(ch.stats().reordered, 30U);
  std::array<int, 200> seen{};
  for (const auto& m : got)
    ++seen[m.message_id];
  for (int n : seen)
    EXPECT_GE(n, 1);  // nothing lost
  expect_accounted(ch.stats(), ch.in_flight());
}

TEST(Link, BusOffFailsTheSenderAndSilenceSwallowsTheHost) {
  InProcessLink link(4, 1);
  LinkConditions off;
  off.bus_off = true;
  link.set_conditions({}, off);
  const std::array<std::uint8_t, 2> payload{1, 2};
  EXPECT_FALSE(link.send(0x20, payload));  // the node learns its frame did not go
  LinkConditions silent;
  silent.silenced = true;
  link.set_conditions(silent, {});
  EXPECT_TRUE(link.host_send(0x02, payload));
  fw::ReceivedMessage m;
  EXPECT_FALSE(link.receive(m));
  EXPECT_EQ(link.host_to_node_stats().silenced, 1U);
  link.set_conditions({}, {});
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(link.send(0x20, payload));
  EXPECT_FALSE(link.send(0x20, payload));  // transmit queue full
  EXPECT_EQ(link.node_to_host_stats().queue_full, 1U);
  ASSERT_TRUE(link.host_receive());
  EXPECT_TRUE(link.host_send(0x02, payload));
  ASSERT_TRUE(link.receive(m));
  EXPECT_EQ(m.message_id, 0x02);
  EXPECT_EQ(m.source_node, 1);
  EXPECT_EQ(std::vector<std::uint8_t>(m.payload.begin(), m.payload.end()),
            std::vector<std::uint8_t>({1, 2}));
}

TEST(FaultSpec, FlagsAndYamlGiveTheSameFaults) {
  const FaultSpec flag = parse_fault_flag(
      "frame_loss,start_s=1.5,duration_s=2,probability=0.25,direction=node_to_host");
  const auto yaml = parse_faults_yaml(R"(
faults:
  - {kind: frame_loss, start_s: 1.5, duration_s: 2, probability: 0.25, direction: node_to_host}
  - {kind: limit_stuck, axis: pan, switch: max, state: inactive}
  - {kind: reset, start_s: 4}
)",
                                      "faults.yaml");
  ASSERT_EQ(yaml.size(), 3U);
  EXPECT_EQ(flag.kind, yaml[0].kind);
  EXPECT_EQ(flag.start_s, yaml[0].start_s);
  EXPECT_EQ(flag.duration_s, yaml[0].duration_s);
  EXPECT_EQ(flag.probability, yaml[0].probability);
  EXPECT_EQ(flag.direction, yaml[0].direction);
  EXPECT_TRUE(flag.active_at(3.4));
  EXPECT_FALSE(flag.active_at(3.5));
  EXPECT_FALSE(yaml[1].stuck_active);
  EXPECT_TRUE(std::isinf(yaml[1].duration_s));
  EXPECT_TRUE(yaml[2].is_instant());
}

TEST(FaultSpec, BadFaultsAreNamed) {
  auto error_of = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const plant::ConfigError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error_of([] { parse_fault_flag("frame_los"); }).find("expected one of frame_loss"),
            std::string::npos);
  EXPECT_NE(
      error_of([] { parse_fault_flag("frame_loss,probability=2"); }).find("fault.probability"),
      std::string::npos);
  EXPECT_NE(error_of([] { parse_fault_flag("motor_jam"); }).find("fault.axis"), std::string::npos);
  EXPECT_NE(error_of([] { parse_fault_flag("delay,start_s"); }).find("key=value"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              parse_faults_yaml("faults:\n  - {kind: reset, when: 3}\n", "f.yaml");
            }).find("f.yaml:2: faults[0].when: unknown key"),
            std::string::npos);
  const std::vector<AxisNames> axes{{"pan", {"min", "max"}}};
  EXPECT_NE(error_of([&] {
              check_fault_targets({parse_fault_flag("motor_jam,axis=tilt")}, axes, "--fault");
            }).find("expected an axis of the robot (pan)"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              check_fault_targets({parse_fault_flag("limit_stuck,axis=pan,switch=home")}, axes,
                                  "--fault");
            }).find("(min, max)"),
            std::string::npos);
}

TEST(SimulatedFlash, BehavesLikeNorFlash) {
  SimulatedFlash flash(64);
  std::array<std::uint8_t, 4> buf{};
  ASSERT_TRUE(flash.read(60, buf));
  EXPECT_EQ(buf, (std::array<std::uint8_t, 4>{0xFF, 0xFF, 0xFF, 0xFF}));
  const std::array<std::uint8_t, 2> data{0x12, 0x34};
  EXPECT_TRUE(flash.write(10, data));
  EXPECT_FALSE(flash.write(10, data));  // not erased
  EXPECT_FALSE(flash.write(63, data));  // out of range
  EXPECT_FALSE(flash.read(62, buf));
  EXPECT_EQ(flash.failed_writes(), 2U);
  EXPECT_TRUE(flash.erase());
  EXPECT_TRUE(flash.write(10, data));
  EXPECT_EQ(flash.contents()[11], 0x34);
}

TEST(SimulatedFlash, BackingFileKeepsTheContentsBetweenRuns) {
  const auto path = std::filesystem::path(VERGENCE_BINARY_DIR) / "hil_flash_test.bin";
  std::filesystem::remove(path);
  {
    SimulatedFlash flash(32, path);
    const std::array<std::uint8_t, 1> data{0x5A};
    ASSERT_TRUE(flash.write(3, data));
  }
  SimulatedFlash again(32, path);
  EXPECT_EQ(again.contents()[3], 0x5A);
  EXPECT_THROW(SimulatedFlash(16, path), std::runtime_error);
}

TEST(PlantHal, MapsEncodersSwitchesAndOutputsByAxisName) {
  plant::RobotParams robot = robot_at_zero();
  robot.axes.erase(robot.axes.begin() + 4, robot.axes.end());  // a head without a base
  robot.vehicle.enabled = false;
  plant::Plant p(robot);
  PlantHal hal(p);
  EXPECT_TRUE(hal.plant_axis(0));
  EXPECT_FALSE(hal.plant_axis(5));
  fw::ServoOutputs out{};
  out.gpio_out = fw::gpio_out::axis_enable(0) | fw::gpio_out::axis_enable(5);
  out.pwm_duty[0] = -fw::kPwmDutyFullScale / 2;
  out.pwm_duty[5] = 1000;  // no such axis: ignored
  hal.write_servo_outputs(out);
  EXPECT_TRUE(p.axis(0).bridge_enabled());
  EXPECT_NEAR(p.axis(0).duty(), -0.5, 1e-4);
  EXPECT_FALSE(p.axis(1).bridge_enabled());
  bool negative_switch = false, index = false;
  std::uint16_t last = 0;
  for (int k = 0; k < 20000 && !negative_switch; ++k) {
    p.advance_tick();
    fw::ServoInputs in;
    hal.read_servo_inputs(in);
    EXPECT_EQ(in.now_us, p.time_us());
    negative_switch = (in.gpio_in & fw::gpio_in::limit_negative(0)) != 0U;
    index = index || (in.gpio_in & fw::gpio_in::index_pulse(0)) != 0U;
    EXPECT_EQ(in.gpio_in & fw::gpio_in::limit_positive(0), 0U);
    last = in.encoder_counts[0];
  }
  EXPECT_TRUE(negative_switch);  // pan ran down to its min switch
  EXPECT_TRUE(index);
  // The 16-bit counter is the low bits of the plant's count (it went negative and wrapped).
  EXPECT_EQ(last, static_cast<std::uint16_t>(static_cast<std::uint64_t>(p.axis(0).encoder_count()) &
                                             0xFFFFU));
  hal.set_emergency_stop(true);
  fw::ServoInputs in;
  hal.read_servo_inputs(in);
  EXPECT_NE(in.gpio_in & fw::gpio_in::emergency_stop, 0U);
}

}  // namespace
}  // namespace vergence::emulator::test
