// The fault vocabulary, declared once: the head controller's own fault causes (latched per
// axis; FaultReport.detail carries the cause's bit), the wire's FaultCode each one is reported
// as, the axis_fault bit it shows in AxisState.fault_bits, and the names, descriptions and
// recovery rules that the firmware, the host and the docs (docs/protocol.md, "Faults") print.
// The firmware's fault bits (vergence/fw/faults.hpp) and its mapping to the wire
// (dispatcher.cpp) are derived from this list.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "headlink/messages.hpp"

namespace headlink {

/// The head controller's fault causes. Bit i of a latched fault word is NodeFault i.
enum class NodeFault : std::uint8_t {
  heartbeat_lost,
  following_error,
  encoder_jump,
  limit_switch,
  effort_limit,
  parameter_store_corrupt,
  homing_failed,
  emergency_stop,
  stop_timeout,
};

[[nodiscard]] constexpr std::uint32_t bit_of(NodeFault f) {
  return 1U << static_cast<unsigned>(f);
}

/// One fault cause and everything said about it.
struct FaultCause {
  NodeFault fault;
  std::string_view name;
  FaultCode code;           ///< how FaultReport and NodeStatus.active_faults report it
  std::uint16_t axis_bits;  ///< axis_fault bits it sets in AxisState.fault_bits (0: none)
  bool controlled_stop;     ///< reaction: brake to rest first (else the bridge goes off at once)
  std::string_view cause;
  std::string_view reaction;
  std::string_view recovery;
  std::string_view summary;  ///< one line: cause, reaction and recovery
};

inline constexpr std::array<FaultCause, 9> kFaultCauses{{
    {NodeFault::heartbeat_lost, "heartbeat_lost", FaultCode::watchdog_expired,
     axis_fault::kWatchdog, true,
     "no host heartbeat for `heartbeat_timeout_s` (100 ms) while an axis drives",
     "controlled stop, then disable", "clear once heartbeats arrive again",
     "host heartbeat lost: controlled stop then disable; clears once heartbeats resume"},
    {NodeFault::following_error, "following_error", FaultCode::following_error,
     axis_fault::kFollowingError, false,
     "\\|reference − position\\| > `following_error_rad` in closed loop", "disable now",
     "clear any time", "position error above the following-error limit: disabled; clear any time"},
    {NodeFault::encoder_jump, "encoder_jump", FaultCode::encoder, axis_fault::kEncoder, false,
     "more than `encoder_jump_counts` in one tick", "disable now, homing forgotten",
     "clear, then home again",
     "implausible encoder jump: disabled, homing lost; clear, then home again"},
    {NodeFault::limit_switch, "limit_switch", FaultCode::limit_switch, axis_fault::kLimitSwitch,
     true, "a limit switch active while the reference moves into it (outside homing)",
     "controlled stop, then disable", "clear; then only motion away from the switch",
     "limit switch hit while moving into it: stopped, disabled; clear, then move away"},
    {NodeFault::effort_limit, "effort_limit", FaultCode::overcurrent, axis_fault::kOvercurrent,
     false, "duty at `effort_limit` for longer than `effort_timeout_s` (jam, stall)", "disable now",
     "clear any time", "effort at its limit for too long (jam or stall): disabled; clear any time"},
    {NodeFault::parameter_store_corrupt, "parameter_store_corrupt", FaultCode::param_store_corrupt,
     0, false, "the store failed its checks at boot (magic, CRC, length, newer layout)",
     "no axis can be enabled; defaults in use",
     "clear (accepting the defaults) or a successful save",
     "parameter store corrupt, defaults in use: clear to accept them, or save"},
    {NodeFault::homing_failed, "homing_failed", FaultCode::homing_failed, axis_fault::kNotHomed,
     true, "no index/switch within `homing_max_travel_rad`", "controlled stop", "clear any time",
     "homing found no index or switch within the maximum travel: stopped; clear"},
    {NodeFault::emergency_stop, "emergency_stop", FaultCode::internal, 0, false,
     "the e-stop input is active", "disable now", "clear once the input is released",
     "emergency-stop input active: disabled; clears once the input is released"},
    {NodeFault::stop_timeout, "stop_timeout", FaultCode::internal, 0, false,
     "a controlled stop took longer than 2·v_max/decel + 50 ms", "disable now", "clear any time",
     "controlled stop took too long: disabled; clear any time"},
}};

/// Every cause's bit.
inline constexpr std::uint32_t kAllNodeFaults = (1U << kFaultCauses.size()) - 1;

/// The cause of a single fault bit, or nullptr.
[[nodiscard]] constexpr const FaultCause* find_fault_cause(std::uint32_t bit) {
  for (const FaultCause& c : kFaultCauses) {
    if (bit_of(c.fault) == bit) return &c;
  }
  return nullptr;
}

/// The wire code a single fault bit is reported as (`internal` for a bit without a cause).
[[nodiscard]] constexpr FaultCode fault_code_of(std::uint32_t bit) {
  const FaultCause* c = find_fault_cause(bit);
  return c != nullptr ? c->code : FaultCode::internal;
}

/// The fault bits a wire code stands for (FaultClear.code); kAllNodeFaults for kAllFaults, 0
/// for a code no cause is reported as.
[[nodiscard]] constexpr std::uint32_t fault_mask_of(std::uint16_t wire_code) {
  if (wire_code == kAllFaults) return kAllNodeFaults;
  std::uint32_t mask = 0;
  for (const FaultCause& c : kFaultCauses) {
    if (static_cast<std::uint16_t>(c.code) == wire_code) mask |= bit_of(c.fault);
  }
  return mask;
}

/// The axis_fault bits of a latched fault word (not_homed also for an axis not yet homed).
[[nodiscard]] constexpr std::uint16_t axis_fault_bits_of(std::uint32_t faults, bool homed) {
  std::uint16_t bits = homed ? 0 : axis_fault::kNotHomed;
  for (const FaultCause& c : kFaultCauses) {
    if ((faults & bit_of(c.fault)) != 0) bits = static_cast<std::uint16_t>(bits | c.axis_bits);
  }
  return bits;
}

/// What each wire FaultCode means, indexed by its value.
inline constexpr std::array<std::string_view, EnumTraits<FaultCode>::kNames.size()>
    kFaultCodeMeanings{
        "no fault",
        "no host heartbeat within the watchdog timeout",
        "position error above the axis' following-error limit",
        "effort or current held at its limit",
        "a limit switch hit while moving into it",
        "implausible encoder reading",
        "motor supply below its minimum",
        "board or motor too hot",
        "homing found no index or switch",
        "the CAN controller went bus-off",
        "the parameter store failed its checks at boot; defaults in use",
        "a cause without a code of its own (the cause's bit is in FaultReport.detail)",
    };

/// "watchdog_expired, following_error": the FaultCode names of the bits of
/// NodeStatus.active_faults (a bit beyond the codes by its number), empty for none.
template <std::size_t N = 256>
[[nodiscard]] constexpr Text<N> active_fault_names(std::uint32_t active_faults) {
  const auto& names = EnumTraits<FaultCode>::kNames;
  Text<N> t;
  bool first = true;
  for (std::uint32_t i = 1; i < 32; ++i) {
    if ((active_faults & (1U << i)) == 0) continue;
    if (!first) t << ", ";
    first = false;
    if (i < names.size()) {
      t << names[i];
    } else {
      t << i;
    }
  }
  return t;
}

/// The axis_fault bits (AxisState.fault_bits) with their names.
struct AxisFaultBit {
  std::uint16_t mask;
  std::string_view name;
};
inline constexpr std::array<AxisFaultBit, 8> kAxisFaultBits{{
    {axis_fault::kNotHomed, "not_homed"},
    {axis_fault::kLimitSwitch, "limit_switch"},
    {axis_fault::kFollowingError, "following_error"},
    {axis_fault::kOvercurrent, "overcurrent"},
    {axis_fault::kEncoder, "encoder"},
    {axis_fault::kSoftLimit, "soft_limit"},
    {axis_fault::kWatchdog, "watchdog"},
    {axis_fault::kOverTemperature, "over_temperature"},
}};

namespace detail {
constexpr bool fault_causes_in_order() {
  for (std::size_t i = 0; i < kFaultCauses.size(); ++i) {
    if (static_cast<std::size_t>(kFaultCauses[i].fault) != i) return false;
  }
  return true;
}
}  // namespace detail
static_assert(detail::fault_causes_in_order(), "kFaultCauses lists NodeFault in order");

}  // namespace headlink
