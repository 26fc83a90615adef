// headlink dispatcher: one function per message kind, telemetry streams, fault reports.
#include "vergence/fw/dispatcher.hpp"

#include <cmath>

#include "headlink/codec.hpp"
#include "headlink/faults.hpp"
#include "headlink/units.hpp"

namespace vergence::fw {
namespace {

using headlink::AckCode;
using headlink::Error;
using headlink::MessageId;
namespace units = headlink::units;

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr std::size_t kDrive = axis_index(AxisId::drive);

constexpr std::size_t stream_index(headlink::StreamId s) {
  return static_cast<std::size_t>(s);
}

// The boot steps after BootEnter, which only the bootloader serves.
constexpr bool is_boot_step(MessageId id) {
  return id == MessageId::boot_erase || id == MessageId::boot_write ||
         id == MessageId::boot_verify || id == MessageId::boot_jump;
}

}  // namespace

headlink::AxisMode to_axis_mode(const AxisStatus& s, bool fitted,
                                TrajectoryRunner::Mode reference_mode) {
  using headlink::AxisMode;
  if (!fitted) return AxisMode::absent;
  switch (s.state) {
    case DriveState::disabled:
    case DriveState::ready:
      return AxisMode::disabled;
    case DriveState::homing:
      return AxisMode::homing;
    case DriveState::operating:
      if (reference_mode == TrajectoryRunner::Mode::profile) return AxisMode::moving;
      if (reference_mode == TrajectoryRunner::Mode::ramp) return AxisMode::velocity;
      return AxisMode::holding;
    case DriveState::quick_stop:
    case DriveState::fault_reaction:
      return AxisMode::quick_stop;
    case DriveState::fault:
      return AxisMode::fault;
  }
  return AxisMode::fault;
}

headlink::AckCode to_ack_code(CommandResult r) {
  switch (r) {
    case CommandResult::ok:
      return AckCode::ok;
    case CommandResult::invalid_axis:
    case CommandResult::not_fitted:
    case CommandResult::wrong_axis_kind:
      return AckCode::bad_axis;
    case CommandResult::not_operating:
      return AckCode::not_enabled;
    case CommandResult::not_homed:
      return AckCode::not_homed;
    case CommandResult::faulted:
      return AckCode::faulted;
    case CommandResult::out_of_limits:
      return AckCode::out_of_limits;
    case CommandResult::busy:
    case CommandResult::invalid_state:
      return AckCode::busy;
    case CommandResult::invalid_argument:
      return AckCode::bad_value;
  }
  return AckCode::bad_value;
}

headlink::ParamError to_wire_param_error(ParamError e) {
  using W = headlink::ParamError;
  switch (e) {
    case ParamError::ok:
      return W::ok;
    case ParamError::unknown_id:
      return W::unknown_id;
    case ParamError::wrong_type:
    case ParamError::not_finite:
      return W::wrong_type;
    case ParamError::below_min:
      return W::below_min;
    case ParamError::above_max:
    case ParamError::inconsistent:  // above the bound another parameter sets
      return W::above_max;
    case ParamError::axis_active:
      return W::read_only;  // read-only while the axis drives
    case ParamError::storage_error:
      return W::storage_error;
  }
  return W::wrong_type;
}

std::uint16_t Dispatcher::stream_rate_hz(headlink::StreamId s) const {
  const std::size_t i = stream_index(s);
  return i < streams_.size() ? streams_[i].rate_hz : 0;
}

double Dispatcher::to_rad(std::size_t axis, std::int32_t wire) const {
  if (axis == kDrive) return units::from_um(wire) / config_.odometry.wheel_radius_m;
  return units::from_urad(wire);
}

std::int32_t Dispatcher::to_wire(std::size_t axis, double rad) const {
  if (axis == kDrive) return units::to_um(rad * config_.odometry.wheel_radius_m);
  return units::to_urad(rad);
}

template <class M>
void Dispatcher::send(const M& m) {
  std::array<std::uint8_t, headlink::kMaxPayloadBytes> buf{};
  const auto r = headlink::encode(m, buf);
  if (r.error != headlink::Error::ok ||
      !hal_.transport.send(static_cast<std::uint16_t>(M::kInfo.id),
                           std::span<const std::uint8_t>(buf.data(), r.value))) {
    ++send_failures_;
  }
}

void Dispatcher::ack(std::uint16_t tag, MessageId request, AckCode code, std::uint16_t detail) {
  headlink::Ack a;
  a.tag = tag;
  a.request = request;
  a.code = code;
  a.detail = detail;
  send(a);
}

void Dispatcher::begin(const NodeIdentity& identity, std::uint32_t boot_counter) {
  identity_ = identity;
  boot_counter_ = boot_counter;
  boot_us_ = hal_.clock.now_us();
  using headlink::StreamId;
  streams_ = {};
  streams_[stream_index(StreamId::axis_states)].rate_hz = headlink::kDefaultTelemetryRateHz;
  streams_[stream_index(StreamId::odometry)].rate_hz = headlink::kDefaultTelemetryRateHz;
  streams_[stream_index(StreamId::node_status)].rate_hz =
      static_cast<std::uint16_t>(1'000'000 / headlink::kNodeStatusPeriodUs);
  streams_[stream_index(StreamId::capture_event)].rate_hz = 1;  // on
  for (Stream& s : streams_)
    s.next_us = boot_us_;
  reported_faults_ = {};
  last_odometry_ = c_.status().odometry;
  headlink::Hello h;
  h.schema_hash = headlink::kSchemaHash;
  h.firmware_major = identity.firmware_major;
  h.firmware_minor = identity.firmware_minor;
  h.firmware_patch = identity.firmware_patch;
  h.build_id = identity.build_id;
  h.board_id = identity.board_id;
  h.node_id = identity.node_id;
  h.capabilities = identity.capabilities;
  h.boot_counter = boot_counter;
  send(h);
}

headlink::AckCode Dispatcher::for_each_axis(std::uint8_t mask, AxisRequest r,
                                            std::uint16_t& detail) {
  if ((mask & ~headlink::kAllAxes) != 0 || mask == 0) return AckCode::bad_axis;
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    if ((mask & (1u << i)) == 0) continue;
    const CommandResult res = c_.request(static_cast<AxisId>(i), r);
    if (res != CommandResult::ok) {
      detail = static_cast<std::uint16_t>(i);
      return to_ack_code(res);
    }
  }
  return AckCode::ok;
}

template <class M>
constexpr bool Dispatcher::handles() {
  return requires(Dispatcher & d, const M& m, const Request& r) {
    d.on(m, r);
  };
}

template <class... Ms>
bool Dispatcher::serves(headlink::MessageList<Ms...> /*catalogue*/, MessageId id) const {
  return ((Ms::kInfo.id == id && handles<Ms>()) || ...);
}

void Dispatcher::handle(const ReceivedMessage& msg) {
  if (msg.message_id > 0xff) {  // headlink ids are 8 bits
    decode_counters_.count(Error::unknown_message);
    return ack(0, MessageId::ack, AckCode::unknown_message, msg.message_id);
  }
  const auto id = static_cast<MessageId>(msg.message_id);
  const Request request{msg, c_.status()};
  if (is_boot_step(id)) return refuse_boot_step(request);
  if (!serves(headlink::Catalogue{}, id)) {
    decode_counters_.count(Error::unknown_message);
    return ack(0, id, AckCode::unknown_message, msg.message_id);
  }
  const Error e = headlink::dispatch(id, msg.payload, [&](const auto& m) {
    if constexpr (handles<std::decay_t<decltype(m)>>()) on(m, request);
  });
  // A payload that does not decode is counted and answered decode_error (detail = Error).
  decode_counters_.count(e);
  if (e != Error::ok) ack(0, id, AckCode::decode_error, static_cast<std::uint16_t>(e));
}

template <class M>
void Dispatcher::reply(const M& request, AckCode code, std::uint16_t detail) {
  ack(request.tag, M::kInfo.id, code, detail);
}

void Dispatcher::on(const headlink::Hello& peer, const Request& /*r*/) {
  const Error compat =
      headlink::check_compatible(headlink::local_version(), headlink::version_of(peer));
  if (compat != Error::ok) {
    decode_counters_.count(compat);
    ack(0, MessageId::hello, AckCode::decode_error, static_cast<std::uint16_t>(compat));
  }
  begin(identity_, boot_counter_);  // answers with our Hello, restarts the streams
}

void Dispatcher::on(const headlink::Heartbeat& /*m*/, const Request& /*r*/) {
  c_.heartbeat();
}

void Dispatcher::on(const headlink::MoveAxis& m, const Request& /*r*/) {
  const auto i = static_cast<std::size_t>(m.axis);
  if (i >= kAxisCount) return reply(m, AckCode::bad_axis, static_cast<std::uint16_t>(i));
  const CommandResult res = c_.move_to(static_cast<AxisId>(i), to_rad(i, m.target),
                                       to_rad(i, m.max_velocity), to_rad(i, m.max_acceleration));
  reply(m, to_ack_code(res), static_cast<std::uint16_t>(i));
}

void Dispatcher::on(const headlink::Saccade& m, const Request& r) {
  headlink::SaccadePlanned planned;
  planned.tag = m.tag;
  if ((m.axis_mask & ~headlink::kHeadAxes) != 0 || m.axis_mask == 0) {
    planned.code = AckCode::bad_axis;
    return send(planned);
  }
  std::array<SaccadeTarget, headlink::kHeadAxisCount> targets{};
  std::size_t n = 0;
  for (std::size_t k = 0; k < headlink::kHeadAxisCount; ++k) {
    if (m.axis_mask & (1u << k)) {
      targets[n++] = SaccadeTarget{static_cast<AxisId>(k), to_rad(k, m.target[k])};
    }
  }
  double duration_s = 0.0;
  const CommandResult res = c_.saccade(std::span(targets.data(), n), &duration_s);
  planned.code = to_ack_code(res);
  if (res == CommandResult::ok) {
    const double latency_us = (config_.plan_latency_ticks + 1) * 1e6 / config_.servo_hz;
    planned.start_us = static_cast<std::uint32_t>(
        r.status.now_us + static_cast<std::uint64_t>(std::llround(latency_us)));
    planned.duration_us = static_cast<std::uint32_t>(std::llround(duration_s * units::kMicro));
  }
  send(planned);
}

void Dispatcher::on(const headlink::SetVelocity& m, const Request& /*r*/) {
  const auto i = static_cast<std::size_t>(m.axis);
  if (i >= kAxisCount) return reply(m, AckCode::bad_axis, static_cast<std::uint16_t>(i));
  const CommandResult res =
      c_.set_velocity(static_cast<AxisId>(i), to_rad(i, m.velocity), to_rad(i, m.max_acceleration));
  reply(m, to_ack_code(res), static_cast<std::uint16_t>(i));
}

void Dispatcher::on(const headlink::QuickStop& m, const Request& /*r*/) {
  // Quick stop applies to every selected axis that is moving; the others are fine as they are.
  if ((m.axis_mask & ~headlink::kAllAxes) != 0) return reply(m, AckCode::bad_axis);
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    if ((m.axis_mask & (1u << i)) && config_.axes[i].fitted) c_.quick_stop(static_cast<AxisId>(i));
  }
  reply(m, AckCode::ok);
}

void Dispatcher::on(const headlink::EnableAxes& m, const Request& /*r*/) {
  std::uint16_t detail = 0;
  const AckCode code =
      for_each_axis(m.axis_mask, m.enable ? AxisRequest::enable : AxisRequest::disable, detail);
  reply(m, code, detail);
}

void Dispatcher::on(const headlink::HomeAxes& m, const Request& /*r*/) {
  std::uint16_t detail = 0;
  const AckCode code = for_each_axis(m.axis_mask, AxisRequest::home, detail);
  reply(m, code, detail);
}

void Dispatcher::on(const headlink::TelemetryConfig& m, const Request& /*r*/) {
  const std::size_t s = stream_index(m.stream);
  if (s >= streams_.size() || m.rate_hz > config_.servo_hz) return reply(m, AckCode::bad_value);
  streams_[s].rate_hz = m.rate_hz;
  streams_[s].next_us = hal_.clock.now_us();
  reply(m, AckCode::ok);
}

void Dispatcher::on(const headlink::TimeSyncRequest& m, const Request& r) {
  headlink::TimeSyncResponse response;
  response.host_send_us = m.host_send_us;
  response.node_receive_us = r.msg.received_us;
  response.node_transmit_us = hal_.clock.now_us();
  send(response);
}

void Dispatcher::on(const headlink::ParamGet& m, const Request& /*r*/) {
  send_param_value(m.tag, m.param_id, ParamError::ok);
}

void Dispatcher::on(const headlink::ParamSet& m, const Request& r) {
  std::uint32_t driving = 0;
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    if (bridge_on(r.status.axes[i].state)) driving |= 1u << i;
  }
  ControllerConfig candidate = config_;
  const ParamError err = ParamTable::set(candidate, m.param_id, ParamValue{m.type, m.raw}, driving);
  if (err == ParamError::ok) {
    config_ = candidate;
    c_.reconfigure(config_);
  }
  send_param_value(m.tag, m.param_id, err);
}

// ParamValue answers ParamGet and ParamSet: the parameter's value after the request.
void Dispatcher::send_param_value(std::uint16_t tag, std::uint16_t param_id, ParamError err) {
  headlink::ParamValue reply;
  reply.tag = tag;
  reply.param_id = param_id;
  const auto value = ParamTable::get(config_, param_id);
  if (!value) err = ParamError::unknown_id;
  reply.error = to_wire_param_error(err);
  if (value) {
    reply.type = value->type;
    reply.raw = value->bits;
  }
  send(reply);
}

void Dispatcher::on(const headlink::ParamSave& m, const Request& r) {
  if (save_params(hal_.flash, config_, boot_counter_) != ParamError::ok) {
    return reply(m, AckCode::bad_value, static_cast<std::uint16_t>(ParamError::storage_error));
  }
  // A good store replaces a corrupt one: that fault's cause is gone.
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    if (r.status.axes[i].faults == fault::parameter_store_corrupt) {
      c_.clear_faults(static_cast<AxisId>(i));
    }
  }
  reply(m, AckCode::ok);
}

void Dispatcher::on(const headlink::ParamReset& m, const Request& r) {
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    if (bridge_on(r.status.axes[i].state))
      return reply(m, AckCode::busy, static_cast<std::uint16_t>(i));
  }
  ControllerConfig candidate = config_;
  const ParamError err = ParamTable::reset(candidate, m.param_id);
  if (err != ParamError::ok) return reply(m, AckCode::bad_value, static_cast<std::uint16_t>(err));
  config_ = candidate;
  c_.reconfigure(config_);
  reply(m, AckCode::ok);
}

void Dispatcher::on(const headlink::FaultClear& m, const Request& /*r*/) {
  // The selected faults (code: one FaultCode, or kAllFaults) of the selected axes (axis, or
  // kNoAxis: every axis) are cleared where their cause has gone. One whose cause persists
  // stays latched and the Ack says so: faulted, detail = its FaultCode.
  const bool known_code = m.code == headlink::kAllFaults ||
                          (m.code > static_cast<std::uint16_t>(headlink::FaultCode::none) &&
                           m.code <= static_cast<std::uint16_t>(headlink::FaultCode::internal));
  if (!known_code) return reply(m, AckCode::bad_value, m.code);
  if (m.axis != headlink::kNoAxis && m.axis >= kAxisCount) {
    return reply(m, AckCode::bad_axis, m.axis);
  }
  const std::uint32_t mask = headlink::fault_mask_of(m.code);
  std::uint32_t persisting = 0;
  CommandResult res = CommandResult::ok;
  if (m.axis == headlink::kNoAxis) {
    res = c_.request_all(AxisRequest::clear_faults, mask);
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      if (config_.axes[i].fitted) persisting |= c_.persisting_faults(static_cast<AxisId>(i), mask);
    }
  } else {
    const auto axis = static_cast<AxisId>(m.axis);
    res = c_.clear_faults(axis, mask);
    persisting = c_.persisting_faults(axis, mask);
  }
  if (res == CommandResult::ok && persisting != 0) {
    const std::uint32_t lowest = persisting & (~persisting + 1u);
    return reply(m, AckCode::faulted, static_cast<std::uint16_t>(headlink::fault_code_of(lowest)));
  }
  reply(m, to_ack_code(res), m.axis == headlink::kNoAxis ? 0 : m.axis);
}

void Dispatcher::on(const headlink::BootEnter& m, const Request& /*r*/) {
  headlink::BootAck a;
  a.tag = m.tag;
  a.request = MessageId::boot_enter;
  if (m.magic != headlink::kBootEnterMagic) {
    a.error = headlink::BootError::bad_magic;
  } else if (board_ == nullptr || !board_->enter_bootloader()) {
    a.error = headlink::BootError::flash_error;
    a.detail = 1;  // this board cannot enter a bootloader
  }
  send(a);
}

// BootErase, BootWrite, BootVerify, BootJump: the application refuses them without decoding.
// Every boot_* message starts with its tag (u16, little-endian): echo it, so that the host
// matches this refusal to its request instead of timing out.
void Dispatcher::refuse_boot_step(const Request& r) {
  headlink::BootAck a;
  if (r.msg.payload.size() >= 2) {
    a.tag = static_cast<std::uint16_t>(r.msg.payload[0] | (r.msg.payload[1] << 8));
  }
  a.request = static_cast<MessageId>(r.msg.message_id);
  a.error = headlink::BootError::not_in_bootloader;
  decode_counters_.count(Error::ok);
  send(a);
}

void Dispatcher::poll() {
  ReceivedMessage msg;
  // Bounded: at most 32 messages per poll so telemetry is never starved.
  for (int k = 0; k < 32 && hal_.transport.receive(msg); ++k)
    handle(msg);
  c_.service();
  send_capture();
  send_telemetry(hal_.clock.now_us());
}

void Dispatcher::send_capture() {
  CaptureEvent ev;
  if (!c_.take_capture(ev)) return;
  Stream& s = streams_[stream_index(headlink::StreamId::capture_event)];
  if (s.rate_hz == 0) return;
  headlink::CaptureEvent m;
  m.timestamp_us = static_cast<std::uint32_t>(ev.trigger_time_us);
  m.seq = s.seq++;
  m.frame_counter = ev.frame_counter;
  for (std::size_t i = 0; i < kAxisCount; ++i)
    m.position[i] = to_wire(i, ev.position_rad[i]);
  send(m);
}

void Dispatcher::send_fault_changes(const ControllerStatus& s) {
  for (std::size_t i = 0; i < kAxisCount; ++i) {
    const std::uint32_t now = s.axes[i].faults;
    const std::uint32_t changed = now ^ reported_faults_[i];
    for (std::uint32_t bit = 1; bit <= fault::kAll && changed != 0; bit <<= 1) {
      if ((changed & bit) == 0) continue;
      headlink::FaultReport r;
      r.timestamp_us = static_cast<std::uint32_t>(s.now_us);
      r.seq = fault_seq_++;
      r.code = headlink::fault_code_of(bit);
      r.axis = static_cast<std::uint8_t>(i);
      r.active = (now & bit) != 0;
      r.detail = static_cast<std::int32_t>(bit);  // the core's own fault bit
      send(r);
    }
    reported_faults_[i] = now;
  }
}

void Dispatcher::send_telemetry(std::uint64_t now_us) {
  using headlink::StreamId;
  const ControllerStatus s = c_.status();
  send_fault_changes(s);
  auto due = [&](StreamId id) {
    Stream& st = streams_[stream_index(id)];
    if (st.rate_hz == 0 || now_us < st.next_us) return false;
    const std::uint64_t period = 1'000'000u / st.rate_hz;
    st.next_us += period;
    if (st.next_us <= now_us) st.next_us = now_us + period;  // fell behind: skip, don't burst
    return true;
  };
  const auto ts = static_cast<std::uint32_t>(s.now_us);
  if (due(StreamId::axis_states)) {
    headlink::AxisStates m;
    m.timestamp_us = ts;
    m.seq = streams_[stream_index(StreamId::axis_states)].seq++;
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      const AxisStatus& a = s.axes[i];
      m.position[i] = to_wire(i, a.position_rad);
      m.velocity[i] = units::micro_to_compact(to_wire(i, a.velocity_rad_s));
      m.effort_pct[i] = units::saturate<std::int8_t>(100.0 * a.effort /
                                                     std::max(1e-6, config_.axes[i].effort_limit));
      m.status[i] = headlink::pack_axis_status(
          to_axis_mode(a, config_.axes[i].fitted,
                       c_.axis(static_cast<AxisId>(i)).reference().mode()),
          headlink::axis_fault_bits_of(a.faults, a.homed));
    }
    send(m);
  }
  if (due(StreamId::axis_state)) {
    const std::size_t i = axis_state_next_;
    axis_state_next_ = (axis_state_next_ + 1) % kAxisCount;
    const AxisStatus& a = s.axes[i];
    headlink::AxisState m;
    m.timestamp_us = ts;
    m.seq = streams_[stream_index(StreamId::axis_state)].seq++;
    m.axis = static_cast<headlink::AxisId>(i);
    m.mode =
        to_axis_mode(a, config_.axes[i].fitted, c_.axis(static_cast<AxisId>(i)).reference().mode());
    m.position = to_wire(i, a.position_rad);
    m.velocity = to_wire(i, a.velocity_rad_s);
    m.setpoint = to_wire(i, a.reference_rad);
    m.effort_permille = units::saturate<std::int16_t>(1000.0 * a.effort /
                                                      std::max(1e-6, config_.axes[i].effort_limit));
    m.fault_bits = headlink::axis_fault_bits_of(a.faults, a.homed);
    send(m);
  }
  if (due(StreamId::odometry)) {
    const OdometryPose now = c_.odometry().to_pose(s.odometry);
    const OdometryPose before = c_.odometry().to_pose(last_odometry_);
    headlink::Odometry m;
    m.timestamp_us = ts;
    m.seq = streams_[stream_index(StreamId::odometry)].seq++;
    m.delta_distance_um = units::to_um(now.distance_m - before.distance_m);
    // Heading difference from the exact integer angles (wraps correctly).
    const auto dh = static_cast<std::int64_t>(s.odometry.heading - last_odometry_.heading);
    m.delta_heading_urad =
        units::to_urad(static_cast<double>(dh) / 18446744073709551616.0 * kTwoPi);
    m.x_um = units::to_um(now.x_m);
    m.z_um = units::to_um(now.z_m);
    m.heading_urad = units::to_urad(now.heading_rad);
    last_odometry_ = s.odometry;
    send(m);
  }
  if (due(StreamId::node_status)) {
    headlink::NodeStatus m;
    m.timestamp_us = ts;
    m.seq = streams_[stream_index(StreamId::node_status)].seq++;
    bool watchdog = false, any_fault = false;
    for (std::size_t i = 0; i < kAxisCount; ++i) {
      const std::uint32_t f = s.axes[i].faults;
      watchdog = watchdog || (f & fault::heartbeat_lost) != 0;
      any_fault = any_fault || f != 0;
      for (std::uint32_t bit = 1; bit <= fault::kAll; bit <<= 1) {
        if (f & bit) m.active_faults |= 1u << static_cast<unsigned>(headlink::fault_code_of(bit));
      }
    }
    m.mode = watchdog ? headlink::NodeMode::safe_stop
                      : (any_fault ? headlink::NodeMode::fault : headlink::NodeMode::operational);
    m.health = any_fault ? headlink::Health::warning : headlink::Health::nominal;
    m.uptime_s = static_cast<std::uint32_t>((now_us - boot_us_) / 1'000'000u);
    send(m);
  }
}

}  // namespace vergence::fw
