// The headlink v1 message catalogue: one struct per message, each declaring its fields once
// (name, wire type, unit, description, the minor version that added it). That declaration
// drives encode/decode (codec.hpp), the size pins below, the schema hash sent in Hello, the
// dispatch helper and the generated specification (docs/protocol.md).
//
// Wire units (struct members hold wire values, so there is no hidden scaling):
//   rotary axis position   µrad, i32: ±2147 rad range, 1 µrad resolution (encoders resolve
//                          ~100 µrad at the output, so nothing is lost)
//   rotary axis velocity   µrad/s, i32 (detailed) or mrad/s, i16 (compact: ±32.7 rad/s)
//   drive axis             µm of travel at the wheel, µm/s (compact: mm/s, ±32.7 m/s)
//   effort                 ‰ of the axis' configured limit, i16 (compact: %, i8)
//   time                   µs of the node clock: u32 in telemetry (wraps after 71.6 min; the
//                          host unwraps it against the time sync), u64 in time sync.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "headlink/codec.hpp"
#include "headlink/error.hpp"
#include "headlink/wire.hpp"

namespace headlink {

// ---- versions and nodes ------------------------------------------------------------------

inline constexpr std::uint8_t kProtocolMajor = 1;
inline constexpr std::uint8_t kProtocolMinor = 0;

/// Node ids are 7 bits. 0 is anonymous (not yet configured), 127 addresses every node.
inline constexpr std::uint8_t kNodeAnonymous = 0;
inline constexpr std::uint8_t kHostNodeId = 1;
inline constexpr std::uint8_t kDefaultHeadNodeId = 10;
inline constexpr std::uint8_t kNodeBroadcast = 127;
inline constexpr std::uint8_t kMaxNodeId = 127;

/// Timing defaults (see docs/protocol.md, "Timing").
inline constexpr std::uint32_t kHeartbeatPeriodUs = 25'000;      ///< host sends at 40 Hz
inline constexpr std::uint32_t kWatchdogTimeoutUs = 100'000;     ///< node quick-stops after
inline constexpr std::uint32_t kNodeStatusPeriodUs = 100'000;    ///< node sends at 10 Hz
inline constexpr std::uint32_t kNodeOfflineAfterUs = 500'000;    ///< host declares node lost
inline constexpr std::uint32_t kDefaultTelemetryRateHz = 200;    ///< axis states, odometry
inline constexpr std::uint32_t kCanTransferTimeoutUs = 100'000;  ///< reassembly gives up
inline constexpr std::uint32_t kBootEnterMagic = 0x544F4F42U;    ///< "BOOT" little-endian

// ---- identifiers and enums ---------------------------------------------------------------

enum class MessageId : std::uint8_t {
  hello = 0x01,
  heartbeat = 0x02,
  node_status = 0x03,
  ack = 0x04,

  move_axis = 0x10,
  saccade = 0x11,
  saccade_planned = 0x12,
  set_velocity = 0x13,
  quick_stop = 0x14,
  enable_axes = 0x15,
  home_axes = 0x16,

  axis_states = 0x20,
  axis_state = 0x21,
  odometry = 0x22,
  capture_event = 0x23,
  telemetry_config = 0x28,

  time_sync_request = 0x30,
  time_sync_response = 0x31,

  param_get = 0x38,
  param_set = 0x39,
  param_value = 0x3A,
  param_save = 0x3B,
  param_reset = 0x3C,

  fault_report = 0x40,
  fault_clear = 0x41,

  boot_enter = 0x50,
  boot_erase = 0x51,
  boot_write = 0x52,
  boot_verify = 0x53,
  boot_jump = 0x54,
  boot_ack = 0x55,
};

/// MessageId fields (Ack.request, BootAck.request) carry any u8: a node answers
/// AckCode::unknown_message about ids it does not know, so no value is out of range.
template <>
struct WireType<MessageId> {
  static constexpr std::size_t kMinSize = 1;
  static constexpr std::size_t kMaxSize = 1;
  static constexpr std::string_view name() { return "MessageId"; }
  static constexpr void write(Writer& w, MessageId v) { w.put(static_cast<std::uint8_t>(v)); }
  static constexpr Error read(Reader& r, MessageId& v) {
    std::uint8_t u = 0;
    if (!r.get(u)) return Error::truncated;
    v = static_cast<MessageId>(u);
    return Error::ok;
  }
};

enum class AxisId : std::uint8_t { pan, elevation, vergence_left, vergence_right, steering, drive };
inline constexpr std::size_t kAxisCount = 6;
inline constexpr std::size_t kHeadAxisCount = 4;  ///< pan, elevation, vergence_left, _right

/// Bit i of an axis mask selects AxisId i.
[[nodiscard]] constexpr std::uint8_t axis_bit(AxisId a) {
  return static_cast<std::uint8_t>(1U << static_cast<unsigned>(a));
}
inline constexpr std::uint8_t kAllAxes = 0x3F;
inline constexpr std::uint8_t kHeadAxes = 0x0F;

/// State of one axis' drive state machine (after CiA 402: disabled ~ switch-on-disabled,
/// holding/moving/velocity ~ operation-enabled, quick_stop ~ quick-stop-active).
enum class AxisMode : std::uint8_t {
  absent,      ///< not fitted on this node
  disabled,    ///< power stage off
  homing,      ///< searching its index or limit switch
  holding,     ///< enabled and servoing a fixed position
  moving,      ///< following a position trajectory
  velocity,    ///< following a velocity command
  quick_stop,  ///< decelerating to rest after a quick stop or watchdog expiry
  fault,       ///< latched fault; needs FaultClear
};

/// Fault bits of one axis (AxisState.fault_bits; the low 5 also in AxisStates.status).
namespace axis_fault {
inline constexpr std::uint16_t kNotHomed = 1U << 0;
inline constexpr std::uint16_t kLimitSwitch = 1U << 1;
inline constexpr std::uint16_t kFollowingError = 1U << 2;
inline constexpr std::uint16_t kOvercurrent = 1U << 3;
inline constexpr std::uint16_t kEncoder = 1U << 4;
inline constexpr std::uint16_t kSoftLimit = 1U << 5;
inline constexpr std::uint16_t kWatchdog = 1U << 6;
inline constexpr std::uint16_t kOverTemperature = 1U << 7;
}  // namespace axis_fault

/// AxisStates.status packs the mode (bits 0-2) and the five most urgent fault bits (3-7).
[[nodiscard]] constexpr std::uint8_t pack_axis_status(AxisMode mode, std::uint16_t fault_bits) {
  return static_cast<std::uint8_t>((static_cast<unsigned>(mode) & 0x7U) |
                                   ((static_cast<unsigned>(fault_bits) & 0x1FU) << 3));
}
[[nodiscard]] constexpr AxisMode status_mode(std::uint8_t status) {
  return static_cast<AxisMode>(status & 0x7U);
}
[[nodiscard]] constexpr std::uint16_t status_faults(std::uint8_t status) {
  return static_cast<std::uint16_t>(status >> 3);
}

enum class NodeMode : std::uint8_t {
  booting,      ///< initialising, not accepting motion commands yet
  operational,  ///< normal operation
  safe_stop,    ///< watchdog expired or e-stop: axes quick-stopped until a heartbeat returns
  fault,        ///< a latched node-level fault
  bootloader,   ///< the bootloader is running; only boot_* messages are served
};

enum class Health : std::uint8_t { nominal, advisory, caution, warning };

/// Reply code in Ack, SaccadePlanned.
enum class AckCode : std::uint8_t {
  ok,
  unknown_message,  ///< the node does not implement this message
  bad_value,        ///< a field outside what the node accepts
  bad_axis,         ///< axis absent on this node, or a mask naming one
  busy,             ///< a conflicting operation is in progress (homing, flashing)
  not_enabled,      ///< the axis is disabled
  not_homed,        ///< position commands need a homed axis
  out_of_limits,    ///< the target lies outside the soft limits
  faulted,          ///< a latched fault prevents it; clear the fault first
  safe_stop,        ///< the node is in safe stop (no heartbeat); send heartbeats
  decode_error,     ///< the payload could not be decoded (detail = headlink::Error)
};

enum class ParamType : std::uint8_t { boolean, int32, uint32, float32 };

enum class ParamError : std::uint8_t {
  ok,
  unknown_id,
  wrong_type,
  below_min,
  above_max,
  read_only,
  storage_error,  ///< save/reset could not write the parameter store
};

enum class FaultCode : std::uint16_t {
  none,
  watchdog_expired,
  following_error,
  overcurrent,
  limit_switch,
  encoder,
  supply_undervoltage,
  over_temperature,
  homing_failed,
  can_bus_off,
  param_store_corrupt,
  internal,
};

enum class StreamId : std::uint8_t {
  axis_states,    ///< AxisStates (compact, all axes)
  axis_state,     ///< AxisState (detailed, one axis per message, axes in turn)
  odometry,       ///< Odometry
  node_status,    ///< NodeStatus
  capture_event,  ///< CaptureEvent on every trigger edge (rate_hz 0 = off, nonzero = on)
};

enum class BootError : std::uint8_t {
  ok,
  not_in_bootloader,  ///< erase/write/verify/jump sent to the application
  bad_magic,          ///< BootEnter without kBootEnterMagic
  image_too_large,    ///< does not fit the application area
  bad_offset,         ///< write outside the erased area, or not contiguous
  flash_error,        ///< the flash controller reported an error
  crc_mismatch,       ///< verify: CRC-32 over the written image differs
  sha256_mismatch,    ///< verify: SHA-256 over the written image differs
  not_verified,       ///< jump before a successful verify
  bad_image,          ///< the image header is invalid
};

template <>
struct EnumTraits<AxisId> {
  static constexpr std::string_view kName = "AxisId";
  static constexpr std::array<std::string_view, 6> kNames{
      "pan", "elevation", "vergence_left", "vergence_right", "steering", "drive"};
};
template <>
struct EnumTraits<AxisMode> {
  static constexpr std::string_view kName = "AxisMode";
  static constexpr std::array<std::string_view, 8> kNames{
      "absent", "disabled", "homing", "holding", "moving", "velocity", "quick_stop", "fault"};
};
template <>
struct EnumTraits<NodeMode> {
  static constexpr std::string_view kName = "NodeMode";
  static constexpr std::array<std::string_view, 5> kNames{"booting", "operational", "safe_stop",
                                                          "fault", "bootloader"};
};
template <>
struct EnumTraits<Health> {
  static constexpr std::string_view kName = "Health";
  static constexpr std::array<std::string_view, 4> kNames{"nominal", "advisory", "caution",
                                                          "warning"};
};
template <>
struct EnumTraits<AckCode> {
  static constexpr std::string_view kName = "AckCode";
  static constexpr std::array<std::string_view, 11> kNames{
      "ok",        "unknown_message", "bad_value", "bad_axis",  "busy",        "not_enabled",
      "not_homed", "out_of_limits",   "faulted",   "safe_stop", "decode_error"};
};
template <>
struct EnumTraits<ParamType> {
  static constexpr std::string_view kName = "ParamType";
  static constexpr std::array<std::string_view, 4> kNames{"boolean", "int32", "uint32", "float32"};
};
template <>
struct EnumTraits<ParamError> {
  static constexpr std::string_view kName = "ParamError";
  static constexpr std::array<std::string_view, 7> kNames{
      "ok", "unknown_id", "wrong_type", "below_min", "above_max", "read_only", "storage_error"};
};
template <>
struct EnumTraits<FaultCode> {
  static constexpr std::string_view kName = "FaultCode";
  static constexpr std::array<std::string_view, 12> kNames{
      "none",          "watchdog_expired", "following_error",     "overcurrent",
      "limit_switch",  "encoder",          "supply_undervoltage", "over_temperature",
      "homing_failed", "can_bus_off",      "param_store_corrupt", "internal"};
};
template <>
struct EnumTraits<StreamId> {
  static constexpr std::string_view kName = "StreamId";
  static constexpr std::array<std::string_view, 5> kNames{"axis_states", "axis_state", "odometry",
                                                          "node_status", "capture_event"};
};
template <>
struct EnumTraits<BootError> {
  static constexpr std::string_view kName = "BootError";
  static constexpr std::array<std::string_view, 10> kNames{
      "ok",          "not_in_bootloader", "bad_magic",       "image_too_large", "bad_offset",
      "flash_error", "crc_mismatch",      "sha256_mismatch", "not_verified",    "bad_image"};
};

/// Capability bits announced in Hello.
namespace capability {
inline constexpr std::uint32_t kCanClassic = 1U << 0;
inline constexpr std::uint32_t kCanFd = 1U << 1;
inline constexpr std::uint32_t kStream = 1U << 2;  ///< USB bulk / UART with stream framing
inline constexpr std::uint32_t kCaptureTrigger = 1U << 3;
inline constexpr std::uint32_t kOdometry = 1U << 4;
inline constexpr std::uint32_t kParamStore = 1U << 5;
inline constexpr std::uint32_t kBootloader = 1U << 6;  ///< can be updated over headlink
}  // namespace capability

// ---- session -----------------------------------------------------------------------------

/// Sent by the node at boot and in reply to the host's Hello; sent by the host first. A side
/// refuses a peer whose major differs (incompatible_version) or whose schema hash differs at
/// the same major.minor (schema_mismatch); see check_compatible().
struct Hello {
  static constexpr MessageInfo kInfo{MessageId::hello, "Hello", Direction::both,
                                     "version and identity; first message of a session"};
  std::uint8_t protocol_major = kProtocolMajor;
  std::uint8_t protocol_minor = kProtocolMinor;
  std::uint32_t schema_hash = 0;
  std::uint8_t firmware_major = 0;
  std::uint8_t firmware_minor = 0;
  std::uint8_t firmware_patch = 0;
  std::array<std::uint8_t, 8> build_id{};
  std::uint16_t board_id = 0;
  std::uint8_t node_id = 0;
  std::uint32_t capabilities = 0;
  std::uint32_t boot_counter = 0;
  bool operator==(const Hello&) const = default;

  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.protocol_major, {"protocol_major", "", "headlink major version; differs = refuse"});
    v(m.protocol_minor, {"protocol_minor", "", "headlink minor version"});
    v(m.schema_hash, {"schema_hash", "", "FNV-1a hash of the whole catalogue (kSchemaHash)"});
    v(m.firmware_major, {"firmware_major", "", "sender's software version, major"});
    v(m.firmware_minor, {"firmware_minor", "", "sender's software version, minor"});
    v(m.firmware_patch, {"firmware_patch", "", "sender's software version, patch"});
    v(m.build_id, {"build_id", "", "first 8 bytes of the git commit of the build"});
    v(m.board_id, {"board_id", "", "board type (0 = host, 1 = STM32F405 head, 2 = emulator)"});
    v(m.node_id, {"node_id", "", "sender's node id"});
    v(m.capabilities, {"capabilities", "bits", "capability:: bits"});
    v(m.boot_counter, {"boot_counter", "", "number of boots since the parameter store was made"});
  }
};

/// Host → node, every kHeartbeatPeriodUs. The node quick-stops every axis when none arrived
/// for kWatchdogTimeoutUs (NodeMode::safe_stop) and resumes accepting commands on the next.
struct Heartbeat {
  static constexpr MessageInfo kInfo{MessageId::heartbeat, "Heartbeat", Direction::host_to_node,
                                     "feeds the node's watchdog"};
  std::uint32_t seq = 0;
  bool operator==(const Heartbeat&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.seq, {"seq", "", "incremented by one per heartbeat"});
  }
};

struct NodeStatus {
  static constexpr MessageInfo kInfo{MessageId::node_status, "NodeStatus", Direction::node_to_host,
                                     "node health, periodic (default 10 Hz)"};
  std::uint32_t timestamp_us = 0;
  std::uint16_t seq = 0;
  NodeMode mode = NodeMode::booting;
  Health health = Health::nominal;
  std::uint32_t active_faults = 0;
  std::uint16_t supply_mv = 0;
  std::int16_t temperature_cdeg = 0;
  std::uint32_t uptime_s = 0;
  bool operator==(const NodeStatus&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.timestamp_us, {"timestamp_us", "µs", "node clock when sampled"});
    v(m.seq, {"seq", "", "per-stream sequence number"});
    v(m.mode, {"mode", "", "node mode"});
    v(m.health, {"health", "", "worst health of any subsystem"});
    v(m.active_faults, {"active_faults", "bits", "bit i set = FaultCode i active"});
    v(m.supply_mv, {"supply_mv", "mV", "motor supply voltage"});
    v(m.temperature_cdeg, {"temperature_cdeg", "0.01 °C", "board temperature"});
    v(m.uptime_s, {"uptime_s", "s", "time since boot"});
  }
};

/// Generic reply to a command: which message (and which tag) and the outcome.
struct Ack {
  static constexpr MessageInfo kInfo{MessageId::ack, "Ack", Direction::node_to_host,
                                     "ack/nack of a command"};
  std::uint16_t tag = 0;
  MessageId request = MessageId::heartbeat;
  AckCode code = AckCode::ok;
  std::uint16_t detail = 0;
  bool operator==(const Ack&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "tag of the command being answered"});
    v(m.request, {"request", "", "message id of the command being answered"});
    v(m.code, {"code", "", "ok, or why it was refused"});
    v(m.detail, {"detail", "", "code-specific detail (axis, headlink::Error, ...)"});
  }
};

// ---- axis commands (each answered by Ack, Saccade by SaccadePlanned) -------------------

struct MoveAxis {
  static constexpr MessageInfo kInfo{MessageId::move_axis, "MoveAxis", Direction::host_to_node,
                                     "trapezoidal move of one axis to a position"};
  std::uint16_t tag = 0;
  AxisId axis = AxisId::pan;
  std::int32_t target = 0;
  std::int32_t max_velocity = 0;
  std::int32_t max_acceleration = 0;
  bool operator==(const MoveAxis&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the reply"});
    v(m.axis, {"axis", "", "axis to move"});
    v(m.target, {"target", "µrad | µm", "target position"});
    v(m.max_velocity, {"max_velocity", "µrad/s | µm/s", "profile limit; 0 = axis default"});
    v(m.max_acceleration,
      {"max_acceleration", "µrad/s² | µm/s²", "profile limit; 0 = axis default"});
  }
};

/// Synchronised move of the head axes: every selected axis starts together and arrives at the
/// same time (the slowest axis sets the duration; the others are slowed to match).
struct Saccade {
  static constexpr MessageInfo kInfo{MessageId::saccade, "Saccade", Direction::host_to_node,
                                     "synchronised multi-axis move of the head"};
  std::uint16_t tag = 0;
  std::uint8_t axis_mask = kHeadAxes;
  std::array<std::int32_t, kHeadAxisCount> target{};
  bool operator==(const Saccade&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in SaccadePlanned"});
    v(m.axis_mask, {"axis_mask", "bits", "bit i = head axis i takes part (bits 0-3)"});
    v(m.target, {"target", "µrad", "targets of pan, elevation, vergence_left, vergence_right"});
  }
};

struct SaccadePlanned {
  static constexpr MessageInfo kInfo{MessageId::saccade_planned, "SaccadePlanned",
                                     Direction::node_to_host,
                                     "reply to Saccade with the planned duration"};
  std::uint16_t tag = 0;
  AckCode code = AckCode::ok;
  std::uint32_t start_us = 0;
  std::uint32_t duration_us = 0;
  bool operator==(const SaccadePlanned&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "tag of the Saccade"});
    v(m.code, {"code", "", "ok, or why it was refused (then no motion)"});
    v(m.start_us, {"start_us", "µs", "node clock at which the motion starts"});
    v(m.duration_us, {"duration_us", "µs", "planned duration until every axis has arrived"});
  }
};

struct SetVelocity {
  static constexpr MessageInfo kInfo{MessageId::set_velocity, "SetVelocity",
                                     Direction::host_to_node,
                                     "velocity mode for one axis (steering rate, drive speed)"};
  std::uint16_t tag = 0;
  AxisId axis = AxisId::drive;
  std::int32_t velocity = 0;
  std::int32_t max_acceleration = 0;
  bool operator==(const SetVelocity&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the Ack"});
    v(m.axis, {"axis", "", "axis"});
    v(m.velocity, {"velocity", "µrad/s | µm/s", "velocity setpoint"});
    v(m.max_acceleration, {"max_acceleration", "µrad/s² | µm/s²", "ramp limit; 0 = axis default"});
  }
};

struct QuickStop {
  static constexpr MessageInfo kInfo{
      MessageId::quick_stop, "QuickStop", Direction::host_to_node,
      "decelerate the selected axes to rest at the quick-stop limit"};
  std::uint16_t tag = 0;
  std::uint8_t axis_mask = kAllAxes;
  bool operator==(const QuickStop&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the Ack"});
    v(m.axis_mask, {"axis_mask", "bits", "bit i = AxisId i"});
  }
};

struct EnableAxes {
  static constexpr MessageInfo kInfo{MessageId::enable_axes, "EnableAxes", Direction::host_to_node,
                                     "switch the power stage of the selected axes on or off"};
  std::uint16_t tag = 0;
  std::uint8_t axis_mask = 0;
  bool enable = false;
  bool operator==(const EnableAxes&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the Ack"});
    v(m.axis_mask, {"axis_mask", "bits", "bit i = AxisId i"});
    v(m.enable, {"enable", "", "true = enable (hold position), false = disable"});
  }
};

struct HomeAxes {
  static constexpr MessageInfo kInfo{MessageId::home_axes, "HomeAxes", Direction::host_to_node,
                                     "run the homing sequence of the selected axes"};
  std::uint16_t tag = 0;
  std::uint8_t axis_mask = 0;
  bool operator==(const HomeAxes&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the Ack (sent when homing has started)"});
    v(m.axis_mask, {"axis_mask", "bits", "bit i = AxisId i"});
  }
};

// ---- telemetry ---------------------------------------------------------------------------

/// Compact state of all six axes in one transfer (8 classic CAN frames, 1 FD frame): the
/// 200 Hz stream. Absent axes report AxisMode::absent and zeros.
struct AxisStates {
  static constexpr MessageInfo kInfo{MessageId::axis_states, "AxisStates", Direction::node_to_host,
                                     "compact state of every axis, periodic (default 200 Hz)"};
  std::uint32_t timestamp_us = 0;
  std::uint16_t seq = 0;
  std::array<std::int32_t, kAxisCount> position{};
  std::array<std::int16_t, kAxisCount> velocity{};
  std::array<std::int8_t, kAxisCount> effort_pct{};
  std::array<std::uint8_t, kAxisCount> status{};
  bool operator==(const AxisStates&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.timestamp_us, {"timestamp_us", "µs", "node clock when the axes were sampled"});
    v(m.seq, {"seq", "", "per-stream sequence number"});
    v(m.position, {"position", "µrad | µm", "position, indexed by AxisId"});
    v(m.velocity, {"velocity", "mrad/s | mm/s", "velocity, indexed by AxisId"});
    v(m.effort_pct, {"effort_pct", "%", "effort as % of the axis' limit"});
    v(m.status, {"status", "", "bits 0-2 AxisMode, bits 3-7 axis_fault bits 0-4"});
  }
};

/// Full-resolution state of one axis (diagnostics, lower rate).
struct AxisState {
  static constexpr MessageInfo kInfo{MessageId::axis_state, "AxisState", Direction::node_to_host,
                                     "detailed state of one axis"};
  std::uint32_t timestamp_us = 0;
  std::uint16_t seq = 0;
  AxisId axis = AxisId::pan;
  AxisMode mode = AxisMode::absent;
  std::int32_t position = 0;
  std::int32_t velocity = 0;
  std::int32_t setpoint = 0;
  std::int16_t effort_permille = 0;
  std::uint16_t fault_bits = 0;
  bool operator==(const AxisState&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.timestamp_us, {"timestamp_us", "µs", "node clock when sampled"});
    v(m.seq, {"seq", "", "per-stream sequence number"});
    v(m.axis, {"axis", "", "axis"});
    v(m.mode, {"mode", "", "drive state machine"});
    v(m.position, {"position", "µrad | µm", "measured position"});
    v(m.velocity, {"velocity", "µrad/s | µm/s", "measured velocity"});
    v(m.setpoint, {"setpoint", "µrad | µm", "trajectory setpoint this tick"});
    v(m.effort_permille, {"effort_permille", "‰", "effort as ‰ of the axis' limit"});
    v(m.fault_bits, {"fault_bits", "bits", "axis_fault:: bits"});
  }
};

/// Odometry of the bicycle model (rear axle centre; see the interfaces' frame conventions):
/// increments since the previous message and the pose integrated since boot or reset.
struct Odometry {
  static constexpr MessageInfo kInfo{MessageId::odometry, "Odometry", Direction::node_to_host,
                                     "odometry increments and integrated pose (default 200 Hz)"};
  std::uint32_t timestamp_us = 0;
  std::uint16_t seq = 0;
  std::int32_t delta_distance_um = 0;
  std::int32_t delta_heading_urad = 0;
  std::int32_t x_um = 0;
  std::int32_t z_um = 0;
  std::int32_t heading_urad = 0;
  bool operator==(const Odometry&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.timestamp_us, {"timestamp_us", "µs", "node clock at the end of the interval"});
    v(m.seq, {"seq", "", "per-stream sequence number"});
    v(m.delta_distance_um, {"delta_distance_um", "µm", "distance driven since the last message"});
    v(m.delta_heading_urad,
      {"delta_heading_urad", "µrad", "heading change since the last message"});
    v(m.x_um, {"x_um", "µm", "integrated x (world frame, left)"});
    v(m.z_um, {"z_um", "µm", "integrated z (world frame, forward at start)"});
    v(m.heading_urad, {"heading_urad", "µrad", "integrated heading φ, wrapped to (-π, π]"});
  }
};

/// Positions of every axis latched by the camera trigger edge.
struct CaptureEvent {
  static constexpr MessageInfo kInfo{MessageId::capture_event, "CaptureEvent",
                                     Direction::node_to_host,
                                     "axis positions latched at a camera trigger edge"};
  std::uint32_t timestamp_us = 0;
  std::uint16_t seq = 0;
  std::uint32_t frame_counter = 0;
  std::array<std::int32_t, kAxisCount> position{};
  bool operator==(const CaptureEvent&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.timestamp_us, {"timestamp_us", "µs", "node clock at the trigger edge"});
    v(m.seq, {"seq", "", "per-stream sequence number"});
    v(m.frame_counter, {"frame_counter", "", "trigger edges counted since boot"});
    v(m.position, {"position", "µrad | µm", "latched positions, indexed by AxisId"});
  }
};

struct TelemetryConfig {
  static constexpr MessageInfo kInfo{MessageId::telemetry_config, "TelemetryConfig",
                                     Direction::host_to_node, "set the rate of one stream"};
  std::uint16_t tag = 0;
  StreamId stream = StreamId::axis_states;
  std::uint16_t rate_hz = 0;
  bool operator==(const TelemetryConfig&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the Ack"});
    v(m.stream, {"stream", "", "stream to configure"});
    v(m.rate_hz, {"rate_hz", "Hz", "0 = off; the node rounds to a divisor of its servo rate"});
  }
};

// ---- time sync ---------------------------------------------------------------------------

/// NTP-like exchange: offset = ((t1 - t0) + (t2 - t3)) / 2 with t0 = host_send_us, t1 =
/// node_receive_us, t2 = node_transmit_us and t3 the host's receive time.
struct TimeSyncRequest {
  static constexpr MessageInfo kInfo{MessageId::time_sync_request, "TimeSyncRequest",
                                     Direction::host_to_node, "start of a clock exchange"};
  std::uint64_t host_send_us = 0;
  bool operator==(const TimeSyncRequest&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.host_send_us, {"host_send_us", "µs", "host clock at transmission (t0)"});
  }
};

struct TimeSyncResponse {
  static constexpr MessageInfo kInfo{MessageId::time_sync_response, "TimeSyncResponse",
                                     Direction::node_to_host, "reply to TimeSyncRequest"};
  std::uint64_t host_send_us = 0;
  std::uint64_t node_receive_us = 0;
  std::uint64_t node_transmit_us = 0;
  bool operator==(const TimeSyncResponse&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.host_send_us, {"host_send_us", "µs", "t0 echoed"});
    v(m.node_receive_us, {"node_receive_us", "µs", "node clock at reception (t1)"});
    v(m.node_transmit_us, {"node_transmit_us", "µs", "node clock at transmission (t2)"});
  }
};

// ---- parameters --------------------------------------------------------------------------

/// A typed parameter value: `raw` holds the bits (bool 0/1, int32 two's complement, float32
/// IEEE-754 bits).
struct ParamGet {
  static constexpr MessageInfo kInfo{MessageId::param_get, "ParamGet", Direction::host_to_node,
                                     "read a parameter; answered by ParamValue"};
  std::uint16_t tag = 0;
  std::uint16_t param_id = 0;
  bool operator==(const ParamGet&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in ParamValue"});
    v(m.param_id, {"param_id", "", "parameter id (firmware parameter table)"});
  }
};

struct ParamSet {
  static constexpr MessageInfo kInfo{MessageId::param_set, "ParamSet", Direction::host_to_node,
                                     "write a parameter (RAM); answered by ParamValue"};
  std::uint16_t tag = 0;
  std::uint16_t param_id = 0;
  ParamType type = ParamType::int32;
  std::uint32_t raw = 0;
  bool operator==(const ParamSet&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in ParamValue"});
    v(m.param_id, {"param_id", "", "parameter id"});
    v(m.type, {"type", "", "type of raw; must match the parameter's"});
    v(m.raw, {"raw", "", "value bits"});
  }
};

struct ParamValue {
  static constexpr MessageInfo kInfo{MessageId::param_value, "ParamValue", Direction::node_to_host,
                                     "value (after validation) of a parameter"};
  std::uint16_t tag = 0;
  std::uint16_t param_id = 0;
  ParamError error = ParamError::ok;
  ParamType type = ParamType::int32;
  std::uint32_t raw = 0;
  bool operator==(const ParamValue&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "tag of the ParamGet/ParamSet"});
    v(m.param_id, {"param_id", "", "parameter id"});
    v(m.error, {"error", "", "ok, or why the set was refused (value then unchanged)"});
    v(m.type, {"type", "", "type of the parameter"});
    v(m.raw, {"raw", "", "current value bits"});
  }
};

struct ParamSave {
  static constexpr MessageInfo kInfo{MessageId::param_save, "ParamSave", Direction::host_to_node,
                                     "persist every parameter to flash; answered by Ack"};
  std::uint16_t tag = 0;
  bool operator==(const ParamSave&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the Ack"});
  }
};

inline constexpr std::uint16_t kAllParams = 0xFFFF;

struct ParamReset {
  static constexpr MessageInfo kInfo{MessageId::param_reset, "ParamReset", Direction::host_to_node,
                                     "restore a parameter's default; answered by Ack"};
  std::uint16_t tag = 0;
  std::uint16_t param_id = kAllParams;
  bool operator==(const ParamReset&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the Ack"});
    v(m.param_id, {"param_id", "", "parameter id, 0xFFFF = all"});
  }
};

// ---- faults ------------------------------------------------------------------------------

inline constexpr std::uint8_t kNoAxis = 0xFF;

struct FaultReport {
  static constexpr MessageInfo kInfo{MessageId::fault_report, "FaultReport",
                                     Direction::node_to_host,
                                     "a fault was raised or cleared (sent on every change)"};
  std::uint32_t timestamp_us = 0;
  std::uint16_t seq = 0;
  FaultCode code = FaultCode::none;
  std::uint8_t axis = kNoAxis;
  bool active = false;
  std::int32_t detail = 0;
  bool operator==(const FaultReport&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.timestamp_us, {"timestamp_us", "µs", "node clock at the change"});
    v(m.seq, {"seq", "", "per-stream sequence number"});
    v(m.code, {"code", "", "fault"});
    v(m.axis, {"axis", "", "AxisId, or 0xFF for a node-level fault"});
    v(m.active, {"active", "", "true = raised, false = cleared"});
    v(m.detail, {"detail", "", "fault-specific value (error in µrad, current in mA, ...)"});
  }
};

inline constexpr std::uint16_t kAllFaults = 0xFFFF;

struct FaultClear {
  static constexpr MessageInfo kInfo{MessageId::fault_clear, "FaultClear", Direction::host_to_node,
                                     "clear latched faults whose cause is gone; answered by Ack"};
  std::uint16_t tag = 0;
  std::uint16_t code = kAllFaults;
  std::uint8_t axis = kNoAxis;
  bool operator==(const FaultClear&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in the Ack"});
    v(m.code, {"code", "", "FaultCode, or 0xFFFF = all"});
    v(m.axis, {"axis", "", "AxisId, or 0xFF = any"});
  }
};

// ---- bootloader (each step answered by BootAck) ----------------------------------------

inline constexpr std::size_t kBootChunkBytes = 128;

struct BootEnter {
  static constexpr MessageInfo kInfo{MessageId::boot_enter, "BootEnter", Direction::host_to_node,
                                     "reboot into the bootloader"};
  std::uint16_t tag = 0;
  std::uint32_t magic = kBootEnterMagic;
  bool operator==(const BootEnter&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in BootAck"});
    v(m.magic, {"magic", "", "must be 0x544F4F42 (\"BOOT\"), guards against stray frames"});
  }
};

struct BootErase {
  static constexpr MessageInfo kInfo{MessageId::boot_erase, "BootErase", Direction::host_to_node,
                                     "erase the application area for an image of this size"};
  std::uint16_t tag = 0;
  std::uint32_t image_size = 0;
  bool operator==(const BootErase&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in BootAck"});
    v(m.image_size, {"image_size", "bytes", "size of the image including its header"});
  }
};

struct BootWrite {
  static constexpr MessageInfo kInfo{MessageId::boot_write, "BootWrite", Direction::host_to_node,
                                     "write one chunk of the image"};
  std::uint16_t tag = 0;
  std::uint32_t offset = 0;
  Bytes<kBootChunkBytes> data{};
  bool operator==(const BootWrite&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in BootAck"});
    v(m.offset, {"offset", "bytes", "offset of data in the image; chunks go in order"});
    v(m.data, {"data", "", "image bytes"});
  }
};

struct BootVerify {
  static constexpr MessageInfo kInfo{MessageId::boot_verify, "BootVerify", Direction::host_to_node,
                                     "check the written image"};
  std::uint16_t tag = 0;
  std::uint32_t image_size = 0;
  std::uint32_t crc32 = 0;
  std::array<std::uint8_t, 32> sha256{};
  bool operator==(const BootVerify&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in BootAck"});
    v(m.image_size, {"image_size", "bytes", "bytes written"});
    v(m.crc32, {"crc32", "", "CRC-32 (IEEE) of the image"});
    v(m.sha256, {"sha256", "", "SHA-256 of the image"});
  }
};

struct BootJump {
  static constexpr MessageInfo kInfo{MessageId::boot_jump, "BootJump", Direction::host_to_node,
                                     "start the verified application"};
  std::uint16_t tag = 0;
  bool operator==(const BootJump&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "echoed in BootAck (sent before the jump)"});
  }
};

struct BootAck {
  static constexpr MessageInfo kInfo{MessageId::boot_ack, "BootAck", Direction::node_to_host,
                                     "outcome of a boot_* step"};
  std::uint16_t tag = 0;
  MessageId request = MessageId::boot_enter;
  BootError error = BootError::ok;
  std::uint32_t detail = 0;
  bool operator==(const BootAck&) const = default;
  template <class Self, class V>
  static constexpr void fields(Self& m, V& v) {
    v(m.tag, {"tag", "", "tag of the step"});
    v(m.request, {"request", "", "message id of the step"});
    v(m.error, {"error", "", "ok, or why the step failed"});
    v(m.detail, {"detail", "", "write: next expected offset; verify: computed CRC-32"});
  }
};

// ---- the catalogue -----------------------------------------------------------------------

template <class... Ms>
struct MessageList {
  static constexpr std::size_t kSize = sizeof...(Ms);
};

using Catalogue =
    MessageList<Hello, Heartbeat, NodeStatus, Ack, MoveAxis, Saccade, SaccadePlanned, SetVelocity,
                QuickStop, EnableAxes, HomeAxes, AxisStates, AxisState, Odometry, CaptureEvent,
                TelemetryConfig, TimeSyncRequest, TimeSyncResponse, ParamGet, ParamSet, ParamValue,
                ParamSave, ParamReset, FaultReport, FaultClear, BootEnter, BootErase, BootWrite,
                BootVerify, BootJump, BootAck>;

namespace detail {
template <class... Ms>
constexpr std::uint32_t schema_hash_of(MessageList<Ms...> /*list*/) {
  Fnv1a h;
  h.number(kProtocolMajor);
  h.number(kProtocolMinor);
  (hash_message<Ms>(h), ...);
  return h.h;
}
template <class... Ms>
constexpr const MessageInfo* find_info(MessageList<Ms...> /*list*/, std::uint8_t id) {
  const MessageInfo* found = nullptr;
  ((static_cast<std::uint8_t>(Ms::kInfo.id) == id ? (found = &Ms::kInfo, 0) : 0), ...);
  return found;
}
template <class... Ms>
constexpr bool ids_unique(MessageList<Ms...> /*list*/) {
  constexpr std::array<std::uint8_t, sizeof...(Ms)> ids{static_cast<std::uint8_t>(Ms::kInfo.id)...};
  for (std::size_t i = 0; i < ids.size(); ++i) {
    for (std::size_t j = i + 1; j < ids.size(); ++j) {
      if (ids[i] == ids[j]) return false;
    }
  }
  return true;
}
template <class... Ms>
constexpr bool sizes_fit(MessageList<Ms...> /*list*/) {
  return ((max_payload_size<Ms>() <= kMaxPayloadBytes) && ...);
}
}  // namespace detail

/// Hash of the whole catalogue (versions, every message's id, name, fields, types, units,
/// enum value names). Sent in Hello; equal versions with different hashes = schema_mismatch.
inline constexpr std::uint32_t kSchemaHash = detail::schema_hash_of(Catalogue{});

static_assert(detail::ids_unique(Catalogue{}), "two messages share an id");
static_assert(detail::sizes_fit(Catalogue{}), "a message exceeds kMaxPayloadBytes");

/// MessageInfo for an id, or nullptr if the id is not in this catalogue.
[[nodiscard]] constexpr const MessageInfo* find_message(std::uint8_t id) {
  return detail::find_info(Catalogue{}, id);
}
[[nodiscard]] constexpr bool is_known_message(std::uint8_t id) {
  return find_message(id) != nullptr;
}

// Size pins: changing any of these breaks the wire (and the golden vectors, and the bus load).
static_assert(max_payload_size<Hello>() == 28);
static_assert(max_payload_size<Heartbeat>() == 4);
static_assert(max_payload_size<NodeStatus>() == 20);
static_assert(max_payload_size<Ack>() == 6);
static_assert(max_payload_size<MoveAxis>() == 15);
static_assert(max_payload_size<Saccade>() == 19);
static_assert(max_payload_size<SaccadePlanned>() == 11);
static_assert(max_payload_size<SetVelocity>() == 11);
static_assert(max_payload_size<QuickStop>() == 3);
static_assert(max_payload_size<EnableAxes>() == 4);
static_assert(max_payload_size<HomeAxes>() == 3);
static_assert(max_payload_size<AxisStates>() == 54);
static_assert(max_payload_size<AxisState>() == 24);
static_assert(max_payload_size<Odometry>() == 26);
static_assert(max_payload_size<CaptureEvent>() == 34);
static_assert(max_payload_size<TelemetryConfig>() == 5);
static_assert(max_payload_size<TimeSyncRequest>() == 8);
static_assert(max_payload_size<TimeSyncResponse>() == 24);
static_assert(max_payload_size<ParamGet>() == 4);
static_assert(max_payload_size<ParamSet>() == 9);
static_assert(max_payload_size<ParamValue>() == 10);
static_assert(max_payload_size<ParamSave>() == 2);
static_assert(max_payload_size<ParamReset>() == 4);
static_assert(max_payload_size<FaultReport>() == 14);
static_assert(max_payload_size<FaultClear>() == 5);
static_assert(max_payload_size<BootEnter>() == 6);
static_assert(max_payload_size<BootErase>() == 6);
static_assert(max_payload_size<BootWrite>() == 7 + kBootChunkBytes);
static_assert(max_payload_size<BootVerify>() == 42);
static_assert(max_payload_size<BootJump>() == 2);
static_assert(max_payload_size<BootAck>() == 8);

// ---- dispatch ----------------------------------------------------------------------------

namespace detail {
template <class M, class Visitor>
constexpr bool dispatch_one(std::uint8_t id, std::span<const std::uint8_t> payload,
                            Visitor& visitor, Error& result) {
  if (static_cast<std::uint8_t>(M::kInfo.id) != id) return false;
  M m{};
  result = decode(payload, m);
  if (result == Error::ok) visitor(static_cast<const M&>(m));
  return true;
}
template <class Visitor, class... Ms>
constexpr Error dispatch_in(MessageList<Ms...> /*list*/, std::uint8_t id,
                            std::span<const std::uint8_t> payload, Visitor& visitor) {
  Error result = Error::unknown_message;
  (void)(dispatch_one<Ms>(id, payload, visitor, result) || ...);
  return result;
}
}  // namespace detail

/// Decodes a payload of message `id` into its struct and calls visitor(const M&). Returns
/// unknown_message for ids outside the catalogue (the visitor is not called), or the decode
/// error. Use an overload set; a generic fallback `[](const auto&) {}` ignores the rest.
template <class Visitor>
constexpr Error dispatch(std::uint8_t id, std::span<const std::uint8_t> payload,
                         Visitor&& visitor) {
  return detail::dispatch_in(Catalogue{}, id, payload, visitor);
}

template <class Visitor>
constexpr Error dispatch(MessageId id, std::span<const std::uint8_t> payload, Visitor&& visitor) {
  return dispatch(static_cast<std::uint8_t>(id), payload, static_cast<Visitor&&>(visitor));
}

/// A message payload with its addressing, as produced by either framing (CAN reassembly or
/// stream deframing) and consumed by the framing-agnostic dispatcher of the firmware core.
struct Envelope {
  std::uint8_t message_id = 0;
  std::uint8_t source = kNodeAnonymous;
  std::uint8_t destination = kNodeBroadcast;
  std::uint64_t timestamp_us = 0;  ///< receive time (first frame), from the caller's clock
  std::span<const std::uint8_t> payload{};
};

// ---- version compatibility ---------------------------------------------------------------

/// What one side knows of itself or learnt from the peer's Hello.
struct VersionInfo {
  std::uint8_t major = kProtocolMajor;
  std::uint8_t minor = kProtocolMinor;
  std::uint32_t schema_hash = kSchemaHash;
};

[[nodiscard]] constexpr VersionInfo local_version() {
  return {};
}

/// A Hello with this build's protocol version and schema hash filled in; the caller adds its
/// identity (firmware version, build id, board, node id, capabilities, boot counter).
[[nodiscard]] constexpr Hello local_hello() {
  Hello h;
  h.protocol_major = kProtocolMajor;
  h.protocol_minor = kProtocolMinor;
  h.schema_hash = kSchemaHash;
  return h;
}
[[nodiscard]] constexpr VersionInfo version_of(const Hello& h) {
  return {h.protocol_major, h.protocol_minor, h.schema_hash};
}

/// ok when the peer can be talked to: same major (a different minor is fine: fields are only
/// appended within a major); incompatible_version for a different major; schema_mismatch for
/// the same major.minor with a different catalogue hash.
[[nodiscard]] constexpr Error check_compatible(const VersionInfo& local, const VersionInfo& peer) {
  if (local.major != peer.major) return Error::incompatible_version;
  if (local.minor == peer.minor && local.schema_hash != peer.schema_hash) {
    return Error::schema_mismatch;
  }
  return Error::ok;
}

/// A fixed-capacity text buffer for messages in freestanding code.
template <std::size_t N>
class Text {
 public:
  constexpr Text& operator<<(std::string_view s) {
    for (const char c : s) {
      if (size_ + 1 < N) buf_[size_++] = c;
    }
    buf_[size_] = '\0';
    return *this;
  }
  constexpr Text& operator<<(std::uint32_t v) {
    std::array<char, 10> digits{};
    std::size_t n = 0;
    do {
      digits[n++] = static_cast<char>('0' + static_cast<char>(v % 10U));
      v /= 10U;
    } while (v != 0U && n < digits.size());
    while (n > 0)
      *this << std::string_view(&digits[--n], 1);
    return *this;
  }
  constexpr Text& hex(std::uint32_t v) {
    constexpr std::string_view kDigits = "0123456789abcdef";
    *this << "0x";
    for (int i = 7; i >= 0; --i)
      *this << kDigits.substr((v >> (4 * i)) & 0xFU, 1);
    return *this;
  }
  [[nodiscard]] constexpr std::string_view view() const { return {buf_.data(), size_}; }
  [[nodiscard]] const char* c_str() const { return buf_.data(); }

 private:
  std::array<char, N> buf_{};
  std::size_t size_ = 0;
};

/// Human text for a failed check_compatible(), naming both versions and what to do, e.g.
/// "head controller speaks headlink 2.1, this host speaks 1.0: update the host software ...".
/// `local_name`/`peer_name` say who is who ("this host" / "head controller").
template <std::size_t N = 256>
[[nodiscard]] constexpr Text<N> describe_mismatch(const VersionInfo& local, const VersionInfo& peer,
                                                  std::string_view local_name = "this host",
                                                  std::string_view peer_name = "head controller") {
  Text<N> t;
  const Error e = check_compatible(local, peer);
  t << peer_name << " speaks headlink " << std::uint32_t{peer.major} << "."
    << std::uint32_t{peer.minor};
  t << ", " << local_name << " speaks " << std::uint32_t{local.major} << "."
    << std::uint32_t{local.minor};
  if (e == Error::incompatible_version) {
    if (peer.major < local.major) {
      t << ": incompatible major versions; update the " << peer_name
        << " (for a head controller: `vergence flash`)";
    } else {
      t << ": incompatible major versions; update " << local_name
        << " to a release that speaks headlink " << std::uint32_t{peer.major} << ".x";
    }
  } else if (e == Error::schema_mismatch) {
    t << " but the catalogues differ (schema hash " << std::string_view{};
    t.hex(peer.schema_hash) << " vs ";
    t.hex(local.schema_hash) << "): one side was built from a modified protocol; rebuild both "
                                "from the same source (or flash the head controller with "
                                "`vergence flash`)";
  } else {
    t << ": compatible";
  }
  return t;
}

}  // namespace headlink
