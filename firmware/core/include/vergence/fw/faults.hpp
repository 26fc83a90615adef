// Fault bits of the core: the causes declared in the headlink fault catalogue
// (headlink/faults.hpp, with their names, causes, reactions and recovery rules; docs/protocol.md,
// "Faults", prints them). fault_description() is what telemetry decoders and logs print.
#pragma once

#include <cstdint>

#include "headlink/faults.hpp"

namespace vergence::fw {

/// How the drive reacts to a fault.
enum class FaultReaction : std::uint8_t {
  disable_now,      ///< bridge off at once (the loop cannot be trusted to stop the axis)
  controlled_stop,  ///< decelerate at the quick-stop deceleration, then bridge off
};

/// Latched fault bits (per axis; the global ones are set on every affected axis).
namespace fault {
using headlink::bit_of;
using headlink::NodeFault;
inline constexpr std::uint32_t heartbeat_lost = bit_of(NodeFault::heartbeat_lost);
inline constexpr std::uint32_t following_error = bit_of(NodeFault::following_error);
inline constexpr std::uint32_t encoder_jump = bit_of(NodeFault::encoder_jump);
inline constexpr std::uint32_t limit_switch = bit_of(NodeFault::limit_switch);
inline constexpr std::uint32_t effort_limit = bit_of(NodeFault::effort_limit);
inline constexpr std::uint32_t parameter_store_corrupt = bit_of(NodeFault::parameter_store_corrupt);
inline constexpr std::uint32_t homing_failed = bit_of(NodeFault::homing_failed);
inline constexpr std::uint32_t emergency_stop = bit_of(NodeFault::emergency_stop);
inline constexpr std::uint32_t stop_timeout = bit_of(NodeFault::stop_timeout);

inline constexpr std::uint32_t kAll = headlink::kAllNodeFaults;
}  // namespace fault

/// Short name of a single fault bit ("heartbeat_lost", ...), or "unknown".
const char* fault_name(std::uint32_t bit);
/// One-line cause, reaction and recovery rule of a single fault bit.
const char* fault_description(std::uint32_t bit);
/// The reaction to a fault bit.
FaultReaction fault_reaction(std::uint32_t bit);

}  // namespace vergence::fw
