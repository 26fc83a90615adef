#include "vergence/plant/limit_switch.hpp"

#include <gtest/gtest.h>

namespace vergence::plant {
namespace {

TEST(LimitSwitch, TripsAtThePositionAndReleasesAfterHysteresis) {
  LimitSwitchParams p;
  p.position_rad = 1.0;
  p.side = LimitSide::above;
  p.hysteresis_rad = 0.1;
  LimitSwitch s(p, 0.0);
  EXPECT_FALSE(s.active());
  s.update(0.999);
  EXPECT_FALSE(s.active());
  s.update(1.0);
  EXPECT_TRUE(s.active());
  s.update(0.95);  // inside the hysteresis band: still tripped
  EXPECT_TRUE(s.active());
  s.update(0.89);
  EXPECT_FALSE(s.active());
  s.update(0.95);  // coming back up through the band: still released
  EXPECT_FALSE(s.active());
}

TEST(LimitSwitch, LowerSwitchMirrors) {
  LimitSwitchParams p;
  p.position_rad = -1.0;
  p.side = LimitSide::below;
  p.hysteresis_rad = 0.1;
  LimitSwitch s(p, -2.0);  // powered on beyond the switch: tripped from the start
  EXPECT_TRUE(s.active());
  s.update(-0.95);
  EXPECT_TRUE(s.active());
  s.update(-0.85);
  EXPECT_FALSE(s.active());
}

TEST(LimitSwitch, StuckFaultsOverrideThePosition) {
  LimitSwitchParams p;
  p.position_rad = 1.0;
  LimitSwitch s(p, 0.0);
  s.set_fault(SwitchFault::stuck_active);
  EXPECT_TRUE(s.active());
  s.set_fault(SwitchFault::stuck_inactive);
  s.update(2.0);
  EXPECT_FALSE(s.active());
  s.set_fault(SwitchFault::none);
  EXPECT_TRUE(s.active());
}

}  // namespace
}  // namespace vergence::plant
