// The mobile base: bicycle or tricycle kinematics with wheel slip (the interfaces file's model,
// shared with the firmware odometry and the SLAM motion model):
//   φ' = v·tan(s)/L,  x' = v·sin φ,  z' = v·cos φ,   reference point: the rear axle centre,
// v the rear axle speed, s the steering angle (positive left), L the wheelbase.
//
// The steering actuator and the drive wheel are ordinary axes of the plant (motor, gearbox,
// encoder); the vehicle turns their true output angles into a true pose. The firmware's odometry
// sees only the encoders, so the slip below is what makes odometry drift from the truth.
#pragma once

#include <cstdint>

#include "vergence/plant/params.hpp"
#include "vergence/plant/random.hpp"

namespace vergence::plant {

// Exact integration along an arc of constant curvature: travel `distance_m` along the heading
// while it turns by `heading_change_rad` (chord of the arc, so straight lines are exact too).
VehiclePose integrate_arc(const VehiclePose& pose, double distance_m, double heading_change_rad);

class Vehicle {
 public:
  Vehicle(const VehicleParams& params, std::uint64_t seed);

  // Advance over one step in which the drive wheel turned by `wheel_delta_rad` (its rim travels
  // r·Δθ) while the steering angle was `steering_rad`.
  void advance(double steering_rad, double wheel_delta_rad);

  const VehiclePose& pose() const { return pose_; }
  // The true distance travelled by the reference point (after slip), m.
  double distance_m() const { return distance_m_; }
  // The distance the wheel's rim has rolled (what an ideal odometer would read), m.
  double rolled_m() const { return rolled_m_; }
  const VehicleParams& params() const { return params_; }

 private:
  VehicleParams params_;
  Rng rng_;
  VehiclePose pose_;
  double distance_m_ = 0.0;
  double rolled_m_ = 0.0;
};

}  // namespace vergence::plant
