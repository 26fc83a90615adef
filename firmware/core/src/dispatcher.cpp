// headlink dispatcher: one function per message kind, telemetry streams, fault reports.
#include "vergence/fw/dispatcher.hpp"

#include <cmath>

#include "headlink/codec.hpp"

namespace vergence::fw {
namespace {

using headlink::AckCode;
using headlink::MessageId;

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr std::size_t kDrive = axis_index(AxisId::drive);

std::int32_t sat32(double x) {
  if (!(x == x)) return 0;
  if (x >= 2147483647.0) return 2147483647;
  if (x <= -2147483648.0) return -2147483647 - 1;
  return static_cast<std::int32_t>(std::lround(x));
}
std::int16_t sat16(double x) {
  if (!(x == x)) return 0;
  if (x >= 32767.0) return 32767;
  if (x <= -32768.0) return -32768;
  return static_cast<std::int16_t>(std::lround(x));
}
std::int8_t sat8(double x) {
  if (x >= 127.0) return 127;
  if (x <= -128.0) return -128;
  return static_cast<std::int8_t>(std::lround(x));
}

constexpr std::size_t stream_index(headlink::StreamId s) {
  return static_cast<std::size_t>(s);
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

std::uint16_t to_axis_fault_bits(std::uint32_t f, bool homed) {
  namespace af = headlink::axis_fault;
  std::uint16_t b = 0;
  if (!homed || (f & fault::homing_failed)) b |= af::kNotHomed;
  if (f & fault::limit_switch) b |= af::kLimitSwitch;
  if (f & fault::following_error) b |= af::kFollowingError;
  if (f & fault::effort_limit) b |= af::kOvercurrent;
  if (f & fault::encoder_jump) b |= af::kEncoder;
  if (f & fault::heartbeat_lost) b |= af::kWatchdog;
  return b;
}

headlink::FaultCode to_fault_code(std::uint32_t bit) {
  using headlink::FaultCode;
  switch (bit) {
    case fault::heartbeat_lost:
      return FaultCode::watchdog_expired;
    case fault::following_error:
      return FaultCode::following_error;
    case fault::encoder_jump:
      return FaultCode::encoder;
    case fault::limit_switch:
      return FaultCode::limit_switch;
    case fault::effort_limit:
      return FaultCode::overcurrent;  // headlink has no "effort held at limit" code
    case fault::parameter_store_corrupt:
      return FaultCode::param_store_corrupt;
    case fault::homing_failed:
      return FaultCode::homing_failed;
    default:
      return FaultCode::internal;  // emergency_stop, stop_timeout: no headlink code yet
  }
}

std::uint32_t to_fault_mask(std::uint16_t wire_code) {
  using headlink::FaultCode;
  if (wire_code == headlink::kAllFaults) return fault::kAll;
  switch (static_cast<FaultCode>(wire_code)) {
    case FaultCode::watchdog_expired:
      return fault::heartbeat_lost;
    case FaultCode::following_error:
      return fault::following_error;
    case FaultCode::encoder:
      return fault::encoder_jump;
    case FaultCode::limit_switch:
      return fault::limit_switch;
    case FaultCode::overcurrent:
      return fault::effort_limit;
    case FaultCode::param_store_corrupt:
      return fault::parameter_store_corrupt;
    case FaultCode::homing_failed:
      return fault::homing_failed;
    case FaultCode::internal:
      return fault::emergency_stop | fault::stop_timeout;
    case FaultCode::none:
    case FaultCode::supply_undervoltage:
    case FaultCode::over_temperature:
    case FaultCode::can_bus_off:
      return 0;
  }
  return 0;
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
  if (axis == kDrive) return static_cast<double>(wire) * 1e-6 / config_.odometry.wheel_radius_m;
  return static_cast<double>(wire) * 1e-6;
}

std::int32_t Dispatcher::to_wire(std::size_t axis, double rad) const {
  if (axis == kDrive) return sat32(rad * config_.odometry.wheel_radius_m * 1e6);
  return sat32(rad * 1e6);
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

void Dispatcher::handle(const ReceivedMessage& msg) {
  using headlink::decode;
  using headlink::Error;
  if (msg.message_id > 0xff) {  // headlink ids are 8 bits
    decode_counters_.count(Error::unknown_message);
    return ack(0, MessageId::ack, AckCode::unknown_message, msg.message_id);
  }
  const auto id = static_cast<MessageId>(msg.message_id);
  // Decodes into m; on failure counts the error and answers decode_error (detail = Error).
  auto get = [&](auto& m) {
    const Error e = decode(msg.payload, m);
    decode_counters_.count(e);
    if (e != Error::ok) ack(0, id, AckCode::decode_error, static_cast<std::uint16_t>(e));
    return e == Error::ok;
  };
  const ControllerStatus st = c_.status();
  switch (id) {
    case MessageId::hello: {
      headlink::Hello peer;
      if (!get(peer)) return;
      const Error compat =
          headlink::check_compatible(headlink::local_version(), headlink::version_of(peer));
      if (compat != Error::ok) {
        decode_counters_.count(compat);
        ack(0, id, AckCode::decode_error, static_cast<std::uint16_t>(compat));
      }
      begin(identity_, boot_counter_);  // answers with our Hello, restarts the streams
      return;
    }
    case MessageId::heartbeat: {
      headlink::Heartbeat m;
      if (get(m)) c_.heartbeat();
      return;
    }
    case MessageId::move_axis: {
      headlink::MoveAxis m;
      if (!get(m)) return;
      const auto i = static_cast<std::size_t>(m.axis);
      if (i >= kAxisCount) return ack(m.tag, id, AckCode::bad_axis, static_cast<std::uint16_t>(i));
      const CommandResult r = c_.move_to(static_cast<AxisId>(i), to_rad(i, m.target),
                                         to_rad(i, m.max_velocity), to_rad(i, m.max_acceleration));
      return ack(m.tag, id, to_ack_code(r), static_cast<std::uint16_t>(i));
    }
    case MessageId::saccade: {
      headlink::Saccade m;
      if (!get(m)) return;
      headlink::SaccadePlanned reply;
      reply.tag = m.tag;
      std::array<SaccadeTarget, headlink::kHeadAxisCount> targets{};
      std::size_t n = 0;
      if ((m.axis_mask & ~headlink::kHeadAxes) != 0 || m.axis_mask == 0) {
        reply.code = AckCode::bad_axis;
        return send(reply);
      }
      for (std::size_t k = 0; k < headlink::kHeadAxisCount; ++k) {
        if (m.axis_mask & (1u << k)) {
          targets[n++] = SaccadeTarget{static_cast<AxisId>(k), to_rad(k, m.target[k])};
        }
      }
      double duration_s = 0.0;
      const CommandResult r = c_.saccade(std::span(targets.data(), n), &duration_s);
      reply.code = to_ack_code(r);
      if (r == CommandResult::ok) {
        reply.start_us = static_cast<std::uint32_t>(
            st.now_us + static_cast<std::uint64_t>(std::llround((config_.plan_latency_ticks + 1) *
                                                                1e6 / config_.servo_hz)));
        reply.duration_us = static_cast<std::uint32_t>(std::llround(duration_s * 1e6));
      }
      return send(reply);
    }
    case MessageId::set_velocity: {
      headlink::SetVelocity m;
      if (!get(m)) return;
      const auto i = static_cast<std::size_t>(m.axis);
      if (i >= kAxisCount) return ack(m.tag, id, AckCode::bad_axis, static_cast<std::uint16_t>(i));
      const CommandResult r = c_.set_velocity(static_cast<AxisId>(i), to_rad(i, m.velocity),
                                              to_rad(i, m.max_acceleration));
      return ack(m.tag, id, to_ack_code(r), static_cast<std::uint16_t>(i));
    }
    case MessageId::quick_stop: {
      headlink::QuickStop m;
      if (!get(m)) return;
      // Quick stop applies to every selected axis that is moving; the others are fine as they are.
      if ((m.axis_mask & ~headlink::kAllAxes) != 0) return ack(m.tag, id, AckCode::bad_axis);
      for (std::size_t i = 0; i < kAxisCount; ++i) {
        if ((m.axis_mask & (1u << i)) && config_.axes[i].fitted) {
          c_.quick_stop(static_cast<AxisId>(i));
        }
      }
      return ack(m.tag, id, AckCode::ok);
    }
    case MessageId::enable_axes: {
      headlink::EnableAxes m;
      if (!get(m)) return;
      std::uint16_t detail = 0;
      const AckCode code =
          for_each_axis(m.axis_mask, m.enable ? AxisRequest::enable : AxisRequest::disable, detail);
      return ack(m.tag, id, code, detail);
    }
    case MessageId::home_axes: {
      headlink::HomeAxes m;
      if (!get(m)) return;
      std::uint16_t detail = 0;
      const AckCode code = for_each_axis(m.axis_mask, AxisRequest::home, detail);
      return ack(m.tag, id, code, detail);
    }
    case MessageId::telemetry_config: {
      headlink::TelemetryConfig m;
      if (!get(m)) return;
      const std::size_t s = stream_index(m.stream);
      if (s >= streams_.size() || m.rate_hz > config_.servo_hz) {
        return ack(m.tag, id, AckCode::bad_value);
      }
      streams_[s].rate_hz = m.rate_hz;
      streams_[s].next_us = hal_.clock.now_us();
      return ack(m.tag, id, AckCode::ok);
    }
    case MessageId::time_sync_request: {
      headlink::TimeSyncRequest m;
      if (!get(m)) return;
      headlink::TimeSyncResponse r;
      r.host_send_us = m.host_send_us;
      r.node_receive_us = msg.received_us;
      r.node_transmit_us = hal_.clock.now_us();
      return send(r);
    }
    case MessageId::param_get:
    case MessageId::param_set: {
      headlink::ParamValue reply;
      std::uint16_t pid = 0;
      ParamError err = ParamError::ok;
      if (id == MessageId::param_get) {
        headlink::ParamGet m;
        if (!get(m)) return;
        reply.tag = m.tag;
        pid = m.param_id;
      } else {
        headlink::ParamSet m;
        if (!get(m)) return;
        reply.tag = m.tag;
        pid = m.param_id;
        std::uint32_t driving = 0;
        for (std::size_t i = 0; i < kAxisCount; ++i) {
          if (bridge_on(st.axes[i].state)) driving |= 1u << i;
        }
        ControllerConfig candidate = config_;
        err = ParamTable::set(candidate, pid, ParamValue{static_cast<ParamType>(m.type), m.raw},
                              driving);
        if (err == ParamError::ok) {
          config_ = candidate;
          c_.reconfigure(config_);
        }
      }
      reply.param_id = pid;
      const auto value = ParamTable::get(config_, pid);
      if (!value) err = ParamError::unknown_id;
      reply.error = to_wire_param_error(err);
      if (value) {
        reply.type = static_cast<headlink::ParamType>(value->type);
        reply.raw = value->bits;
      }
      return send(reply);
    }
    case MessageId::param_save: {
      headlink::ParamSave m;
      if (!get(m)) return;
      if (save_params(hal_.flash, config_, boot_counter_) != ParamError::ok) {
        return ack(m.tag, id, AckCode::bad_value,
                   static_cast<std::uint16_t>(ParamError::storage_error));
      }
      // A good store replaces a corrupt one: that fault's cause is gone.
      for (std::size_t i = 0; i < kAxisCount; ++i) {
        if (st.axes[i].faults == fault::parameter_store_corrupt) {
          c_.clear_faults(static_cast<AxisId>(i));
        }
      }
      return ack(m.tag, id, AckCode::ok);
    }
    case MessageId::param_reset: {
      headlink::ParamReset m;
      if (!get(m)) return;
      for (std::size_t i = 0; i < kAxisCount; ++i) {
        if (bridge_on(st.axes[i].state))
          return ack(m.tag, id, AckCode::busy, static_cast<std::uint16_t>(i));
      }
      ControllerConfig candidate = config_;
      const ParamError err = ParamTable::reset(candidate, m.param_id);
      if (err != ParamError::ok)
        return ack(m.tag, id, AckCode::bad_value, static_cast<std::uint16_t>(err));
      config_ = candidate;
      c_.reconfigure(config_);
      return ack(m.tag, id, AckCode::ok);
    }
    case MessageId::fault_clear: {
      headlink::FaultClear m;
      if (!get(m)) return;
      // The selected faults (code: one FaultCode, or kAllFaults) of the selected axes (axis,
      // or kNoAxis: every axis) are cleared where their cause has gone. One whose cause
      // persists stays latched and the Ack says so: faulted, detail = its FaultCode.
      const bool known_code = m.code == headlink::kAllFaults ||
                              (m.code > static_cast<std::uint16_t>(headlink::FaultCode::none) &&
                               m.code <= static_cast<std::uint16_t>(headlink::FaultCode::internal));
      if (!known_code) return ack(m.tag, id, AckCode::bad_value, m.code);
      if (m.axis != headlink::kNoAxis && m.axis >= kAxisCount) {
        return ack(m.tag, id, AckCode::bad_axis, m.axis);
      }
      const std::uint32_t mask = to_fault_mask(m.code);
      std::uint32_t persisting = 0;
      CommandResult r = CommandResult::ok;
      if (m.axis == headlink::kNoAxis) {
        r = c_.request_all(AxisRequest::clear_faults, mask);
        for (std::size_t i = 0; i < kAxisCount; ++i) {
          if (config_.axes[i].fitted)
            persisting |= c_.persisting_faults(static_cast<AxisId>(i), mask);
        }
      } else {
        const auto axis = static_cast<AxisId>(m.axis);
        r = c_.clear_faults(axis, mask);
        persisting = c_.persisting_faults(axis, mask);
      }
      if (r == CommandResult::ok && persisting != 0) {
        const std::uint32_t lowest = persisting & (~persisting + 1u);
        return ack(m.tag, id, AckCode::faulted, static_cast<std::uint16_t>(to_fault_code(lowest)));
      }
      return ack(m.tag, id, to_ack_code(r), m.axis == headlink::kNoAxis ? 0 : m.axis);
    }
    case MessageId::boot_enter: {
      headlink::BootEnter m;
      if (!get(m)) return;
      headlink::BootAck a;
      a.tag = m.tag;
      a.request = id;
      if (m.magic != headlink::kBootEnterMagic) {
        a.error = headlink::BootError::bad_magic;
      } else if (board_ == nullptr || !board_->enter_bootloader()) {
        a.error = headlink::BootError::flash_error;
        a.detail = 1;  // this board cannot enter a bootloader
      }
      return send(a);
    }
    case MessageId::boot_erase:
    case MessageId::boot_write:
    case MessageId::boot_verify:
    case MessageId::boot_jump: {
      headlink::BootAck a;
      // Every boot_* message starts with its tag (u16, little-endian): echo it, so that the
      // host matches this refusal to its request instead of timing out.
      if (msg.payload.size() >= 2) {
        a.tag = static_cast<std::uint16_t>(msg.payload[0] | (msg.payload[1] << 8));
      }
      a.request = id;
      a.error = headlink::BootError::not_in_bootloader;
      decode_counters_.count(Error::ok);
      return send(a);
    }
    default:
      decode_counters_.count(Error::unknown_message);
      return ack(0, id, AckCode::unknown_message, msg.message_id);
  }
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
      r.code = to_fault_code(bit);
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
      m.velocity[i] = sat16(static_cast<double>(to_wire(i, a.velocity_rad_s)) * 1e-3);
      m.effort_pct[i] = sat8(100.0 * a.effort / std::max(1e-6, config_.axes[i].effort_limit));
      m.status[i] = headlink::pack_axis_status(
          to_axis_mode(a, config_.axes[i].fitted,
                       c_.axis(static_cast<AxisId>(i)).reference().mode()),
          to_axis_fault_bits(a.faults, a.homed));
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
    m.effort_permille = sat16(1000.0 * a.effort / std::max(1e-6, config_.axes[i].effort_limit));
    m.fault_bits = to_axis_fault_bits(a.faults, a.homed);
    send(m);
  }
  if (due(StreamId::odometry)) {
    const OdometryPose now = c_.odometry().to_pose(s.odometry);
    const OdometryPose before = c_.odometry().to_pose(last_odometry_);
    headlink::Odometry m;
    m.timestamp_us = ts;
    m.seq = streams_[stream_index(StreamId::odometry)].seq++;
    m.delta_distance_um = sat32((now.distance_m - before.distance_m) * 1e6);
    // Heading difference from the exact integer angles (wraps correctly).
    const auto dh = static_cast<std::int64_t>(s.odometry.heading - last_odometry_.heading);
    m.delta_heading_urad = sat32(static_cast<double>(dh) / 18446744073709551616.0 * kTwoPi * 1e6);
    m.x_um = sat32(now.x_m * 1e6);
    m.z_um = sat32(now.z_m * 1e6);
    m.heading_urad = sat32(now.heading_rad * 1e6);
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
        if (f & bit) m.active_faults |= 1u << static_cast<unsigned>(to_fault_code(bit));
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
