// A limit switch on an output angle, with hysteresis and the faults of a real one (stuck).
#pragma once

#include <cstdint>

#include "vergence/plant/params.hpp"

namespace vergence::plant {

enum class SwitchFault : std::uint8_t { none, stuck_active, stuck_inactive };

class LimitSwitch {
 public:
  LimitSwitch() = default;
  LimitSwitch(const LimitSwitchParams& params, double initial_angle_rad);

  // Follow the true output angle: trips at the position, releases hysteresis_rad back inside.
  void update(double angle_rad);

  // What the firmware reads (true = tripped), including a stuck fault.
  bool active() const {
    switch (fault_) {
      case SwitchFault::stuck_active:
        return true;
      case SwitchFault::stuck_inactive:
        return false;
      case SwitchFault::none:
        break;
    }
    return tripped_;
  }

  void set_fault(SwitchFault fault) { fault_ = fault; }
  const LimitSwitchParams& params() const { return params_; }

 private:
  LimitSwitchParams params_{};
  bool tripped_ = false;
  SwitchFault fault_ = SwitchFault::none;
};

}  // namespace vergence::plant
