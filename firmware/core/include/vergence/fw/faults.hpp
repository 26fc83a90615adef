// Fault bits, their causes, reactions and recovery rules. docs/firmware.md has the same table;
// fault_description() is what telemetry decoders and logs print.
#pragma once

#include <cstdint>

namespace vergence::fw {

/// How the drive reacts to a fault.
enum class FaultReaction : std::uint8_t {
  disable_now,      ///< bridge off at once (the loop cannot be trusted to stop the axis)
  controlled_stop,  ///< decelerate at the quick-stop deceleration, then bridge off
};

/// Latched fault bits (per axis; the global ones are set on every affected axis).
namespace fault {
/// Host heartbeat not seen for heartbeat_timeout (default 100 ms) while an axis was driving.
/// Reaction: controlled stop, then disable. Clear: only once heartbeats arrive again.
inline constexpr std::uint32_t heartbeat_lost = 1u << 0;
/// |reference - position| above following_error_limit while in closed loop.
/// Reaction: disable now. Clear: any time.
inline constexpr std::uint32_t following_error = 1u << 1;
/// Encoder moved more than encoder_jump_limit counts in one tick (noise, a loose connector, a
/// counter reset). Reaction: disable now, and the homing is forgotten. Clear: any time; the
/// axis must be homed again.
inline constexpr std::uint32_t encoder_jump = 1u << 2;
/// A limit switch active while the reference moves into it (outside homing).
/// Reaction: controlled stop (braking is shorter than coasting into the end stop), then
/// disable. Clear: any time; afterwards only motion away from the switch is allowed.
inline constexpr std::uint32_t limit_switch = 1u << 3;
/// PWM duty at the effort limit for longer than effort_timeout (jam, stall, missing supply).
/// Reaction: disable now. Clear: any time.
inline constexpr std::uint32_t effort_limit = 1u << 4;
/// The parameter sector failed its checks at boot (bad magic, CRC, length or version); the
/// defaults are in use. Reaction: axes cannot be enabled. Clear: a clear request (accepting the
/// defaults) or a successful parameter save.
inline constexpr std::uint32_t parameter_store_corrupt = 1u << 5;
/// Homing found neither index nor switch within homing_max_travel. Reaction: controlled stop.
/// Clear: any time.
inline constexpr std::uint32_t homing_failed = 1u << 6;
/// The emergency-stop input is active. Reaction: disable now. Clear: once the input is released.
inline constexpr std::uint32_t emergency_stop = 1u << 7;
/// A controlled stop did not reach rest in the time it should have. Reaction: disable now.
/// Clear: any time.
inline constexpr std::uint32_t stop_timeout = 1u << 8;

inline constexpr std::uint32_t kAll = (1u << 9) - 1;
}  // namespace fault

/// Short name of a single fault bit ("heartbeat_lost", ...), or "unknown".
const char* fault_name(std::uint32_t bit);
/// One-line cause, reaction and recovery rule of a single fault bit.
const char* fault_description(std::uint32_t bit);
/// The reaction to a fault bit.
FaultReaction fault_reaction(std::uint32_t bit);

}  // namespace vergence::fw
