#include "vergence/fw/faults.hpp"

namespace vergence::fw {

const char* fault_name(std::uint32_t bit) {
  switch (bit) {
    case fault::heartbeat_lost:
      return "heartbeat_lost";
    case fault::following_error:
      return "following_error";
    case fault::encoder_jump:
      return "encoder_jump";
    case fault::limit_switch:
      return "limit_switch";
    case fault::effort_limit:
      return "effort_limit";
    case fault::parameter_store_corrupt:
      return "parameter_store_corrupt";
    case fault::homing_failed:
      return "homing_failed";
    case fault::emergency_stop:
      return "emergency_stop";
    case fault::stop_timeout:
      return "stop_timeout";
    default:
      return "unknown";
  }
}

const char* fault_description(std::uint32_t bit) {
  switch (bit) {
    case fault::heartbeat_lost:
      return "host heartbeat lost: controlled stop then disable; clears once heartbeats resume";
    case fault::following_error:
      return "position error above the following-error limit: disabled; clear any time";
    case fault::encoder_jump:
      return "implausible encoder jump: disabled, homing lost; clear, then home again";
    case fault::limit_switch:
      return "limit switch hit while moving into it: stopped, disabled; clear, then move away";
    case fault::effort_limit:
      return "effort at its limit for too long (jam or stall): disabled; clear any time";
    case fault::parameter_store_corrupt:
      return "parameter store corrupt, defaults in use: clear to accept them, or save";
    case fault::homing_failed:
      return "homing found no index or switch within the maximum travel: stopped; clear";
    case fault::emergency_stop:
      return "emergency-stop input active: disabled; clears once the input is released";
    case fault::stop_timeout:
      return "controlled stop took too long: disabled; clear any time";
    default:
      return "unknown fault bit";
  }
}

FaultReaction fault_reaction(std::uint32_t bit) {
  switch (bit) {
    case fault::heartbeat_lost:
    case fault::homing_failed:
    case fault::limit_switch:
      return FaultReaction::controlled_stop;
    default:
      return FaultReaction::disable_now;
  }
}

}  // namespace vergence::fw
