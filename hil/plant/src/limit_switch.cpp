#include "vergence/plant/limit_switch.hpp"

namespace vergence::plant {

LimitSwitch::LimitSwitch(const LimitSwitchParams& params, double initial_angle_rad)
    : params_(params) {
  update(initial_angle_rad);
}

void LimitSwitch::update(double angle_rad) {
  const double trip = params_.position_rad;
  const double hyst = params_.hysteresis_rad;
  if (params_.side == LimitSide::above) {
    if (angle_rad >= trip) {
      tripped_ = true;
    } else if (angle_rad < trip - hyst) {
      tripped_ = false;
    }
  } else {
    if (angle_rad <= trip) {
      tripped_ = true;
    } else if (angle_rad > trip + hyst) {
      tripped_ = false;
    }
  }
}

}  // namespace vergence::plant
