// Parameters of the physical models, one struct per component (ODrive's Config_t habit), with the
// defaults in one place. The defaults describe a small, plausible axis so that a test can build
// one without a config file; the robot's real numbers come from config/robot/*.yaml (config.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vergence::plant {

// Brushed DC motor, motor-shaft quantities. u = R i + L di/dt + Ke ω,  J ω' = Kt i − b ω − τ_c.
struct DcMotorParams {
  double resistance_ohm = 2.0;              // terminal resistance R
  double inductance_h = 0.0;                // terminal inductance L; 0 = neglected (i algebraic)
  double torque_constant_nm_per_a = 0.025;  // Kt
  double back_emf_v_s_per_rad = 0.025;      // Ke (equal to Kt in SI for an ideal motor)
  double rotor_inertia_kg_m2 = 1.0e-6;      // J_rotor
  double viscous_nm_s_per_rad = 0.0;        // bearing/brush viscous friction on the motor shaft
  double coulomb_nm = 0.0;                  // brush/bearing Coulomb friction on the motor shaft
};

// H-bridge, averaged over a PWM period: terminal voltage = duty · supply (duty in [−1, 1]).
struct HBridgeParams {
  double supply_v = 24.0;          // DC bus voltage
  double max_duty = 1.0;           // the bridge saturates at ±max_duty (bootstrap limits)
  double on_resistance_ohm = 0.0;  // two switches in series with the winding, added to R
};

// Gearbox between motor shaft and output. Output angle = motor angle / ratio (in mesh).
struct GearboxParams {
  double ratio = 1.0;         // motor revolutions per output revolution (> 0)
  double efficiency = 1.0;    // in (0, 1]; the load seen by the motor is scaled by 1/η
  double backlash_rad = 0.0;  // total free play at the output (0 = rigid mesh)
};

// The driven load on the output side, with its friction.
struct LoadParams {
  double inertia_kg_m2 = 1.0e-4;  // output-side inertia (the head link, an eye, the vehicle)
  double viscous_nm_s_per_rad = 0.0;
  double coulomb_nm = 0.0;  // kinetic Coulomb friction
  double static_nm = -1.0;  // breakaway friction; < 0 means "equal to coulomb_nm"
};

// Mechanical end stops on the output angle. The output cannot pass them; an impact is inelastic.
struct HardStopParams {
  bool enabled = false;  // continuous axes (the drive wheel) have none
  double min_rad = 0.0;
  double max_rad = 0.0;
};

// Current sense amplifier + ADC: reads the winding current.
struct CurrentSenseParams {
  double lsb_a = 0.001;   // ADC resolution in amps per count
  double range_a = 10.0;  // saturates at ±range_a
  double noise_a = 0.0;   // Gaussian noise, standard deviation (A)
  double offset_a = 0.0;  // amplifier offset (A)
};

// Incremental quadrature encoder.
enum class EncoderMount : std::uint8_t { motor, output };

struct EncoderParams {
  std::int64_t counts_per_rev = 4096;  // quadrature counts per revolution of the shaft it is on
  EncoderMount mount = EncoderMount::motor;
  double index_angle_rad = 0.0;    // shaft angle of the once-per-rev index mark
  double noise_rad = 0.0;          // Gaussian jitter on the sensed shaft angle (std dev, rad)
  double glitch_rate_hz = 0.0;     // mean rate of spurious/missed-count events
  std::int64_t glitch_counts = 1;  // size of each glitch (counts, sign random)
};

// A limit switch on the output angle, with hysteresis.
enum class LimitSide : std::uint8_t { below, above };

struct LimitSwitchParams {
  std::string name = "limit";
  double position_rad = 0.0;          // trips when the output reaches this angle ...
  LimitSide side = LimitSide::above;  // ... from below (kAbove: trips at θ ≥ position) or above
  double hysteresis_rad = 0.0;        // releases only this far back inside
};

struct AxisParams {
  std::string name = "axis";
  DcMotorParams motor;
  HBridgeParams bridge;
  GearboxParams gearbox;
  LoadParams load;
  HardStopParams hard_stop;
  CurrentSenseParams current_sense;
  EncoderParams encoder;
  std::vector<LimitSwitchParams> limit_switches;
  double initial_position_rad = 0.0;  // output angle at power-on (the encoder reads 0 there)
};

// Vehicle kinematics (the interfaces file's bicycle model, reference point the rear axle centre):
// φ' = v·tan(s)/L, x' = v·sin φ, z' = v·cos φ.
enum class VehicleKinematics : std::uint8_t {
  bicycle,   // rear wheel driven, front wheel steered: v = rim speed of the drive wheel
  tricycle,  // front wheel steered and driven: v = rim speed · cos(s) at the rear axle
};

struct VehicleSlipParams {
  // Longitudinal slip: each travelled distance Δd becomes Δd·(1 + bias) + σ_d·√|Δd|·n, so the
  // variance of the distance error grows linearly with distance (σ_d in √m).
  double longitudinal_bias = 0.0;
  double longitudinal_sigma_sqrt_m = 0.0;
  // Lateral slip: the heading change gains σ_φ·√|Δd|·n (σ_φ in rad/√m).
  double heading_sigma_rad_per_sqrt_m = 0.0;
};

struct VehiclePose {
  double x_m = 0.0;          // world x (to the left at the start)
  double z_m = 0.0;          // world z (forward at the start)
  double heading_rad = 0.0;  // φ, from +z towards +x
};

struct VehicleParams {
  bool enabled = true;
  VehicleKinematics kinematics = VehicleKinematics::bicycle;
  double wheelbase_m = 0.5;
  double wheel_radius_m = 0.1;
  std::string steering_axis = "steering";  // the axis whose output angle is the steering angle
  std::string drive_axis = "drive";        // the axis whose output turns the drive wheel
  VehicleSlipParams slip;
  VehiclePose initial_pose;
};

struct HeadGeometry {
  double interocular_m = 0.338;  // I, between the two vergence axes
  double height_m = 1.0;         // H, head centre above the ground
};

struct SimulationParams {
  double servo_rate_hz = 10000.0;  // the firmware tick; the plant advances once per tick
  std::uint32_t substeps = 4;      // plant substeps per tick (for friction, backlash, stops)
  std::uint64_t seed = 1;          // every noise source derives its stream from this
};

struct RobotParams {
  std::string name = "robot";
  SimulationParams simulation;
  HeadGeometry head;
  std::vector<AxisParams> axes;
  VehicleParams vehicle;
};

}  // namespace vergence::plant
