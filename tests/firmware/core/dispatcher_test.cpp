// The headlink dispatcher end to end on the simulated HAL: commands, replies, telemetry
// streams with sequence numbers, parameters, faults, time sync, captures, bad input.
#include "vergence/fw/dispatcher.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "headlink/codec.hpp"
#include "rig.hpp"

namespace vergence::fw {
namespace {

using headlink::AckCode;
using headlink::MessageId;

struct Link {
  test::Rig r;
  Dispatcher d{r.c, r.hal, r.cfg};
  std::size_t read = 0;

  Link() {
    r.start();
    d.begin(NodeIdentity{}, 42);
  }
  template <class M>
  void post(const M& m) {
    std::array<std::uint8_t, headlink::kMaxPayloadBytes> buf{};
    const auto e = headlink::encode(m, buf);
    ASSERT_EQ(e.error, headlink::Error::ok);
    r.sim.incoming.push_back({static_cast<std::uint16_t>(M::kInfo.id),
                              std::vector<std::uint8_t>(buf.begin(), buf.begin() + e.value)});
  }
  /// Runs ticks with the dispatcher polled every millisecond (and heartbeats if enabled).
  void run(double seconds) {
    const int ticks = static_cast<int>(std::lround(seconds * r.cfg.servo_hz));
    for (int k = 0; k < ticks; ++k) {
      r.c.tick();
      r.sim.advance_plant();
      if (k % 10 == 0) d.poll();
      if (r.send_heartbeats && k % 250 == 0) post(headlink::Heartbeat{});
    }
  }
  /// Every message of type M sent since the start.
  template <class M>
  std::vector<M> all() const {
    std::vector<M> out;
    for (const auto& s : r.sim.sent) {
      if (s.id != static_cast<std::uint16_t>(M::kInfo.id)) continue;
      M m;
      EXPECT_EQ(headlink::decode(s.payload, m), headlink::Error::ok);
      out.push_back(m);
    }
    return out;
  }
  template <class M>
  M last() const {
    const auto v = all<M>();
    EXPECT_FALSE(v.empty()) << M::kInfo.name;
    return v.empty() ? M{} : v.back();
  }
};

TEST(Dispatcher, HelloAtBootAndOnRequest) {
  Link l;
  auto hellos = l.all<headlink::Hello>();
  ASSERT_EQ(hellos.size(), 1u);
  EXPECT_EQ(hellos[0].schema_hash, headlink::kSchemaHash);
  EXPECT_EQ(hellos[0].boot_counter, 42u);
  EXPECT_EQ(hellos[0].node_id, headlink::kDefaultHeadNodeId);
  headlink::Hello host;
  host.schema_hash = headlink::kSchemaHash;
  l.post(host);
  l.run(0.002);
  EXPECT_EQ(l.all<headlink::Hello>().size(), 2u);
  // A host of another major is told so (decode_error with incompatible_version).
  host.protocol_major = 2;
  l.post(host);
  l.run(0.002);
  const auto a = l.last<headlink::Ack>();
  EXPECT_EQ(a.code, AckCode::decode_error);
  EXPECT_EQ(a.detail, static_cast<std::uint16_t>(headlink::Error::incompatible_version));
}

TEST(Dispatcher, EnableSaccadeAndPlannedDuration) {
  Link l;
  headlink::EnableAxes en;
  en.tag = 7;
  en.axis_mask = headlink::kAllAxes;
  en.enable = true;
  l.post(en);
  l.run(0.005);
  auto ack = l.last<headlink::Ack>();
  EXPECT_EQ(ack.tag, 7);
  EXPECT_EQ(ack.request, MessageId::enable_axes);
  EXPECT_EQ(ack.code, AckCode::ok);
  headlink::Saccade s;
  s.tag = 9;
  s.axis_mask = headlink::kHeadAxes;
  s.target = {400000, -150000, 80000, 90000};  // µrad
  l.post(s);
  l.run(0.002);
  const auto planned = l.last<headlink::SaccadePlanned>();
  EXPECT_EQ(planned.tag, 9);
  EXPECT_EQ(planned.code, AckCode::ok);
  std::array<double, 4> start{}, target{0.4, -0.15, 0.08, 0.09};
  std::array<MotionLimits, 4> limits{};
  for (std::size_t k = 0; k < 4; ++k) {
    limits[k] = {l.r.cfg.axes[k].max_velocity_rad_s, l.r.cfg.axes[k].max_accel_rad_s2};
  }
  const auto predicted = saccade_duration_s(start, target, limits, l.r.cfg.servo_hz);
  EXPECT_EQ(planned.duration_us, static_cast<std::uint32_t>(std::llround(*predicted.value * 1e6)));
  l.run(0.6);
  const auto st = l.last<headlink::AxisStates>();
  EXPECT_NEAR(st.position[0], 400000, 1000);
  EXPECT_NEAR(st.position[1], -150000, 1000);
  EXPECT_EQ(headlink::status_mode(st.status[0]), headlink::AxisMode::holding);
  // Moving: a bad axis mask and an out-of-limits target are refused with the reason.
  s.axis_mask = 0x30;
  l.post(s);
  s.axis_mask = 0x1;
  s.target[0] = 9'000'000;
  l.post(s);
  l.run(0.002);
  const auto replies = l.all<headlink::SaccadePlanned>();
  ASSERT_GE(replies.size(), 3u);
  EXPECT_EQ(replies[replies.size() - 2].code, AckCode::bad_axis);
  EXPECT_EQ(replies.back().code, AckCode::out_of_limits);
}

TEST(Dispatcher, TelemetryStreamsAtConfiguredRatesWithSequenceNumbers) {
  Link l;
  l.run(0.5);
  auto states = l.all<headlink::AxisStates>();
  auto odo = l.all<headlink::Odometry>();
  auto node = l.all<headlink::NodeStatus>();
  EXPECT_NEAR(static_cast<double>(states.size()), 100.0, 2.0);  // 200 Hz
  EXPECT_NEAR(static_cast<double>(odo.size()), 100.0, 2.0);
  EXPECT_NEAR(static_cast<double>(node.size()), 5.0, 1.0);  // 10 Hz
  for (std::size_t k = 1; k < states.size(); ++k) {
    EXPECT_EQ(states[k].seq, static_cast<std::uint16_t>(states[k - 1].seq + 1));
    EXPECT_NEAR(static_cast<double>(states[k].timestamp_us - states[k - 1].timestamp_us), 5000.0,
                1000.0);
  }
  headlink::TelemetryConfig tc;
  tc.tag = 3;
  tc.stream = headlink::StreamId::axis_states;
  tc.rate_hz = 50;
  l.post(tc);
  tc.stream = headlink::StreamId::axis_state;
  tc.rate_hz = 60;
  l.post(tc);
  const std::size_t before = l.all<headlink::AxisStates>().size();
  l.run(1.0);
  EXPECT_NEAR(static_cast<double>(l.all<headlink::AxisStates>().size() - before), 50.0, 2.0);
  const auto detailed = l.all<headlink::AxisState>();
  EXPECT_NEAR(static_cast<double>(detailed.size()), 60.0, 2.0);
  EXPECT_NE(detailed[0].axis, detailed[1].axis);  // axes in turn
  EXPECT_EQ(l.d.stream_rate_hz(headlink::StreamId::axis_states), 50);
  tc.rate_hz = 60000;  // above the servo rate
  l.post(tc);
  l.run(0.002);
  EXPECT_EQ(l.last<headlink::Ack>().code, AckCode::bad_value);
}

TEST(Dispatcher, DriveUnitsAndOdometryIncrements) {
  Link l;
  headlink::EnableAxes en;
  en.axis_mask = headlink::kAllAxes;
  en.enable = true;
  l.post(en);
  l.run(0.002);
  headlink::SetVelocity v;
  v.axis = headlink::AxisId::drive;
  v.velocity = 1'000'000;  // 1 m/s at the wheel
  l.post(v);
  l.run(1.5);
  const auto st = l.last<headlink::AxisStates>();
  EXPECT_NEAR(st.velocity[5], 1000, 10);  // mm/s
  EXPECT_EQ(headlink::status_mode(st.status[5]), headlink::AxisMode::velocity);
  const auto odo = l.all<headlink::Odometry>();
  std::int64_t sum = 0;
  for (const auto& o : odo)
    sum += o.delta_distance_um;
  EXPECT_NEAR(static_cast<double>(sum), static_cast<double>(odo.back().z_um), 50.0);
  EXPECT_GT(odo.back().z_um, 900'000);  // 1.5 s with a 0.5 s ramp at 2 m/s²
}

TEST(Dispatcher, ParametersGetSetSaveWithValidation) {
  Link l;
  headlink::ParamGet g;
  g.tag = 1;
  g.param_id = 0x0108;  // pan.max_velocity_rad_s
  l.post(g);
  headlink::ParamSet s;
  s.tag = 2;
  s.param_id = 0x0108;
  s.type = headlink::ParamType::float32;
  s.raw = std::bit_cast<std::uint32_t>(3.5f);
  l.post(s);
  s.tag = 3;
  s.raw = std::bit_cast<std::uint32_t>(-3.5f);  // below the minimum
  l.post(s);
  s.tag = 4;
  s.type = headlink::ParamType::int32;
  l.post(s);
  l.run(0.002);
  const auto values = l.all<headlink::ParamValue>();
  ASSERT_EQ(values.size(), 4u);
  EXPECT_EQ(values[0].error, headlink::ParamError::ok);
  EXPECT_EQ(std::bit_cast<float>(values[0].raw), 8.0f);
  EXPECT_EQ(values[1].error, headlink::ParamError::ok);
  EXPECT_EQ(std::bit_cast<float>(values[1].raw), 3.5f);
  EXPECT_EQ(values[2].error, headlink::ParamError::below_min);
  EXPECT_EQ(std::bit_cast<float>(values[2].raw), 3.5f);  // unchanged
  EXPECT_EQ(values[3].error, headlink::ParamError::wrong_type);
  EXPECT_EQ(l.r.cfg.axes[0].max_velocity_rad_s, 3.5);
  EXPECT_EQ(l.r.c.config().axes[0].max_velocity_rad_s, 3.5);  // live in the controller
  headlink::ParamSave save;
  save.tag = 5;
  l.post(save);
  l.run(0.002);
  EXPECT_EQ(l.last<headlink::Ack>().code, AckCode::ok);
  ControllerConfig loaded;
  EXPECT_EQ(load_params(l.r.sim, loaded).status, ParamLoadResult::Status::loaded);
  EXPECT_EQ(loaded.axes[0].max_velocity_rad_s, 3.5);
  headlink::ParamReset reset;
  reset.param_id = 0x0108;
  l.post(reset);
  l.run(0.002);
  EXPECT_EQ(l.last<headlink::Ack>().code, AckCode::ok);
  EXPECT_EQ(l.r.cfg.axes[0].max_velocity_rad_s, 8.0);
}

TEST(Dispatcher, WatchdogFaultReportAndClear) {
  Link l;
  headlink::EnableAxes en;
  en.axis_mask = headlink::kHeadAxes;
  en.enable = true;
  l.post(en);
  l.run(0.01);
  l.r.send_heartbeats = false;
  l.run(0.2);
  const auto reports = l.all<headlink::FaultReport>();
  ASSERT_EQ(reports.size(), 4u);  // one per enabled axis
  for (const auto& f : reports) {
    EXPECT_EQ(f.code, headlink::FaultCode::watchdog_expired);
    EXPECT_TRUE(f.active);
  }
  EXPECT_EQ(l.last<headlink::NodeStatus>().mode, headlink::NodeMode::safe_stop);
  const auto st = l.last<headlink::AxisStates>();
  EXPECT_EQ(headlink::status_mode(st.status[0]), headlink::AxisMode::fault);
  // The watchdog bit is beyond the five the compact status carries; AxisState has it.
  headlink::TelemetryConfig tc;
  tc.stream = headlink::StreamId::axis_state;
  tc.rate_hz = 600;
  l.post(tc);
  l.run(0.02);
  bool seen = false;
  for (const auto& a : l.all<headlink::AxisState>()) {
    if (a.axis != headlink::AxisId::pan) continue;
    seen = true;
    EXPECT_NE(a.fault_bits & headlink::axis_fault::kWatchdog, 0);
    EXPECT_EQ(a.mode, headlink::AxisMode::fault);
  }
  EXPECT_TRUE(seen);
  l.r.send_heartbeats = true;
  l.run(0.01);
  headlink::FaultClear clear;
  clear.tag = 11;
  l.post(clear);
  l.run(0.01);
  EXPECT_EQ(l.last<headlink::Ack>().code, AckCode::ok);
  const auto after = l.all<headlink::FaultReport>();
  ASSERT_EQ(after.size(), 8u);
  EXPECT_FALSE(after.back().active);
  EXPECT_EQ(l.r.c.status().faults, 0u);
}

// FaultClear honours code and axis; a fault whose cause persists is not cleared and the Ack
// says so (faulted, detail = its FaultCode).
TEST(Dispatcher, FaultClearByCodeAndAxis) {
  Link l;
  l.r.start(fault::parameter_store_corrupt);
  l.r.sim.gpio_in = gpio_in::emergency_stop;
  l.run(0.002);
  constexpr std::uint32_t both = fault::parameter_store_corrupt | fault::emergency_stop;
  const auto pan = static_cast<std::uint8_t>(AxisId::pan);
  auto clear = [&](std::uint16_t code, std::uint8_t axis) {
    headlink::FaultClear m;
    m.tag = 7;
    m.code = code;
    m.axis = axis;
    l.post(m);
    l.run(0.003);
    const auto a = l.last<headlink::Ack>();
    EXPECT_EQ(a.tag, 7);
    EXPECT_EQ(a.request, MessageId::fault_clear);
    return a;
  };
  const auto code = [](headlink::FaultCode c) { return static_cast<std::uint16_t>(c); };
  // E-stop still pressed: refused with the reason, nothing cleared.
  auto a = clear(code(headlink::FaultCode::internal), pan);
  EXPECT_EQ(a.code, AckCode::faulted);
  EXPECT_EQ(a.detail, code(headlink::FaultCode::internal));
  EXPECT_EQ(l.r.axis(AxisId::pan).faults, both);
  // All faults: the store fault goes everywhere, the e-stop stays, and the Ack says so.
  a = clear(headlink::kAllFaults, pan);
  EXPECT_EQ(a.code, AckCode::faulted);
  EXPECT_EQ(l.r.axis(AxisId::pan).faults, fault::emergency_stop);
  EXPECT_EQ(l.r.axis(AxisId::elevation).faults, both);  // another axis: untouched
  // Released; one code on every axis.
  l.r.sim.gpio_in = 0;
  l.run(0.002);
  a = clear(code(headlink::FaultCode::internal), headlink::kNoAxis);
  EXPECT_EQ(a.code, AckCode::ok);
  EXPECT_EQ(l.r.axis(AxisId::pan).faults, 0u);
  EXPECT_EQ(l.r.axis(AxisId::elevation).faults, fault::parameter_store_corrupt);
  // A code not latched anywhere: ok, nothing changes.
  a = clear(code(headlink::FaultCode::following_error), headlink::kNoAxis);
  EXPECT_EQ(a.code, AckCode::ok);
  EXPECT_EQ(l.r.axis(AxisId::elevation).faults, fault::parameter_store_corrupt);
  // Bad requests.
  EXPECT_EQ(clear(code(headlink::FaultCode::none), pan).code, AckCode::bad_value);
  EXPECT_EQ(clear(0x1234, pan).code, AckCode::bad_value);
  EXPECT_EQ(clear(headlink::kAllFaults, 9).code, AckCode::bad_axis);
  EXPECT_EQ(l.r.axis(AxisId::elevation).faults, fault::parameter_store_corrupt);
  // The store fault by its code, on every axis.
  a = clear(code(headlink::FaultCode::param_store_corrupt), headlink::kNoAxis);
  EXPECT_EQ(a.code, AckCode::ok);
  EXPECT_EQ(l.r.c.status().faults, 0u);
  // Each change was reported.
  const auto reports = l.all<headlink::FaultReport>();
  ASSERT_FALSE(reports.empty());
  EXPECT_FALSE(reports.back().active);
}

TEST(Dispatcher, TimeSyncCaptureAndBadInput) {
  Link l;
  l.run(0.01);
  headlink::TimeSyncRequest t;
  t.host_send_us = 123456789;
  l.post(t);
  l.run(0.002);
  const auto ts = l.last<headlink::TimeSyncResponse>();
  EXPECT_EQ(ts.host_send_us, 123456789u);
  EXPECT_GE(ts.node_transmit_us, ts.node_receive_us);
  EXPECT_NEAR(static_cast<double>(ts.node_receive_us), static_cast<double>(l.r.sim.now_us()), 3000);

  l.r.sim.trigger_edges = 1;
  l.r.sim.trigger_time_us = l.r.sim.now_us();
  l.run(0.002);
  const auto cap = l.last<headlink::CaptureEvent>();
  EXPECT_EQ(cap.frame_counter, 1u);
  EXPECT_EQ(cap.seq, 0);

  // Unknown id, truncated payload, an id above 8 bits.
  l.r.sim.incoming.push_back({0x7e, {}});
  l.r.sim.incoming.push_back({static_cast<std::uint16_t>(MessageId::move_axis), {1, 2}});
  l.r.sim.incoming.push_back({0x1ff, {}});
  l.run(0.002);
  const auto acks = l.all<headlink::Ack>();
  ASSERT_GE(acks.size(), 3u);
  EXPECT_EQ(acks[acks.size() - 3].code, AckCode::unknown_message);
  EXPECT_EQ(acks[acks.size() - 2].code, AckCode::decode_error);
  EXPECT_EQ(acks[acks.size() - 2].detail, static_cast<std::uint16_t>(headlink::Error::truncated));
  EXPECT_EQ(acks.back().code, AckCode::unknown_message);
  EXPECT_EQ(acks.back().detail, 0x1ff);
  EXPECT_GE(l.d.decode_counters()[headlink::Error::unknown_message], 2u);
  // Boot messages: the application has no bootloader service here.
  headlink::BootEnter be;
  be.magic = 0;
  l.post(be);
  l.run(0.002);
  EXPECT_EQ(l.last<headlink::BootAck>().error, headlink::BootError::bad_magic);
}

}  // namespace
}  // namespace vergence::fw
