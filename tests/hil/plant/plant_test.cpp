#include "vergence/plant/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "vergence/plant/config.hpp"

namespace vergence::plant {
namespace {

RobotParams default_robot() {
  return load_robot_config(default_robot_config_path(VERGENCE_SOURCE_DIR));
}

TEST(Plant, TimeAdvancesByWholeTicks) {
  Plant plant(default_robot());
  EXPECT_EQ(plant.tick_period_ns(), 100000U);
  for (int k = 0; k < 10; ++k)
    plant.advance_tick();
  EXPECT_EQ(plant.time_us(), 1000U);
  EXPECT_EQ(plant.ticks(), 10U);
  EXPECT_EQ(plant.axis_count(), 6U);
  ASSERT_TRUE(plant.find_axis("vergence_right"));
  EXPECT_EQ(*plant.find_axis("vergence_right"), 3U);
  EXPECT_FALSE(plant.find_axis("tail"));
}

TEST(Plant, DriveAxisMovesTheVehicleForwardAndSteeringTurnsIt) {
  RobotParams params = default_robot();
  params.vehicle.slip = {};
  Plant plant(params);
  const std::size_t drive = *plant.find_axis("drive");
  const std::size_t steer = *plant.find_axis("steering");
  plant.axis(drive).set_bridge_enabled(true);
  plant.axis(drive).set_duty(0.3);
  for (int k = 0; k < 10000; ++k)
    plant.advance_tick();  // 1 s
  const auto& pose = plant.vehicle().pose();
  EXPECT_GT(pose.z_m, 0.05);
  EXPECT_NEAR(pose.x_m, 0.0, 1e-12);
  const double rolled = plant.axis(drive).state().output_angle_rad * params.vehicle.wheel_radius_m;
  EXPECT_NEAR(plant.vehicle().distance_m(), rolled, 1e-12);
  plant.axis(steer).set_bridge_enabled(true);
  plant.axis(steer).set_duty(0.5);
  for (int k = 0; k < 10000; ++k)
    plant.advance_tick();
  EXPECT_GT(plant.axis(steer).state().output_angle_rad, 0.1);
  EXPECT_GT(plant.vehicle().pose().heading_rad, 0.01);  // steering left turns left
  EXPECT_GT(plant.vehicle().pose().x_m, 0.0);
}

TEST(Plant, SameSeedIsBitIdenticalAndAnotherSeedIsNot) {
  auto run = [](std::uint64_t seed) {
    RobotParams params = default_robot();
    params.simulation.seed = seed;
    params.axes[0].encoder.noise_rad = 0.001;
    Plant plant(params);
    for (std::size_t i = 0; i < plant.axis_count(); ++i) {
      plant.axis(i).set_bridge_enabled(true);
      plant.axis(i).set_duty(0.1);
    }
    std::int64_t count_sum = 0;
    for (int k = 0; k < 3000; ++k) {
      plant.advance_tick();
      count_sum += plant.axis(0).encoder_count();
    }
    return std::tuple{plant.vehicle().pose().x_m, plant.vehicle().pose().z_m,
                      plant.axis(0).measured_current_a(), count_sum};
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(Plant, DefaultHeadReachesItsLimitSwitchesAndStopsAtTheHardStops) {
  Plant plant(default_robot());
  for (std::size_t i = 0; i < 4; ++i) {
    plant.axis(i).set_bridge_enabled(true);
    plant.axis(i).set_duty(0.2);
  }
  for (int k = 0; k < 20000; ++k)
    plant.advance_tick();  // 2 s at 20 % duty
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& axis = plant.axis(i);
    EXPECT_DOUBLE_EQ(axis.state().output_angle_rad, axis.params().hard_stop.max_rad)
        << axis.params().name;
    EXPECT_FALSE(axis.limit_active(0)) << axis.params().name;
    EXPECT_TRUE(axis.limit_active(1)) << axis.params().name;
  }
}

}  // namespace
}  // namespace vergence::plant
